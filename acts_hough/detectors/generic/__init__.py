"""ACTS's Generic detector: the ODD's layer layout under other volume and layer ids.

Its profile is the ODD's, renumbered: the volumes map one to one, and the negative
pixel end-cap numbers its seven disks 2-14 where the ODD's (after its passive
end-plate, layer 2) number 4-16.
"""

from __future__ import annotations

import numpy as np

from acts_hough.detectors.odd.profile import ODD
from acts_hough.hough.layers import DetectorProfile, LayerSpec

#: ODD volume id -> Generic detector volume id
VOLUME_OF_ODD = {16: 7, 17: 8, 18: 9, 23: 12, 24: 13, 25: 14, 28: 16, 29: 17, 30: 18}
#: the ODD's negative pixel end-cap, whose layer ids start one step later
_ODD_PIXEL_ENDCAP_NEG = 16


def from_odd_ids(volume_id, layer_id):
    """(volume, layer) ids of the Generic detector for the ODD ids of the same layers."""
    volume_id, layer_id = np.asarray(volume_id), np.asarray(layer_id)
    layer_id = np.where(volume_id == _ODD_PIXEL_ENDCAP_NEG, layer_id - 2, layer_id)
    volume_id = np.vectorize(VOLUME_OF_ODD.get, otypes=[np.int32])(volume_id)
    return volume_id, layer_id


def _generic_layer(spec: LayerSpec) -> LayerSpec:
    volume_id, layer_id = from_odd_ids(spec.volume_id, spec.layer_id)
    return LayerSpec(int(volume_id), int(layer_id), spec.subdetector, spec.barrel)


GENERIC = DetectorProfile("generic", tuple(_generic_layer(s) for s in ODD.layers), ODD.slice_thresholds)
