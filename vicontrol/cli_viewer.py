"""The live view of ``vicontrol run --viz`` and ``vicontrol view``: opening the viewer, its
callback during a run, and the shutdown of its meshcat server on SIGTERM and SIGHUP."""

from __future__ import annotations

import signal
import sys
from contextlib import contextmanager

import numpy as np

from vicontrol.exceptions import VicontrolError

SHUTDOWN_SIGNALS = ("SIGTERM", "SIGHUP")


class _Terminated(KeyboardInterrupt):
    """Raised by the handler of :data:`SHUTDOWN_SIGNALS`: unwinds like Ctrl-C (a run records
    itself as interrupted), so every ``with``/``finally`` closes its viewer and server."""

    def __init__(self, signum: int):
        super().__init__(f"stopped by signal {signum}")
        self.signum = signum


@contextmanager
def _servers_closed_on_signals(active: bool = True):
    """While inside, SIGTERM and SIGHUP raise :class:`_Terminated` (the first one; later ones
    are only recorded, so closing is not cut short). Yields the list of signal numbers
    received; give it to :func:`_signal_exit`."""
    received: list[int] = []

    def handler(signum, frame):
        received.append(signum)
        if len(received) == 1:
            raise _Terminated(signum)

    previous = {}
    for name in SHUTDOWN_SIGNALS if active else ():
        sig = getattr(signal, name, None)
        if sig is not None:
            previous[sig] = signal.signal(sig, handler)
    try:
        yield received
    finally:
        for sig, old in previous.items():
            signal.signal(sig, old)


def _signal_exit(received: list[int], code: int) -> int:
    """``code``, or 128 + the number of the first shutdown signal received (with a line on
    stderr)."""
    if not received:
        return code
    name = signal.Signals(received[0]).name
    print(f"stopped by {name}; the meshcat server is shut down", file=sys.stderr)
    return 128 + received[0]


class _ViewerGuard:
    """Wrap a live-view callback: a viewer that fails mid-run is dropped (once, with a
    message), the run goes on. KeyboardInterrupt still stops the run."""

    def __init__(self, callback):
        self.callback = callback
        self.error: str | None = None

    def __call__(self, t, q) -> None:
        if self.error is not None:
            return
        try:
            self.callback(t, q)
        except Exception as exc:
            self.error = f"{type(exc).__name__}: {exc}"
            print(f"viewer lost at t = {t:.3f} s: {self.error}; the run goes on without it",
                  file=sys.stderr)


def _live_view(viewer, sim, realtime: bool):
    """The live-view callback of ``viewer`` for the built simulator ``sim``, or None when the
    viewer fails to start drawing (the run goes on without it)."""
    from vicontrol.viz import LiveView

    try:
        viewer.display(sim.q0)
        viewer.frame_camera()
        X_d = np.array([sim.trajectory.sample(t)[0]
                        for t in np.linspace(0.0, sim.settings.duration, 400)])
        viewer.set_paths(X_d=X_d)
        return _ViewerGuard(LiveView(viewer, realtime=realtime, environment=sim.environment))
    except Exception as exc:
        print(f"no viewer: {type(exc).__name__}: {exc}; the run goes on without it",
              file=sys.stderr)
        return None


def _show_end(viewer, result, sc) -> None:
    """Show the run's end state in the live view's overlay (best effort: the run is done)."""
    try:
        last = result.n_samples - 1
        f = result["force_normal"][last] if last >= 0 else 0.0
        contact = bool(result["in_contact"][last]) if last >= 0 else False
        viewer.set_readout(float(result.t[last]) if last >= 0 else 0.0, f,
                           sc.config["desired"]["force"], contact, result.status)
    except Exception:  # noqa: BLE001 - a viewer that went away, a fake one
        pass


def _open_viewer(args, sc, sim):
    """A Meshcat viewer of the built simulator ``sim`` (its robot, surface and initial
    state), or None when none can start (the run never depends on the viewer)."""
    try:
        from vicontrol.viz import Viewer, ViewerUnavailable
        from vicontrol.viz.replay import viewer_options
    except ImportError as exc:  # pragma: no cover - meshcat is a dependency
        print(f"no viewer: {exc} (pip install meshcat)", file=sys.stderr)
        return None
    surface = sim.environment.surface if sim.environment is not None else None
    try:
        viewer = Viewer(sim.plant, surface, zmq_url=args.zmq_url, timeout=args.viz_timeout,
                        q0=sim.q0, **viewer_options(sc.config))
    except (ViewerUnavailable, VicontrolError, OSError) as exc:
        # no meshcat, no server, no visual geometry: the run never depends on the viewer
        print(f"no viewer: {exc}; the run goes on without it", file=sys.stderr)
        return None
    print(f"meshcat: {viewer.url}", flush=True)
    return viewer
