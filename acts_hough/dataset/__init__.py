"""Dataset processing: ColliderML-style Parquet in, seeds, peaks and metrics out.

Layout read (``reader.py``), the same as ColliderML's and as the project's chain
writes it (``acts_hough/acts/outputs.py``): *one file per object type*, one row
per event, ``event_id`` first, the rest list columns:

* ``tracker_hits``: x, y, z (measured, mm), particle_id (0 = noise), volume_id,
  layer_id; optionally true_x, true_y, true_z, time, detector, surface_id
  (ColliderML) or space_point_index (the chain);
* ``particles``: particle_id, px, py, pz (GeV), vz (mm); optionally the other
  ColliderML columns (pdg_id, charge, vx, vy, ...) and pt, eta, phi.

A shard is one ``tracker_hits`` file; its particles are the file at the same path
with ``tracker_hits`` replaced by ``particles`` (directory and file name, as in
ColliderML's ``.../ttbar_pu200_tracker_hits/...tracker_hits.events0-999.parquet``
and the chain's ``tracker_hits.parquet`` / ``particles.parquet``), matched by
``event_id``. Without it the shard is seeded without truth metrics.
ColliderML event-display JSON files (``event_display.py``) are shards too.

Long strips: see ``strips.py``.
"""

from acts_hough.io.parquet import EventData, Shard, ShardError, discover_shards, read_shard
from acts_hough.io.strips import LongStripMode, apply_long_strips

__all__ = [
    "EventData",
    "LongStripMode",
    "Shard",
    "ShardError",
    "apply_long_strips",
    "discover_shards",
    "read_shard",
]
