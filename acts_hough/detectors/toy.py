"""A toy ODD: exact helices through the ODD's sensitive cylinders and disks.

For tests and benchmarks of the engine without ACTS: particles from a vertex on
the beam line follow exact helices in a uniform solenoid field and leave one hit
on every ODD layer they cross (ideal cylinders and disks at the layer positions
of the ODD layout, acts_hough.detectors.odd), smeared by the sub-detector resolution.
No material, no module gaps: what is tested is the seeder, not the detector.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from acts_hough.detectors.odd import ODD_BARRELS, ODD_DISKS
from acts_hough.edm import Particles, SpacePoints
from acts_hough.hough.plane import C_GEV_PER_T_MM

#: Gaussian resolution per sub-detector: (r-phi, other coordinate) in mm; the other
#: coordinate is z in the barrel and r in the disks. Pixels 15 um, short strips
#: 43 um x 1.2 mm (the ODD smearing configuration); long strips 72 um across and,
#: for space points built from stereo pairs, a few mm along the strip.
DEFAULT_RESOLUTION = ((0.015, 0.015), (0.043, 1.2), (0.072, 3.0))


@dataclass
class ToyEvent:
    points: SpacePoints
    particles: Particles


def helix_hits(pt, eta, phi0, charge, z0, bfield_tesla=2.0):
    """Ideal hits (x, y, z, volume, layer) of one particle from (0, 0, z0), ordered by path.

    The transverse arc length to radius rho is s = 2R asin(rho / 2R); the track
    is followed for half a turn (s <= pi R), the loopers' outward branch.
    """
    radius = pt / (C_GEV_PER_T_MM * bfield_tesla)
    h = 1.0 if charge > 0 else -1.0
    cot = math.sinh(eta)
    hits = []
    for vol, lay, rho, half_z, _ in ODD_BARRELS:
        if rho > 2.0 * radius:
            continue
        s = 2.0 * radius * math.asin(rho / (2.0 * radius))
        z = z0 + s * cot
        if abs(z) <= half_z:
            hits.append((s, vol, lay, z))
    for vol, lay, zd, rmin, rmax, _ in ODD_DISKS:
        if cot == 0.0:
            continue
        s = (zd - z0) / cot
        if s <= 0 or s > math.pi * radius:
            continue
        rho = 2.0 * radius * abs(math.sin(s / (2.0 * radius)))
        if rmin <= rho <= rmax:
            hits.append((s, vol, lay, zd))
    hits.sort()
    out = []
    for s, vol, lay, z in hits:
        phi = phi0 - h * s / radius
        x = -(radius / h) * (math.sin(phi) - math.sin(phi0))
        y = (radius / h) * (math.cos(phi) - math.cos(phi0))
        out.append((x, y, z, vol, lay))
    return out


_SUBDETECTOR_OF = {v: sub for v, _, _, _, sub in ODD_BARRELS} | {
    v: sub for v, _, _, _, _, sub in ODD_DISKS
}
_BARREL_VOLUMES = {v for v, *_ in ODD_BARRELS}


def smear(x, y, z, volume, rng, resolution=DEFAULT_RESOLUTION):
    """Gaussian smearing in r-phi and in z (barrel) or r (disks)."""
    x = np.asarray(x, float)
    y = np.asarray(y, float)
    z = np.asarray(z, float).copy()
    sub = np.array([_SUBDETECTOR_OF[int(v)] for v in volume], dtype=int)
    barrel = np.isin(volume, list(_BARREL_VOLUMES))
    res = np.asarray(resolution, float)
    r = np.hypot(x, y)
    phi = np.arctan2(y, x)
    phi = phi + rng.normal(0.0, 1.0, len(r)) * res[sub, 0] / r
    other = rng.normal(0.0, 1.0, len(r)) * res[sub, 1]
    z = np.where(barrel, z + other, z)
    r = np.where(barrel, r, r + other)
    return r * np.cos(phi), r * np.sin(phi), z


def make_event(particles: Particles, rng, bfield_tesla=2.0, resolution=DEFAULT_RESOLUTION,
               n_noise=0) -> ToyEvent:
    """Hits of all particles, smeared, plus ``n_noise`` uniform noise points (particle 0)."""
    cols = [[], [], [], [], [], []]
    for k in range(len(particles)):
        for x, y, z, vol, lay in helix_hits(
            particles.pt[k], particles.eta[k], particles.phi[k], particles.charge[k],
            particles.vz[k], bfield_tesla,
        ):
            for c, v in zip(cols, (x, y, z, vol, lay, particles.particle_id[k]), strict=True):
                c.append(v)
    x, y, z = (np.array(c, float) for c in cols[:3])
    vol, lay = np.array(cols[3], np.int32), np.array(cols[4], np.int32)
    pid = np.array(cols[5], np.uint64)
    if len(x):
        x, y, z = smear(x, y, z, vol, rng, resolution)
    if n_noise:
        nx, ny, nz, nvol, nlay = noise_hits(n_noise, rng)
        x, y, z = np.concatenate([x, nx]), np.concatenate([y, ny]), np.concatenate([z, nz])
        vol, lay = np.concatenate([vol, nvol]), np.concatenate([lay, nlay])
        pid = np.concatenate([pid, np.zeros(n_noise, np.uint64)])
    return ToyEvent(SpacePoints(x, y, z, vol, lay, particle_id=pid), particles)


def noise_hits(n, rng):
    """Uniform points on random layers (in phi and along the layer)."""
    layers = [(v, ly, ("b", r, hz)) for v, ly, r, hz, _ in ODD_BARRELS] + [
        (v, ly, ("d", zd, rmin, rmax)) for v, ly, zd, rmin, rmax, _ in ODD_DISKS
    ]
    pick = rng.integers(0, len(layers), n)
    phi = rng.uniform(-math.pi, math.pi, n)
    u = rng.uniform(0.0, 1.0, n)
    r = np.empty(n)
    z = np.empty(n)
    vol = np.empty(n, np.int32)
    lay = np.empty(n, np.int32)
    for k, p in enumerate(pick):
        v, ly, geo = layers[p]
        vol[k], lay[k] = v, ly
        if geo[0] == "b":
            r[k], z[k] = geo[1], (2 * u[k] - 1) * geo[2]
        else:
            z[k], r[k] = geo[1], geo[2] + u[k] * (geo[3] - geo[2])
    return r * np.cos(phi), r * np.sin(phi), z, vol, lay


def particle_gun(n, rng, pt_range=(1.0, 100.0), eta_range=(-3.0, 3.0), z0_sigma=0.0,
                 log_pt=True) -> Particles:
    """n particles of random charge, pT (log-uniform by default), eta, phi and z0."""
    lo, hi = pt_range
    pt = np.exp(rng.uniform(math.log(lo), math.log(hi), n)) if log_pt else rng.uniform(lo, hi, n)
    return Particles(
        particle_id=np.arange(1, n + 1, dtype=np.uint64),
        charge=rng.choice([-1.0, 1.0], n),
        pt=pt,
        eta=rng.uniform(*eta_range, n),
        phi=rng.uniform(-math.pi, math.pi, n),
        vz=rng.normal(0.0, z0_sigma, n) if z0_sigma > 0 else np.zeros(n),
    )


def pileup_like(n_particles, rng, pt_min=0.4, z0_sigma=55.5) -> Particles:
    """A soft spectrum like minimum-bias pile-up: dN/dpT ~ pT^-3 above pt_min, |eta| < 3.5."""
    u = rng.uniform(0.0, 1.0, n_particles)
    pt = pt_min / np.sqrt(1.0 - u * (1.0 - (pt_min / 50.0) ** 2))
    return Particles(
        particle_id=np.arange(1, n_particles + 1, dtype=np.uint64),
        charge=rng.choice([-1.0, 1.0], n_particles),
        pt=pt,
        eta=rng.uniform(-3.5, 3.5, n_particles),
        phi=rng.uniform(-math.pi, math.pi, n_particles),
        vz=rng.normal(0.0, z0_sigma, n_particles),
    )
