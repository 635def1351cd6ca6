"""The live view during a run: a throttled ``callback`` for :meth:`Simulator.run`."""

from __future__ import annotations

import math
import time

import numpy as np

from vicontrol.exceptions import ParameterError
from vicontrol.viz.scene import Scene


class LiveView:
    """A throttled ``callback`` for :meth:`Simulator.run`: redraws at most ``rate_hz`` times per
    simulated second.

    Each redraw costs a fraction of a millisecond: :meth:`Scene.display` sends its updates
    without waiting for meshcat's replies.

    Args:
        viewer: The :class:`~vicontrol.viz.Viewer` (or any :class:`~vicontrol.viz.scene.Scene`)
            to draw in.
        rate_hz: Redraws per second of simulated time [Hz].
        realtime: Sleep so that simulated time never runs ahead of wall-clock time.
        environment: The :class:`~vicontrol.environment.base.Environment`; when given, the force
            arrow shows its force (velocity from consecutive calls). Without it, the arrow only
            turns red while the task frame is behind ``viewer.surface``.
        desired_force: F_d [N] shown in the overlay (default the viewer's ``desired_force``).

    Each redraw also sets the page's overlay (time, normal force, F_d, status "running") when
    the viewer has one (:meth:`~vicontrol.viz.scene.Scene.set_readout_nowait`).

    Attributes:
        n_calls: Calls so far. ``n_draws``: redraws so far. ``last_q``: the configuration drawn
            last. ``draw_time``: wall seconds spent drawing. ``sleep_time``: wall seconds slept
            for real-time pacing.
    """

    def __init__(self, viewer: Scene, rate_hz: float = 30.0, realtime: bool = False,
                 environment=None, desired_force: float | None = None):
        if not (isinstance(rate_hz, (int, float)) and math.isfinite(rate_hz) and rate_hz > 0):
            raise ParameterError("rate_hz", rate_hz, "a positive rate [Hz]")
        self.viewer = viewer
        self.rate_hz = float(rate_hz)
        self.period = 1.0 / self.rate_hz
        self.realtime = bool(realtime)
        self.environment = environment
        self.desired_force = (getattr(viewer, "desired_force", 0.0) if desired_force is None
                              else float(desired_force))
        self.reset()

    def reset(self) -> None:
        """Forget the previous run (the next call draws and restarts the real-time clock)."""
        self._last_draw = -math.inf
        self._t0 = None
        self._wall0 = 0.0
        self._prev = None
        self.last_q: np.ndarray | None = None
        self.n_calls = 0
        self.n_draws = 0
        self.draw_time = 0.0
        self.sleep_time = 0.0

    def __call__(self, t: float, q) -> None:
        """Draw ``q`` [rad] at simulated time ``t`` [s] if a redraw is due (and pace to wall
        time when ``realtime``)."""
        self.n_calls += 1
        if self._t0 is None or t < self._last_draw:
            self._t0, self._wall0 = t, time.perf_counter()
            self._last_draw = -math.inf
        if t - self._last_draw >= self.period * (1.0 - 1e-9):
            w = time.perf_counter()
            self._draw(t, q)
            self._last_draw = t
            self.last_q = np.array(q, float)
            self.n_draws += 1
            self.draw_time += time.perf_counter() - w
        if self.environment is not None:
            self._prev = (t, np.array(q, float))
        if self.realtime:
            ahead = (t - self._t0) - (time.perf_counter() - self._wall0)
            if ahead > 0.0:
                time.sleep(ahead)
                self.sleep_time += ahead

    def _draw(self, t, q) -> None:
        v = self.viewer
        force, in_contact, f_normal = None, False, 0.0
        if self.environment is not None:
            p = v._frame_position(q)
            vel = np.zeros(3)
            if self._prev is not None and t > self._prev[0]:
                vel = (p - v._frame_position(self._prev[1])) / (t - self._prev[0])
            c = self.environment.contact(p, vel)
            force, in_contact = -np.asarray(c.force_on_robot, float), bool(c.in_contact)
            f_normal = float(c.force)
        elif v.surface is not None:
            in_contact = v.surface.penetration(v._frame_position(q)) > 0.0
        v.display(q, force, in_contact)
        readout = getattr(v, "set_readout_nowait", None)
        if readout is not None:
            readout(t, f_normal, self.desired_force, in_contact, "running")
