"""A place numba can write its cache of compiled kernels (``@njit(cache=True)``), set
before any kernel is defined (``acts_hough/__init__.py`` calls it first).

numba looks for one when a cached kernel is *defined*, not when it runs: in
``NUMBA_CACHE_DIR``, else in ``__pycache__`` beside the module, else in the user's cache
folder (``~/.cache/numba``). On a read-only install (CVMFS, a container image, a grid
worker) with no writable home, none is writable, and the import itself fails
("cannot cache function ...: no locator available"). There this module points
``NUMBA_CACHE_DIR`` at a private folder in the temporary directory: the kernels compile
once per machine instead of once per install, and the import works.
"""

from __future__ import annotations

import os
import stat
import tempfile
from pathlib import Path

#: the package folder whose ``__pycache__`` numba would use first (the engine's)
_KERNELS = Path(__file__).resolve().parent / "hough"


def ensure_writable_cache() -> str | None:
    """Set ``NUMBA_CACHE_DIR`` (and numba's config) to a private temporary folder when
    neither the package's ``__pycache__`` nor the user's cache folder is writable;
    returns that folder, or None when numba's own choice stands."""
    if os.environ.get("NUMBA_CACHE_DIR"):
        return None  # the user's choice
    if _writable(_KERNELS / "__pycache__") or _writable(_user_cache()):
        return None
    folder = _private_temporary_folder()
    if folder is None:
        return None  # nothing writable at all: numba's own error says so
    os.environ["NUMBA_CACHE_DIR"] = folder  # numba rereads the environment before compiling
    import numba

    numba.config.CACHE_DIR = folder  # where numba was imported before this
    return folder


def _writable(folder: Path | None) -> bool:
    """Whether numba could keep its cache in ``folder``: its own test (create the
    folder, write a temporary file in it)."""
    if folder is None:
        return False
    try:
        folder.mkdir(parents=True, exist_ok=True)
        tempfile.TemporaryFile(dir=folder).close()
    except OSError:
        return False
    return True


def _user_cache() -> Path | None:
    """The user-wide cache folder numba uses (its AppDirs), None where it cannot tell."""
    try:
        from numba.misc.appdirs import AppDirs
    except ImportError:
        return None
    try:
        return Path(AppDirs(appname="numba", appauthor=False).user_cache_dir)
    except (KeyError, RuntimeError, OSError):  # no HOME at all
        return None


def _private_temporary_folder() -> str | None:
    """``TMPDIR/acts-hough-numba-UID``, this user's alone (0700): the cache holds code
    numba loads, so a folder another user made or can write is never used."""
    uid = os.getuid() if hasattr(os, "getuid") else None
    folder = Path(tempfile.gettempdir()) / f"acts-hough-numba-{uid if uid is not None else 'user'}"
    try:
        folder.mkdir(mode=0o700, exist_ok=True)
        st = folder.lstat()
        private = (stat.S_ISDIR(st.st_mode) and not st.st_mode & (stat.S_IWGRP | stat.S_IWOTH)
                   and (uid is None or st.st_uid == uid))
        if not private:
            folder = Path(tempfile.mkdtemp(prefix="acts-hough-numba-"))
        return str(folder) if _writable(folder) else None
    except OSError:
        return None


def stamp_kernels_by_the_whole_engine() -> None:
    """Make every engine kernel's cache entry depend on all of the engine's sources.

    numba keys a cached kernel on its own source file only, yet compiles the kernels
    it calls into it: the pipeline's whole-event kernel (hough/pipeline.py) would keep
    running an old fill or r-z kernel after hough/fill.py changed, and recompiling it
    costs some 15 s, too much for every start. Here the engine's cache locators add
    the SHA-256 of every source of ``acts_hough/hough/`` to the stamp numba checks, so
    an edit anywhere in the engine invalidates exactly the engine's kernels.
    """
    from numba.core import caching

    if any(getattr(k, "_acts_hough_engine", False) for k in caching.CacheImpl._locator_classes):
        return
    engine = _engine_sources_hash()

    def engine_locator(base):
        class EngineLocator(base):
            _acts_hough_engine = True

            @classmethod
            def from_function(cls, py_func, py_file):
                if Path(py_file).resolve().parent != _KERNELS:
                    return None
                return super().from_function(py_func, py_file)

            def get_source_stamp(self):
                return (super().get_source_stamp(), engine)

        EngineLocator.__name__ = f"Engine{base.__name__}"
        return EngineLocator

    bases = (caching.UserProvidedCacheLocator, caching.InTreeCacheLocator, caching.UserWideCacheLocator)
    caching.CacheImpl._locator_classes[0:0] = [engine_locator(b) for b in bases]


def _engine_sources_hash() -> str:
    import hashlib

    digest = hashlib.sha256()
    for path in sorted(_KERNELS.glob("*.py")):
        digest.update(path.name.encode())
        digest.update(path.read_bytes())
    return digest.hexdigest()
