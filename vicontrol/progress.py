"""Progress lines on stderr: of one run (a fraction done) and of a sweep (samples done)."""

from __future__ import annotations

import sys
import time

__all__ = ["RunProgress", "SweepProgress", "progress_bar"]


def progress_bar(done: float, total: float, width: int) -> str:
    """``[####......]``: ``width`` characters, filled in proportion to ``done / total``."""
    n = int(width * done / total)
    return f"[{'#' * n}{'.' * (width - n)}]"


class _ProgressLine:
    """A line on ``stream`` (default stderr), written only when enabled."""

    def __init__(self, enabled: bool, stream=None):
        self.stream = stream or sys.stderr
        self.enabled = enabled
        self.tty = bool(getattr(self.stream, "isatty", lambda: False)())
        self.t0 = time.perf_counter()

    def elapsed(self) -> float:
        """Seconds since the line was made [s]."""
        return time.perf_counter() - self.t0

    def write(self, text: str) -> None:
        """Write ``text`` as it is (when enabled) and flush."""
        if self.enabled:
            self.stream.write(text)
            self.stream.flush()


class RunProgress(_ProgressLine):
    """The progress of one run, rewritten in place: ``label [###...] 42.0% 3.1 s``.

    Pass it as ``progress`` to :meth:`~vicontrol.simulation.Simulator.run` (it is called with
    the fraction done, 0 to 1). Enabled by default only when the stream is a terminal.
    """

    def __init__(self, label: str, enabled: bool | None = None, stream=None):
        super().__init__(False, stream)
        self.enabled = self.tty if enabled is None else enabled
        self.label = label
        self.t_written: float | None = None  # start of the second stage [s, perf_counter]
        self.stages: list[tuple[str, float]] = []  # (name, start [s, perf_counter])

    #: What the second stage writes, shown once the simulation reaches 100 %.
    WRITING = "writing the run folder"

    def __call__(self, frac: float) -> None:
        self.write(f"\r{self.label} {progress_bar(frac, 1.0, 30)} {100 * frac:5.1f}% "
                   f"{self.elapsed():5.1f} s" + ("\n" if frac >= 1.0 else ""))
        if frac >= 1.0:  # second stage: the run folder (it can take longer than the run)
            self.t_written = time.perf_counter()
            self.write(f"{self.label} {self.WRITING} ...")

    def stage(self, name: str) -> None:
        """The run folder's writing moved on to ``name`` (``"figures"``, ``"csv"``,
        ``"replay"``, ...): the line shows it with the time the writing has taken so far."""
        now = time.perf_counter()
        if self.t_written is None:
            self.t_written = now
        self.stages.append((name, now))
        self.write(f"\r{self.label} {self.WRITING}: {name} ({now - self.t_written:.1f} s)"
                   + ("\033[K" if self.tty else ""))

    def written(self) -> None:
        """End the second stage: the run folder is written, with the time it took and that of
        each stage."""
        if self.t_written is None:
            return
        now = time.perf_counter()
        if not self.stages:
            self.write(f" done in {now - self.t_written:.1f} s\n")
            return
        ends = [t for _, t in self.stages[1:]] + [now]
        parts = ", ".join(f"{name} {end - start:.1f} s"
                          for (name, start), end in zip(self.stages, ends, strict=True))
        self.write(f"\r{self.label} wrote the run folder in {now - self.t_written:.1f} s"
                   + f" ({parts})" + ("\033[K" if self.tty else "") + "\n")


class SweepProgress(_ProgressLine):
    """The progress of a sweep: one line per finished sample (rewritten in place on a
    terminal) with the count, the time so far and the time left; a sample that did not
    complete adds its message.

    Args:
        todo: Samples to run now.
        total: Samples of the sweep (with those already done).
        enabled: Write anything at all.
        stream: Where to write (default stderr).
    """

    def __init__(self, todo: int, total: int, enabled: bool, stream=None):
        super().__init__(enabled, stream)
        self.todo, self.total = todo, total
        self.done = self.failed = 0

    def __call__(self, rec: dict) -> None:
        """Count one finished sample (``name``, ``status``, ``message``)."""
        self.done += 1
        if rec["status"] != "completed":
            self.failed += 1
        el = self.elapsed()
        eta = el / self.done * (self.todo - self.done)
        line = (f"sweep {progress_bar(self.done, max(self.todo, 1), 20)} "
                f"{self.done}/{self.todo}"
                f"{f' ({self.failed} not completed)' if self.failed else ''} "
                f"{el:.1f} s, eta {eta:.0f} s: {rec['name']} {rec['status']}")
        if self.tty:
            self.write("\r" + line + "\033[K" + ("\n" if self.done == self.todo else ""))
        else:
            self.write(line + "\n")
        if rec["status"] != "completed" and rec.get("message"):
            self.write(("\n" if self.tty and self.done < self.todo else "")
                       + f"  {rec['name']}: {rec['message']}\n")
