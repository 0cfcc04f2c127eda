"""ACTS's Generic detector: the ODD's layer layout under other volume and layer ids.

Its profile is the ODD's, renumbered: the volumes map one to one, and the negative
pixel end-cap numbers its seven disks 2-14 where the ODD's (after its passive
end-plate, layer 2) number 4-16.
"""

from __future__ import annotations

from acts_hough.detectors.odd.profile import ODD
from acts_hough.hough.layers import DetectorProfile, LayerSpec

#: ODD volume id -> Generic detector volume id
VOLUME_OF_ODD = {16: 7, 17: 8, 18: 9, 23: 12, 24: 13, 25: 14, 28: 16, 29: 17, 30: 18}
#: the ODD's negative pixel end-cap, whose layer ids start one step later
_ODD_PIXEL_ENDCAP_NEG = 16


def _generic_layer(spec: LayerSpec) -> LayerSpec:
    layer_id = spec.layer_id - 2 if spec.volume_id == _ODD_PIXEL_ENDCAP_NEG else spec.layer_id
    return LayerSpec(VOLUME_OF_ODD[spec.volume_id], layer_id, spec.subdetector, spec.barrel)


GENERIC = DetectorProfile("generic", tuple(_generic_layer(s) for s in ODD.layers), ODD.slice_thresholds)
