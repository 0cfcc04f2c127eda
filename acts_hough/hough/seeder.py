"""The seeder: the stages in the order they run.

Per eta slice: slicing -> fill (the plane, its local maxima and their points, in
one pass) -> plateaux -> r-z test -> ridges -> seeds (cot(theta) cleaning, one
point per layer) -> windows. Per event: features -> classifier -> selection ->
the seeds of the kept peaks, in the CKF's order.

Each stage is a pure function in its own module; this one wires them per event
and times them. Slices are independent (the paper's first level of parallelism):
with ``n_threads > 1`` they run on a thread pool, the numba kernels release the
GIL, and results are gathered in slice order so the output does not depend on
the number of threads.
"""

from __future__ import annotations

import threading
import time
import warnings
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field

import numpy as np

from acts_hough.edm import (
    PeakPoints,
    Peaks,
    PointColumns,
    Seeds,
    SpacePoints,
    WindowBatch,
    concat_offsets,
    csr_take,
)
from acts_hough.hough.config import DerivedConfig, HoughConfig
from acts_hough.hough.features import peak_features
from acts_hough.hough.fill import fill_and_find_maxima
from acts_hough.hough.plateaux import cluster_plateaux
from acts_hough.hough.provenance import engine_differences
from acts_hough.hough.ridges import merge_ridges
from acts_hough.hough.rzcheck import rz_consistent
from acts_hough.hough.seeds import build_seeds
from acts_hough.hough.selection import seeded_peaks, select_peaks
from acts_hough.hough.slicing import eta_slice_mask, slice_members
from acts_hough.hough.windows import extract_windows

#: Timed stages. "fill" is one pass that fills the plane, finds its local maxima
#: and collects their points; "peaks" is the plateau clustering; "ridges" merges
#: the maxima of one ridge.
#: Points closer to the beam axis are not used (no tracking layer is; r = 0 has no phi).
MIN_RADIUS_MM = 1.0

STAGES = ("slicing", "fill", "peaks", "rz", "ridges", "windows", "classifier", "seeds")




@dataclass
class EventResult:
    """One event's peaks, the seeds passed on (of the kept peaks, in the CKF's order)
    and ``candidate_seeds``: every peak's seeds before the classifier's selection."""

    peaks: Peaks
    seeds: Seeds
    windows: WindowBatch | None
    timings: dict = field(default_factory=dict)
    candidate_seeds: Seeds | None = None
    n_points_used: int = 0
    n_slice_entries: int = 0



@dataclass
class _SliceOutput:
    qpt_bin: np.ndarray
    phi_bin: np.ndarray
    n_layers: np.ndarray
    plateau_size: np.ndarray
    offsets: np.ndarray
    rows: np.ndarray
    seeds: Seeds
    windows: np.ndarray
    window_peak: np.ndarray
    timings: dict


class HoughSeeder:
    """Runs the Hough seeding of one event at a time.

    ``classifier`` is any callable taking a WindowBatch and returning one score in
    [0, 1] per window, with a ``threshold`` attribute (and optionally ``peaks``,
    the peak set it was trained on; see acts_hough.hough.classifier). Without one, the
    config's ``classifier`` builds it; with neither every peak is kept, score 1.
    """

    def __init__(self, config: HoughConfig = HoughConfig(), classifier=None):
        self.config = config
        self.classifier = classifier if classifier is not None else config.classifier.build()
        self.classify = config.classify
        if self.classify == "auto":
            self.classify = getattr(self.classifier, "peaks", "all")
        self.derived = DerivedConfig.of(config)
        self._scratch = threading.local()
        self._warn_engine_mismatch()

    @property
    def profile(self):
        """The detector's layer table (DetectorProfile)."""
        return self.derived.profile

    @property
    def qpt_edges(self) -> np.ndarray:
        return self.derived.binning.qpt_edges

    @property
    def thresholds(self) -> np.ndarray:
        """The peak threshold of each eta slice."""
        return self.derived.thresholds

    def _warn_engine_mismatch(self):
        """A model learns the peaks of the engine that made its training windows; with
        another peak finder or cleaning its scores (and working point) are not those
        it was validated at."""
        card = getattr(self.classifier, "card", None)
        if not isinstance(card, dict):
            return
        name = getattr(getattr(self.classifier, "path", None), "name", "the classifier")
        if "engine" not in card:
            warnings.warn(f"{name}: its card does not say which peak finder made its training windows "
                          "(a model from before the r-z test and ridge merging?); retrain it for this "
                          "seeder", UserWarning, stacklevel=3)
            return
        diffs = engine_differences(card["engine"], self.config)
        if diffs:
            shown = "; ".join(diffs[:4]) + (f"; and {len(diffs) - 4} more" if len(diffs) > 4 else "")
            warnings.warn(f"{name} was trained on windows of another peak finder or cleaning ({shown}): "
                          "its scores and working point do not hold for this seeder", UserWarning,
                          stacklevel=3)

    def run(self, points: SpacePoints) -> EventResult:
        cfg = self.config
        timings = dict.fromkeys(STAGES, 0.0)
        t0 = time.perf_counter()
        layer, used_rows, members = self._slice_rows(points)
        timings["slicing"] = time.perf_counter() - t0

        # Which peaks get a window: all of them for training data or for the
        # paper's peak-level filtering metrics, else only those that made a seed
        # (the classifier's decision on the others cannot change the seeds).
        if cfg.keep_windows or (self.classifier is not None and self.classify == "all"):
            windows_for = "all"
        elif self.classifier is not None:
            windows_for = "seeded"
        else:
            windows_for = "none"

        columns = PointColumns.of(points, layer)

        def work(s):
            return self._run_slice(points, columns, members[s], s, windows_for)

        if cfg.n_threads > 1:
            with ThreadPoolExecutor(cfg.n_threads) as pool:
                outputs = list(pool.map(work, range(cfg.slices.n_slices)))
        else:
            outputs = [work(s) for s in range(cfg.slices.n_slices)]
        for out in outputs:
            for k, v in out.timings.items():
                timings[k] += v

        peaks, seeds, windows = self._merge(outputs, windows_for)
        if windows is not None:
            t0 = time.perf_counter()
            windows.features = peak_features(windows.peak, peaks, seeds, columns, self.derived.binning)
            timings["windows"] += time.perf_counter() - t0

        t0 = time.perf_counter()
        if self.classifier is not None:
            scores = np.asarray(self.classifier(windows), dtype=np.float32) if len(windows) else np.zeros(0, np.float32)
            if scores.shape != (len(windows),):
                raise ValueError(f"classifier returned {scores.shape} scores for {len(windows)} windows")
            if not np.all((scores >= 0.0) & (scores <= 1.0)):  # NaN fails both
                raise ValueError("classifier returned scores that are NaN or outside [0, 1]; "
                                 "it must return P(true) per window")
            peaks.score = np.zeros(len(peaks), dtype=np.float32)
            peaks.score[windows.peak] = scores
            peaks.kept = select_peaks(peaks.score, self.classifier.threshold, seeds, len(points),
                                      cfg.classifier.second_chance)
            if self.classify == "seeded":  # the cascade: a peak without a seed is rejected
                peaks.kept &= seeded_peaks(seeds, len(peaks))
        timings["classifier"] = time.perf_counter() - t0

        t0 = time.perf_counter()
        candidates = seeds
        seeds = self._order_seeds(seeds, peaks)
        timings["seeds"] += time.perf_counter() - t0
        return EventResult(
            peaks=peaks,
            seeds=seeds,
            candidate_seeds=candidates,
            windows=windows,
            timings=timings,
            n_points_used=len(used_rows),
            n_slice_entries=int(sum(len(m) for m in members)),
        )

    def _slice_rows(self, points: SpacePoints):
        """(dense layer index per point, rows in Hough layers, the rows of each slice)."""
        layer = self.profile.layer_index(points.volume_id, points.layer_id)
        # a point on the beam axis has no azimuth: it lies on no track's curve
        used_rows = np.flatnonzero(self.derived.layer_used[layer] & (points.r >= MIN_RADIUS_MM))
        mask = eta_slice_mask(points.r[used_rows], points.z[used_rows], self.config.slices)
        members = [used_rows[slice_members(mask, s)] for s in range(self.config.slices.n_slices)]
        return layer, used_rows, members

    def slice_plane(self, points: SpacePoints, s: int) -> np.ndarray:
        """The layer-count plane (q/pT bins x phi bins) of slice ``s``, as ``run`` fills it
        (for pictures: ``run`` keeps no plane)."""
        if not 0 <= s < self.config.slices.n_slices:
            raise ValueError(f"slice must be in 0..{self.config.slices.n_slices - 1}, got {s}")
        layer, _, members = self._slice_rows(points)
        return self._fill(points, layer, members[s], s)[0]

    def _fill(self, points, layer, rows, s):
        """One pass: the plane of slice ``s``, its local maxima and the points of each."""
        return fill_and_find_maxima(points.phi[rows], points.r[rows], layer[rows], self.qpt_edges,
                                    self.config.accumulator, int(self.thresholds[s]),
                                    self.config.peaks.neighbourhood)

    def _run_slice(self, points, columns, rows, s, windows_for) -> _SliceOutput:
        layer = columns.layer
        cfg = self.config
        acc = cfg.accumulator
        t0 = time.perf_counter()
        plane, cand_q, cand_p, cand_offsets, cand_rows = self._fill(points, layer, rows, s)
        t1 = time.perf_counter()
        scratch = self._cand_map(plane.shape)
        rep, size = cluster_plateaux(plane, cand_q, cand_p, cfg.peaks, scratch)
        qi, pj = cand_q[rep], cand_p[rep]
        offsets, local = csr_take(cand_offsets, cand_rows, rep)
        t_plateaux = time.perf_counter()
        binning = self.derived.binning
        maxima = PeakPoints(offsets, rows[local], binning.qpt_centres[qi], binning.phi_centres[pj])
        ok, on_line = rz_consistent(maxima, columns, cfg.slices.eta_range(s), cfg.slices.z0_max_mm,
                                    acc.curvature_constant, self.thresholds[s], cfg.rz)
        if not ok.all():
            rep, size, qi, pj, on_line = rep[ok], size[ok], qi[ok], pj[ok], on_line[ok]
            offsets, local = csr_take(offsets, local, np.flatnonzero(ok))
        t_rz = time.perf_counter()
        # the ridge's representative: most layers on an r-z line, then the highest
        rank = on_line.astype(np.int64) * 256 + plane[qi, pj]
        into = merge_ridges(qi, pj, rank, offsets, local, self.qpt_edges, plane.shape[1],
                            cfg.ridges, scratch, on_line,
                            layer[rows] if cfg.ridges.overlap == "line" else None)
        t2 = time.perf_counter()
        # every maximum gives a seed; those merged into a ridge are its fallbacks
        seeds = build_seeds(PeakPoints(offsets, rows[local], binning.qpt_centres[qi], binning.phi_centres[pj]),
                            columns, binning, cfg.seeds)
        keep = into < 0
        if not keep.all():
            owner = np.where(keep, np.arange(len(keep)), into)
            new_index = np.cumsum(keep) - 1
            seeds.fallback = ~keep[seeds.peak]
            seeds.peak = new_index[owner[seeds.peak]]
            rep, size, qi, pj = rep[keep], size[keep], qi[keep], pj[keep]
            offsets, local = csr_take(offsets, local, np.flatnonzero(keep))
        else:
            seeds.fallback = np.zeros(len(seeds), dtype=bool)
        peak_rows = rows[local]
        t3 = time.perf_counter()
        if windows_for == "all":
            window_peak = np.arange(len(qi))
        elif windows_for == "seeded":
            window_peak = np.unique(seeds.peak)
        else:
            window_peak = np.zeros(0, np.int64)
        windows = extract_windows(plane, qi[window_peak], pj[window_peak], cfg.windows)
        t4 = time.perf_counter()
        t = dict(fill=t1 - t0, peaks=t_plateaux - t1, rz=t_rz - t_plateaux, ridges=t2 - t_rz,
                 seeds=t3 - t2, windows=t4 - t3)
        return _SliceOutput(qi, pj, plane[qi, pj], size, offsets, peak_rows, seeds, windows, window_peak, t)

    def _cand_map(self, shape):
        """A -1 filled int32 scratch plane per thread (the clustering leaves it at -1)."""
        cached = getattr(self._scratch, "cand_map", None)
        if cached is None or cached.shape != shape:
            cached = np.full(shape, -1, dtype=np.int32)
            self._scratch.cand_map = cached
        return cached

    def _merge(self, outputs, windows_for):
        """Peaks, seeds and windows of all slices, in slice order."""
        counts = np.array([len(o.qpt_bin) for o in outputs])
        first_peak = np.concatenate([[0], np.cumsum(counts)[:-1]]).astype(np.int64)
        qi = np.concatenate([o.qpt_bin for o in outputs]).astype(np.int32)
        pj = np.concatenate([o.phi_bin for o in outputs]).astype(np.int32)
        n = len(qi)
        peaks = Peaks(
            slice=np.repeat(np.arange(len(outputs), dtype=np.int16), counts),
            qpt_bin=qi,
            phi_bin=pj,
            qpt=self.derived.binning.qpt_centres[qi],
            phi=self.derived.binning.phi_centres[pj],
            n_layers=np.concatenate([o.n_layers for o in outputs]).astype(np.uint8),
            plateau_size=np.concatenate([o.plateau_size for o in outputs]).astype(np.int32),
            offsets=concat_offsets([o.offsets for o in outputs]),
            rows=np.concatenate([o.rows for o in outputs]).astype(np.int64),
            score=np.ones(n, dtype=np.float32),
            kept=np.ones(n, dtype=bool),
        )
        seeds = Seeds(
            offsets=concat_offsets([o.seeds.offsets for o in outputs]),
            rows=np.concatenate([o.seeds.rows for o in outputs]).astype(np.int64),
            peak=np.concatenate([o.seeds.peak + f for o, f in zip(outputs, first_peak, strict=True)]).astype(np.int64),
            fallback=np.concatenate([o.seeds.fallback for o in outputs]).astype(bool),
        )
        size = self.config.windows.size
        windows = None
        if windows_for != "none":
            windows = WindowBatch(
                np.concatenate([o.windows for o in outputs]).astype(np.float32, copy=False)
                if n else np.zeros((0, size, size), np.float32),
                np.zeros(0, np.float32),
                np.concatenate([o.window_peak + f for o, f in zip(outputs, first_peak, strict=True)]).astype(np.int64),
            )
            windows.qpt = peaks.qpt[windows.peak].astype(np.float32)
        return peaks, seeds, windows

    def _order_seeds(self, seeds: Seeds, peaks: Peaks) -> Seeds:
        """Seeds of kept peaks, best score first, the ridges' fallbacks after all others.

        The CKF takes seeds in order and skips those already used by a track:
        best-scored peaks first (stable, so equal scores keep slice order); a
        fallback seed is tried only when its ridge's own seed found no track.
        """
        keep = np.flatnonzero(peaks.kept[seeds.peak])
        fallback = seeds.fallback[keep] if seeds.fallback is not None else np.zeros(len(keep), bool)
        keep = keep[np.lexsort((-peaks.score[seeds.peak[keep]], fallback))]
        offsets, rows = csr_take(seeds.offsets, seeds.rows, keep)
        return Seeds(offsets, rows, seeds.peak[keep], np.sort(fallback))

