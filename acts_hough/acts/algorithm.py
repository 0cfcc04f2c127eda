"""The Hough seeder as an algorithm of the ACTS examples framework (pyacts).

``HoughSeedingAlgorithm`` reads the whiteboard's ``acts.SpacePointContainer``, runs
``acts_hough.HoughSeeder`` on its columns and writes an ``acts.SeedContainer`` that
points at that same container: seeds ordered by descending score, innermost point
first, as ``TrackParamsEstimationAlgorithm`` (FirstThree) and the CKF's seed
deduplication expect.

``addHoughSeeding`` adds it in the style of ``acts.examples.reconstruction`` and works
as the ``customSeeder`` of ``addSeeding(seedingAlgorithm=SeedingAlgorithm.PythonCallable)``.
"""

from __future__ import annotations

import threading
import time
from dataclasses import dataclass, field, replace
from pathlib import Path

import acts
import acts.examples
import numpy as np

from acts_hough import HoughConfig, HoughSeeder, SpacePoints
from acts_hough.acts.convert import SpacePointConverter

#: the most space points ACTS's SeedContainer stores per seed (uint8 counts)
MAX_SEED_SIZE = 255


@dataclass
class EventRecord:
    """What the algorithm keeps of one event for the summary and the dataset."""

    n_space_points: int
    n_seeds: int
    n_peaks: int
    timings: dict
    convert_s: float
    write_s: float
    # with keepEvents: the engine's input and peaks, and each point's measurement index
    # (the EventCollector attaches the truth particles, outside the seeding time)
    measurement_index: np.ndarray | None = None
    peaks: object = None
    points: SpacePoints | None = None


@dataclass
class HoughRunStats:
    """Per-event records, filled by the algorithm (thread safe), keyed by event number."""

    events: dict = field(default_factory=dict)
    lock: threading.Lock = field(default_factory=threading.Lock, repr=False)

    def add(self, event: int, rec: EventRecord) -> None:
        with self.lock:
            self.events[event] = rec


class SeedingError(ValueError):
    """The seeder refused an event (bad input, a broken classifier): the chain stops."""


class HoughSeedingAlgorithm(acts.examples.IAlgorithm):
    """Hough-transform seeding (+ optional CNN filter) on the whiteboard space points.

    Parameters
    ----------
    inputSpacePoints, outputSeeds : whiteboard keys
    config : acts_hough.HoughConfig (detector profile, field, ...)
    model : a classifier model (path or shipped name), overriding
        ``config.classifier.model``; None keeps the config's (peak finding only
        when it has none)
    keepEvents : keep per-event peaks, points and measurement indices (for the truth
        metrics and the dataset, see ``acts_hough.acts.collect.EventCollector``)
    conversion : "bisect" (fast, checked) or "loop" (per-point source links)
    """

    def __init__(
        self,
        inputSpacePoints: str = "spacepoints",
        outputSeeds: str = "seeds",
        config: HoughConfig | None = None,
        model: str | Path | None = None,
        level: acts.logging.Level = acts.logging.INFO,
        keepEvents: bool = False,
        conversion: str = "bisect",
        name: str = "HoughSeedingAlgorithm",
    ):
        super().__init__(name, level)
        config = config if config is not None else HoughConfig(detector="generic")
        self.config = _with_model(config, model)
        self.seeder = HoughSeeder(self.config)
        self.model = self.config.classifier.model
        self.converter = SpacePointConverter(conversion)
        self.keepEvents = keepEvents
        self.stats = HoughRunStats()
        self.inputSpacePoints = inputSpacePoints
        self.outputSeeds = outputSeeds
        self._sp = acts.examples.ReadDataHandle(self, acts.SpacePointContainer, "InputSpacePoints")
        self._sp.initialize(inputSpacePoints)
        self._out = acts.examples.WriteDataHandle(self, acts.SeedContainer, "OutputSeeds")
        self._out.initialize(outputSeeds)

    def initialize(self):
        """Warm the engine up (numba kernels load or compile) outside the event loop,
        so that per-event timings measure seeding only."""
        t0 = time.perf_counter()
        try:
            warm_up(self.seeder)
        except Exception as exc:  # the warm-up is an optimisation only
            self.logger.warning(f"engine warm-up failed ({type(exc).__name__}: {exc})")
        self.logger.info(f"Hough engine ready ({time.perf_counter() - t0:.2f} s warm-up)")
        return acts.examples.ProcessCode.SUCCESS

    def execute(self, ctx):
        container = self._sp(ctx.eventStore)
        t0 = time.perf_counter()
        x, y, z, vol, lay, meas = self.converter.convert(container)
        points = SpacePoints(x, y, z, vol, lay)
        t1 = time.perf_counter()
        try:
            res = self.seeder.run(points)
        except ValueError as exc:  # a broken model or input: stop at this event, say which
            raise SeedingError(f"Hough seeding failed on event {ctx.eventNumber}: {exc}") from None
        t2 = time.perf_counter()
        seeds = make_seed_container(container, res.seeds.offsets, res.seeds.rows, points,
                                    res.peaks.score[res.seeds.peak])
        n_seeds = len(seeds) if hasattr(seeds, "__len__") else seeds.size
        self._out(ctx, seeds)
        del seeds
        t3 = time.perf_counter()
        rec = EventRecord(
            n_space_points=len(points),
            n_seeds=n_seeds,
            n_peaks=len(res.peaks),
            timings=dict(res.timings, engine=t2 - t1),
            convert_s=t1 - t0,
            write_s=t3 - t2,
        )
        if self.keepEvents:
            rec.measurement_index = meas
            rec.peaks = res.peaks
            rec.points = points
        self.stats.add(int(ctx.eventNumber), rec)
        self.logger.debug(
            f"event {ctx.eventNumber}: {len(points)} space points, {len(res.peaks)} peaks, "
            f"{n_seeds} seeds; convert {1e3 * (t1 - t0):.1f} ms, engine "
            f"{1e3 * (t2 - t1):.1f} ms, write {1e3 * (t3 - t2):.1f} ms"
        )
        return acts.examples.ProcessCode.SUCCESS


def make_seed_container(container, offsets, rows, points: SpacePoints, scores=None):
    """An ``acts.SeedContainer`` on ``container`` from CSR seeds (rows index ``points``)."""
    seeds = acts.SeedContainer()
    seeds.assignSpacePointContainer(container)
    src = points.source_index[rows]
    offsets = np.asarray(offsets)
    sizes = np.diff(offsets)
    if np.any(sizes > MAX_SEED_SIZE) or np.any(sizes < 3):
        raise ValueError(
            f"seeds must have 3..{MAX_SEED_SIZE} space points, got sizes "
            f"{int(sizes.min())}..{int(sizes.max())}"
        )
    src_list = src.tolist()
    off_list = offsets.tolist()
    q = None if scores is None else np.asarray(scores, dtype=np.float64).tolist()
    for k in range(len(sizes)):
        s = seeds.createSeed()
        s.assignSpacePointIndices(src_list[off_list[k] : off_list[k + 1]])
        if q is not None:
            s.quality = q[k]
    return seeds


#: ODD (volume, layer) -> Generic detector (volume, layer) of the same layer
_ODD_TO_GENERIC_VOLUME = {16: 7, 17: 8, 18: 9, 23: 12, 24: 13, 25: 14, 28: 16, 29: 17, 30: 18}


def warm_up(seeder: HoughSeeder, n_particles: int = 20) -> None:
    """Run the seeder once on a small toy event (helices through the ODD-like layers)."""
    from acts_hough.detectors import toy

    rng = np.random.default_rng(0)
    ev = toy.make_event(toy.particle_gun(n_particles, rng, eta_range=(-2.5, 2.5)), rng)
    pts = ev.points
    vol, lay = pts.volume_id.copy(), pts.layer_id.copy()
    if seeder.profile.name == "generic":
        # the ODD's negative pixel end-cap counts its end-plate as layer 2
        lay = np.where(vol == 16, lay - 2, lay)
        vol = np.vectorize(_ODD_TO_GENERIC_VOLUME.get, otypes=[np.int32])(vol)
    known = {(sp.volume_id, sp.layer_id) for sp in seeder.profile.layers}
    keep = np.array([(int(v), int(l_)) in known for v, l_ in zip(vol, lay, strict=True)], dtype=bool)
    seeder.run(SpacePoints(pts.x[keep], pts.y[keep], pts.z[keep], vol[keep], lay[keep]))


def _with_model(config: HoughConfig, model) -> HoughConfig:
    """``config`` with its classifier's model set to ``model`` (a path or a shipped
    model's name), checked to exist; unchanged for None; "none" switches it off."""
    if model is None:
        return config
    from acts_hough.hough.classifier import NO_MODEL, resolve_model

    if str(model).strip().lower() in NO_MODEL:
        return replace(config, classifier=replace(config.classifier, model=None))

    path = resolve_model(model)  # a path, "default" or a shipped model's name
    if not path.is_file():
        raise FileNotFoundError(f"Hough classifier model not found: {path}")
    return replace(config, classifier=replace(config.classifier, model=str(path)))


def addHoughSeeding(
    s: acts.examples.Sequencer,
    spacePoints: str = "spacepoints",
    outputSeeds: str = "seeds",
    config=None,
    model=None,
    logLevel: acts.logging.Level | None = None,
    trackingGeometry=None,
    keepEvents: bool = False,
    name: str = "HoughSeedingAlgorithm",
    **kwargs,
) -> str:
    """Add the Hough seeder to ``s``; returns the output seeds key.

    ``config`` is a HoughConfig, or a dict (as ``customSeederConfig`` of addSeeding),
    whose keys may be ``hough`` (a HoughConfig), ``detector`` (profile name), ``bField``
    (T), ``model``, ``keepEvents``, ``name``;
    unknown keys raise. ``trackingGeometry`` is accepted (addSeeding passes it) and
    unused.
    """
    if kwargs:
        raise TypeError(f"addHoughSeeding: unexpected arguments {sorted(kwargs)}")
    level = acts.examples.defaultLogging(s, logLevel)()
    hough = None
    if isinstance(config, HoughConfig):
        hough = config
    elif isinstance(config, dict):
        cfg = dict(config)
        hough = cfg.pop("hough", None)
        detector = cfg.pop("detector", None)
        bfield = cfg.pop("bField", None)
        model = cfg.pop("model", model)
        keepEvents = cfg.pop("keepEvents", keepEvents)
        name = cfg.pop("name", name)
        if cfg:
            raise ValueError(f"addHoughSeeding: unknown config keys {sorted(cfg)}")
        if hough is None:
            hough = HoughConfig(detector=detector or "generic")
        if bfield is not None:
            hough = hough.with_field(float(bfield))
    elif config is not None:
        raise TypeError(f"addHoughSeeding: config must be a HoughConfig or a dict, got {config!r}")
    alg = HoughSeedingAlgorithm(
        inputSpacePoints=spacePoints,
        outputSeeds=outputSeeds,
        config=hough,
        model=model,
        level=level,
        keepEvents=keepEvents,
        name=name,
    )
    s.addAlgorithm(alg)
    _ALGORITHMS[outputSeeds] = alg
    return outputSeeds


#: the last algorithm added by addHoughSeeding per output key (for its statistics)
_ALGORITHMS: dict = {}


def lastHoughAlgorithm(outputSeeds: str = "seeds") -> HoughSeedingAlgorithm | None:
    """The algorithm the last ``addHoughSeeding`` call made for ``outputSeeds``."""
    return _ALGORITHMS.get(outputSeeds)
