"""Training data: windows and truth labels of every peak, from the chain's Parquet datasets.

A dataset folder (``OUT/dataset`` of ``scripts/full_chain_odd.py``, read by
acts_hough.io.dataset) holds the Hough seeder's space points with their truth
particle and the particles, one row per event. The engine is re-run on
each event with ``keep_windows=True``; a peak is *true* when the paper's 50% rule
associates its points with a particle (``acts_hough.hough.metrics.associate``).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from acts_hough.edm import SpacePoints
from acts_hough.hough.config import HoughConfig
from acts_hough.hough.features import N_FEATURES
from acts_hough.hough.metrics import associate, purity
from acts_hough.hough.seeder import HoughSeeder
from acts_hough.hough.selection import first_seeds
from acts_hough.io.dataset import read_dataset


@dataclass
class WindowSet:
    """Windows (uint8 layer counts), q/pT, labels (1 = true peak) and bookkeeping per window."""

    images: np.ndarray  # (N, S, S) uint8
    qpt: np.ndarray  # (N,) float32
    label: np.ndarray  # (N,) int8
    event: np.ndarray  # (N,) int32, running event number over all sources
    source: np.ndarray  # (N,) int8, index into ``sources``
    sources: list = field(default_factory=list)
    #: (N,) float32: 1 / the probability a window of its kind was kept when fakes were
    #: subsampled at build time (1 for every true window); None means all ones
    base_weight: np.ndarray | None = None
    #: the peaks the windows are of (one of PEAK_SETS)
    peak_set: str = "all"
    #: (N, F) float32: the peaks' seed features as the seeder computes them
    #: (acts_hough.hough.features, scaled); zeros for window sets made before them
    features: np.ndarray | None = None
    #: (N,) float32: the fraction of the points of the peak's first seed that come
    #: from its most frequent particle (0 without a seed): the seed's purity
    purity: np.ndarray | None = None

    def __post_init__(self):
        n = len(self.qpt)
        if self.base_weight is None:
            self.base_weight = np.ones(n, np.float32)
        if self.features is None:
            self.features = np.zeros((n, N_FEATURES), np.float32)
        if self.purity is None:
            self.purity = np.zeros(n, np.float32)

    def __len__(self) -> int:
        return len(self.qpt)

    def take(self, idx) -> WindowSet:
        return WindowSet(self.images[idx], self.qpt[idx], self.label[idx], self.event[idx],
                         self.source[idx], list(self.sources), self.base_weight[idx], self.peak_set,
                         self.features[idx], self.purity[idx])

    def save(self, path) -> Path:
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        tmp = path.with_name(path.name + ".part.npz")
        np.savez(tmp, images=self.images, qpt=self.qpt, label=self.label, event=self.event,
                 source=self.source, sources=np.array(self.sources, dtype=str),
                 base_weight=self.base_weight, peak_set=np.array(self.peak_set),
                 features=self.features, purity=self.purity)
        tmp.replace(path)
        return path

    @classmethod
    def load(cls, path) -> WindowSet:
        with np.load(path) as f:
            def get(name):
                return f[name] if name in f.files else None

            return cls(f["images"], f["qpt"], f["label"], f["event"], f["source"],
                       [str(s) for s in f["sources"]], get("base_weight"),
                       str(f["peak_set"]) if "peak_set" in f.files else "all",
                       get("features"), get("purity"))

    @classmethod
    def concatenate(cls, sets) -> WindowSet:
        sets = list(sets)
        kinds = {s.peak_set for s in sets}
        if len(kinds) > 1:
            raise ValueError(f"cannot mix windows of different peak sets: {sorted(kinds)}")
        sources, src, ev, base = [], [], [], 0
        for s in sets:
            remap = np.array([len(sources) + i for i in range(len(s.sources))], np.int8)
            sources += s.sources
            src.append(remap[s.source] if len(s) else s.source)
            ev.append(s.event + base)
            base += int(s.event.max()) + 1 if len(s) else 0
        return cls(
            np.concatenate([s.images for s in sets]), np.concatenate([s.qpt for s in sets]),
            np.concatenate([s.label for s in sets]), np.concatenate(ev), np.concatenate(src), sources,
            np.concatenate([s.base_weight for s in sets]), kinds.pop() if kinds else "all",
            np.concatenate([s.features for s in sets]), np.concatenate([s.purity for s in sets]),
        )

    def summary(self) -> dict:
        fake = self.label == 0
        out = {"peaks": self.peak_set, "windows": int(len(self)), "true": int(self.label.sum()),
               "events": int(len(np.unique(self.event))),
               "fake_windows_represented": float(self.base_weight[fake].sum())}
        for i, name in enumerate(self.sources):
            m = self.source == i
            out[name] = {"windows": int(m.sum()), "true": int(self.label[m].sum()),
                         "events": int(len(np.unique(self.event[m])))}
        return out


def read_events(dataset, max_events: int | None = None):
    """Yield (event_id, SpacePoints with truth, Particles) of a dataset folder."""
    for ev in read_dataset(dataset, max_events):
        yield ev.event_id, ev.space_points(), ev.particles


#: which peaks give training windows: every peak (the paper's filter) or only
#: those whose points survive the seed cleaning (the cascade, ``classify="seeded"``)
PEAK_SETS = ("all", "seeded")


def seed_purity(seeds, n_peaks: int, particle_id) -> np.ndarray:
    """Per peak: the purity of its first seed (the fraction of its points from its most
    frequent particle), 0 for a peak without a seed."""
    out = np.zeros(n_peaks, np.float32)
    first = first_seeds(seeds, n_peaks)
    pid = np.asarray(particle_id, np.uint64)
    for p in np.flatnonzero(first >= 0):
        out[p] = purity(pid[seeds.points_of(first[p])]) or 0.0
    return out


def event_windows(seeder: HoughSeeder, points: SpacePoints, peaks: str = "all"):
    """(images uint8, qpt, labels, features, seed purity) of the peaks of one event
    (``peaks``: see PEAK_SETS)."""
    if peaks not in PEAK_SETS:
        raise ValueError(f"peaks must be one of {PEAK_SETS}, got {peaks!r}")
    result = seeder.run(points)
    win = result.windows
    label = (associate(result.peaks.offsets, result.peaks.rows, points.particle_id) != 0).astype(np.int8)
    if len(win) and win.images.max() > 255:
        raise ValueError("layer counts above 255 do not fit the uint8 window store")
    purity = seed_purity(result.seeds, len(result.peaks), points.particle_id)
    # keep_windows: window k is peak k's
    take = slice(None) if peaks == "all" else np.unique(result.seeds.peak)
    return (win.images[take].astype(np.uint8), win.qpt[take].astype(np.float32), label[take],
            win.features[take], purity[take])


def build_windows(datasets: dict, config: HoughConfig | None = None, max_events: int | None = None,
                  progress: bool = True, fake_fraction: float = 1.0, seed: int = 0,
                  peaks: str = "all") -> WindowSet:
    """Windows of every event of ``datasets`` ({source name: dataset folder, or a list
    of SpacePoints with truth}), of every peak or only of the seeded ones (``peaks``).

    Every true window is kept; fake windows with probability ``fake_fraction``
    (seeded), recorded in ``base_weight`` = 1 / fake_fraction.
    """
    rng = np.random.default_rng(seed)
    from tqdm import tqdm

    config = config or HoughConfig()
    from dataclasses import replace

    from acts_hough.hough.classifier import ClassifierConfig

    # the windows of the engine's peaks, before any classifier
    seeder = HoughSeeder(replace(config, keep_windows=True, classifier=ClassifierConfig(model=None)))
    imgs, qpts, labels, events, srcs, bws, feats, purs = [], [], [], [], [], [], [], []
    n_event = 0
    for s, (name, folder) in enumerate(datasets.items()):
        if isinstance(folder, (list, tuple)):  # SpacePoints with truth, e.g. toy events
            it = [(k, p, None) for k, p in enumerate(folder[:max_events])]
        else:
            it = read_events(folder, max_events)
        for _, points, _ in tqdm(it, desc=f"windows {name}", unit="event", disable=not progress):
            im, q, lab, feat, pur = event_windows(seeder, points, peaks)
            bw = np.ones(len(q), np.float32)
            if fake_fraction < 1.0:
                keep = (lab == 1) | (rng.random(len(q)) < fake_fraction)
                im, q, lab, feat, pur = im[keep], q[keep], lab[keep], feat[keep], pur[keep]
                bw = np.where(lab == 1, 1.0, 1.0 / fake_fraction).astype(np.float32)
            bws.append(bw)
            feats.append(feat)
            purs.append(pur)
            imgs.append(im)
            qpts.append(q)
            labels.append(lab)
            events.append(np.full(len(q), n_event, np.int32))
            srcs.append(np.full(len(q), s, np.int8))
            n_event += 1
    size = config.windows.size
    if not imgs:
        return WindowSet(np.zeros((0, size, size), np.uint8), np.zeros(0, np.float32),
                         np.zeros(0, np.int8), np.zeros(0, np.int32), np.zeros(0, np.int8),
                         list(datasets), None, peaks)
    return WindowSet(np.concatenate(imgs), np.concatenate(qpts), np.concatenate(labels),
                     np.concatenate(events), np.concatenate(srcs), list(datasets),
                     np.concatenate(bws), peaks, np.concatenate(feats), np.concatenate(purs))


def qpt_flat_weights(qpt, label, bins: int | np.ndarray = 32, qpt_range=None) -> np.ndarray:
    """Per-sample weights flattening the q/pT distribution within each class.

    Within each class every occupied q/pT bin gets the same total weight; the
    weights of each class are then scaled to unit mean within the class (so the
    classes keep their relative sizes) and the whole sample has unit mean.
    """
    qpt = np.asarray(qpt, np.float64)
    label = np.asarray(label)
    if qpt_range is None:
        lo, hi = (float(qpt.min()), float(qpt.max())) if len(qpt) else (0.0, 1.0)
        qpt_range = (lo, hi if hi > lo else lo + 1.0)
    edges = np.linspace(*qpt_range, bins + 1) if np.isscalar(bins) else np.asarray(bins, float)
    w = np.zeros(len(qpt), np.float64)
    for c in np.unique(label):
        m = label == c
        idx = np.clip(np.searchsorted(edges, qpt[m], side="right") - 1, 0, len(edges) - 2)
        counts = np.bincount(idx, minlength=len(edges) - 1).astype(np.float64)
        wc = 1.0 / counts[idx]
        w[m] = wc / wc.mean()
    return (w / w.mean()).astype(np.float32) if len(w) else w.astype(np.float32)
