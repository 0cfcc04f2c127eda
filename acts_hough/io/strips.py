"""Long-strip hits: 1D measurements placed at the strip centre.

ColliderML's long-strip hits (ODD volumes 28, 29, 30) measure one coordinate;
the other sits at the centre of the strip. What that does to the seeder:

* Barrel (29): strips run along z, so the strip centre has the true r and phi;
  only z is unknown (the module centre, up to 54 mm off). The Hough transform
  uses (r, phi) only; z enters the eta-slice membership, where 54 mm is inside
  the slices' +-150 mm z0 allowance (a slice takes a point for any vertex in
  +-150 mm, neighbouring slices overlap), and the cot(theta) cleaning, which
  takes their z as coarse (``SpacePoints.coarse_z``, acts_hough.io.colliderml):
  they do not vote for the track's direction and agree with it within 54 mm
  (taken as precise, they draw the direction off tracks with few short-strip
  points). **Barrel hits are kept at the strip centre.**
  Stereo points would not be better here: the two sides are 6.6 mm apart along
  a normal tilted by 0.15 rad, so a 1 GeV track crossing at 0.37 rad shifts by
  2.6 mm between them, which the 0.04 rad stereo angle turns into 65 mm in z.
* End-caps (28, 30): strips are radial, so phi is measured and *r* is unknown
  (the ring's centre radius, up to 78 mm off). r enters the Hough curve itself,
  phi_s + asin(r A q/pT): 70 mm is 12 mrad (13 phi bins) at 2.7 GeV, so an
  end-cap long-strip hit at the strip centre is useless below ~20 GeV.
  **End-cap hits are moved to the crossing of the two sides' strips**, the
  paper's stereo space points under its assumption that the track comes from
  the interaction region (no change of phi between the two sides): the two
  sensors of a module are 5 mm apart in z, their strips at -0.02 rad (the side
  at smaller |z|) and +0.02 rad (larger |z|) from the module's axis, the axes at
  phi = k 2 pi / 48 (48 modules per ring, phi0 = 0); the signs were fixed on the
  real ColliderML events (NOTES.md). Each hit keeps its own z and its row, so
  seeds still index the input hits one to one. A hit without a partner stays at
  its strip centre.

Space points written by the chain (``space_point_index``) are left alone.
"""

from __future__ import annotations

import math
from enum import StrEnum

import numpy as np

from acts_hough.hough.layers import DetectorProfile, SubDetector
from acts_hough.io.schema import LAYOUT_SPACE_POINTS

#: ODD long-strip end-cap modules: stereo half-angle, sensor separation in z and
#: radial half-length (odd_tracker_geometry.json, rings of volumes 28 and 30).
STEREO_HALF_ANGLE = 0.02
SIDE_SEPARATION_MM = 5.0
MODULE_HALF_LENGTH_MM = 78.0
MODULES_PER_RING = 48


class LongStripMode(StrEnum):
    AUTO = "auto"  # stereo for measurements, nothing for space points
    STEREO = "stereo"
    CENTRE = "centre"


def endcap_long_strip_mask(volume_id, layer_id, profile: DetectorProfile) -> np.ndarray:
    keys = {
        (s.volume_id, s.layer_id)
        for s in profile.layers
        if s.subdetector == SubDetector.LONG_STRIP and not s.barrel
    }
    vols = np.asarray(volume_id)
    out = np.zeros(len(vols), dtype=bool)
    for v in {k[0] for k in keys}:
        lays = [k[1] for k in keys if k[0] == v]
        out |= (vols == v) & np.isin(layer_id, lays)
    return out


def pair_endcap_strips(x, y, z, volume_id, layer_id, rows):
    """(near, far) row pairs of the two sides of end-cap modules among ``rows``.

    Candidates: same (volume, layer), far side 5 +- 1.5 mm further out in |z|,
    radii within 15 mm (same ring), a transverse offset that puts the crossing
    on the module (|dw| <= 2 tan(a) L (1.25)); each hit is used once, best
    (smallest |dw|) pairs first.
    """
    rows = np.asarray(rows, np.int64)
    if len(rows) < 2:
        return np.zeros(0, np.int64), np.zeros(0, np.int64)
    r = np.hypot(x[rows], y[rows])
    phi = np.arctan2(y[rows], x[rows])
    az = np.abs(z[rows])
    max_dw = 2.0 * math.tan(STEREO_HALF_ANGLE) * MODULE_HALF_LENGTH_MM * 1.25
    cand_a, cand_b, cand_w = [], [], []
    key = (volume_id[rows].astype(np.int64) << 16) | layer_id[rows].astype(np.int64)
    for k in np.unique(key):
        idx = np.flatnonzero(key == k)
        order = idx[np.argsort(phi[idx])]
        ph = phi[order]
        # wrap-around: far candidates also at phi +- 2 pi
        ext = np.concatenate([order, order, order])
        ext_phi = np.concatenate([ph - 2 * math.pi, ph, ph + 2 * math.pi])
        win = max_dw / np.maximum(r[order], 1.0)
        lo = np.searchsorted(ext_phi, ph - win, side="left")
        hi = np.searchsorted(ext_phi, ph + win, side="right")
        n = hi - lo
        a = np.repeat(order, n)
        pos = np.repeat(lo - np.concatenate([[0], np.cumsum(n)[:-1]]), n) + np.arange(n.sum())
        b = ext[pos]
        dphi = np.repeat(ph, n) - ext_phi[pos]
        dz = az[b] - az[a]
        ok = (np.abs(dz - SIDE_SEPARATION_MM) <= 1.5) & (np.abs(r[a] - r[b]) <= 15.0)
        dw = 0.5 * (r[a] + r[b]) * dphi
        ok &= np.abs(dw) <= max_dw
        cand_a.append(a[ok])
        cand_b.append(b[ok])
        cand_w.append(np.abs(dw[ok]))
    a = np.concatenate(cand_a)
    b = np.concatenate(cand_b)
    w = np.concatenate(cand_w)
    used = np.zeros(len(rows), dtype=bool)
    near, far = [], []
    for j in np.argsort(w, kind="stable"):
        if used[a[j]] or used[b[j]]:
            continue
        used[a[j]] = used[b[j]] = True
        near.append(a[j])
        far.append(b[j])
    return rows[np.asarray(near, np.int64)], rows[np.asarray(far, np.int64)]


def apply_long_strips(hits: dict, profile: DetectorProfile, mode: LongStripMode, layout: str):
    """New (x, y) of the hits and the number of end-cap long-strip hits paired / left."""
    x = np.asarray(hits["x"], np.float64)
    y = np.asarray(hits["y"], np.float64)
    mode = LongStripMode(mode)
    if mode == LongStripMode.CENTRE or (mode == LongStripMode.AUTO and layout == LAYOUT_SPACE_POINTS):
        return x, y, 0, 0
    z = np.asarray(hits["z"], np.float64)
    vol = np.asarray(hits["volume_id"])
    lay = np.asarray(hits["layer_id"])
    rows = np.flatnonzero(endcap_long_strip_mask(vol, lay, profile))
    if len(rows) == 0:
        return x, y, 0, 0
    near, far = pair_endcap_strips(x, y, z, vol, lay, rows)
    if len(near) == 0:
        return x, y, 0, len(rows)
    x = x.copy()
    y = y.copy()
    xc, yc = strip_crossing(x[near], y[near], x[far], y[far])
    for rows_ in (near, far):
        x[rows_] = xc
        y[rows_] = yc
    return x, y, 2 * len(near), len(rows) - 2 * len(near)


def strip_crossing(xn, yn, xf, yf):
    """Transverse crossing of the near-side and far-side strips through these centres."""
    step = 2.0 * math.pi / MODULES_PER_RING
    axis = np.round(np.arctan2(yn + yf, xn + xf) / step) * step
    a_n = axis - STEREO_HALF_ANGLE
    a_f = axis + STEREO_HALF_ANGLE
    cn, sn, cf, sf = np.cos(a_n), np.sin(a_n), np.cos(a_f), np.sin(a_f)
    # (xn, yn) + t (cn, sn) = (xf, yf) + u (cf, sf)
    det = sn * cf - cn * sf  # = sin(a_f - a_n), never 0
    t = ((yf - yn) * cf - (xf - xn) * sf) / det
    return xn + t * cn, yn + t * sn
