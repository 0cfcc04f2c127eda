"""glibc's malloc thresholds for the processes that seed events (the local pool's
workers and the Dask workers).

Seeding allocates and frees arrays of a few hundred KiB to tens of MiB per event.
Above the mmap threshold glibc maps each one afresh and unmaps it when freed, so its
pages are faulted in and zeroed again every event; the dynamic threshold starts at
128 KiB and only grows as such blocks are freed, and setting any threshold through the
environment (Dask's nanny sets ``MALLOC_TRIM_THRESHOLD_``) fixes it at 128 KiB. Two
workers faulting in pages at once share the memory bus: `process -j 2` on 400 ttbar
PU200 events spent 0.473 CPU-s an event in its workers with glibc's own thresholds and
0.395 with them fixed at the values they grow to (NOTES.md, session of 2026-12-22).
``restore_glibc_malloc`` sets those values.
"""

from __future__ import annotations

import ctypes
import ctypes.util
import os

#: glibc's mallopt parameters (malloc.h)
M_TRIM_THRESHOLD, M_MMAP_THRESHOLD = -1, -3
#: where glibc's dynamic thresholds end up on 64-bit Linux (DEFAULT_MMAP_THRESHOLD_MAX,
#: and twice it for the trim threshold)
MMAP_THRESHOLD, TRIM_THRESHOLD = 32 << 20, 64 << 20
#: the environment variables that fix glibc's thresholds (and so turn off their growth)
MALLOC_VARIABLES = ("MALLOC_TRIM_THRESHOLD_", "MALLOC_MMAP_THRESHOLD_", "MALLOC_TOP_PAD_")


def restore_glibc_malloc(force: bool = False) -> bool:
    """Raise glibc's mmap and trim thresholds to the values its own dynamic ones
    reach, when an environment variable fixed them (Dask's nanny does) or ``force``
    (a pool worker: from its start, not after the first events); True when it did. A
    no-op (False) off glibc."""
    if not force and not any(os.environ.get(v) for v in MALLOC_VARIABLES):
        return False
    name = ctypes.util.find_library("c")
    try:
        libc = ctypes.CDLL(name or "libc.so.6")
        mallopt = libc.mallopt
    except (OSError, AttributeError):  # musl, macOS: no glibc thresholds to restore
        return False
    mallopt.argtypes = (ctypes.c_int, ctypes.c_int)
    return bool(mallopt(M_MMAP_THRESHOLD, MMAP_THRESHOLD)) and bool(mallopt(M_TRIM_THRESHOLD, TRIM_THRESHOLD))
