"""Toy events (acts_hough.detectors.toy) written as a ColliderML-schema shard, for tests and benchmarks."""

from __future__ import annotations

from pathlib import Path

import numpy as np

from acts_hough.detectors.odd import BFIELD_COLLIDERML_T
from acts_hough.detectors.toy import make_event, particle_gun, pileup_like
from acts_hough.edm import Particles
from acts_hough.io.description import description_metadata
from acts_hough.io.schema import PARTICLES, TRACKER_HITS, dtypes
from acts_hough.io.writer import write_event_table

#: ColliderML's ``detector`` code of each ODD tracker volume.
DETECTOR_CODE = {16: 0, 17: 1, 18: 2, 23: 3, 24: 4, 25: 5, 28: 6, 29: 7, 30: 8}
MUON_MASS = 0.1056583755


def toy_events(n_events, seed=0, n_muons=5, n_pileup=0, bfield_tesla=BFIELD_COLLIDERML_T):
    """(event_id, ToyEvent) pairs: muons (pT 1-100 GeV) plus soft pile-up-like particles."""
    rng = np.random.default_rng(seed)
    for event_id in range(n_events):
        gun = particle_gun(n_muons, rng, z0_sigma=55.5)
        parts = gun
        if n_pileup:
            pu = pileup_like(n_pileup, rng)
            pu.particle_id += np.uint64(len(gun))
            parts = Particles(*(np.concatenate([getattr(gun, f), getattr(pu, f)])
                                for f in gun.__dataclass_fields__))
        yield event_id, make_event(parts, rng, bfield_tesla=bfield_tesla)


def write_toy_shard(folder, name="toy", n_events=4, seed=0, first_event=0, description=None,
                    **kw) -> tuple[Path, Path]:
    """``folder/tracker_hits/NAME.tracker_hits.parquet`` and ``folder/particles/NAME.particles.parquet``,
    every ColliderML column, in its order and dtype; ``description``: what the tables
    record of their events (acts_hough.io.description; None: nothing, as ColliderML's)."""
    metadata = description_metadata(description)
    folder = Path(folder)
    hits, parts = [], []
    for event_id, ev in toy_events(n_events, seed, **kw):
        hits.append(_hit_row(first_event + event_id, ev.points))
        parts.append(_particle_row(first_event + event_id, ev.particles))
    h = write_event_table(folder / "tracker_hits" / f"{name}.tracker_hits.parquet", hits, metadata)
    q = write_event_table(folder / "particles" / f"{name}.particles.parquet", parts, metadata)
    return h, q


def _hit_row(event_id, sp) -> dict:
    n = len(sp)
    cols = {"x": sp.x, "y": sp.y, "z": sp.z, "true_x": sp.x, "true_y": sp.y, "true_z": sp.z,
            "time": np.zeros(n), "particle_id": sp.particle_id,
            "detector": [DETECTOR_CODE[int(v)] for v in sp.volume_id], "volume_id": sp.volume_id,
            "layer_id": sp.layer_id, "surface_id": np.zeros(n)}
    return _row(event_id, cols, TRACKER_HITS)


def _particle_row(event_id, p) -> dict:
    m = len(p)
    px, py, pz = p.pt * np.cos(p.phi), p.pt * np.sin(p.phi), p.pt * np.sinh(p.eta)
    cols = {"particle_id": p.particle_id, "pdg_id": np.where(p.charge > 0, -13, 13),
            "mass": np.full(m, MUON_MASS), "energy": np.sqrt(px**2 + py**2 + pz**2 + MUON_MASS**2),
            "charge": p.charge, "vx": np.zeros(m), "vy": np.zeros(m), "vz": p.vz, "time": np.zeros(m),
            "px": px, "py": py, "pz": pz, "perigee_d0": np.zeros(m), "perigee_z0": p.vz,
            "vertex_primary": np.ones(m), "parent_id": np.zeros(m), "primary": np.ones(m)}
    return _row(event_id, cols, PARTICLES)


def _row(event_id, cols, table) -> dict:
    row = {"event_id": event_id}
    for name, dt in dtypes(table).items():
        if name in cols:
            row[name] = np.asarray(cols[name]).astype(dt)
    return row
