"""Benchmark the simulation loop on the paper's Example 2 (and the Pinocchio floor).

    python benchmarks/bench_loop.py [--duration 20] [--repeat 3]

Prints, measured in this one process: simulated seconds per wall second for a full run (the
median of --repeat runs, figures excluded), the cost per controller step split into plant
dynamics (the integrator: ABA, kinematics and contact), the controller's model terms
(RobotModel.compute + task_dynamics), the generator, the control law and recording, and the
ratio of the loop to the bare Pinocchio calls one controller step needs.
"""

from __future__ import annotations

import argparse
import platform
import statistics
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import vicontrol as vc

ROOT = Path(__file__).resolve().parents[1]
SCENARIO = ROOT / "configs" / "paper" / "example2_fbavic.yaml"


def timed(obj, name, bucket):
    """Wrap obj.name so its wall time accumulates in bucket[name]."""
    fn = getattr(obj, name)

    def wrapper(*a, **k):
        t0 = time.perf_counter()
        try:
            return fn(*a, **k)
        finally:
            bucket[name] = bucket.get(name, 0.0) + time.perf_counter() - t0

    setattr(obj, name, wrapper)


def floor_per_step(robot, substeps_stages: int, n: int = 20000) -> float:
    """Bare Pinocchio calls of one controller step: the controller's computeAllTerms, Coriolis
    matrix, Jacobian time variation and frame Jacobian, plus ABA and forward kinematics for each
    integrator stage."""
    model, data = robot.model, robot.model.createData()
    rng = np.random.default_rng(0)
    qs = rng.uniform(-1, 1, (64, model.nq))
    vs = rng.normal(0, 1, (64, model.nv))
    tau = np.zeros(model.nv)
    fid = robot.frame_id
    t0 = time.perf_counter()
    for i in range(n):
        q, v = qs[i % 64], vs[i % 64]
        pin.computeAllTerms(model, data, q, v)
        pin.computeCoriolisMatrix(model, data, q, v)
        pin.computeJointJacobiansTimeVariation(model, data, q, v)
        pin.getFrameJacobian(model, data, fid, pin.LOCAL_WORLD_ALIGNED)
        for _ in range(substeps_stages):
            pin.forwardKinematics(model, data, q, v)
            pin.aba(model, data, q, v, tau)
    return (time.perf_counter() - t0) / n


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--duration", type=float, default=20.0)
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--scenario", default=str(SCENARIO))
    args = ap.parse_args()

    walls = []
    for _ in range(args.repeat):
        sc = vc.load_scenario(args.scenario)
        sc.config["simulation"]["duration"] = args.duration
        sc.config["simulation"]["engine"] = "python"
        sim = sc.build()
        t0 = time.perf_counter()
        r = sim.run()
        walls.append(time.perf_counter() - t0)
    wall = statistics.median(walls)
    steps = r.n_samples
    print(f"scenario: {sc.name} ({args.duration:g} s, {steps} controller steps)")
    print(f"machine: {platform.machine()} {platform.processor() or ''}, Python "
          f"{platform.python_version()}, Pinocchio {pin.__version__}, numpy {np.__version__}")
    print(f"full run: median {wall:.3f} s wall over {args.repeat} runs -> "
          f"{args.duration / wall:.2f} simulated s per wall s; {1e6 * wall / steps:.1f} us per "
          "controller step")

    # split, in one instrumented run (the wrappers add a little overhead of their own)
    sc = vc.load_scenario(args.scenario)
    sc.config["simulation"]["duration"] = args.duration
    sc.config["simulation"]["engine"] = "python"
    sim = sc.build()
    b: dict[str, float] = {}
    timed(sim.true_plant, "integrate", b)
    timed(sim.true_plant, "contact", b)
    timed(sim.nominal, "compute_unchecked", b)
    timed(sim.nominal, "task_dynamics", b)
    timed(sim.generator, "step", b)
    timed(sim.controller.law, "task_wrench", b)
    has_fls = hasattr(sim.controller.law, "fls")
    if has_fls:
        timed(sim.controller.law.fls, "basis_batch_unchecked", b)
        timed(sim.controller.law.adaptive, "update", b)
    t0 = time.perf_counter()
    r = sim.run()
    total = time.perf_counter() - t0
    steps = r.n_samples
    measure_contact = b.get("contact", 0.0)  # includes the integrator's calls
    parts = {
        "plant dynamics (integrator: ABA, FK, contact)": b["integrate"],
        "controller model terms (compute + task_dynamics)": (b["compute_unchecked"]
                                                             + b["task_dynamics"]),
        "generator": b["step"],
    }
    if has_fls:
        fuzzy = b["basis_batch_unchecked"] + b["update"]
        parts["fuzzy system (basis + adaptive law)"] = fuzzy
        # the adaptive law runs after the limits (FBAVIC.after_limits), not in task_wrench
        parts["control law without the fuzzy system"] = (b["task_wrench"]
                                                         - b["basis_batch_unchecked"])
    else:
        parts["control law"] = b["task_wrench"]
    rest = total - sum(parts.values())
    parts["recording, limits and loop overhead"] = rest
    print(f"\nper controller step (instrumented run, {1e6 * total / steps:.1f} us in all):")
    for k, v in parts.items():
        print(f"  {k:55s} {1e6 * v / steps:8.1f} us  {100 * v / total:5.1f} %")
    print(f"  (contact evaluations inside the above: {1e6 * measure_contact / steps:.1f} us)")
    stages = sim.settings.substeps * (4 if sim.settings.integrator == "rk4" else 1)
    fl = floor_per_step(sim.plant, stages)
    print(f"\nPinocchio floor (bare calls of one step: controller terms + {stages} x (FK + ABA)): "
          f"{1e6 * fl:.1f} us")
    print(f"ratio loop / floor: {wall / steps / fl:.1f}x")

    from vicontrol.simulation import compiled

    if compiled.available():
        sc = vc.load_scenario(args.scenario)
        sc.config["simulation"]["duration"] = args.duration
        runs = [compiled.benchmark(sc.build(), steps) for _ in range(args.repeat)]
        loop = statistics.median(r["loop_us_per_step"] for r in runs)
        floor_c = statistics.median(r["floor_us_per_step"] for r in runs)
        print(f"\ncompiled loop: {loop:.1f} us per controller step; C++ Pinocchio floor "
              f"{floor_c:.1f} us; loop / floor {loop / floor_c:.2f}x; Python loop / compiled "
              f"{1e6 * wall / steps / loop:.1f}x")
    else:
        print(f"\ncompiled loop: not available ({compiled.UNAVAILABLE})")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
