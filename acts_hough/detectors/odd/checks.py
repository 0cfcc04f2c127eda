"""Numpy checks of the ODD replica: points against its modules, material along rays.

These use the module placements of :mod:`acts_hough.detectors.odd.builder` (the very numbers
handed to ACTS) and need no acts.
"""

from __future__ import annotations

import math

import numpy as np

from acts_hough.detectors.odd import builder
from acts_hough.detectors.odd import layout as L


class LayerModules:
    """The modules of one layer as arrays: centres (n,3), rotations (n,3,3), bounds."""

    def __init__(self, lay):
        mods = builder.layer_modules(lay)
        self.layer = lay
        self.centre = np.array([m.centre for m in mods])
        self.rot = np.array([m.rotation for m in mods])
        self.x0 = np.array([m.x0_fraction for m in mods])
        b = np.array([m.bounds[1:] if m.bounds[0] == "trap" else (m.bounds[1], m.bounds[1], m.bounds[2]) for m in mods])
        self.hx_inner, self.hx_outer, self.hy = b[:, 0], b[:, 1], b[:, 2]

    def local(self, points):
        """Local coordinates (npoints, nmodules, 3) of ``points`` (npoints, 3)."""
        d = points[:, None, :] - self.centre[None, :, :]
        return np.einsum("pmi,mij->pmj", d, self.rot)

    def outside(self, loc):
        """In-plane distance outside the bounds (0 inside), same shape as loc[..., 0]."""
        u, v = loc[..., 0], loc[..., 1]
        hy = self.hy[None, :]
        t = np.clip((v + hy) / (2 * hy), 0.0, 1.0)
        hx = self.hx_inner[None, :] + t * (self.hx_outer - self.hx_inner)[None, :]
        du = np.maximum(np.abs(u) - hx, 0.0)
        dv = np.maximum(np.abs(v) - hy, 0.0)
        return np.hypot(du, dv)

    def distance(self, points):
        """Distance of each point to the nearest module (bounded plane) and its index."""
        points = np.asarray(points, float).reshape(-1, 3)
        out_d = np.empty(len(points))
        out_i = np.empty(len(points), dtype=np.int64)
        for s in range(0, len(points), 64):
            loc = self.local(points[s : s + 64])
            d = np.hypot(loc[..., 2], self.outside(loc))
            i = np.argmin(d, axis=1)
            out_i[s : s + 64] = i
            out_d[s : s + 64] = d[np.arange(len(i)), i]
        return out_d, out_i


_CACHE: dict = {}


def layer_modules(volume_id, layer_id) -> LayerModules:
    key = (volume_id, layer_id)
    if key not in _CACHE:
        _CACHE[key] = LayerModules(L.layer(volume_id, layer_id))
    return _CACHE[key]


def assign_layer(volume_id: int, x, y, z) -> int:
    """The layer id of a point of ``volume_id``: nearest radius (barrels) or z (end-caps)."""
    lays = L.layers(volume_id)
    if lays[0].kind == "barrel":
        r = math.hypot(x, y)
        return min(lays, key=lambda l_: abs(r - 0.5 * sum(l_.r_sensor))).layer_id
    return min(lays, key=lambda l_: abs(z - l_.z)).layer_id


def hit_distances(volume_id, x, y, z):
    """Distance of each hit to the nearest sensitive module of its volume and layer.

    Returns (distances, layer ids) for the hits (arrays of one volume).
    """
    x, y, z = (np.asarray(a, float) for a in (x, y, z))
    lids = np.array([assign_layer(volume_id, *p) for p in zip(x, y, z, strict=True)], dtype=int)
    d = np.full(len(x), np.inf)
    for lid in np.unique(lids):
        sel = lids == lid
        d[sel], _ = layer_modules(volume_id, int(lid)).distance(np.column_stack([x[sel], y[sel], z[sel]]))
    return d, lids


def ray_material(lay, phi, eta, origin_z=0.0):
    """x/X0 that straight rays from (0, 0, origin_z) see in one layer's modules.

    Counts every module a ray crosses, at its angle of incidence. Returns one value per
    ray.
    """
    mods = layer_modules(lay.volume_id, lay.layer_id)
    phi = np.asarray(phi, float)
    eta = np.broadcast_to(np.asarray(eta, float), phi.shape)
    theta = 2 * np.arctan(np.exp(-eta))
    d = np.column_stack([np.sin(theta) * np.cos(phi), np.sin(theta) * np.sin(phi), np.cos(theta)])
    o = np.array([0.0, 0.0, origin_z])
    n = mods.rot[:, :, 2]  # normals (m, 3)
    total = np.zeros(len(phi))
    for s in range(0, len(phi), 256):
        dd = d[s : s + 256]
        dn = dd @ n.T  # (p, m)
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((mods.centre - o) * n).sum(1)[None, :] / dn
        ok = (t > 0) & np.isfinite(t)
        t = np.where(ok, t, 0.0)
        p = o[None, None, :] + t[..., None] * dd[:, None, :]
        loc = np.einsum("pmi,mij->pmj", p - mods.centre[None], mods.rot)
        inside = ok & (mods.outside(loc) == 0.0)
        cosi = np.abs(dn)
        total[s : s + 256] = np.where(inside, mods.x0[None, :] / np.maximum(cosi, 1e-6), 0.0).sum(1)
    return total


def cylinder_material(c: L.PassiveCylinder, eta):
    """x/X0 of a passive cylinder for a ray at ``eta`` from the origin (0 if it misses)."""
    theta = 2 * np.arctan(np.exp(-np.asarray(eta, float)))
    z_at_r = c.r / np.tan(theta)
    return np.where(np.abs(z_at_r) <= c.half_length, c.x0 / np.sin(theta), 0.0)
