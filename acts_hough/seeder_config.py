"""One path from a command's options to the HoughConfig the engine runs, for every
command (``chain``, ``process``, ``show``, the benchmarks) and ``addHoughSeeding``.

Precedence, each step over the ones before it (written here only):

1. the defaults: ``HoughConfig()``, or a run's recorded config (``show`` of a run);
2. the detector: its layer table and its field (a chain's detector, or what a dataset says
   of its events: ``build_data_config``);
3. the preset: what a data format implies (``PRESETS``; colliderml: ODD ids, 3 T, the
   barrel long strips' coarse z);
4. the named options: ``--detector``, ``--bfield``, ``--threads``, ``--model``, ``--force-model``,
   ``--cnn-threshold``, ``--cnn-threads``, ``--classify`` (``NAMED_OPTIONS``);
5. the ``--set section.field=value`` settings, in their order.

Last, the classifier's model is resolved (``acts_hough.hough.classifier.resolve_model``):
the config names the file the engine loads, and ``summary.json`` records it
(``config_dict``).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, fields, is_dataclass, replace

from acts_hough.hough.classifier import ModelNotFound, resolve_model
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.layers import DetectorProfile
from acts_hough.io.colliderml import colliderml_config


@dataclass(frozen=True)
class Preset:
    """What a data format implies for the seeder, and for reading its events."""

    name: str
    #: HoughConfig -> HoughConfig: the settings the data need
    apply: object
    #: the data's barrel long-strip points carry z only to their strip's centre
    #: (SpacePoints.coarse_z); read when the events are read, not by the engine
    coarse_z: bool


def _colliderml(config: HoughConfig) -> HoughConfig:
    ref = colliderml_config()  # the io module's definition of the format
    return replace(config, detector=ref.detector, seeds=replace(config.seeds, coarse_z_mm=ref.seeds.coarse_z_mm)
                   ).with_field(ref.accumulator.bfield_tesla)


PRESETS = {
    "colliderml": Preset("colliderml", _colliderml, coarse_z=True),
    "none": Preset("none", lambda config: config, coarse_z=False),
}


def preset(name: str) -> Preset:
    try:
        return PRESETS[name]
    except KeyError:
        raise ValueError(f"unknown preset {name!r}; known: {', '.join(PRESETS)}") from None


#: the named options of the commands (argparse's dest) and the field each sets
NAMED_OPTIONS = {
    "detector": "detector",
    "bfield": "accumulator.bfield_tesla",
    "threads": "n_threads",
    "model": "classifier.model",
    "cnn_threshold": "classifier.threshold",
    "cnn_threads": "classifier.n_threads",
    "classify": "classify",
    "force_model": "classifier.force",
}


def build_config(*, base: HoughConfig | None = None, detector: tuple[str, float] | None = None,
                 preset_name: str | None = None, named: dict | None = None, settings=()) -> HoughConfig:
    """The HoughConfig of a command's options, in the module's order of precedence.

    ``detector``: (profile name, field in T) of a chain's detector; ``preset_name``: a
    key of PRESETS; ``named``: {dest: value} of the named options given (a key of
    NAMED_OPTIONS; an option not given is absent, never None); ``settings``:
    'section.field=value' strings. ValueError names the option that fails."""
    config = HoughConfig() if base is None else base
    if detector is not None:
        profile, field = detector
        config = replace(config, detector=profile).with_field(float(field))
    if preset_name is not None:
        config = preset(preset_name).apply(config)
    for dest, value in (named or {}).items():
        if dest not in NAMED_OPTIONS:
            raise ValueError(f"unknown option {dest!r}; known: {', '.join(NAMED_OPTIONS)}")
        config = set_value(config, NAMED_OPTIONS[dest], value, f"--{dest.replace('_', '-')} {value}")
    config = apply_settings(config, settings)
    config.profile  # noqa: B018 - an unknown detector fails here, naming it
    try:
        return resolved(config)
    except ModelNotFound as e:
        if any(item.strip().startswith("classifier.model") for item in settings):
            raise ModelNotFound(f"--set classifier.model: {e}") from None
        raise ModelNotFound(f"--model: {e}" if "model" in (named or {}) else f"classifier model: {e}") from None


#: the preset of events that do not describe themselves (ColliderML's files)
DEFAULT_PRESET = "colliderml"


def build_data_config(description: dict | None, *, preset_name: str | None = None, named: dict | None = None,
                      settings=()) -> tuple[HoughConfig, str]:
    """(HoughConfig, preset) for events read from files: where the data describe
    themselves (``description``: acts_hough.io.description, a chain's dataset) their
    detector and field are step 2 and their preset step 3; else the preset is
    ``preset_name`` or DEFAULT_PRESET. ``preset_name`` (given: over the data's), the named
    options and ``settings`` go on as in build_config. ValueError where the result would
    seed the data in another field or with another detector's layer table than theirs
    (an explicit option against what the data say: their curves would not be found)."""
    if description is None:
        name = preset_name or DEFAULT_PRESET
        return build_config(preset_name=name, named=named, settings=settings), name
    name = preset_name or description["preset"]
    detector, field = description["detector"], float(description["bfield_tesla"])
    source = f"the data's description ({description['writer']})"
    from acts_hough.hough.layers import PROFILES

    if detector not in PROFILES:
        raise ValueError(f"{source} names the detector {detector!r}, whose layer table acts-hough does not "
                         f"know by name (known: {', '.join(sorted(PROFILES))})")
    config = build_config(detector=(detector, field), preset_name=name, named=named, settings=settings)
    if abs(config.accumulator.bfield_tesla - field) > 0.01 * field:
        raise ValueError(f"the seeder's field would be {config.accumulator.bfield_tesla:g} T (the preset {name!r}, "
                         f"--bfield or --set), but {source} says the events were made in {field:g} T: in another "
                         "field it looks for other curves")
    if config.profile.name != detector:
        raise ValueError(f"the seeder's layer table would be {config.profile.name!r}, but {source} says the events "
                         f"are of the {detector!r} detector")
    return config, name


def named_options(args, skip=()) -> dict:
    """{dest: value} of the named options an argparse Namespace holds (the option
    groups of acts_hough.cli_options leave an option not given out of it); ``skip``:
    those the command reads otherwise (the chain's --detector is its detector)."""
    return {dest: getattr(args, dest) for dest in NAMED_OPTIONS if hasattr(args, dest) and dest not in skip}


def resolved(config: HoughConfig) -> HoughConfig:
    """``config`` with its classifier's model as the file it names (None: no network)."""
    path = resolve_model(config.classifier.model)
    model = None if path is None else str(path)
    if model == config.classifier.model:
        return config
    return replace(config, classifier=replace(config.classifier, model=model))


# ------------------------------------------------------------ --set settings


def apply_settings(config, settings):
    """``config`` with 'section.field=value' settings (values in JSON, else strings)."""
    for item in settings:
        key, sep, raw = item.partition("=")
        if not sep:
            raise ValueError(f"--set {item!r}: expected section.field=value")
        try:
            value = json.loads(raw)
        except ValueError:
            value = raw
        config = set_value(config, key.strip(), value, f"--set {item!r}")
    return config


def set_value(config, key: str, value, what: str):
    """``config`` with the field ``key`` (``section.field``) set to ``value``, checked
    against the field's type and the config's own checks; ``what`` names the option in
    the error."""
    if isinstance(value, list):
        value = tuple(value)

    def set_in(obj, path):
        names = {f.name for f in fields(obj)}
        if path[0] not in names:
            raise ValueError(f"{what}: {type(obj).__name__} has no field {path[0]!r}; "
                             f"known: {', '.join(sorted(names))}")
        if len(path) == 1:
            return _replace_named(obj, path[0], _typed_like(getattr(obj, path[0]), value, what), what)
        inner = getattr(obj, path[0])
        if not is_dataclass(inner):
            raise ValueError(f"{what}: {path[0]!r} is not a section")
        return _replace_named(obj, path[0], set_in(inner, path[1:]), what)

    return set_in(config, key.split("."))


def _replace_named(obj, name, value, what: str):
    """``obj`` with ``name`` set: the config's own checks (of the field, and those across
    the sections, HoughConfig's) named by the option that failed them."""
    try:
        return replace(obj, **{name: value})
    except (TypeError, ValueError) as e:
        raise ValueError(f"{what}: {e}") from None


def _typed_like(current, value, what: str):
    """``value`` as the type of the field's current value: a clear error for
    ``n_phi=abc`` instead of a TypeError deep in the config's checks."""
    def wrong(expected):
        return ValueError(f"{what}: expected {expected}, got {value!r}")

    if is_dataclass(current):
        raise ValueError(f"{what}: this is a section; set one of its fields "
                         f"({', '.join(f.name for f in fields(current))})")
    if isinstance(current, bool):
        if not isinstance(value, bool):
            raise wrong("true or false")
        return value
    if isinstance(current, int):
        if isinstance(value, bool) or not isinstance(value, int):
            raise wrong("an integer")
        return value
    if isinstance(current, float):
        # JSON's reader takes NaN and Infinity, which pass every ``value < low`` check
        if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value):
            raise wrong("a finite number")
        return float(value)
    if isinstance(current, tuple) and not isinstance(value, tuple):
        raise wrong("a JSON list, e.g. [1, 2]")
    return value  # strings, None (optional fields) and the rest: the config checks them


# ------------------------------------------------------------ summary.json


def config_dict(config) -> dict:
    """The config as JSON, nested by section (``hough_config.accumulator.bfield_tesla``);
    the detector by its profile's name."""
    out = {}
    for f in fields(config):
        value = getattr(config, f.name)
        if isinstance(value, DetectorProfile):
            value = value.name
        elif is_dataclass(value):
            value = config_dict(value)
        elif isinstance(value, tuple):
            value = list(value)
        out[f.name] = value
    return out


def config_from_dict(data: dict, template=None):
    """The config ``config_dict`` wrote (a section a later version added keeps its
    defaults); each section built at once, so that no check sees half a config."""
    template = HoughConfig() if template is None else template
    known = {f.name: getattr(template, f.name) for f in fields(template)}
    unknown = set(data) - set(known)
    if unknown:
        raise ValueError(f"{type(template).__name__} has no field {', '.join(sorted(unknown))}")
    values = {}
    for name, value in data.items():
        current = known[name]
        if is_dataclass(current):
            values[name] = config_from_dict(value, current)
        else:
            values[name] = tuple(value) if isinstance(value, list) else value
    return replace(template, **values)
