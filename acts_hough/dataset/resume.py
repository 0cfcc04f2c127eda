"""What makes ``acts-hough process`` safe to interrupt, rerun and share a folder.

* ``FolderLock``: one run per output folder. A second run on the same folder stops
  with a clear error instead of deleting the first one's temporary files.
* ``remove_stale_temporaries``: the temporary files of an interrupted earlier run,
  removed only under the lock (so never those of a run still working).
* ``output_record`` / ``verify_outputs``: the size and SHA-256 of each output a
  shard's ``done.json`` vouches for. Resume redoes a shard whose outputs are
  missing, truncated or changed, instead of trusting them by name.
"""

from __future__ import annotations

import errno
import hashlib
import os
import socket
import warnings
from pathlib import Path

LOCK_NAME = ".acts-hough-process.lock"


class FolderBusy(RuntimeError):
    """Another run holds the output folder."""


class FolderLock:
    """An exclusive advisory lock (``flock``) on ``folder/.acts-hough-process.lock``.

    The lock goes with the process: a run killed with ``kill -9`` leaves the file
    but not the lock, so the next run starts normally.
    """

    def __init__(self, folder):
        self.path = Path(folder) / LOCK_NAME
        self._fd = None

    def __enter__(self):
        import fcntl

        fd = os.open(self.path, os.O_RDWR | os.O_CREAT, 0o644)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except OSError as e:
            holder = os.pread(fd, 200, 0).decode(errors="replace").strip() or "unknown"
            os.close(fd)
            if e.errno in (errno.EAGAIN, errno.EACCES, errno.EWOULDBLOCK):
                raise FolderBusy(
                    f"{self.path.parent} is in use by another acts-hough process run ({holder}); "
                    "wait for it to finish or choose another --output") from None
            if e.errno in (errno.ENOLCK, errno.EOPNOTSUPP):  # a file system without locks
                warnings.warn(f"cannot lock {self.path.parent} ({e.strerror}): do not start a second "
                              "run on this folder while this one works", RuntimeWarning, stacklevel=2)
                return self
            raise
        os.ftruncate(fd, 0)
        os.pwrite(fd, f"pid {os.getpid()} on {socket.gethostname()}\n".encode(), 0)
        self._fd = fd
        return self

    def __exit__(self, *exc):
        if self._fd is not None:
            os.close(self._fd)  # releases the lock; the file stays for the next run
            self._fd = None
        return False


def remove_stale_temporaries(folder) -> int:
    """Remove the temporary files (``.NAME.tmp-PID``) an interrupted run left; call
    only while holding the folder's lock and before any worker starts."""
    folder = Path(folder)
    n = 0
    if folder.is_dir():
        for p in folder.glob(".*.tmp-*"):
            p.unlink(missing_ok=True)
            n += 1
    return n


def file_digest(path) -> str:
    with open(path, "rb") as f:
        return hashlib.file_digest(f, "sha256").hexdigest()


def output_record(paths: dict) -> dict:
    """{kind: {"size", "sha256"}} of the outputs that exist."""
    out = {}
    for kind, p in paths.items():
        p = Path(p)
        if p.is_file():
            out[kind] = {"size": p.stat().st_size, "sha256": file_digest(p)}
    return out


def verify_outputs(paths: dict, record: dict, required) -> str | None:
    """Why the outputs do not match their record (None when they do). ``required``:
    the kinds that must be present."""
    for kind in required:
        if kind not in record:
            return f"the done record lists no {kind} output"
    for kind, rec in record.items():
        p = Path(paths[kind])
        try:
            size = p.stat().st_size
        except OSError:
            return f"{p.name} is missing"
        if size != rec.get("size"):
            return f"{p.name} has {size} bytes, its done record says {rec.get('size')}"
        if file_digest(p) != rec.get("sha256"):
            return f"{p.name} changed since it was written (checksum)"
    return None
