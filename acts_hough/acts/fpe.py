"""Floating-point underflow left untrapped around the engine, inside ACTS's FPE monitor.

ACTS's Sequencer traps floating-point exceptions in every algorithm (``FpeMonitor``) and
stops the run at the end on any it has no mask for. Its masks name C++ source lines, and
the underflows of the engine happen where no source line is known: in onnxruntime (a
network's softmax, or a sigmoid, of a window it is sure of rounds a probability to 0)
and in compiled kernels. An underflow there is harmless (the value is 0 to float
precision; ACTS's physmon masks underflows too), but one in a whole run cost the run
all its output. So the Hough algorithm runs the engine with the underflow trap off and
restores the thread's traps afterwards; division by zero, invalid operations and
overflows stay trapped.
"""

from __future__ import annotations

import contextlib
import ctypes
import ctypes.util
import platform

#: FE_UNDERFLOW of glibc's <fenv.h>, per architecture (None: not known, nothing changed)
_FE_UNDERFLOW = {"x86_64": 0x10, "AMD64": 0x10, "i686": 0x10, "aarch64": 0x08, "arm64": 0x08}.get(platform.machine())


def _libm():
    """glibc's libm when it has the trap controls (fegetexcept is a GNU extension), else None."""
    name = ctypes.util.find_library("m")
    if name is None or _FE_UNDERFLOW is None:
        return None
    try:
        lib = ctypes.CDLL(name)
        lib.fegetexcept.argtypes = []
        for fn in (lib.fegetexcept, lib.fedisableexcept, lib.feenableexcept, lib.feclearexcept):
            fn.restype = ctypes.c_int
        for fn in (lib.fedisableexcept, lib.feenableexcept, lib.feclearexcept):
            fn.argtypes = [ctypes.c_int]
    except (OSError, AttributeError):  # not glibc
        return None
    return lib


_LIBM = _libm()


def underflow_trapped() -> bool:
    """Whether this thread traps floating-point underflow now (False where unknown)."""
    return _LIBM is not None and bool(_LIBM.fegetexcept() & _FE_UNDERFLOW)


@contextlib.contextmanager
def underflow_untrapped():
    """Run the block with this thread's underflow trap off, when it is on; restore it after
    (its flag cleared first, so that an underflow of the block cannot fire later)."""
    if not underflow_trapped():
        yield
        return
    _LIBM.fedisableexcept(_FE_UNDERFLOW)
    try:
        yield
    finally:
        _LIBM.feclearexcept(_FE_UNDERFLOW)
        _LIBM.feenableexcept(_FE_UNDERFLOW)
