"""What the pictures show, computed with the engine itself on the event's points.

Peak labels follow the paper's metrics (acts_hough.hough.metrics): a peak is fake when no
particle holds more than half of its bin's points. Of the peaks a particle holds in
one slice, the one with the most layers is its true peak and the others are its
duplicates, so that true plus duplicate peaks are the metrics' "true peaks" of the
slice. Kept or rejected is the classifier's decision (all kept without one).
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from acts_hough.edm import PointColumns
from acts_hough.hough.metrics import associate, purity, reconstructable
from acts_hough.hough.seeder import EventResult, HoughSeeder
from acts_hough.hough.seeds import peak_outliers
from acts_hough.hough.selection import first_seeds
from acts_hough.hough.slicing import point_eta_range

TRUE, DUPLICATE, FAKE = 0, 1, 2
CATEGORY_NAMES = ("true", "duplicate", "fake")


@dataclass
class EventScene:
    """One event through the seeder, and one slice of it in detail."""

    input: object  # source.EventInput
    seeder: HoughSeeder
    result: EventResult
    slice: int
    plane: np.ndarray
    #: peaks of the slice (indices into result.peaks) and their labels
    peaks: np.ndarray
    category: np.ndarray
    #: per peak of the event: the particle holding > 50% of its points (0: fake; all
    #: 0 without truth)
    peak_particle: np.ndarray
    #: reconstructable particles whose eta lies in the slice: (q/pT, phi) and found flag
    truth_qpt: np.ndarray
    truth_phi: np.ndarray
    truth_found: np.ndarray
    #: reconstructable particles with no peak in any slice (the metrics' misses)
    missed: np.ndarray

    @property
    def has_truth(self) -> bool:
        return self.input.points.particle_id is not None

    def counts(self) -> dict:
        kept = self.result.peaks.kept[self.peaks]
        out = {name: int((self.category == c).sum()) for c, name in enumerate(CATEGORY_NAMES)}
        out.update(peaks=len(self.peaks), kept=int(kept.sum()), rejected=int((~kept).sum()),
                   truth_particles=len(self.truth_qpt), truth_found=int(self.truth_found.sum()),
                   missed_in_event=len(self.missed))
        return out

    def worst_fakes(self, n: int = 3) -> np.ndarray:
        """The slice's fake peaks with the most layers (ties: the higher plane count)."""
        fakes = self.peaks[self.category == FAKE]
        peaks = self.result.peaks
        order = np.lexsort((-self.plane[peaks.qpt_bin[fakes], peaks.phi_bin[fakes]], -peaks.n_layers[fakes]))
        return fakes[order[:n]]


def build_scene(inp, slice_index: int | None = None) -> EventScene:
    """Run the seeder on the event (windows of every peak kept for the gallery) and
    look at ``slice_index`` (None: the slice with the most peaks)."""
    seeder = HoughSeeder(replace(inp.config, keep_windows=True))
    points = inp.points
    result = seeder.run(points)
    peaks = result.peaks
    n_slices = inp.config.slices.n_slices
    if slice_index is None:
        slice_index = int(np.argmax(np.bincount(peaks.slice, minlength=n_slices))) if len(peaks) else 0
    if not 0 <= slice_index < n_slices:
        raise ValueError(f"--slice must be in 0..{n_slices - 1}, got {slice_index}")
    plane = seeder.slice_plane(points, slice_index)
    in_slice = np.flatnonzero(peaks.slice == slice_index)
    if points.particle_id is not None:
        particle = associate(peaks.offsets, peaks.rows, points.particle_id)
    else:
        particle = np.zeros(len(peaks), np.uint64)
    category = _categories(particle[in_slice], peaks.n_layers[in_slice])
    t_qpt, t_phi, t_found, missed = _truth(inp, seeder, particle, in_slice, slice_index)
    return EventScene(inp, seeder, result, slice_index, plane, in_slice, category, particle,
                      t_qpt, t_phi, t_found, missed)


def _categories(particle, n_layers):
    cat = np.full(len(particle), FAKE, np.int8)
    order = np.lexsort((np.arange(len(particle)), -n_layers.astype(int)))
    seen = set()
    for i in order:
        p = int(particle[i])
        if p == 0:
            continue
        cat[i] = DUPLICATE if p in seen else TRUE
        seen.add(p)
    return cat


def _truth(inp, seeder, particle, in_slice, s):
    empty = np.zeros(0)
    parts = inp.particles
    if parts is None or inp.points.particle_id is None or not len(parts):
        return empty, empty, np.zeros(0, bool), np.zeros(0, np.uint64)
    reco = reconstructable(parts, inp.points, seeder.profile)
    ids = np.asarray(parts.particle_id, np.uint64)
    found_anywhere = np.isin(ids, particle[particle != 0])
    missed = ids[reco & ~found_anywhere]
    lo, hi = inp.config.slices.eta_range(s)
    here = reco & (parts.eta >= lo) & (parts.eta <= hi)
    charge = np.where(np.asarray(parts.charge) == 0, 1.0, np.sign(parts.charge))
    qpt = charge[here] / parts.pt[here]
    found = np.isin(ids[here], particle[in_slice][particle[in_slice] != 0])
    return qpt, np.asarray(parts.phi)[here], found, missed


@dataclass
class PeakDetail:
    """One peak's points: innermost first, which the cot(theta) cleaning removed, which
    make its seed, and each point's truth particle."""

    peak: int
    rows: np.ndarray
    removed: np.ndarray
    seed_rows: np.ndarray
    particle: np.ndarray
    category: str
    title: str


def check_peak(scene: EventScene, k: int) -> None:
    """ValueError naming ``--peak`` unless ``k`` is a peak of the event."""
    n = len(scene.result.peaks)
    if not 0 <= k < n:
        raise ValueError(f"--peak must be in 0..{n - 1}, got {k}")


def peak_detail(scene: EventScene, k: int) -> PeakDetail:
    """The r-z and x-y picture data of peak ``k`` (an index into result.peaks)."""
    res, pts, seeder = scene.result, scene.input.points, scene.seeder
    check_peak(scene, k)
    cfg = seeder.config
    columns = PointColumns.of(pts, seeder.profile.layer_index(pts.volume_id, pts.layer_id))
    rows, removed = peak_outliers(res.peaks.points_of(k), res.peaks.qpt[k], columns, seeder.derived.binning,
                                  cfg.seeds)
    first = first_seeds(res.seeds, len(res.peaks))[k]  # its own seed before fallbacks
    seed_rows = res.seeds.points_of(int(first)) if first >= 0 else np.zeros(0, np.int64)
    pid = pts.particle_id[rows] if pts.particle_id is not None else np.zeros(len(rows), np.uint64)
    where = np.flatnonzero(scene.peaks == k)
    category = CATEGORY_NAMES[scene.category[where[0]]] if len(where) else \
        ("fake" if scene.peak_particle[k] == 0 else "true")
    p = res.peaks
    title = (f"peak {k}: slice {p.slice[k]}, q/pT {p.qpt[k]:+.3f} e/GeV, phi {p.phi[k]:+.4f}, "
             f"{p.n_layers[k]} layers, {category}, score {p.score[k]:.2f}")
    return PeakDetail(k, rows, removed, seed_rows, pid, category, title)


def missed_particle_rows(scene: EventScene, particle_id) -> np.ndarray:
    """The event's points of a truth particle, innermost first."""
    pts = scene.input.points
    rows = np.flatnonzero(pts.particle_id == np.uint64(particle_id))
    return rows[np.argsort(pts.r[rows], kind="stable")]


def slice_eta_of_points(scene: EventScene, rows) -> np.ndarray:
    """Whether each point can belong to the scene's slice (its vertex-range eta overlaps)."""
    pts = scene.input.points
    lo, hi = point_eta_range(pts.r[rows], pts.z[rows], scene.input.config.slices.z0_max_mm)
    slo, shi = scene.input.config.slices.eta_range(scene.slice)
    return (hi >= slo) & (lo <= shi)


def fake_seed_purity(scene: EventScene) -> dict:
    """The own seeds of the slice's fake peaks: how many, and how many come mostly
    (>= 75%) or wholly from one particle (fake by the bin's 50% rule, true as seeds)."""
    seeds, pid = scene.result.seeds, scene.input.points.particle_id
    fakes = scene.peaks[scene.category == FAKE]
    own = np.flatnonzero(np.isin(seeds.peak, fakes) & ~seeds.fallback)
    pur = np.array([purity(pid[seeds.points_of(int(j))]) for j in own], float)
    return {"fake_peaks": len(fakes), "with_a_seed": len(own),
            "seeds_75pct_one_particle": int((pur >= 0.75).sum()), "seeds_pure": int((pur == 1).sum())}


def category_summary(scene: EventScene, category: int) -> dict:
    """The slice's peaks of one label: how many, their mean |q/pT|, the share above
    0.5 e/GeV and their mean number of layers."""
    p = scene.result.peaks
    sel = scene.peaks[scene.category == category]
    if not len(sel):
        return {"peaks": 0}
    return {"peaks": len(sel), "mean_abs_qpt": float(np.abs(p.qpt[sel]).mean()),
            "share_abs_qpt_above_0.5": float((np.abs(p.qpt[sel]) > 0.5).mean()),
            "mean_layers": float(p.n_layers[sel].mean())}
