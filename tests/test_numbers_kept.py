"""Refactors keep the numbers: every shipped scenario against the metrics recorded.

``tests/data/scenario_metrics_short.json`` holds the metrics of the first 1.5 s of every shipped
scenario and ``scenario_metrics.json`` those of the full runs, both written by
``tools/record_metrics.py``. A restructuring must give the same numbers to the printed digits
(4 significant digits, as every table prints them). A change that alters numbers on purpose
re-records both tables in its own commit and says why (git log of tests/data tells the story:
recorded before the restructuring, then re-recorded for the 200 N m actuator, the smooth contact
entry, the anti-windup and the force ramp of the tuned sets).
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import pytest

from tools.record_metrics import one, scenario_files
from vicontrol.simulation.result import json_clean

ROOT = Path(__file__).resolve().parents[1]
DATA = Path(__file__).parent / "data"
SHORT = json.loads((DATA / "scenario_metrics_short.json").read_text(encoding="utf-8"))
FULL = json.loads((DATA / "scenario_metrics.json").read_text(encoding="utf-8"))


def _printed(v):
    """A value as the tables print it (4 significant digits), recursively."""
    if isinstance(v, dict):
        return {k: _printed(x) for k, x in v.items()}
    if isinstance(v, list):
        return [_printed(x) for x in v]
    if isinstance(v, float):
        return None if not math.isfinite(v) else f"{v:.4g}"
    return v


def _compare(rel: str, recorded: dict, now: dict) -> None:
    missing = sorted(set(recorded) - set(now))
    assert not missing, f"{rel}: metrics no longer reported: {missing}"
    now = dict(now)
    if recorded.get("status") == "completed" and now.get("status") == "completed_degraded":
        # the same run: the degraded verdict (status and its reason) is new, not a change
        now["status"], now["stop_reason"] = "completed", recorded.get("stop_reason", "")
    diff = {k: (recorded[k], now[k]) for k in recorded if _printed(recorded[k]) != _printed(now[k])}
    assert not diff, f"{rel}: metrics changed (recorded, now): {diff}"


def test_every_shipped_scenario_is_in_the_tables():
    assert sorted(SHORT) == sorted(FULL) == scenario_files()


@pytest.mark.parametrize("rel", sorted(SHORT))
def test_short_runs_keep_their_numbers(rel):
    _, now = one(rel, 1.5)
    _compare(rel, SHORT[rel], now)


@pytest.mark.slow
@pytest.mark.parametrize("rel", sorted(FULL))
def test_full_runs_keep_their_numbers(rel, full_run):
    """The full runs, shared with the other tests through the session's ``full_run``."""
    _compare(rel, FULL[rel], json_clean(full_run(ROOT / rel).metrics))
