"""Per-event truth collection: the particle table, the paper's peak metrics, dataset rows.

``EventCollector`` runs after the Hough seeder in the same event. It reads the
simulated particles, builds a numpy particle table (ColliderML column names), takes
the engine's input and result of the event from the run record
(:class:`~acts_hough.acts.record.HoughRunRecord`), gives the points their truth
particles, computes the peak metrics with ``acts_hough.hough.metrics`` (the one place
that call happens) and puts them, with the dataset rows, into the same record.
"""

from __future__ import annotations

import threading
import time

import acts
import acts.examples
import numpy as np

from acts_hough import SpacePoints
from acts_hough.acts.convert import barcode_id, measurement_particles
from acts_hough.acts.record import CollectedEvent, HoughRunRecord
from acts_hough.acts.vertexing import truth_vertices
from acts_hough.io.schema import particles_from_columns


def particle_columns(particles) -> tuple[dict, list]:
    """(ColliderML-style columns (acts_hough.io.schema.PARTICLES) of a
    ``SimParticleContainer`` (initial state), pT, eta and phi included; each particle's
    barcode, for measurement_particles), in one pass over the container."""
    rows = []
    barcodes = []
    for p in particles:
        barcodes.append(p.particleId)
        pos = p.fourPosition
        mom = p.momentum  # (px, py, pz, |p|) in GeV
        rows.append(
            (
                barcode_id(barcodes[-1]), int(p.pdg), float(p.charge), float(p.mass),
                float(p.energy), float(mom[0]), float(mom[1]), float(mom[2]),
                float(pos[0]), float(pos[1]), float(pos[2]), float(pos[3]),
                float(p.numberOfHits), 0.0 if p.isSecondary else 1.0,
            )
        )
    n = len(rows)
    a = np.array(rows, dtype=np.float64).reshape(n, 14)
    cols = {
        "particle_id": np.array([r[0] for r in rows], dtype=np.uint64),
        "pdg_id": a[:, 1].astype(np.int64),
        "charge": a[:, 2].astype(np.float32),
        "mass": a[:, 3],
        "energy": a[:, 4],
        "px": a[:, 5],
        "py": a[:, 6],
        "pz": a[:, 7],
        "vx": a[:, 8],
        "vy": a[:, 9],
        "vz": a[:, 10],
        "time": a[:, 11],
        "num_hits": a[:, 12].astype(np.int64),
        "primary": a[:, 13].astype(bool),
    }
    # one formula for the momentum's pT, eta, phi (no division by zero: the Sequencer
    # traps floating-point exceptions)
    kinematics = particles_from_columns(cols)
    cols["pt"], cols["phi"], cols["eta"] = kinematics.pt, kinematics.phi, kinematics.eta
    return cols, barcodes


class EventCollector(acts.examples.IAlgorithm):
    """Collects the particle table, peak metrics and dataset rows of every event into
    ``record``.

    The Hough seeder's points and peaks come from ``record`` (its seeding algorithm
    keeps them: ``HoughRunRecord(keep_engine_output=True)``); without a Hough seeder,
    ``inputSpacePoints`` gives the dataset's hits. ``progress`` is called once per
    event collected.
    """

    def __init__(
        self,
        record: HoughRunRecord,
        inputParticles: str = "particles_simulated",
        inputSelectedParticles: str | None = "particles_selected",
        keepDataset: bool = True,
        inputSpacePoints: str | None = None,
        inputMeasurementParticlesMap: str = "measurement_particles_map",
        level=acts.logging.INFO,
        name: str = "HoughEventCollector",
        progress=None,
    ):
        super().__init__(name, level)
        self.record = record
        self.progress = progress
        self._progress_lock = threading.Lock()
        self.keepDataset = keepDataset
        self._mp = acts.examples.ReadDataHandle(
            self, acts.examples.MeasurementParticlesMap, "InputMeasurementParticlesMap"
        )
        self._mp.initialize(inputMeasurementParticlesMap)
        self._sp = None
        if inputSpacePoints:
            from acts_hough.acts.convert import SpacePointConverter

            self._conv = SpacePointConverter()
            self._sp = acts.examples.ReadDataHandle(self, acts.SpacePointContainer, "InputSpacePoints")
            self._sp.initialize(inputSpacePoints)
        self._p = acts.examples.ReadDataHandle(self, acts.examples.SimParticleContainer, "InputParticles")
        self._p.initialize(inputParticles)
        self._sel = None
        if inputSelectedParticles:
            self._sel = acts.examples.ReadDataHandle(
                self, acts.examples.SimParticleContainer, "InputSelectedParticles"
            )
            self._sel.initialize(inputSelectedParticles)

    def execute(self, ctx):
        event = int(ctx.eventNumber)
        columns, barcodes = particle_columns(self._p(ctx.eventStore))
        particles = particles_from_columns(columns)
        n_sel = None
        selected = np.zeros(len(particles), dtype=bool)
        if self._sel is not None:
            sel_ids = np.array(
                [barcode_id(p.particleId) for p in self._sel(ctx.eventStore)], dtype=np.uint64
            )
            n_sel = len(sel_ids)
            selected = np.isin(particles.particle_id, sel_ids)
        columns["selected"] = selected
        t0 = time.perf_counter()
        mp = measurement_particles(self._mp(ctx.eventStore), barcodes)
        t_truth = time.perf_counter() - t0
        perf, hits = None, None
        if self._sp is not None:
            x, y, z, vol, lay, meas = self._conv.convert(self._sp(ctx.eventStore))
            hits = {
                "x": x, "y": y, "z": z,
                "particle_id": _lookup(mp, meas), "volume_id": vol, "layer_id": lay,
                "space_point_index": np.arange(len(x), dtype=np.int64),
            }
        elif (out := self.record.take_engine_output(event)) is not None:
            pts = _with_truth(out.points, out.measurement_index, mp)
            perf = self._evaluate(out.result, pts, particles)
            # float64, as the seeder saw them: a rerun on the dataset (acts-hough
            # show, process) gives the chain's very peaks
            hits = {
                "x": pts.x,
                "y": pts.y,
                "z": pts.z,
                "particle_id": pts.particle_id,
                "volume_id": pts.volume_id.astype(np.int32),
                "layer_id": pts.layer_id.astype(np.int32),
                "space_point_index": pts.source_index,
            }
        self.record.add_collected(event, CollectedEvent(
            truth_s=t_truth, n_selected=n_sel, peak_performance=perf,
            dataset_rows=(columns, hits) if self.keepDataset else None,
            truth_vertices=truth_vertices(columns["particle_id"], columns["vz"], columns["primary"], selected),
        ))
        if self.progress is not None:
            with self._progress_lock:
                self.progress(1)
        return acts.examples.ProcessCode.SUCCESS

    def _evaluate(self, result, points, particles):
        from acts_hough.hough import metrics

        return metrics.evaluate_peaks(result.peaks, points, particles, self.record.seeder.profile)


def _lookup(mp: np.ndarray, meas: np.ndarray) -> np.ndarray:
    pid = np.zeros(len(meas), dtype=np.uint64)
    ok = (meas >= 0) & (meas < len(mp))
    pid[ok] = mp[meas[ok]]
    return pid


def _with_truth(points: SpacePoints, meas: np.ndarray, mp: np.ndarray) -> SpacePoints:
    """The same points with the truth particle of each one's measurement."""
    return SpacePoints(
        points.x, points.y, points.z, points.volume_id, points.layer_id,
        points.source_index, _lookup(mp, meas),
    )
