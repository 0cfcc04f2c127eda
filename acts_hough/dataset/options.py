"""The options of a processing run and their fingerprint: a resumed run redoes a shard
whose outputs were made with other options, another engine or another model."""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path

from acts_hough.dataset.settings import preset_coarse_z
from acts_hough.hough.config import HoughConfig
from acts_hough.io.colliderml import colliderml_config
from acts_hough.io.strips import LongStripMode

#: of the per-shard outputs (acts_hough.dataset.outputs) and of the summary
FORMAT_VERSION = 1


@dataclass(frozen=True)
class ProcessOptions:
    config: HoughConfig = colliderml_config()
    long_strips: str = LongStripMode.AUTO.value
    batch_events: int = 16
    #: how ``config`` was built (build_config), recorded in the summary so that a
    #: run's seeder can be rebuilt (acts-hough show); it also says whether the data's
    #: barrel long strips are coarse in z (settings.preset_coarse_z)
    preset: str = "colliderml"
    settings: tuple = ()

    def fingerprint(self) -> str:
        text = repr((FORMAT_VERSION, self.config, str(LongStripMode(self.long_strips).value),
                     preset_coarse_z(self.preset),
                     engine_fingerprint(self.config)))
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def engine_fingerprint(config: HoughConfig) -> str:
    """Hash of the engine's code and of the classifier model, if any: a resumed run
    redoes its shards after either changes, not only after an option does."""
    h = hashlib.sha1(_engine_code_hash().encode())
    if config.classifier.model is not None:
        from acts_hough.hough.classifier import resolve_model

        model = resolve_model(config.classifier.model)
        if model.is_file():
            h.update(model.read_bytes())
    return h.hexdigest()[:16]


@functools.cache
def _engine_code_hash() -> str:
    """The engine's modules, read once per process (the code does not change under it)."""
    h = hashlib.sha1()
    package = Path(__file__).resolve().parents[1]
    for module in sorted([package / "edm.py", *(package / "hough").glob("*.py")]):
        h.update(module.name.encode())
        h.update(module.read_bytes())
    return h.hexdigest()
