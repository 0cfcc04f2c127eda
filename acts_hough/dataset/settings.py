"""The seeder's configuration from a preset and 'section.field=value' settings (the
``--set`` of ``process``, ``chain`` and ``show``), each value checked against its field."""

from __future__ import annotations

import json
import math
from dataclasses import fields, is_dataclass, replace

from acts_hough.hough.config import HoughConfig
from acts_hough.io.colliderml import colliderml_config


def build_config(preset="colliderml", bfield=None, detector=None, threads=1, settings=()):
    """HoughConfig from a preset and overrides; ``settings``: 'section.field=value'."""
    if preset == "colliderml":
        cfg = colliderml_config()
    elif preset in (None, "none", "default"):
        cfg = HoughConfig()
    else:
        raise ValueError(f"unknown preset {preset!r}; known: colliderml, none")
    if detector is not None:
        cfg = replace(cfg, detector=detector)
        cfg.profile  # noqa: B018 - validates the name
    if bfield is not None:
        cfg = cfg.with_field(float(bfield))
    cfg = replace(cfg, n_threads=int(threads))
    return apply_settings(cfg, settings)


def preset_coarse_z(preset) -> bool:
    """Whether a preset's data mark the barrel long-strip points as coarse in z."""
    return preset == "colliderml"


def apply_settings(cfg, settings):
    """``cfg`` with 'section.field=value' overrides (values in JSON, else strings)."""
    for item in settings:
        cfg = _apply_setting(cfg, item)
    return cfg


def _apply_setting(cfg, item: str):
    key, sep, raw = item.partition("=")
    if not sep:
        raise ValueError(f"--set {item!r}: expected section.field=value")
    try:
        value = json.loads(raw)
    except ValueError:
        value = raw
    if isinstance(value, list):
        value = tuple(value)
    path = key.strip().split(".")

    def set_in(obj, path):
        names = {f.name for f in fields(obj)}
        if path[0] not in names:
            raise ValueError(f"--set {item!r}: {type(obj).__name__} has no field {path[0]!r}; "
                             f"known: {', '.join(sorted(names))}")
        if len(path) == 1:
            return _replace_named(obj, path[0], _typed_like(getattr(obj, path[0]), value, item), item)
        inner = getattr(obj, path[0])
        if not is_dataclass(inner):
            raise ValueError(f"--set {item!r}: {path[0]!r} is not a section")
        return _replace_named(obj, path[0], set_in(inner, path[1:]), item)

    return set_in(cfg, path)


def _replace_named(obj, name, value, item: str):
    """``obj`` with ``name`` set: the config's own checks (of the field, and those across
    the sections, HoughConfig's) named by the setting that failed them."""
    try:
        return replace(obj, **{name: value})
    except (TypeError, ValueError) as e:
        raise ValueError(f"--set {item!r}: {e}") from None


def _typed_like(current, value, item: str):
    """``value`` as the type of the field's current value: a clear error for
    ``n_phi=abc`` instead of a TypeError deep in the config's checks."""
    def wrong(expected):
        return ValueError(f"--set {item!r}: expected {expected}, got {value!r}")

    if is_dataclass(current):
        raise ValueError(f"--set {item!r}: this is a section; set one of its fields "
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
