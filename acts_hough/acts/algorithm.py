"""The Hough seeder as an algorithm of the ACTS examples framework (pyacts).

``HoughSeedingAlgorithm`` reads the whiteboard's ``acts.SpacePointContainer``, runs
``acts_hough.HoughSeeder`` on its columns and writes an ``acts.SeedContainer`` that
points at that same container: seeds ordered by descending score, innermost point
first, as ``TrackParamsEstimationAlgorithm`` (FirstThree) and the CKF's seed
deduplication expect.

``acts_hough.acts.seeding.addHoughSeeding`` adds it in the style of
``acts.examples.reconstruction``; what it records goes to a
:class:`~acts_hough.acts.record.HoughRunRecord`.
"""

from __future__ import annotations

import time

import acts
import acts.examples
import numpy as np

from acts_hough import HoughConfig, HoughSeeder, SpacePoints
from acts_hough.acts.convert import SpacePointConverter
from acts_hough.acts.fpe import underflow_untrapped
from acts_hough.acts.record import EngineOutput, HoughRunRecord, SeederInfo, SeedingRecord
from acts_hough.seeder_config import resolved

#: the most space points ACTS's SeedContainer stores per seed (uint8 counts)
MAX_SEED_SIZE = 255


class SeedingError(ValueError):
    """The seeder refused an event (bad input, a broken classifier): the chain stops."""


class HoughSeedingAlgorithm(acts.examples.IAlgorithm):
    """Hough-transform seeding (+ optional CNN filter) on the whiteboard space points.

    Parameters
    ----------
    inputSpacePoints, outputSeeds : whiteboard keys
    config : acts_hough.HoughConfig (detector profile, field, classifier, ...); None:
        the default one (the ODD, the shipped default network). Its model is resolved
        to the file it names (acts_hough.seeder_config.resolved): the algorithm's
        ``config`` is the one the engine runs
    record : the :class:`~acts_hough.acts.record.HoughRunRecord` that gets every
        event's figures (and, if it keeps them, the engine's input and result for the
        ``EventCollector``); None: nothing is recorded
    conversion : "bisect" (fast, checked) or "loop" (per-point source links)
    """

    def __init__(
        self,
        inputSpacePoints: str = "spacepoints",
        outputSeeds: str = "seeds",
        config: HoughConfig | None = None,
        level: acts.logging.Level = acts.logging.INFO,
        record: HoughRunRecord | None = None,
        conversion: str = "bisect",
        name: str = "HoughSeedingAlgorithm",
    ):
        super().__init__(name, level)
        self.config = resolved(config if config is not None else HoughConfig())
        self.seeder = HoughSeeder(self.config)
        self.converter = SpacePointConverter(conversion)
        self.record = record
        if record is not None:
            record.attach_seeder(SeederInfo(self.config, self.seeder.profile,
                                           getattr(self.seeder.classifier, "threshold", None),
                                           self.seeder.classify, self.seeder.network))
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
            with underflow_untrapped():  # ACTS's FPE monitor: acts_hough.acts.fpe says why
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
        if self.record is not None:
            self.record.add_seeding(
                int(ctx.eventNumber),
                SeedingRecord(n_space_points=len(points), n_seeds=n_seeds, n_peaks=len(res.peaks),
                              timings=dict(res.timings, engine=t2 - t1), convert_s=t1 - t0,
                              write_s=t3 - t2),
                EngineOutput(points, meas, res),
            )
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
    q = [None] * len(sizes) if scores is None else np.asarray(scores, dtype=np.float64).tolist()
    create = seeds.createSeed  # bound once: the loop is a few pybind calls per seed
    for a, b, quality in zip(off_list[:-1], off_list[1:], q, strict=True):
        s = create()
        s.assignSpacePointIndices(src_list[a:b])
        if quality is not None:
            s.quality = quality
    return seeds


def warm_up(seeder: HoughSeeder, n_particles: int = 20) -> None:
    """Run the seeder once on a small toy event (helices through the ODD-like layers)."""
    from acts_hough.detectors import toy

    rng = np.random.default_rng(0)
    ev = toy.make_event(toy.particle_gun(n_particles, rng, eta_range=(-2.5, 2.5)), rng)
    pts = ev.points
    vol, lay = pts.volume_id.copy(), pts.layer_id.copy()
    if seeder.profile.name == "generic":
        from acts_hough.detectors.generic import from_odd_ids

        vol, lay = from_odd_ids(vol, lay)
    known = {(sp.volume_id, sp.layer_id) for sp in seeder.profile.layers}
    keep = np.array([(int(v), int(l_)) in known for v, l_ in zip(vol, lay, strict=True)], dtype=bool)
    seeder.run(SpacePoints(pts.x[keep], pts.y[keep], pts.z[keep], vol[keep], lay[keep]))
