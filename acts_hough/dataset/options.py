"""The options of a processing run and their fingerprint: a resumed run redoes a shard
whose outputs were made with other options, another engine or another model."""

from __future__ import annotations

import functools
import hashlib
from dataclasses import dataclass
from pathlib import Path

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
    #: the preset and --set settings ``config`` was built from
    #: (acts_hough.seeder_config.build_config), recorded in the summary
    preset: str = "colliderml"
    settings: tuple = ()
    #: the data's barrel long-strip points carry z only to the strip centre (the
    #: preset's data format: acts_hough.seeder_config.Preset.coarse_z)
    coarse_z: bool = True

    def fingerprint(self) -> str:
        text = repr((FORMAT_VERSION, self.config, str(LongStripMode(self.long_strips).value),
                     self.coarse_z,
                     engine_fingerprint(self.config)))
        return hashlib.sha1(text.encode()).hexdigest()[:16]


def engine_fingerprint(config: HoughConfig) -> str:
    """Hash of what makes the outputs besides the options: the code that reads and
    seeds the events, the versions of the libraries that compute them, and the
    classifier's model and its card (the card's working point and input scales change
    the scores). A resumed run redoes its shards after any of them changes."""
    h = hashlib.sha1(_code_hash().encode())
    if config.classifier.model is not None:
        from acts_hough.hough.classifier import resolve_model

        model = resolve_model(config.classifier.model)
        for path in (model, model.with_suffix(".json")):
            h.update(path.name.encode())
            h.update(path.read_bytes() if path.is_file() else b"(none)")
    return h.hexdigest()[:16]


#: the package's code that the outputs depend on: the engine, the readers of the
#: events and the detectors' layer tables, the per-event step of ``process``
_RESULT_CODE = ("edm.py", "hough/*.py", "io/*.py", "detectors/**/*.py", "dataset/event.py")
#: the libraries whose numbers the outputs are
_RESULT_LIBRARIES = ("numpy", "numba", "onnxruntime", "pyarrow")


@functools.cache
def _code_hash() -> str:
    """The result code and library versions, read once per process (the code does not
    change under it)."""
    from importlib.metadata import PackageNotFoundError, version

    h = hashlib.sha1()
    package = Path(__file__).resolve().parents[1]
    for module in sorted({m for pattern in _RESULT_CODE for m in package.glob(pattern)}):
        h.update(module.relative_to(package).as_posix().encode())
        h.update(module.read_bytes())
    for lib in _RESULT_LIBRARIES:
        try:
            h.update(f"{lib}=={version(lib)}".encode())
        except PackageNotFoundError:
            h.update(f"{lib} absent".encode())
    return h.hexdigest()
