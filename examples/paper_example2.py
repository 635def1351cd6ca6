"""Run the paper's Example 2 (FBAVIC, F_d = 50 N) and plot the contact force.

    python examples/paper_example2.py [--duration 20] [--out force.png]
"""

import argparse
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402

import vicontrol as vc  # noqa: E402

HERE = Path(__file__).resolve().parent

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--duration", type=float, default=20.0, help="simulated time [s]")
parser.add_argument("--out", default="example2_force.png", help="figure to write")
args = parser.parse_args()

scenario = vc.load_scenario(HERE.parent / "configs" / "paper" / "example2_fbavic.yaml")
scenario.config["simulation"]["duration"] = args.duration
result = vc.simulate(scenario)

m = result.metrics
print(f"{result.status}: overshoot {m['force_overshoot_pct']:.2f} %, "
      f"steady-state error {m['force_steady_state_error_n']:.4f} N, "
      f"RMS force error {m['force_rms_error_n']:.3f} N")

fig, ax = plt.subplots(figsize=(8, 3.5))
ax.plot(result.t, result["force_normal"], label="f (actual)")
ax.plot(result.t, result["force_normal_desired"], "k--", label="f_d (desired)")
ax.set_xlabel("time [s]")
ax.set_ylabel("normal force [N]")
ax.legend()
ax.grid(True, alpha=0.4)
fig.tight_layout()
fig.savefig(args.out, dpi=110)
print(f"wrote {args.out}")
