"""``acts-hough show``: the Hough plane, its peaks and the CNN's windows as pictures.

The pipeline of the pictures, one module each:

* ``source``: a chain output folder, a ``process`` output folder or a shard (Parquet
  or event display) to one event's space points, truth and the seeder's config;
* ``scene``: the engine rerun on those points, and what the pictures show, as
  numpy arrays (the plane of a slice, its peaks labelled true / duplicate / fake and
  kept / rejected, the truth particles, a peak's cleaning);
* ``draw``: the matplotlib figures (plane, r-z and x-y views, window gallery);
* ``cli``: the command.
"""

from acts_hough.show.scene import EventScene, build_scene
from acts_hough.show.source import EventInput, open_event

__all__ = ["EventInput", "EventScene", "build_scene", "open_event"]
