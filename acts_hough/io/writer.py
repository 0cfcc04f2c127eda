"""The Parquet writer of one-row-per-event tables: the event tables (acts_hough.io.schema)
and the outputs of ``acts-hough process``; atomic (a temporary file in the same folder,
then os.replace).
"""

from __future__ import annotations

import os
from pathlib import Path

import numpy as np

from acts_hough.atomic import temp_path


def write_event_table(path, rows, metadata: dict | None = None) -> Path:
    """All events at once, one row group: ``rows`` as EventTableWriter.add takes them;
    ``metadata``: the table's Parquet key-value metadata (str to str)."""
    writer = EventTableWriter(path, metadata)
    try:
        for row in rows:
            writer.add(row)
        writer.commit()
    except BaseException:
        writer.abort()
        raise
    return Path(path)


def _list_array(offsets, values):
    import pyarrow as pa

    return pa.ListArray.from_arrays(pa.array(np.asarray(offsets, np.int32)), pa.array(values))


class EventTableWriter:
    """Writes a table one batch of events at a time into a temporary file; ``commit``
    moves it into place, ``abort`` removes it. ``metadata`` (str to str) goes into the
    table's schema."""

    def __init__(self, path, metadata: dict | None = None):
        self.path = Path(path)
        self.metadata = dict(metadata or {})
        self.tmp = temp_path(self.path)
        self._writer = None
        self._rows = []

    def add(self, row: dict):
        """row: event_id, flat columns (1D arrays, one list per event) and nested ones
        ((offsets, values): a list of lists per event); every row has the same columns."""
        self._rows.append(row)

    def flush(self):
        import pyarrow as pa
        import pyarrow.parquet as pq

        if not self._rows:
            return
        names = list(self._rows[0])
        arrays = {}
        for n in names:
            vals = [r[n] for r in self._rows]
            if n == "event_id":
                arrays[n] = pa.array(np.asarray(vals, np.int64))
            elif isinstance(vals[0], tuple):  # nested: per event (offsets, values)
                inner = [_list_array(off, v) for off, v in vals]
                outer = np.zeros(len(inner) + 1, np.int32)
                np.cumsum([len(a) for a in inner], out=outer[1:])
                flat = pa.concat_arrays(inner) if inner else pa.array([], pa.list_(pa.int64()))
                arrays[n] = pa.ListArray.from_arrays(pa.array(outer), flat)
            else:
                lens = np.array([len(v) for v in vals])
                off = np.zeros(len(vals) + 1, np.int32)
                np.cumsum(lens, out=off[1:])
                flat = np.concatenate(vals) if vals else np.zeros(0)
                arrays[n] = pa.ListArray.from_arrays(pa.array(off), pa.array(flat))
        table = pa.table(arrays).replace_schema_metadata(self.metadata or None)
        if self._writer is None:
            self._writer = pq.ParquetWriter(self.tmp, table.schema)
        self._writer.write_table(table)
        self._rows = []

    def commit(self):
        import pyarrow as pa
        import pyarrow.parquet as pq

        self.flush()
        if self._writer is None:  # no event: an empty table
            empty = pa.table({"event_id": pa.array([], pa.int64())}).replace_schema_metadata(self.metadata or None)
            pq.write_table(empty, self.tmp)
        else:
            self._writer.close()
        os.replace(self.tmp, self.path)

    def abort(self):
        """Drop the temporary file; never raises (it runs while another error is handled,
        a full disk among them, where closing the writer fails too)."""
        if self._writer is not None:
            try:
                self._writer.close()
            except Exception:  # noqa: BLE001 - the file is removed just below
                pass
            self._writer = None
        try:
            self.tmp.unlink(missing_ok=True)
        except OSError:
            pass
