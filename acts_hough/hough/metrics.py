"""Truth association and the paper's peak metrics.

Definitions (paper, "Performance"):
- reconstructable particle: vertex |vz| <= 150 mm, pT >= 1 GeV, |eta| <= 3,
  >= 7 hits, >= 3 pixel hits, >= 1 hit on the first pixel layer;
- a peak (its bin) is associated with a particle holding *more than* 50% of the
  bin's hits (at most one can); otherwise the peak is fake;
- technical efficiency: fraction of reconstructable particles with >= 1 peak;
- duplicate rate: fraction of reconstructable particles with > 1 peak;
- fake rate: fraction of peaks associated with no particle;
- peaks per particle: mean number of peaks of the reconstructable particles that
  have at least one.
"""

from __future__ import annotations

from dataclasses import dataclass

import numba
import numpy as np

from acts_hough.edm import Peaks
from acts_hough.hough.layers import DetectorProfile, SubDetector


@dataclass(frozen=True)
class ReconstructableCuts:
    max_abs_vz_mm: float = 150.0
    min_pt: float = 1.0
    max_abs_eta: float = 3.0
    min_hits: int = 7
    min_pixel_hits: int = 3
    min_first_pixel_layer_hits: int = 1


@numba.njit(cache=True)
def _majority_kernel(offsets, rows, particle_id):
    n = len(offsets) - 1
    out = np.zeros(n, dtype=np.uint64)
    for k in range(n):
        pids = np.sort(particle_id[rows[offsets[k] : offsets[k + 1]]])
        m = len(pids)
        best = np.uint64(0)
        best_count = 0
        a = 0
        while a < m:
            b = a
            while b < m and pids[b] == pids[a]:
                b += 1
            if b - a > best_count:
                best_count = b - a
                best = pids[a]
            a = b
        if best != 0 and 2 * best_count > m:
            out[k] = best
    return out


def associate(offsets, rows, particle_id) -> np.ndarray:
    """Particle holding > 50% of the points of each CSR group (0 when none)."""
    return _majority_kernel(
        np.asarray(offsets, np.int64), np.asarray(rows, np.int64), np.asarray(particle_id, np.uint64)
    )


def purity(particle_id) -> float | None:
    """Share of a group's points held by their most common particle (noise never
    counts; None for a group without points)."""
    particle_id = np.asarray(particle_id)
    real = particle_id[particle_id != 0]
    if not len(particle_id) or not len(real):
        return None if not len(particle_id) else 0.0
    return float(np.unique(real, return_counts=True)[1].max() / len(particle_id))


def hit_counts(particle_ids, points, profile: DetectorProfile):
    """Per particle: (hits, pixel hits, hits on the first pixel barrel layer)."""
    if points.particle_id is None:
        raise ValueError("hit counts need space points with particle_id")
    layer = profile.layer_index(points.volume_id, points.layer_id)
    pixel = profile.subdetector_codes()[layer] == SubDetector.PIXEL
    first = profile.pixel_barrel_rank()[layer] == 0
    ids = np.asarray(particle_ids, np.uint64)
    n = len(ids)
    if n == 0:
        return (np.zeros(0, np.int64),) * 3
    order = np.argsort(ids)
    pos = np.clip(np.searchsorted(ids[order], points.particle_id), 0, n - 1)
    known = ids[order][pos] == points.particle_id
    slot = order[pos[known]]
    return (
        np.bincount(slot, minlength=n),
        np.bincount(slot, weights=pixel[known], minlength=n).astype(np.int64),
        np.bincount(slot, weights=first[known], minlength=n).astype(np.int64),
    )


def reconstructable(particles, points, profile: DetectorProfile, cuts=ReconstructableCuts()):
    """Boolean mask over ``particles`` (needs particle_id, pt, eta, vz)."""
    n_hits, n_pixel, n_first = hit_counts(particles.particle_id, points, profile)
    return (
        (np.abs(particles.vz) <= cuts.max_abs_vz_mm)
        & (particles.pt >= cuts.min_pt)
        & (np.abs(particles.eta) <= cuts.max_abs_eta)
        & (n_hits >= cuts.min_hits)
        & (n_pixel >= cuts.min_pixel_hits)
        & (n_first >= cuts.min_first_pixel_layer_hits)
    )


@dataclass
class PeakPerformance:
    """Per-particle and per-peak truth outcome of one stage, for one or more events.

    Particle arrays are over reconstructable particles; peak arrays over peaks.
    """

    particle_pt: np.ndarray
    particle_eta: np.ndarray
    particle_phi: np.ndarray
    particle_n_peaks: np.ndarray
    peak_fake: np.ndarray
    peak_pt: np.ndarray
    peak_phi: np.ndarray
    peak_slice: np.ndarray
    n_events: int = 1

    @classmethod
    def from_association(cls, peak_particle, peak_qpt, peak_phi, peak_slice, particles, reco_mask):
        ids = np.asarray(particles.particle_id, np.uint64)[reco_mask]
        matched = peak_particle[peak_particle != 0]
        order = np.argsort(ids)
        pos = np.clip(np.searchsorted(ids[order], matched), 0, max(len(ids) - 1, 0))
        hit = (ids[order][pos] == matched) if len(ids) else np.zeros(len(matched), bool)
        n_peaks = np.bincount(order[pos[hit]], minlength=len(ids))
        with np.errstate(divide="ignore"):
            peak_pt = 1.0 / np.abs(np.asarray(peak_qpt, float))
        return cls(
            particle_pt=np.asarray(particles.pt, float)[reco_mask],
            particle_eta=np.asarray(particles.eta, float)[reco_mask],
            particle_phi=np.asarray(particles.phi, float)[reco_mask],
            particle_n_peaks=n_peaks,
            peak_fake=peak_particle == 0,
            peak_pt=peak_pt,
            peak_phi=np.asarray(peak_phi, float),
            peak_slice=np.asarray(peak_slice, np.int16),
        )

    @classmethod
    def concatenate(cls, items):
        items = list(items)
        fields = [f for f in cls.__dataclass_fields__ if f != "n_events"]
        return cls(
            **{f: np.concatenate([getattr(i, f) for i in items]) for f in fields},
            n_events=sum(i.n_events for i in items),
        )

    def summary(self, n_slices: int = 13) -> dict:
        n_part = len(self.particle_n_peaks)
        found = self.particle_n_peaks > 0
        n_peaks = len(self.peak_fake)
        per_slice_total = np.bincount(self.peak_slice, minlength=n_slices)
        per_slice_true = np.bincount(self.peak_slice[~self.peak_fake], minlength=n_slices)
        return {
            "technical_efficiency": _ratio(found.sum(), n_part),
            "duplicate_rate": _ratio((self.particle_n_peaks > 1).sum(), n_part),
            "fake_rate": _ratio(self.peak_fake.sum(), n_peaks),
            "peaks_per_particle": _ratio(self.particle_n_peaks[found].sum(), found.sum()),
            "peaks_per_event": n_peaks / max(self.n_events, 1),
            "true_peaks_per_event": int((~self.peak_fake).sum()) / max(self.n_events, 1),
            "reconstructable_particles": int(n_part),
            "events": int(self.n_events),
            "peaks_per_event_by_slice": (per_slice_total / max(self.n_events, 1)).tolist(),
            "true_peaks_per_event_by_slice": (per_slice_true / max(self.n_events, 1)).tolist(),
        }

    # Binned versions, as (numerator, denominator) counts per bin of ``edges``.
    def efficiency_vs(self, var: str, edges):
        x = getattr(self, f"particle_{var}")
        return _hist(x, edges, self.particle_n_peaks > 0), _hist(x, edges)

    def duplicate_vs(self, var: str, edges):
        x = getattr(self, f"particle_{var}")
        return _hist(x, edges, self.particle_n_peaks > 1), _hist(x, edges)

    def peaks_per_particle_vs(self, var: str, edges):
        x = getattr(self, f"particle_{var}")
        found = self.particle_n_peaks > 0
        return _hist(x[found], edges, self.particle_n_peaks[found]), _hist(x[found], edges)

    def fake_vs(self, var: str, edges):
        x = getattr(self, f"peak_{var}")
        return _hist(x, edges, self.peak_fake), _hist(x, edges)


def evaluate_peaks(peaks: Peaks, points, particles, profile: DetectorProfile,
                   cuts=ReconstructableCuts()) -> dict[str, PeakPerformance]:
    """PeakPerformance of an event's peaks after peak finding ("finding") and after the
    classifier ("filtering")."""
    return evaluate_peak_selections(peaks, points, particles, profile,
                                    {"finding": slice(None), "filtering": peaks.kept}, cuts)


def evaluate_peak_selections(peaks: Peaks, points, particles, profile: DetectorProfile, selections: dict,
                             cuts=ReconstructableCuts()) -> dict:
    """PeakPerformance of each selection of the event's peaks ({name: mask or slice});
    the truth association and the reconstructable particles are computed once."""
    peak_particle = associate(peaks.offsets, peaks.rows, points.particle_id)
    reco = reconstructable(particles, points, profile, cuts)
    return {
        name: PeakPerformance.from_association(
            peak_particle[sel], peaks.qpt[sel], peaks.phi[sel], peaks.slice[sel], particles, reco
        )
        for name, sel in selections.items()
    }


@numba.njit(cache=True)
def _pure_kernel(offsets, rows, particle_id):
    out = np.zeros(len(offsets) - 1, dtype=np.uint64)
    for k in range(len(offsets) - 1):
        first = particle_id[rows[offsets[k]]]
        pure = first != 0
        for j in range(offsets[k] + 1, offsets[k + 1]):
            if particle_id[rows[j]] != first:
                pure = False
                break
        if pure:
            out[k] = first
    return out


def pure_seed_counts(seeds, kept, points, particles, profile: DetectorProfile,
                     cuts=ReconstructableCuts()) -> tuple[int, int]:
    """(reconstructable particles with a pure seed among the seeds of the kept peaks,
    reconstructable particles): a seed is pure when all its points are one particle's,
    ACTS's seed matching (ratio 1). This tracks the chain's seeding efficiency and so
    what the CKF can find, where the peak metrics credit the bin's majority."""
    reco = reconstructable(particles, points, profile, cuts)
    wanted = np.asarray(particles.particle_id, np.uint64)[reco]
    if len(seeds) == 0:
        return 0, int(len(wanted))
    owner = _pure_kernel(np.asarray(seeds.offsets, np.int64), np.asarray(seeds.rows, np.int64),
                         np.asarray(points.particle_id, np.uint64))
    take = np.asarray(kept)[seeds.peak] & (owner != 0)
    return int(np.isin(wanted, owner[take]).sum()), int(len(wanted))


def _ratio(num, den) -> float:
    return float(num) / float(den) if den else float("nan")


def _hist(x, edges, weights=None):
    w = None if weights is None else np.asarray(weights, float)
    return np.histogram(np.asarray(x, float), bins=np.asarray(edges, float), weights=w)[0]
