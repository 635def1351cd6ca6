"""Build a scenario in code instead of YAML: the paper's arm pressing 20 N on a soft wall.

    python examples/scenario_in_code.py [--duration 3]
"""

import argparse
from pathlib import Path

import vicontrol as vc

ROOT = Path(__file__).resolve().parents[1]

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--duration", type=float, default=3.0, help="simulated time [s]")
args = parser.parse_args()

scenario = vc.Scenario.from_dict({
    "name": "two-link arm, 20 N on a Hunt-Crossley wall",
    "robot": {"urdf": str(ROOT / "robots" / "two_link_paper.urdf"), "task_frame": "ee",
              "task_axes": ["x", "y"], "gravity": [0.0, -9.8, 0.0]},
    # the controller's model: 15 % lighter links
    "nominal": {"links": {"link1": {"mass_scale": 0.85}, "link2": {"mass_scale": 0.85}}},
    "environment": {"surface": {"point": [1.0, 0.0, 0.0], "normal": [-1.0, 0.0, 0.0]},
                    "model": {"type": "hunt_crossley", "stiffness": 2.0e4, "exponent": 1.5,
                              "damping": 50.0}},
    # approach the wall, then slide along it (minimum-jerk segments)
    "desired": {"motion": {"type": "minimum_jerk",
                           "waypoints": [[0.9, 0.6], [1.05, 0.6], [1.05, 1.0]],
                           "times": [0.0, 1.0, args.duration]},
                "force": 20.0},
    # PBAVITG keeps a Duffing model of its own, deliberately unlike the true wall
    "generator": {"type": "pbavitg", "model": {"a1": 500.0, "a2": 1.0e6},
                  "contact": {"m_d": 1.0, "b_d": 60.0, "k_d": 900.0}, "alpha": 0.005},
    "controller": {"type": "fbavic", "robust": "sat", "lambda_contact_motion": 2.0},
    "simulation": {"duration": args.duration},
})
result = vc.simulate(scenario)
m = result.metrics
print(f"{scenario.name}: {result.status}")
print(f"  force: steady-state error {m['force_steady_state_error_n']:.4f} N "
      f"({m['force_steady_state_error_pct']:.3f} % of {m['force_desired_n']:.0f} N)")
print(f"  y tracking in contact: {1e3 * m['position']['y']['rms_error_contact_m']:.2f} mm RMS")
