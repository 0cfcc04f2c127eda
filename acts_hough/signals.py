"""The signals that stop a command: Ctrl-C (SIGINT, Python's KeyboardInterrupt) and the
stop requests of batch systems and closed terminals (SIGTERM, SIGHUP), all taken the
same way: the work stops at once, ``process`` writes the summary of what was done, the
command says so in one line and exits with 128 + the signal's number, as a shell does.

A library may swallow the exception a signal raises (an extension module whose import it
interrupts turns it into an ImportError that numba's plugin loader only warns about), so
every signal taken is also recorded, and ``raise_if_stopped`` raises it again where the
work can stop cleanly (between events, before a run is called complete)."""

from __future__ import annotations

import signal
import threading

#: the signals taken as a stop request, beside SIGINT
STOP_SIGNALS = tuple(getattr(signal, name) for name in ("SIGTERM", "SIGHUP") if hasattr(signal, name))


class Stopped(KeyboardInterrupt):
    """A stop signal other than SIGINT, raised where Python takes it (the main thread)
    so that every ``except KeyboardInterrupt`` cleans up as for Ctrl-C."""

    def __init__(self, signum: int):
        super().__init__(signal.Signals(signum).name)
        self.signum = signum


#: the stop signals taken since ``take_stop_signals``, in order
_taken: list[int] = []


def _stop(signum: int) -> KeyboardInterrupt:
    return KeyboardInterrupt() if signum == signal.SIGINT else Stopped(signum)


def _raise_stopped(signum, frame):
    _taken.append(signum)
    raise _stop(signum)


def take_stop_signals() -> None:
    """SIGTERM and SIGHUP raise Stopped, SIGINT KeyboardInterrupt, in the main thread (a
    no-op in another thread); SIGINT left ignored stays ignored (nohup, a worker)."""
    _taken.clear()
    if threading.current_thread() is threading.main_thread():
        for signum in STOP_SIGNALS:
            signal.signal(signum, _raise_stopped)
        if signal.getsignal(signal.SIGINT) is signal.default_int_handler:
            signal.signal(signal.SIGINT, _raise_stopped)


def raise_if_stopped() -> None:
    """Raise the stop signal taken earlier, if any (one a library swallowed)."""
    if _taken:
        raise _stop(_taken[-1])


def forget_stops() -> None:
    """The stop was handled (the command ends): a later command in this process starts clean."""
    _taken.clear()


def exit_code(interrupt: KeyboardInterrupt) -> int:
    """128 + the number of the signal that stopped the command (130 for Ctrl-C)."""
    return 128 + getattr(interrupt, "signum", signal.SIGINT)
