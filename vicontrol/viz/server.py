"""The link to a meshcat server: start one (or connect to one), send to it, stop it.

meshcat 0.3.2 chooses the ports itself: a server it starts listens on the first free port from
7000 (web page) and from 6000 (ZeroMQ) on localhost, so the real addresses are only known once
it runs (:attr:`Connection.url`, :attr:`Connection.zmq_url`). A ``zmq_url`` with nothing
behind it makes meshcat wait forever, so every start and connection here is bounded by a
timeout; ``Visualizer.close()`` raises, so the server process is terminated here instead.
"""

from __future__ import annotations

import atexit
import contextlib
import functools
import io
import subprocess
import threading
import time
import weakref

from vicontrol.exceptions import VicontrolError

#: Seconds to wait for a meshcat server process to stop before it is killed.
SERVER_STOP_TIMEOUT = 3.0
#: Pipelined commands waiting for a reply before sending blocks (back-pressure) [commands].
MAX_OUTSTANDING = 256
#: Blocked sending resumes when at most this many replies are missing [commands].
RESUME_OUTSTANDING = 64


class ViewerUnavailable(VicontrolError):
    """The meshcat viewer cannot be used: meshcat is missing or no server answers."""


def import_meshcat():
    """The ``meshcat`` module and pinocchio's ``MeshcatVisualizer`` class.

    Raises:
        ViewerUnavailable: meshcat (or pinocchio's visualizer) is not installed; the message
            gives the install command.
    """
    try:
        import meshcat
        import meshcat.animation
        import meshcat.geometry
    except ImportError as exc:
        raise ViewerUnavailable(
            f"the meshcat viewer needs the meshcat package ({exc}): pip install meshcat"
        ) from None
    try:
        from pinocchio.visualize import MeshcatVisualizer
    except ImportError as exc:  # pragma: no cover - part of pinocchio
        raise ViewerUnavailable(
            f"pinocchio.visualize.MeshcatVisualizer is unavailable ({exc}): pip install meshcat"
        ) from None
    return meshcat, MeshcatVisualizer


def default_ports() -> tuple[int, int]:
    """The first ports meshcat tries for a server it starts: ``(web, zmq)``; it moves up from
    each while a port is taken."""
    from meshcat.servers.zmqserver import DEFAULT_FILESERVER_PORT, DEFAULT_ZMQ_PORT

    return DEFAULT_FILESERVER_PORT, DEFAULT_ZMQ_PORT


def stop_server(proc, timeout: float = SERVER_STOP_TIMEOUT) -> None:
    """Terminate a meshcat server process, kill it if it does not stop, and reap it.

    Args:
        proc: The ``subprocess.Popen`` of the server, or ``None`` (nothing to do).
        timeout: Seconds to wait after terminating, and again after killing.
    """
    if proc is None:
        return
    if proc.poll() is None:
        proc.terminate()
        try:
            proc.wait(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            proc.wait(timeout=timeout)
    for pipe in (proc.stdout, proc.stderr, proc.stdin):
        if pipe is not None:
            try:
                pipe.close()
            except OSError:  # pragma: no cover
                pass


def close_socket(window) -> None:
    """Close the REQ socket of a ``meshcat.visualizer.ViewerWindow`` at once (no linger)."""
    sock = getattr(window, "zmq_socket", None)
    if sock is not None:
        try:
            sock.close(linger=0)
        except Exception:  # pragma: no cover - best effort
            pass


def _no_answer(zmq_url: str, timeout: float) -> ViewerUnavailable:
    return ViewerUnavailable(
        f"no meshcat server answered at {zmq_url} within {timeout:g} s (timeout): start one with "
        "`meshcat-server` and pass the zmq_url it prints, or pass zmq_url=None to start one")


def probe_server(zmq_url: str, timeout: float) -> str | None:
    """Ask a meshcat server at ``zmq_url`` for its web URL.

    Args:
        zmq_url: The server's ZeroMQ address (``tcp://127.0.0.1:6000``).
        timeout: Seconds to wait for the answer.

    Returns:
        The web URL, or ``None`` when nothing answers within ``timeout``.

    Raises:
        ViewerUnavailable: ``zmq_url`` is not an address ZeroMQ can connect to.
    """
    import zmq

    ctx = zmq.Context.instance()
    sock = ctx.socket(zmq.REQ)
    sock.setsockopt(zmq.LINGER, 0)
    try:
        sock.connect(zmq_url)
        sock.send(b"url")
        if not sock.poll(max(1, int(timeout * 1000))):
            return None
        return sock.recv().decode("utf-8")
    except zmq.ZMQError as exc:
        raise ViewerUnavailable(
            f"cannot connect to a meshcat server at {zmq_url!r}: {exc}") from None
    finally:
        sock.close(linger=0)


def create_visualizer(meshcat, zmq_url: str | None, timeout: float):
    """``meshcat.Visualizer(zmq_url)`` in a daemon thread, bounded by ``timeout`` seconds.

    A visualizer that arrives after the timeout is shut down by the worker thread (no server is
    left behind).

    Args:
        meshcat: The ``meshcat`` module (:func:`import_meshcat`).
        zmq_url: Connect to the server there; ``None`` starts a server on localhost.
        timeout: Seconds to wait for the server to start or answer.

    Raises:
        ViewerUnavailable: The server did not start, or did not answer, within ``timeout``.
    """
    box: dict = {}
    lock = threading.Lock()

    def work():
        try:
            # meshcat prints its URL; the callers print the real one once, when it lives on
            with contextlib.redirect_stdout(io.StringIO()):
                vis = meshcat.Visualizer(zmq_url=zmq_url)
        except BaseException as exc:  # noqa: BLE001 - reported to the caller
            with lock:
                box["error"] = exc
            return
        with lock:
            box["vis"] = vis
            abandoned = box.get("abandoned", False)
        if abandoned:
            close_socket(vis.window)
            if zmq_url is None:
                stop_server(getattr(vis.window, "server_proc", None))

    th = threading.Thread(target=work, name="vicontrol-meshcat-connect", daemon=True)
    th.start()
    try:
        th.join(timeout)
    except BaseException:  # a signal or Ctrl-C while waiting: leave no server behind
        with lock:
            box["abandoned"] = True
            vis = box.get("vis")
        if vis is not None:
            close_socket(vis.window)
            if zmq_url is None:
                stop_server(getattr(vis.window, "server_proc", None))
        raise
    with lock:
        if "vis" in box:
            return box["vis"]
        if "error" in box:
            exc = box["error"]
            what = ("start a meshcat server" if zmq_url is None
                    else f"connect to the meshcat server at {zmq_url}")
            raise ViewerUnavailable(f"could not {what}: {type(exc).__name__}: {exc}") from exc
        box["abandoned"] = True
    if zmq_url is None:
        raise ViewerUnavailable(
            f"the meshcat server did not start within {timeout:g} s (timeout); try a longer "
            "timeout or start one with `meshcat-server` and pass its zmq_url")
    raise _no_answer(zmq_url, timeout)


def _close_at_exit(ref) -> None:
    connection = ref()
    if connection is not None:
        try:
            connection.close()
        except Exception:  # pragma: no cover - interpreter shutdown
            pass


def locked(method):
    """Run a method holding ``self._conn.lock`` (the zmq socket and pinocchio data are
    shared between threads)."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._conn.lock:
            return method(self, *args, **kwargs)

    return wrapper


def synced(method):
    """A :func:`locked` method that first waits for the replies to pipelined commands."""

    @functools.wraps(method)
    def wrapper(self, *args, **kwargs):
        with self._conn.lock:
            self._conn.sync()
            return method(self, *args, **kwargs)

    return wrapper


class Connection:
    """One meshcat server, started here or connected to, and the sockets that talk to it.

    meshcat's client waits for the server's reply after every command (REQ/REP), about 0.1 ms
    each. :meth:`set_transform_nowait` instead sends through a DEALER socket without waiting and
    collects the replies later; every other command first waits for them (:meth:`sync`), so the
    server always sees the commands in the order they were made.

    Args:
        meshcat: The ``meshcat`` module (:func:`import_meshcat`).
        zmq_url: Connect to a running server (``tcp://127.0.0.1:6000``); ``None`` starts one on
            localhost, stopped again by :meth:`close`.
        timeout: Seconds to wait for the server to start or answer, and for pending replies.

    Raises:
        ViewerUnavailable: The server did not start, or nothing answered at ``zmq_url``, within
            ``timeout``.

    Attributes:
        lock: Held by one thread at a time while it uses the sockets.
        visualizer: The ``meshcat.Visualizer``.
    """

    def __init__(self, meshcat, zmq_url: str | None, timeout: float):
        self.closed = True
        self.lock = threading.RLock()  # one zmq socket: one thread at a time
        self._owns_server = zmq_url is None
        self._timeout = float(timeout)
        self._dealer = None
        self._outstanding = 0
        if zmq_url is not None and probe_server(zmq_url, timeout) is None:
            raise _no_answer(zmq_url, timeout)
        self.visualizer = create_visualizer(meshcat, zmq_url, timeout)
        self.closed = False
        atexit.register(_close_at_exit, weakref.ref(self))

    @property
    def url(self) -> str:
        """The real web address of the server (meshcat may have moved to another port)."""
        return self.visualizer.url()

    @property
    def zmq_url(self) -> str:
        """The ZeroMQ address of the server."""
        return self.visualizer.window.zmq_url

    @property
    def server_proc(self) -> subprocess.Popen | None:
        """The server process started here, or ``None`` when connected to one."""
        return self.visualizer.window.server_proc if self._owns_server else None

    def open_pipeline(self) -> None:
        """Open the DEALER socket used by :meth:`set_transform_nowait`."""
        import zmq
        from meshcat.commands import SetTransform

        with self.lock:
            self._SetTransform = SetTransform
            self._outstanding = 0
            self._dealer = zmq.Context.instance().socket(zmq.DEALER)
            self._dealer.setsockopt(zmq.LINGER, 0)
            self._dealer.connect(self.zmq_url)

    def set_transform_nowait(self, T, path: str) -> None:
        """Send ``SetTransform(T, path)`` without waiting for the reply (hold :attr:`lock`)."""
        self.send_nowait(self._SetTransform(T, path).lower())

    def send_nowait(self, data: dict) -> None:
        """Send a lowered meshcat command (``{"type", "path", ...}``) without waiting for the
        reply (hold :attr:`lock`)."""
        import umsgpack

        self._dealer.send_multipart([b"", data["type"].encode("utf-8"),
                                     data["path"].encode("utf-8"), umsgpack.packb(data)])
        self._outstanding += 1
        self._drain(block=self._outstanding > MAX_OUTSTANDING)  # back-pressure, slow server

    def send_as(self, command: str, data: dict) -> None:
        """Send the payload ``data`` under the server command name ``command`` and wait for the
        reply (the server relays and stores it as that command; the page acts on
        ``data["type"]``; hold :attr:`lock`)."""
        import umsgpack

        self.sync()
        sock = self.visualizer.window.zmq_socket
        sock.send_multipart([command.encode("utf-8"), data["path"].encode("utf-8"),
                             umsgpack.packb(data)])
        sock.recv()

    def _drain(self, block: bool = False) -> None:
        timeout = 1000 * self._timeout if block else 0
        while self._outstanding and self._dealer.poll(timeout):
            self._dealer.recv_multipart()
            self._outstanding -= 1
            if block and self._outstanding <= RESUME_OUTSTANDING:
                block, timeout = False, 0

    def sync(self) -> None:
        """Wait (at most the timeout) for the replies to every command sent without waiting."""
        if not self._outstanding:
            return
        deadline = time.monotonic() + self._timeout
        while self._outstanding and time.monotonic() < deadline:
            if self._dealer.poll(100):
                self._dealer.recv_multipart()
                self._outstanding -= 1
        self._outstanding = 0

    def close(self) -> None:
        """Close the sockets and stop the server started here (idempotent)."""
        with self.lock:
            if self.closed:
                return
            self.closed = True
            if self._dealer is not None:
                self.sync()
                self._dealer.close(linger=0)
            window = self.visualizer.window
            close_socket(window)
            if self._owns_server:
                stop_server(getattr(window, "server_proc", None))
