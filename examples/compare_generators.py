"""Compare PBAVITG and AVITG on one environment (the Duffing wall of the paper, F_d = 5 N).

    python examples/compare_generators.py [--duration 20] [--out compare]
"""

import argparse
from pathlib import Path

import vicontrol as vc
from vicontrol.plots import plot_compare
from vicontrol.runner import metrics_table

PAPER = Path(__file__).resolve().parents[1] / "configs" / "paper"

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
parser.add_argument("--out", default="compare_generators", help="folder for the figures")
args = parser.parse_args()

results = {}
for name, path in [("PBAVITG", PAPER / "example1_2x2" / "pbavitg_duffing_tuned.yaml"),
                   ("AVITG", PAPER / "example1_2x2" / "avitg_duffing_tuned.yaml")]:
    scenario = vc.load_scenario(path)
    scenario.config["simulation"]["duration"] = args.duration
    results[name] = vc.simulate(scenario)

print(metrics_table({k: r.metrics for k, r in results.items()}), end="")
for f in plot_compare(results, args.out):
    print(f"wrote {f}")
