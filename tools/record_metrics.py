"""Record the metrics of every shipped scenario (the refactor guard of tests/test_numbers_kept.py).

Usage: python tools/record_metrics.py [--out tests/data/scenario_metrics.json] [--jobs 2]
       [--duration S] [--merge] [files...]

With ``--merge`` the scenarios given are recorded into the existing table and every other
entry is kept (a new scenario gets its numbers without re-recording the old ones).

Every YAML under configs/ that is a full scenario (base files and sweep-only files included as
long as they load) is simulated in full; its scalar metrics are written to a JSON table keyed
by the scenario's path relative to the project root.
"""

from __future__ import annotations

import argparse
import json
import math
import sys
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def scenario_files() -> list[str]:
    files = []
    for f in sorted((ROOT / "configs").rglob("*.yaml")):
        if f.name == "base.yaml":
            continue
        files.append(str(f.relative_to(ROOT)))
    return files


def _clean(v):
    if isinstance(v, dict):
        return {k: _clean(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_clean(x) for x in v]
    if isinstance(v, float) and not math.isfinite(v):
        return None
    return v


def one(rel: str, duration: float | None = None) -> tuple[str, dict]:
    """The metrics of one scenario (its first ``duration`` seconds when given)."""
    from vicontrol import load_scenario, simulate

    scenario = load_scenario(str(ROOT / rel))
    if duration is not None:
        scenario.config["simulation"]["duration"] = duration
    result = simulate(scenario)
    return rel, _clean(dict(result.metrics))


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", default=str(ROOT / "tests" / "data" / "scenario_metrics.json"))
    ap.add_argument("--jobs", type=int, default=2)
    ap.add_argument("--duration", type=float, default=None,
                    help="simulate only the first DURATION seconds of each scenario")
    ap.add_argument("--merge", action="store_true",
                    help="keep the other entries of the existing table --out")
    ap.add_argument("files", nargs="*", help="scenario files (default: every shipped one)")
    a = ap.parse_args(argv)
    files = a.files or scenario_files()
    table = {}
    if a.merge and Path(a.out).exists():
        table = json.loads(Path(a.out).read_text(encoding="utf-8"))
    with ProcessPoolExecutor(a.jobs) as pool:
        for rel, metrics in pool.map(one, files, [a.duration] * len(files)):
            table[rel] = metrics
            print(f"{rel}: status {metrics.get('status')}", file=sys.stderr, flush=True)
    Path(a.out).write_text(json.dumps(table, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
