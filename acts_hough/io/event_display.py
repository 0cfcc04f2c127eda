"""ColliderML event-display JSON (``docs/public/event-display/events/event_N.json``).

Each file is one event: ``all_tracker_hits`` (x, y, z, particle_id, pdg_id, pT of
the particle, volume_id, HIT_ID), ``vertex`` (x, y, z of the primary vertex), and
more (tracks, calorimeter, jets) that is not read. There is no layer id and no
particle table, so:

* the layer is the nearest ODD layer of the hit's volume, by r in the barrels and
  by z in the end-caps (positions of ``acts_hough.detectors.odd.ODD_BARRELS`` / ``ODD_DISKS``,
  the layer table of odd_tracker_geometry.json; layers are >= 60 mm apart, the
  sensors within 26 mm of their layer);
* particles are rebuilt from their hits: pT as given, vz the event vertex, eta
  from a fit of z - vz against the transverse arc length of the 3 T helix, phi the
  azimuth of the innermost hit, charge from the PDG id (0 when unknown).
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from acts_hough.detectors.odd import BFIELD_COLLIDERML_T, ODD_BARRELS, ODD_DISKS
from acts_hough.edm import Particles
from acts_hough.hough.plane import C_GEV_PER_T_MM
from acts_hough.io.schema import EventData, ShardError, integer_ids, particle_ids

_CHARGE = {11: -1, 13: -1, 15: -1, 211: 1, 321: 1, 2212: 1, 3222: 1, 3112: -1, 3312: -1, 3334: -1}


def _charge(pdg: int) -> float:
    q = _CHARGE.get(abs(int(pdg)))
    return 0.0 if q is None else float(q if pdg > 0 else -q)


#: the layer of a hit in a volume the ODD does not have: ACTS numbers layers 2, 4, ...,
#: so 0 ("no layer") is in no detector's table, yet a valid id (-1 was refused as out
#: of range, which failed the whole event instead of dropping the hit)
UNKNOWN_LAYER = 0


def odd_layer_id(volume_id, r, z) -> np.ndarray:
    """Layer id of each hit: nearest ODD layer of its volume by r (barrel) or z (disk)."""
    volume_id = np.asarray(volume_id)
    r = np.asarray(r, float)
    z = np.asarray(z, float)
    out = np.full(len(volume_id), UNKNOWN_LAYER, dtype=np.int32)
    for v in np.unique(volume_id):
        m = volume_id == v
        barrel = [(lay, rr) for vv, lay, rr, _, _ in ODD_BARRELS if vv == v]
        disks = [(lay, zd) for vv, lay, zd, _, _, _ in ODD_DISKS if vv == v]
        table, coord = (barrel, r[m]) if barrel else (disks, z[m])
        if not table:
            continue  # unknown volume: UNKNOWN_LAYER, which the processing drops and counts
        lays, pos = (np.asarray(a, float) for a in zip(*table, strict=True))
        out[m] = lays[np.argmin(np.abs(coord[:, None] - pos[None, :]), axis=1)].astype(np.int32)
    return out


def read_event_display(path) -> EventData:
    path = Path(path)
    try:
        data = json.loads(path.read_text())
        hits = data["all_tracker_hits"]
        vertex = data.get("vertex") or [0.0, 0.0, 0.0]
        raw_event_id = data.get("metadata", {}).get("event_id", 0)
        cols = {k: np.array([h[k] for h in hits]) for k in ("x", "y", "z", "volume_id", "particle_id", "pT", "pdg_id")}
    except (OSError, ValueError, KeyError, TypeError, AttributeError) as e:
        raise ShardError(path, f"not a ColliderML event-display file ({type(e).__name__}: {e})") from None
    try:  # ids as integers, not truncated (event 3.9 was event 3)
        event_id = int(integer_ids(np.array([raw_event_id]), "metadata.event_id")[0])
        vol = integer_ids(cols["volume_id"], "volume_id")
        pid = particle_ids(cols["particle_id"])
    except ValueError as e:
        raise ShardError(path, str(e)) from None
    x, y, z = (np.asarray(cols[k], np.float64) for k in ("x", "y", "z"))
    r = np.hypot(x, y)
    out = {
        "x": x, "y": y, "z": z, "volume_id": vol, "layer_id": odd_layer_id(vol, r, z),
        "particle_id": pid,
    }
    return EventData(event_id, out, _particles(x, y, z, pid, cols["pT"], cols["pdg_id"], vertex[2]))


def _particles(x, y, z, pid, pt_of_hit, pdg_of_hit, vz) -> Particles:
    ids = np.unique(pid[pid != 0])
    r = np.hypot(x, y)
    n = len(ids)
    pt, eta, phi, q = (np.zeros(n) for _ in range(4))
    for k, i in enumerate(ids):
        m = np.flatnonzero(pid == i)
        pt[k] = float(pt_of_hit[m[0]])
        q[k] = _charge(int(pdg_of_hit[m[0]]))
        radius = pt[k] / (C_GEV_PER_T_MM * BFIELD_COLLIDERML_T)
        s = 2.0 * radius * np.arcsin(np.clip(r[m] / (2.0 * radius), 0.0, 1.0))
        ss = float(np.sum(s * s))
        eta[k] = np.arcsinh(np.sum(s * (z[m] - vz)) / ss) if ss > 0 else 0.0
        inner = m[np.argmin(r[m])]
        phi[k] = np.arctan2(y[inner], x[inner])
    return Particles(ids, q, pt, eta, phi, np.full(n, float(vz)))
