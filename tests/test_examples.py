"""Every example runs (shortened), so the examples cannot rot."""

import subprocess
import sys

import pytest

from .helpers import ROOT

EXAMPLES = sorted((ROOT / "examples").glob("*.py"))


@pytest.mark.parametrize("script", EXAMPLES, ids=lambda p: p.name)
def test_example_runs(script, tmp_path):
    args = [sys.executable, str(script), "--duration", "1.5"]
    if "--out" in script.read_text():
        args += ["--out", str(tmp_path / "out")]
    p = subprocess.run(args, cwd=tmp_path, capture_output=True, text=True, timeout=300)
    assert p.returncode == 0, p.stderr
    assert "completed" in p.stdout or "wrote" in p.stdout


def test_examples_exist():
    assert {p.name for p in EXAMPLES} >= {"paper_example2.py", "scenario_in_code.py",
                                          "compare_generators.py"}
