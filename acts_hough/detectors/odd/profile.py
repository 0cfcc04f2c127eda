"""What the seeder needs of the ODD, derived from its layout (:mod:`.layout`, the one
description of the detector): the layer profile, the peak threshold per eta slice,
and the layers as ideal cylinders and disks (for toy events and event displays)."""

from __future__ import annotations

from acts_hough.detectors.odd import layout
from acts_hough.hough.layers import DetectorProfile, LayerSpec, SubDetector

_SUBDETECTOR = {"Pixel": SubDetector.PIXEL, "ShortStrip": SubDetector.SHORT_STRIP,
                "LongStrip": SubDetector.LONG_STRIP}

#: Thresholds of the paper's 13 slices for the ODD's layout (the Generic detector has
#: the same): a track crosses 7 Hough layers in the barrel (|eta| < 0.7: the fourth
#: pixel layer, four short-strip and two long-strip layers) and 7-10 in the end-caps
#: (|eta| > 1.6), but only 5-6 where barrel and end-caps meet (the slices centred at
#: |eta| = 0.92 and 1.38). 6 is asked where tracks cross 7 or more, 5 in the
#: transition (NOTES.md: the muon scan that chose them).
ODD_SLICE_THRESHOLDS = (6, 6, 6, 5, 5, 6, 6, 6, 5, 5, 6, 6, 6)


def _is_barrel(layer) -> bool:
    return isinstance(layer, layout.BarrelLayer)


#: The Open Data Detector tracker with the ids of ACTS's Gen1 DD4hep build (the ids of
#: ColliderML and of ``odd_tracker_geometry.json``), in (volume, layer) order; the
#: passive pixel end-plates are not listed.
ODD = DetectorProfile(
    "odd",
    tuple(LayerSpec(s.volume_id, s.layer_id, _SUBDETECTOR[s.subdetector], _is_barrel(s)) for s in layout.LAYERS),
    ODD_SLICE_THRESHOLDS,
)

#: (volume, layer, r, half z, subdetector code) of each barrel layer, innermost first
ODD_BARRELS = tuple((b.volume_id, b.layer_id, b.r, b.half_z, int(_SUBDETECTOR[b.subdetector]))
                    for b in layout.BARRELS)
#: (volume, layer, z, r min, r max, subdetector code) of each end-cap disk
ODD_DISKS = tuple((e.volume_id, e.layer_id, e.z, e.rmin, e.rmax, int(_SUBDETECTOR[e.subdetector]))
                  for e in layout.ENDCAPS)
