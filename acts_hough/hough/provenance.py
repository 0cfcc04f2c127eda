"""Which engine made a model's training windows: the settings written into its card.

A network learns the peaks of the engine that made its training windows; with
another peak finder or cleaning its scores and working point no longer hold. The
card records ``engine_signature`` at training, and the seeder compares it with its
own when it loads the model (``HoughSeeder`` warns, naming the settings).
"""

from __future__ import annotations

import json
from dataclasses import asdict

#: settings that do not change which peaks and windows the classifier sees
_NOT_ENGINE = {"accumulator": ("bfield_tesla",), "seeds": ("coarse_z_mm",)}


def engine_signature(config=None) -> dict:
    """The settings that make the classifier's input (peak finder, r-z test, ridges,
    cleaning, windows), as JSON values: written into a model's card at training and
    compared with the seeder's when it loads the model."""
    if config is None:
        from acts_hough.hough.config import HoughConfig

        config = HoughConfig()
    out = {}
    for name in ("slices", "accumulator", "peaks", "rz", "ridges", "seeds", "windows"):
        d = asdict(getattr(config, name))
        for k in _NOT_ENGINE.get(name, ()):
            d.pop(k, None)
        out[name] = d
    return json.loads(json.dumps(out))


def engine_differences(card_engine: dict, config) -> list[str]:
    """``section.field: card value -> seeder value`` for each setting that differs."""
    now = engine_signature(config)
    diffs = []
    for section, fields in now.items():
        was = card_engine.get(section, {})
        for k, v in fields.items():
            if k in was and was[k] != v:
                diffs.append(f"{section}.{k}: {was[k]!r} -> {v!r}")
    return diffs
