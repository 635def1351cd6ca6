"""SIGTERM and SIGHUP handled like Ctrl-C: what batch schedulers, containers and CI time-outs
send to stop a job.

:func:`stop_on_signals` installs the handlers for a block. In ``defer`` mode (``vicontrol
run``) a signal is only noted: :func:`stop_check` raises :class:`StopSignal` (a
``KeyboardInterrupt``, so the simulator records an ``interrupted`` run and keeps its samples)
at the next controller step, and a signal after the run lets the record be written first. In
raise mode (the parent of a sweep) the handler raises :class:`StopSignal` at once.
"""

from __future__ import annotations

import ctypes
import os
import signal
import threading
from collections.abc import Iterator
from contextlib import contextmanager

__all__ = ["HANDLED", "StopSignal", "die_with_parent", "exit_code", "pending", "stop_check",
           "stop_on_signals", "worker_busy", "worker_handlers"]

#: The signals handled like Ctrl-C (SIGINT keeps Python's own handler).
HANDLED = tuple(getattr(signal, n) for n in ("SIGTERM", "SIGHUP") if hasattr(signal, n))

#: Signals received and not yet acted on, in order (signal numbers).
_PENDING: list[int] = []


class StopSignal(KeyboardInterrupt):
    """A handled signal asked the process to stop.

    Attributes:
        signum: The signal number.
        name: Its name (``"SIGTERM"``).
    """

    def __init__(self, signum: int):
        self.signum = signum
        self.name = signal.Signals(signum).name
        super().__init__(f"interrupted by {self.name}")


def exit_code(signum: int) -> int:
    """The conventional exit code of a process stopped by signal ``signum``: 128 + N."""
    return 128 + int(signum)


def pending() -> int | None:
    """The first handled signal received and not yet acted on, or None."""
    return _PENDING[0] if _PENDING else None


def stop_check() -> None:
    """Raise :class:`StopSignal` when a handled signal is pending (it is then acted on).

    Raises:
        StopSignal: A signal was received.
    """
    if _PENDING:
        raise StopSignal(_PENDING.pop(0))


@contextmanager
def stop_on_signals(defer: bool) -> Iterator[None]:
    """Handle :data:`HANDLED` for the block (main thread only; elsewhere nothing changes).

    Args:
        defer: True: a signal is only noted (see :func:`stop_check`); False: the handler
            raises :class:`StopSignal`.
    """
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def handle(signum, _frame):
        _PENDING.append(signum)
        if not defer:  # still pending: a caller that swallowed it can ask stop_check again
            raise StopSignal(signum)

    # a signal ignored when the process started (nohup, `cmd &` in a script) stays ignored
    old = {s: signal.signal(s, handle) for s in HANDLED
           if signal.getsignal(s) is not signal.SIG_IGN}
    try:
        yield
    finally:
        for s, h in old.items():
            signal.signal(s, h)
        _PENDING.clear()


#: Set in a sweep worker while it runs a sample (see :func:`worker_busy`).
_BUSY: list[int] = [0]
#: Every handled signal a sweep worker received.
_RECEIVED: list[int] = []


def die_with_parent(signum: int) -> None:
    """Ask Linux to send ``signum`` to this process when its parent dies (``PR_SET_PDEATHSIG``),
    so a sweep worker or a figure process never outlives a killed parent; nothing elsewhere."""
    try:
        libc = ctypes.CDLL(None, use_errno=True)
        libc.prctl(1, int(signum), 0, 0, 0)  # 1: PR_SET_PDEATHSIG
    except (OSError, AttributeError):  # pragma: no cover - not Linux
        pass


def worker_handlers() -> None:
    """The handlers of a sweep worker process (its pool initializer): SIGTERM and SIGHUP end
    an idle worker at once (exit 128 + N) and stop a busy one at its run's next step, its
    record written, after which it exits (:func:`worker_busy`). The worker also gets SIGTERM
    when its parent dies."""

    def handle(signum, _frame):
        _PENDING.append(signum)
        _RECEIVED.append(signum)
        if not _BUSY[0]:
            os._exit(exit_code(signum))

    for s in HANDLED:
        if signal.getsignal(s) is not signal.SIG_IGN:  # nohup's ignored SIGHUP stays ignored
            signal.signal(s, handle)
    die_with_parent(signal.SIGTERM)
    import multiprocessing

    parent = multiprocessing.parent_process()
    if parent is not None and os.getppid() != parent.pid:  # it died before the line above
        os._exit(exit_code(signal.SIGTERM))


@contextmanager
def worker_busy() -> Iterator[None]:
    """Mark a sweep worker busy for the block (a signal stops its run, see
    :func:`worker_handlers`); a signal received meanwhile ends the worker after the block."""
    _BUSY[0] += 1
    try:
        yield
    finally:
        _BUSY[0] -= 1
        if _RECEIVED and not _BUSY[0]:
            os._exit(exit_code(_RECEIVED[0]))
