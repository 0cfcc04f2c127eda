"""The ODD tracker's modules, placed with the layout's stave / ring formulas
(:mod:`acts_hough.detectors.odd.layout`): pure numpy, checked without acts. The ACTS
(Gen3) tracking geometry built of them is the adapter's,
:mod:`acts_hough.acts.odd_geometry`.

Material: each sensitive surface carries the layer's x/X0 divided by the mean number of
surfaces a straight track crosses in that layer (barrels: the x/X0 at z = 0, which is
what the ODD's Geant4 reference gives at eta = 0; end-caps: the area average), as
silicon of the equivalent thickness. Passive: the beam pipe, the pixel support tube
and the two pixel end-plates. Services and the long-strip support rings are not in.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from acts_hough.detectors.odd import layout as L

#: disc modules are tilted by this angle about their radial axis: ACTS's surface
#: array refuses flat modules that sit exactly on a disc layer's outer z planes
DISC_TILT_RAD = 2e-4


@dataclass
class Module:
    """One sensitive surface: centre, rotation columns (local x, local y, normal)."""

    volume_id: int
    layer_id: int
    centre: np.ndarray
    rotation: np.ndarray  # 3x3, columns = local axes
    bounds: tuple  # ("rect", hx, hy) or ("trap", hx_inner, hx_outer, hy)
    x0_fraction: float
    ring: int = 0
    stereo: float = 0.0


def _rot_about(axis, angle):
    axis = np.asarray(axis, float) / np.linalg.norm(axis)
    x, y, z = axis
    c, s = math.cos(angle), math.sin(angle)
    C = 1 - c
    return np.array(
        [
            [c + x * x * C, x * y * C - z * s, x * z * C + y * s],
            [y * x * C + z * s, c + y * y * C, y * z * C - x * s],
            [z * x * C - y * s, z * y * C + x * s, c + z * z * C],
        ]
    )


def barrel_modules(lay: L.BarrelLayer) -> list[Module]:
    """The sensors of a barrel layer (stave by stave, module by module along z)."""
    out = []
    # coverage is sensor area over layer area (mean modules per radial ray); a ray
    # crosses every sensor of a double-sided module, so they share the module's part
    x0_per_sensor = lay.x0_at_z0 / (lay.coverage * len(lay.sensors))
    ez = np.array([0.0, 0.0, 1.0])
    for k in range(lay.n_staves):
        phi = lay.phi0 + 2 * math.pi * k / lay.n_staves
        stave = lay.r * np.array([math.cos(phi), math.sin(phi), 0.0])
        a = phi + lay.tilt
        normal = np.array([math.cos(a), math.sin(a), 0.0])
        lx = np.array([-math.sin(a), math.cos(a), 0.0])
        for z in lay.module_z:
            for offset, stereo in lay.sensors:
                c = stave + offset * normal + z * ez
                R = np.column_stack([lx, ez, normal])
                if stereo:
                    R = _rot_about(normal, stereo) @ R
                out.append(
                    Module(lay.volume_id, lay.layer_id, c, R,
                           ("rect", 0.5 * lay.width, 0.5 * lay.length), x0_per_sensor,
                           stereo=stereo)
                )
    return out


def endcap_modules(lay: L.EndcapLayer, disc_tilt: float = DISC_TILT_RAD) -> list[Module]:
    """The sensors of an end-cap layer (ring by ring, module by module in phi).

    Module m of a ring sits on the z plane(s) of index p = 1 - m % 2 (even modules on
    the second plane(s): what the real ColliderML hits show); for double-sided modules
    the two sensors are the consecutive planes ``z_planes[2p]``, ``z_planes[2p+1]``
    with the ring's stereo angles in that order.
    """
    out = []
    ez = np.array([0.0, 0.0, 1.0])
    for iring, ring in enumerate(lay.rings):
        ns = ring.sensors_per_module
        x0_per_sensor = lay.x0 / (ring.coverage * ns)
        for m in range(ring.n_phi):
            phi = ring.phi0 + 2 * math.pi * m / ring.n_phi
            radial = np.array([math.cos(phi), math.sin(phi), 0.0])
            across = np.array([math.sin(phi), -math.cos(phi), 0.0])
            parity = 1 - m % 2
            for s in range(ns):
                z = ring.z_planes[parity * ns + s]
                stereo = ring.stereo[s]
                R = np.column_stack([across, radial, ez])
                if disc_tilt:
                    R = _rot_about(radial, disc_tilt) @ R
                if stereo:
                    R = _rot_about(ez, stereo) @ R
                c = ring.r_centre * radial + z * ez
                out.append(
                    Module(lay.volume_id, lay.layer_id, c, R,
                           ("trap", ring.hx_inner, ring.hx_outer, ring.hy), x0_per_sensor,
                           ring=iring, stereo=stereo)
                )
    return out


def layer_modules(lay) -> list[Module]:
    return barrel_modules(lay) if lay.kind == "barrel" else endcap_modules(lay)
