"""One event of a dataset as the seeder sees it: EventData to SpacePoints."""

from __future__ import annotations

import numpy as np

from acts_hough.edm import SpacePoints, layer_key
from acts_hough.io.colliderml import coarse_z_layers
from acts_hough.io.strips import apply_long_strips, endcap_long_strip_mask


def event_space_points(ev, profile, long_strips: str, coarse_z: bool = False):
    """(SpacePoints, strip hits paired, strip hits left single) of an EventData.

    Long-strip hits become stereo crossings (or strip centres, per ``long_strips``);
    hits on layers the profile does not have are dropped (``source_index`` keeps each
    point's row in the event's hit lists). With ``coarse_z`` (the data's strips measure
    one coordinate: ColliderML, acts_hough.io.colliderml) the barrel long-strip points
    are marked as having a coarse z, the end-cap ones (a pair's crossing, or a strip's
    centre where no partner was found) a coarse r.
    """
    h = ev.hits
    x, y, n_pair, n_single = apply_long_strips(h, profile, long_strips, ev.layout)
    rows = np.flatnonzero(profile.has_layer(h["volume_id"], h["layer_id"]))
    pid = h.get("particle_id")
    volume_id, layer_id = np.asarray(h["volume_id"])[rows], np.asarray(h["layer_id"])[rows]
    coarse = coarse_r = None
    if coarse_z:
        keys = [layer_key(v, ly) for v, ly in coarse_z_layers(profile)]
        coarse = np.isin(layer_key(volume_id, layer_id), keys)
        coarse_r = endcap_long_strip_mask(volume_id, layer_id, profile) & ~coarse
    points = SpacePoints(
        x[rows], y[rows], np.asarray(h["z"], np.float64)[rows], volume_id, layer_id,
        source_index=rows, particle_id=None if pid is None else pid[rows], coarse_z=coarse, coarse_r=coarse_r,
    )
    return points, n_pair, n_single

