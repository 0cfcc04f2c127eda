"""Which engine made a model's training windows: the settings written into its card.

A network learns the peaks of the engine that made its training windows; with
another peak finder or cleaning its scores and working point no longer hold. The
card records ``engine_signature`` at training, and the seeder compares it with its
own when it loads the model (``HoughSeeder`` warns, naming the settings).
"""

from __future__ import annotations

import json
from dataclasses import asdict

#: settings that do not change which peaks and windows the classifier sees (the coarse
#: tolerances act on the points a data format marks coarse, which the ODD chain has none of)
_NOT_ENGINE = {"accumulator": ("bfield_tesla",), "seeds": ("coarse_z_mm", "coarse_r_mm")}


def engine_signature(config=None) -> dict:
    """The settings that make the classifier's input (peak finder, r-z test, ridges,
    cleaning, windows), as JSON values: written into a model's card at training and
    compared with the seeder's when it loads the model."""
    if config is None:
        from acts_hough.hough.config import HoughConfig

        config = HoughConfig()
    out = {}
    for name in ("slices", "accumulator", "peaks", "rz", "ridges", "overlaps", "seeds", "windows"):
        d = asdict(getattr(config, name))
        for k in _NOT_ENGINE.get(name, ()):
            d.pop(k, None)
        out[name] = d
    return json.loads(json.dumps(out))


#: what a card written before a stage existed means by leaving its section out
_ABSENT_SECTION = {"overlaps": {"enabled": False}}


def engine_differences(card_engine: dict, config) -> list[str]:
    """``section.field: card value -> seeder value`` for each setting that differs."""
    now = engine_signature(config)
    diffs = []
    for section, fields in now.items():
        was = card_engine.get(section, _ABSENT_SECTION.get(section, {}))
        for k, v in fields.items():
            if k in was and was[k] != v:
                diffs.append(f"{section}.{k}: {was[k]!r} -> {v!r}")
    return diffs


#: a field this far (relative) from the card's is another field
FIELD_TOLERANCE = 0.01


def trained_on(config) -> dict:
    """Where a network is trained when the windows come from a seeder with ``config``:
    the detector (its profile's name and layer-table fingerprint) and the field."""
    profile = config.profile
    return {"detector": profile.name, "layers_fingerprint": profile.fingerprint,
            "bfield_tesla": float(config.accumulator.bfield_tesla)}


def trained_elsewhere(card: dict, config) -> list[str]:
    """How the seeder's detector and field differ from those the card's network was
    trained on (empty: the same, or a card that does not say)."""
    was = card.get("trained_on")
    if not isinstance(was, dict):
        return []
    now = trained_on(config)
    out = []
    if "layers_fingerprint" in was and was["layers_fingerprint"] != now["layers_fingerprint"]:
        out.append(f"detector {now['detector']!r} (layers {now['layers_fingerprint']}), trained on "
                   f"{was.get('detector')!r} (layers {was['layers_fingerprint']})")
    field = was.get("bfield_tesla")
    if field is not None and abs(now["bfield_tesla"] - field) > FIELD_TOLERANCE * abs(field):
        out.append(f"field {now['bfield_tesla']:g} T, trained at {field:g} T")
    return out
