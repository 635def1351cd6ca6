"""Helpers shared by the scenario, controller and CLI tests."""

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
