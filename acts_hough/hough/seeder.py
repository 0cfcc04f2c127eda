"""The seeder: the stages in the order they run.

Per eta slice: slicing -> fill (the plane, its local maxima and their points, in
one pass) -> plateaux -> r-z test -> ridges -> seeds (cot(theta) cleaning, one
point per layer) -> windows. Per event: features -> classifier -> selection ->
the seeds of the kept peaks, in the CKF's order.

Each stage is a pure function in its own module; the per-slice stages run as one
compiled call for the whole event (acts_hough.hough.pipeline), with the GIL
released, and are timed inside it. Slices are independent (the paper's first level
of parallelism): with ``n_threads > 1`` the slices run on a thread pool, one
compiled call each, the largest first, and results are gathered in slice order so
the output does not depend on the number of threads.
"""

from __future__ import annotations

import threading
import time
import warnings
import weakref
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass, field
from pathlib import Path
from typing import NamedTuple

import numpy as np

from acts_hough.edm import Peaks, PointColumns, Seeds, SpacePoints, WindowBatch, csr_take
from acts_hough.hough.config import DerivedConfig, HoughConfig
from acts_hough.hough.features import peak_features
from acts_hough.hough.fill import fill_and_find_maxima
from acts_hough.hough.gather import (
    WINDOWS_ALL,
    WINDOWS_NONE,
    WINDOWS_SEEDED,
    SliceOutputs,
    join_outputs,
)
from acts_hough.hough.overlaps import apply_merge, overlap_owners
from acts_hough.hough.pipeline import (
    TIMED_STAGES,
    SliceCache,
    run_slices,
    slice_inputs,
    slice_params,
)
from acts_hough.hough.provenance import engine_differences, trained_elsewhere
from acts_hough.hough.selection import seeded_peaks, select_peaks
from acts_hough.hough.slicing import slice_rows

#: Points closer to the beam axis are not used (no tracking layer is; r = 0 has no phi).
MIN_RADIUS_MM = 1.0

#: Timed stages. "fill" is one pass that fills the plane, finds its local maxima
#: and collects their points; "peaks" is the plateau clustering; "ridges" merges
#: the maxima of one ridge; "features" are the classifier's inputs beyond the window;
#: "seeds" are built per slice, then ordered for the CKF.
STAGES = ("slicing", "fill", "peaks", "rz", "ridges", "seeds", "windows", "features", "classifier")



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



class SliceStages(NamedTuple):
    """What the per-slice stages give an event: its point columns, the slices' peaks,
    seeds and windows, the stages' times so far and the counts of EventResult."""

    columns: PointColumns
    peaks: Peaks
    seeds: Seeds
    windows: WindowBatch | None
    timings: dict
    n_points_used: int
    n_slice_entries: int


def network_where_trained(config: HoughConfig, classifier):
    """(the classifier, or None where it was not trained; which network runs and why).

    A network only runs on the detector and field its card was trained on: on another
    one the seeder runs without it, with one warning, unless ``classifier.force``."""
    if classifier is None:
        return None, {"model": None, "runs": False, "reason": "no model configured"}
    card = getattr(classifier, "card", None)
    path = getattr(classifier, "path", None)
    model = None if path is None else str(path)
    if not isinstance(card, dict):
        return classifier, {"model": model, "runs": True, "reason": "a classifier without a card"}
    where = trained_elsewhere(card, config)
    if not where:
        why = "trained on this detector and field" if "trained_on" in card else "its card does not say where it was trained"
        return classifier, {"model": model, "runs": True, "reason": why}
    shown = "; ".join(where)
    name = "the classifier" if path is None else f"{path} (card {Path(path).with_suffix('.json').name})"
    if config.classifier.force:
        warnings.warn(f"{name}: forced to run where it was not trained ({shown})", UserWarning, stacklevel=3)
        return classifier, {"model": model, "runs": True, "reason": f"forced: {shown}"}
    warnings.warn(f"{name} was not trained here ({shown}): the seeder runs without a network "
                  "(classifier.force, --force-model, runs it anyway)", UserWarning, stacklevel=3)
    return None, {"model": model, "runs": False, "reason": f"not trained here: {shown}"}


class HoughSeeder:
    """Runs the Hough seeding of one event at a time.

    ``classifier`` is any callable taking a WindowBatch and returning one score in
    [0, 1] per window, with a ``threshold`` attribute (and optionally ``peaks``,
    the peak set it was trained on; see acts_hough.hough.classifier). Without one, the
    config's ``classifier`` builds it; with neither every peak is kept, score 1.
    """

    def __init__(self, config: HoughConfig = HoughConfig(), classifier=None):
        self.config = config
        classifier = classifier if classifier is not None else config.classifier.build()
        #: which network runs and why (summaries quote it)
        self.classifier, self.network = network_where_trained(config, classifier)
        self.classify = config.classify
        if self.classify == "auto":
            self.classify = getattr(self.classifier, "peaks", "all")
        self.derived = DerivedConfig.of(config)
        self.params = slice_params(config, self.derived)
        self._scratch = threading.local()
        self._pool = None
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
        sliced = self.slice_stages(points)
        peaks, seeds, candidates, windows = self.after_slices(points, sliced.columns, sliced.peaks, sliced.seeds,
                                                              sliced.windows, sliced.timings)
        return EventResult(
            peaks=peaks,
            seeds=seeds,
            candidate_seeds=candidates,
            windows=windows,
            timings=sliced.timings,
            n_points_used=sliced.n_points_used,
            n_slice_entries=sliced.n_slice_entries,
        )

    def slice_stages(self, points: SpacePoints) -> SliceStages:
        """The per-slice stages of an event (slicing to windows, every slice), before
        :meth:`after_slices`."""
        cfg = self.config
        if len(points) > cfg.max_event_points:
            raise ValueError(f"event has {len(points)} space points, more than max_event_points="
                             f"{cfg.max_event_points} (HoughConfig.max_event_points): the engine refuses it "
                             "rather than exhaust the machine's memory")
        timings = dict.fromkeys(STAGES, 0.0)
        t0 = time.perf_counter()
        layer, used_rows, members = self._slice_rows(points)

        # Which peaks get a window: all of them for training data or for the
        # paper's peak-level filtering metrics, else only those that made a seed
        # (the classifier's decision on the others cannot change the seeds).
        if cfg.keep_windows or (self.classifier is not None and self.classify == "all"):
            windows_for = WINDOWS_ALL
        elif self.classifier is not None:
            windows_for = WINDOWS_SEEDED
        else:
            windows_for = WINDOWS_NONE

        columns = PointColumns.of(points, layer)
        inputs = slice_inputs(points.phi, points.r, layer, members, cfg.accumulator)
        timings["slicing"] = time.perf_counter() - t0

        out = self._run_slices(inputs, columns, windows_for, timings)
        peaks, seeds, windows = self._results(out, windows_for)
        return SliceStages(columns, peaks, seeds, windows, timings, len(used_rows),
                           int(sum(len(m) for m in members)))

    def after_slices(self, points: SpacePoints, columns: PointColumns, peaks: Peaks, seeds: Seeds, windows,
                     timings: dict):
        """The event's stages after the slices' (overlaps -> features -> classifier ->
        selection -> the CKF's order), on the peaks, seeds and windows the slices gave:
        (peaks, seeds passed on, every peak's seeds, windows); ``timings`` gets their times."""
        cfg = self.config
        if cfg.overlaps.enabled:  # timed with the ridge merge, which it completes across slices
            t0 = time.perf_counter()
            peaks, seeds, windows = self._merge_overlaps(peaks, seeds, windows, columns)
            timings["ridges"] += time.perf_counter() - t0
        if windows is not None:
            t0 = time.perf_counter()
            windows.features = peak_features(windows.peak, peaks, seeds, columns, self.derived.binning)
            timings["features"] = time.perf_counter() - t0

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
        return peaks, seeds, candidates, windows

    def _slice_rows(self, points: SpacePoints):
        """(dense layer index per point, rows in Hough layers, the rows of each slice)."""
        layer = self.profile.layer_index(points.volume_id, points.layer_id)
        # a point on the beam axis has no azimuth: it lies on no track's curve
        used_rows = np.flatnonzero(self.derived.layer_used[layer] & (points.r >= MIN_RADIUS_MM))
        return layer, used_rows, slice_rows(used_rows, points.r, points.z, self.config.slices)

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

    def _run_slices(self, inputs, columns, windows_for, timings) -> SliceOutputs:
        """All slices' stages: one compiled call, or one per thread on contiguous
        groups of slices (balanced by points), joined in slice order."""
        n_slices = self.config.slices.n_slices
        size = self.config.windows.size
        col = columns.as_tuple()

        def work(group):
            t0 = time.perf_counter()
            out = run_slices(group, inputs, col, self.params, self._cache(), size, windows_for)
            return out, time.perf_counter() - t0

        n_threads = min(self.config.n_threads, n_slices)
        if n_threads > 1:
            # one task per slice, the largest first (slices differ in cost several times
            # over: contiguous groups leave a thread idle), joined back in slice order
            order = np.argsort(-np.diff(inputs.start), kind="stable")
            if self._pool is None:
                # kept from event to event (each thread keeps its buffers), ended with the seeder
                self._pool = ThreadPoolExecutor(n_threads, thread_name_prefix="hough-slices")
                weakref.finalize(self, self._pool.shutdown, wait=False)
            by_slice = dict(zip(order.tolist(), self._pool.map(work, [[s] for s in order]), strict=True))
            results = [by_slice[s] for s in range(n_slices)]
        else:
            results = [work(np.arange(n_slices))]
        for out, wall in results:
            # the call's wall time shared among its stages by their ticks
            share = out.ticks / max(int(out.ticks.sum()), 1)
            for name, f in zip(TIMED_STAGES, share, strict=True):
                timings[name] += wall * float(f)
        if len(results) == 1:
            return results[0][0]
        return join_outputs([out for out, _ in results])

    def _cache(self) -> SliceCache:
        """This thread's buffers (the plane and the scratch map), kept from event to event."""
        cache = getattr(self._scratch, "cache", None)
        if cache is None:
            acc = self.config.accumulator
            cache = SliceCache(acc.n_qpt, acc.n_phi)
            self._scratch.cache = cache
        return cache

    def _results(self, out: SliceOutputs, windows_for):
        """Peaks, seeds and windows of the event from the slices' outputs."""
        qi = out.qpt_bin.astype(np.int32)
        pj = out.phi_bin.astype(np.int32)
        n = len(qi)
        binning = self.derived.binning
        peaks = Peaks(
            slice=out.peak_slice.astype(np.int16),
            qpt_bin=qi,
            phi_bin=pj,
            qpt=binning.qpt_centres[qi],
            phi=binning.phi_centres[pj],
            n_layers=out.n_layers.astype(np.uint8),
            plateau_size=out.plateau_size.astype(np.int32),
            offsets=out.peak_offsets,
            rows=out.peak_rows,
            score=np.ones(n, dtype=np.float32),
            kept=np.ones(n, dtype=bool),
        )
        seeds = Seeds(out.seed_offsets, out.seed_rows, out.seed_peak, out.seed_fallback)
        if out.oversized:
            warnings.warn(
                f"{out.oversized} peak(s) with more than {self.config.seeds.max_peak_points} points (up to "
                f"{out.largest}) gave no seed: duplicated rows or a hot spot in the "
                "input? (SeedConfig.max_peak_points)", UserWarning, stacklevel=3)
        windows = None
        if windows_for != WINDOWS_NONE:
            windows = WindowBatch(out.windows, np.zeros(0, np.float32), out.window_peak)
            windows.qpt = peaks.qpt[windows.peak].astype(np.float32)
        return peaks, seeds, windows

    def _merge_overlaps(self, peaks: Peaks, seeds: Seeds, windows, columns):
        """The event's peaks, seeds and windows after the merge across the overlapping
        slices (acts_hough.hough.overlaps)."""
        cfg = self.config
        into = overlap_owners(peaks, seeds, columns, cfg.accumulator.curvature_constant, cfg.slices, self.qpt_edges,
                              cfg.accumulator.n_phi, cfg.overlaps, cfg.rz)
        return apply_merge(into, peaks, seeds, windows)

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

