"""What a dataset says about itself: the detector, field and format its events were
made with, as Parquet metadata of its tables (key ``DESCRIPTION_KEY``, JSON), so that
``acts-hough process`` and ``show`` seed the chain's datasets as the chain did instead
of taking them for ColliderML's (3 T) files. ColliderML's own files carry none.
"""

from __future__ import annotations

import json

from acts_hough.io.schema import ShardError

#: the Parquet schema metadata key of the description
DESCRIPTION_KEY = "acts_hough.dataset"
#: the fields a description holds, each needed to seed its events
FIELDS = ("writer", "detector", "bfield_tesla", "preset")


def description_metadata(description: dict | None) -> dict | None:
    """The Parquet metadata that records ``description`` (FIELDS, all given; None: none)."""
    if description is None:
        return None
    missing = [f for f in FIELDS if f not in description]
    if missing:
        raise ValueError(f"a dataset description needs {', '.join(missing)}")
    return {DESCRIPTION_KEY: json.dumps(description, sort_keys=True)}


def read_description(path) -> dict | None:
    """The description a Parquet file records (None: none); ShardError when it is not
    readable Parquet, ValueError when its description is not a JSON object with FIELDS."""
    import pyarrow.parquet as pq

    try:
        metadata = pq.read_schema(str(path)).metadata or {}
    except (OSError, ValueError) as e:  # pyarrow's ArrowInvalid is a ValueError
        raise ShardError(path, f"not a readable Parquet file ({e})") from None
    raw = metadata.get(DESCRIPTION_KEY.encode())
    if raw is None:
        return None
    try:
        description = json.loads(raw)
    except ValueError:
        description = None
    if not isinstance(description, dict) or any(f not in description for f in FIELDS):
        raise ValueError(f"{path}: its {DESCRIPTION_KEY} metadata is not a description with {', '.join(FIELDS)}")
    return description


def shards_description(shards) -> dict | None:
    """The one description of the shards' events (None: none records one); ValueError
    when they disagree, or some record one and some do not (one run seeds them with one
    configuration). Unreadable files are left to the run, which fails them one by one."""
    found = {}
    for shard in shards:
        if shard.kind != "parquet":
            found[shard.hits] = None
            continue
        try:
            found[shard.hits] = read_description(shard.hits)
        except ShardError:
            continue
    kinds = {json.dumps(d, sort_keys=True) for d in found.values()}
    if len(kinds) > 1:
        by_kind = {}
        for path, d in found.items():
            by_kind.setdefault(json.dumps(d, sort_keys=True), path)
        listed = "; ".join(f"{path}: {'no description' if k == 'null' else k}" for k, path in by_kind.items())
        raise ValueError(f"the inputs describe their events differently ({listed}): process them in separate runs")
    return next(iter(found.values()), None) if found else None
