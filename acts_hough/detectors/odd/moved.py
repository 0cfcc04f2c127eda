"""A detector no preset describes, for the drop-in's test (issue 26): the ODD with its
strip layers moved and renumbered.

The short-strip barrel layers sit 20 mm further out, the long-strip barrel layers 20 mm
further in, every strip end-cap disk 40 mm further from the centre in z, and the strip
layers' ids are 20 higher; the pixels are the ODD's. The seeder knows it only from its
tracking geometry (``acts-hough chain --detector odd-moved``).
"""

from __future__ import annotations

from dataclasses import replace

from acts_hough.detectors.odd import layout as L

SHORT_STRIP_DR_MM = 20.0
LONG_STRIP_DR_MM = -20.0
ENDCAP_DZ_MM = 40.0
LAYER_ID_OFFSET = 20


def _moved_barrel(lay, dr: float):
    return replace(lay, layer_id=lay.layer_id + LAYER_ID_OFFSET, r=lay.r + dr,
                   r_sensor=tuple(r + dr for r in lay.r_sensor),
                   envelope=(lay.envelope[0] + dr, lay.envelope[1] + dr, lay.envelope[2]))


def _moved_endcap(lay, dz: float):
    rings = tuple(replace(ring, z_planes=tuple(z + dz for z in ring.z_planes)) for ring in lay.rings)
    return replace(lay, layer_id=lay.layer_id + LAYER_ID_OFFSET, z=lay.z + dz,
                   sensor_z=tuple(z + dz for z in lay.sensor_z), rings=rings)


def moved_layers() -> tuple:
    """The ODD's sensitive layers with the strips moved (see the module)."""
    out = []
    for lay in L.LAYERS:
        if lay.volume_id in L.PIXEL_VOLUMES:
            out.append(lay)
        elif lay.kind == "barrel":
            dr = SHORT_STRIP_DR_MM if lay.volume_id in L.SHORT_STRIP_VOLUMES else LONG_STRIP_DR_MM
            out.append(_moved_barrel(lay, dr))
        else:
            out.append(_moved_endcap(lay, ENDCAP_DZ_MM if lay.z > 0 else -ENDCAP_DZ_MM))
    return tuple(out)
