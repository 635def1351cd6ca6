"""Helpers shared by the scenario, controller and CLI tests: paths of the shipped scenarios and
ports chosen at run time."""

import contextlib
import socket
import warnings
from collections.abc import Iterator
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
PAPER = CONFIGS / "paper"
ARMS = CONFIGS / "arms"
EXAMPLE2_FBAVIC = PAPER / "example2_fbavic.yaml"
EXAMPLE2_FBIC = PAPER / "example2_fbic.yaml"

#: The paper's method on each shipped arm.
ARM_FBAVIC_SCENARIOS = [ARMS / "panda" / "fbavic.yaml", ARMS / "ur5" / "fbavic.yaml",
                        ARMS / "z1" / "fbavic.yaml"]
#: The classic Cartesian impedance baseline on each shipped arm.
ARM_IMPEDANCE_SCENARIOS = [ARMS / "panda" / "impedance.yaml", ARMS / "ur5" / "impedance.yaml",
                           ARMS / "z1" / "impedance.yaml"]
#: The Panda reaching to near its singular stretched pose.
PANDA_STRETCH = ARMS / "panda" / "stretch.yaml"
#: The UR5 polishing a ball (a circle near its top) and the Kinova (continuous joints) pressing
#: on a cylinder's side, each with the paper's method and with the impedance baseline.
CURVED_SCENARIOS = [ARMS / "ur5" / "sphere" / "fbavic.yaml",
                    ARMS / "ur5" / "sphere" / "impedance.yaml",
                    ARMS / "kinova" / "fbavic.yaml", ARMS / "kinova" / "impedance.yaml"]
#: Shipped scenarios that some test simulates at full length (through conftest's shared runs).
FULL_LENGTH_SCENARIOS = [EXAMPLE2_FBAVIC, EXAMPLE2_FBIC, *ARM_FBAVIC_SCENARIOS,
                         *ARM_IMPEDANCE_SCENARIOS, PANDA_STRETCH, *CURVED_SCENARIOS]

LOCALHOST = "127.0.0.1"

#: Top-level scenario keys that do not change what is simulated: the names, the outputs, the
#: viewer and a sweep's plan.
NOT_SIMULATED = ("name", "description", "outputs", "sweep", "viz")


def distinct_runs(files: list[str]) -> list[str]:
    """The files of ``files`` (relative to the project) each of which simulates what no earlier
    one does: two files whose loaded scenarios are equal but for :data:`NOT_SIMULATED` (the
    Example 1 runs and their cells of the 2x2) are one run, kept once."""
    import json

    import vicontrol as vc

    seen, kept = set(), []
    for rel in files:
        config = {k: v for k, v in vc.load_scenario(str(ROOT / rel)).config.items()
                  if k not in NOT_SIMULATED}
        key = json.dumps(config, sort_keys=True, default=str)
        if key not in seen:
            seen.add(key)
            kept.append(rel)
    return kept


def cli_in_process(capfd, *args) -> tuple[int, str, str]:
    """Run ``vicontrol.cli.main`` in this process; return (exit code, stdout, stderr)."""
    from vicontrol.cli import main

    code = main([str(a) for a in args])
    out, err = capfd.readouterr()
    return code, out, err


def one_line_error(err: str) -> str:
    """The one ``error: ...`` line of a refused command's stderr (no traceback, nothing else)."""
    assert "Traceback" not in err, err
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("error: "), err
    return lines[0]


def scenario_text(folder: Path, text: str) -> Path:
    """``folder/case.yaml`` from YAML text, ``BASE`` replaced by the Example 2 file."""
    path = folder / "case.yaml"
    path.write_text(text.replace("BASE", str(EXAMPLE2_FBAVIC)), encoding="utf-8")
    return path


def shortened(tmp_path: Path, scenario: Path, duration: float, **overrides) -> Path:
    """A scenario file in tmp_path that extends ``scenario`` with a shorter duration."""
    doc = {"extends": str(scenario), "simulation": {"duration": duration}}
    for key, val in overrides.items():
        doc[key] = val
    out = tmp_path / f"short_{scenario.stem}.yaml"
    out.write_text(yaml.safe_dump(doc), encoding="utf-8")
    return out


def shipped_scenarios() -> list[Path]:
    """Every scenario file shipped in configs/ (bases excluded)."""
    return sorted(p for p in CONFIGS.rglob("*.yaml") if p.name != "base.yaml"
                  and not p.name.startswith("_"))


def taken_port(port: int = 0) -> socket.socket | None:
    """Hold ``port`` on 127.0.0.1 with a listening socket (None if someone else holds it).

    With ``port = 0`` the system picks a free port: ``taken_port().getsockname()[1]``.
    """
    s = socket.socket()
    # SO_REUSEADDR as a server would: lingering TIME_WAIT connections do not block the bind
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        s.bind((LOCALHOST, port))
        s.listen(1)
        return s
    except OSError:  # a live listener holds it already: taken all the same
        s.close()
        return None


def held_port(port: int, wait: float = 120.0) -> socket.socket:
    """Hold ``port`` ourselves: while another process (a meshcat server of a test running in
    parallel) holds it, wait for it to be released, so that no one releases it under us."""
    import time

    deadline = time.monotonic() + wait
    while (s := taken_port(port)) is None:
        if time.monotonic() > deadline:
            raise RuntimeError(f"port {port} stayed taken by another process for {wait} s")
        time.sleep(0.05)
    return s


@contextlib.contextmanager
def refused_port() -> Iterator[int]:
    """A port on 127.0.0.1 where connections are refused, for the duration of the block.

    The system picks it (bind to port 0); the socket stays bound and never listens, so no other
    process can start a server there meanwhile.
    """
    with socket.socket() as s:
        s.bind((LOCALHOST, 0))
        yield s.getsockname()[1]


def meshcat_default_ports() -> tuple[int, int]:
    """The (web, zmq) ports a new meshcat server tries first (meshcat's own constants)."""
    with warnings.catch_warnings():  # pyzmq's deprecation of an import meshcat 0.3.2 makes
        warnings.simplefilter("ignore", DeprecationWarning)
        from meshcat.servers import zmqserver

    return zmqserver.DEFAULT_FILESERVER_PORT, zmqserver.DEFAULT_ZMQ_PORT
