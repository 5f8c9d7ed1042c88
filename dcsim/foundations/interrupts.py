"""SIGINT and SIGTERM as one exception, Interrupted, that no retry loop mistakes for a numerical failure.

Inside compiled solver code a signal can surface as a solver failure (CasADi checks for interrupts and IDAS then
reports a failed step); the handler therefore also records the request, and solver loops ask `requested()` before
treating an error as numerical.
"""
from __future__ import annotations

import signal
from contextlib import contextmanager

_requested: list[int] = []  # the signal numbers received while handled() is active


class Interrupted(KeyboardInterrupt):
    """A stop requested by SIGINT or SIGTERM. `t` is the simulated time reached, `partial` what was computed."""

    def __init__(self, signum: int = signal.SIGINT, t: float | None = None, partial=None):
        super().__init__(signal.Signals(signum).name)
        self.signum = int(signum)
        self.t = t
        self.partial = partial

    @property
    def exit_code(self) -> int:
        return 128 + self.signum  # the shell's convention: 130 for SIGINT, 143 for SIGTERM

    @property
    def signal_name(self) -> str:
        return signal.Signals(self.signum).name


def requested() -> int | None:
    """The signal that asked to stop, or None."""
    return _requested[0] if _requested else None


def check(t: float | None = None, partial=None):
    """Raise Interrupted if a stop was requested (call between solver chunks)."""
    if _requested:
        raise Interrupted(_requested[0], t, partial)


def _handler(signum, frame):
    if not _requested:
        _requested.append(signum)
    raise Interrupted(signum)


@contextmanager
def handled():
    """SIGINT and SIGTERM raise Interrupted inside the block (main thread only); the old handlers come back after."""
    _requested.clear()
    previous = {}
    try:
        for sig in (signal.SIGINT, signal.SIGTERM):
            previous[sig] = signal.signal(sig, _handler)
    except ValueError:  # not the main thread: signals stay as they were
        pass
    try:
        yield
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)
        _requested.clear()
