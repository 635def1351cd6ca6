"""Helpers shared by the scenario, controller and CLI tests."""

import socket
from pathlib import Path

import yaml

ROOT = Path(__file__).resolve().parents[1]
CONFIGS = ROOT / "configs"
PAPER = CONFIGS / "paper"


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


def taken_port(port: int) -> socket.socket | None:
    """Hold ``port`` on 127.0.0.1 with a listening socket (None if someone else holds it)."""
    s = socket.socket()
    # SO_REUSEADDR as a server would: lingering TIME_WAIT connections do not block the bind
    s.setsockopt(socket.SOL_SOCKET, socket.SO_REUSEADDR, 1)
    try:
        s.bind(("127.0.0.1", port))
        s.listen(1)
        return s
    except OSError:  # a live listener holds it already: taken all the same
        s.close()
        return None
