"""A run's figures drawn beside the rest of its writing.

The figures of a 20 s run cost about 1.3 s of matplotlib, its import included; the record
(``signals.npz``, ``signals.csv``) and the 3D replay about as much again, and none of them needs
the others. :class:`FigureJob` draws the figures in a forked process while this one writes the
rest, on another core: where the platform forks and this process runs a single thread (a
process with other threads, a live viewer's for example, does not fork safely, and a daemonic
pool worker may not have children). Otherwise it draws them here, at once.

The figures go to a hidden folder first (:func:`vicontrol.io.files_atomic`) and replace their
old versions only when all are drawn; :meth:`FigureJob.wait` says why they were not.
"""

from __future__ import annotations

import multiprocessing
import signal
import threading
from pathlib import Path

from vicontrol.interrupts import die_with_parent
from vicontrol.io import files_atomic

__all__ = ["FigureJob"]


def _draw(result, folder: Path, label: str | None) -> str | None:
    """Draw the run's figures into ``folder``; the failure as text, or None."""
    try:
        from vicontrol.plots import plot_run

        plot_run(result, folder, label=label)
    except Exception as exc:  # the record matters more than its figures
        return f"{type(exc).__name__}: {exc}"
    return None


def _child(result, folder: Path, label: str | None, send) -> None:
    # Ctrl-C, SIGTERM and SIGHUP reach the whole process group: the parent decides (it writes
    # the folder whole on SIGTERM and SIGHUP, so the figures are finished; it cancels them on
    # Ctrl-C, with SIGKILL), and this process dies with it if it is killed
    for name in ("SIGINT", "SIGTERM", "SIGHUP"):
        if hasattr(signal, name):
            signal.signal(getattr(signal, name), signal.SIG_IGN)
    die_with_parent(signal.SIGKILL)
    send.send(_draw(result, folder, label))
    send.close()


def fork_context():
    """The ``fork`` multiprocessing context, or None where forking is not safe or possible."""
    if "fork" not in multiprocessing.get_all_start_methods():
        return None
    if threading.active_count() > 1 or multiprocessing.current_process().daemon:
        return None  # threads do not fork safely; a daemonic process may have no children
    return multiprocessing.get_context("fork")


class FigureJob:
    """The figures of ``result`` into ``folder`` (see the module docstring).

    Args:
        result: The :class:`~vicontrol.simulation.result.SimulationResult`.
        folder: The run folder's ``figures/``.
        label: The run's name in the titles.
    """

    def __init__(self, result, folder, label: str | None = None):
        self._atomic = files_atomic(Path(folder))
        tmp = self._atomic.__enter__()
        self._error: str | None = None
        self._proc = None
        context = fork_context()
        if context is not None:
            try:
                self._start(context, result, tmp, label)
                return
            except OSError:  # no process to be had (EAGAIN, ENOMEM): draw them here
                self._proc = None
            except BaseException:  # Ctrl-C while starting: no process left behind
                self.cancel()
                raise
        self._error = _draw(result, tmp, label)

    def _start(self, context, result, tmp: Path, label: str | None) -> None:
        self._receive, send = context.Pipe(duplex=False)
        try:
            self._proc = context.Process(target=_child, args=(result, tmp, label, send),
                                         daemon=True, name="vicontrol-figures")
            self._proc.start()
        except BaseException:
            self._receive.close()
            raise
        finally:
            send.close()

    def wait(self) -> str | None:
        """Wait for the figures and move them into place; why they were not drawn, or None."""
        if self._proc is not None:
            try:
                self._error = self._receive.recv()
            except EOFError:  # ended without a word: killed, or a crash in a library
                self._proc.join()
                self._error = f"the figure process ended with exit code {self._proc.exitcode}"
            finally:
                self._receive.close()
            self._proc.join()
            self._proc = None
        if self._error is None:
            self._atomic.__exit__(None, None, None)
        else:
            self._abandon()
        return self._error

    def cancel(self) -> None:
        """Stop the drawing (the run's writing failed); no figure is moved into place."""
        if self._proc is not None:
            if self._proc.pid is not None:  # started
                self._proc.kill()  # it ignores the stop signals (see _child)
                self._proc.join()
            self._receive.close()
            self._proc = None
        self._abandon()

    def _abandon(self) -> None:
        error = RuntimeError("figures abandoned")
        self._atomic.__exit__(RuntimeError, error, None)
