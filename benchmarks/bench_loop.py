"""Benchmark the simulation loop against its floors, for the two-link arm and the Panda.

    python benchmarks/bench_loop.py [--repeat 3] [--duration 20] [--panda-duration 5]
                                    [--no-process] [--split]

Prints, measured in this one process, in us per controller step and as ratios:

* the project's Python loop (``simulation.engine: python`` where that key exists), the median
  of ``--repeat`` full runs, figures excluded;
* the Pinocchio floor in Python: the bare ``pin`` calls one controller step needs (the
  controller's terms, then forward kinematics + ABA per integrator stage);
* for the two-link arm, a hand-written closed-form numpy loop (below: the arm of
  ``robots/two_link_paper.urdf``, RK4, the Duffing wall, a task-space impedance law; dynamics
  only, as a paper author writes it);
* MuJoCo's ``mj_step`` on the same URDF, when ``mujoco`` is importable;
* the compiled loop and its C++ floor (``vicontrol.simulation.compiled.benchmark``), when the
  compiled core is built.

Then (unless ``--no-process``) the main job's whole process, ``vicontrol run
configs/paper/example2_fbavic.yaml`` with its figures, as a subprocess, against the loop's own
time (target: at most 1.5 x the loop + 1 s). ``--split`` adds the cost of the Python loop's
parts (an instrumented run).
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
import pinocchio as pin

import vicontrol as vc

ROOT = Path(__file__).resolve().parents[1]
TWO_LINK = ROOT / "configs" / "paper" / "example2_fbavic.yaml"
PANDA = ROOT / "configs" / "arms" / "panda" / "fbavic.yaml"
URDF = ROOT / "robots" / "two_link_paper.urdf"


# ------------------------------------------------------------------ the project's loop
def load(path: Path, duration: float, engine: str | None = "python"):
    """The scenario at ``path`` for ``duration`` seconds, on ``engine`` where the key exists."""
    sc = vc.load_scenario(path)
    sc.config["simulation"]["duration"] = duration
    if engine is not None and "engine" in sc.config["simulation"]:
        sc.config["simulation"]["engine"] = engine
    return sc


def python_loop(path: Path, duration: float, repeat: int) -> tuple[float, int, object]:
    """Median wall time of ``repeat`` runs [s], the controller steps of one, and a built
    simulator (for the floors)."""
    walls = []
    for _ in range(repeat):
        sim = load(path, duration).build()
        t0 = time.perf_counter()
        r = sim.run()
        walls.append(time.perf_counter() - t0)
    return statistics.median(walls), r.n_samples, sim


def floor_per_step(robot, stages: int, n: int = 20000) -> float:
    """Bare Pinocchio calls of one controller step [s]: the controller's computeAllTerms,
    Coriolis matrix, Jacobian time variation and frame Jacobian, plus forward kinematics and
    ABA for each integrator stage."""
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
        for _ in range(stages):
            pin.forwardKinematics(model, data, q, v)
            pin.aba(model, data, q, v, tau)
    return (time.perf_counter() - t0) / n


# ------------------------------------------------------------------ a paper author's loop
#: The arm of robots/two_link_paper.urdf: point masses [kg] at the ends of links [m], their
#: rotational inertia [kg m^2], gravity along -y [m/s^2]; the Duffing wall x >= X_WALL [m].
M1 = M2 = 1.0
L1 = L2 = 1.0
IZZ = 1e-6
GRAVITY = 9.8
A1, A2, X_WALL = 8.0, 6e5, 1.0


def two_link_dynamics(q, v, tau):
    """Joint accelerations and the wall's force of the hand-written arm: M(q) a = tau + J^T F
    - C(q, v) - G(q), the 2 x 2 system solved in closed form."""
    c1, s1 = math.cos(q[0]), math.sin(q[0])
    c2, s2 = math.cos(q[1]), math.sin(q[1])
    c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
    m11 = (M1 + M2) * L1**2 + M2 * L2**2 + 2 * M2 * L1 * L2 * c2 + 2 * IZZ
    m12 = M2 * L2**2 + M2 * L1 * L2 * c2 + IZZ
    m22 = M2 * L2**2 + IZZ
    h = M2 * L1 * L2 * s2
    depth = L1 * c1 + L2 * c12 - X_WALL
    f = A1 * depth + A2 * depth**3 if depth > 0.0 else 0.0
    # J^T F with F = (-f, 0): the wall pushes back along -x
    r1 = (tau[0] + f * (L1 * s1 + L2 * s12) + h * (2 * v[0] * v[1] + v[1] ** 2)
          - (M1 + M2) * GRAVITY * L1 * c1 - M2 * GRAVITY * L2 * c12)
    r2 = tau[1] + f * L2 * s12 - h * v[0] ** 2 - M2 * GRAVITY * L2 * c12
    det = m11 * m22 - m12 * m12
    return np.array([(m22 * r1 - m12 * r2) / det, (m11 * r2 - m12 * r1) / det]), f


def check_two_link_dynamics(urdf: Path) -> float:
    """The largest difference [rad/s^2] between :func:`two_link_dynamics` and Pinocchio's ABA
    on ``urdf`` (gravity along -y), at random states away from the wall: the same arm."""
    model = pin.buildModelFromUrdf(str(urdf))
    model.gravity.linear = np.array([0.0, -GRAVITY, 0.0])
    data = model.createData()
    rng = np.random.default_rng(1)
    worst = 0.0
    for _ in range(20):
        q = rng.uniform(-np.pi, np.pi, 2)
        q[0] = q[0] if L1 * math.cos(q[0]) + L2 * math.cos(q[0] + q[1]) < X_WALL else q[0] + np.pi
        v, tau = rng.normal(size=2), rng.normal(size=2) * 10
        mine, f = two_link_dynamics(q, v, tau)
        if f == 0.0:
            worst = max(worst, float(np.max(np.abs(mine - pin.aba(model, data, q, v, tau)))))
    return worst


def handwritten_two_link(duration: float = 20.0, dt: float = 1e-3) -> tuple[float, int]:
    """The two-link arm of ``robots/two_link_paper.urdf`` written by hand in numpy
    (:func:`two_link_dynamics`: closed-form M, C, G, the Duffing wall), the paper's
    disturbance, RK4 at ``dt`` with the torque held, and a task-space impedance law (PD on the
    paper's sinusoid plus gravity, the torque clipped at the URDF's 200 N m), every step
    recorded. Returns (wall time [s], steps)."""
    m1, m2, l1, l2, g = M1, M2, L1, L2, GRAVITY
    dynamics = two_link_dynamics
    kp, kd = np.diag([2000.0, 2000.0]), np.diag([90.0, 90.0])

    def kinematics(q):
        c1, s1 = math.cos(q[0]), math.sin(q[0])
        c12, s12 = math.cos(q[0] + q[1]), math.sin(q[0] + q[1])
        x = np.array([l1 * c1 + l2 * c12, l1 * s1 + l2 * s12])
        J = np.array([[-l1 * s1 - l2 * s12, -l2 * s12], [l1 * c1 + l2 * c12, l2 * c12]])
        return x, J

    n = int(round(duration / dt)) + 1
    rec_q, rec_v = np.zeros((n, 2)), np.zeros((n, 2))
    rec_tau, rec_f = np.zeros((n, 2)), np.zeros(n)
    q, v = np.array([0.3, 1.2]), np.zeros(2)
    amp, om, ph = 1.6, 0.4, np.array([math.pi / 6, math.pi / 3])
    t0 = time.perf_counter()
    for k in range(n):
        t = k * dt
        x, J = kinematics(q)
        xd = amp * np.sin(om * t + ph)
        xd_dot = amp * om * np.cos(om * t + ph)
        c1, c12 = math.cos(q[0]), math.cos(q[0] + q[1])
        G = np.array([(m1 + m2) * g * l1 * c1 + m2 * g * l2 * c12, m2 * g * l2 * c12])
        tau = J.T @ (kp @ (xd - x) + kd @ (xd_dot - J @ v)) + G
        tau = np.clip(tau, -200.0, 200.0)
        tau_d = np.array([-2.0 * math.cos(2.0 * t), 2.0 * math.sin(2.0 * t)])
        u = tau + tau_d
        k1v, f = dynamics(q, v, u)
        k1q = v
        k2v, _ = dynamics(q + 0.5 * dt * k1q, v + 0.5 * dt * k1v, u)
        k2q = v + 0.5 * dt * k1v
        k3v, _ = dynamics(q + 0.5 * dt * k2q, v + 0.5 * dt * k2v, u)
        k3q = v + 0.5 * dt * k2v
        k4v, _ = dynamics(q + dt * k3q, v + dt * k3v, u)
        k4q = v + dt * k3v
        rec_q[k], rec_v[k], rec_tau[k], rec_f[k] = q, v, tau, f
        q = q + dt / 6.0 * (k1q + 2 * k2q + 2 * k3q + k4q)
        v = v + dt / 6.0 * (k1v + 2 * k2v + 2 * k3v + k4v)
    wall = time.perf_counter() - t0
    if not np.all(np.isfinite(rec_q)):
        raise RuntimeError("the hand-written loop diverged")
    return wall, n


# ------------------------------------------------------------------ optional engines
def mujoco_step(urdf: Path, n: int = 20000) -> float | None:
    """``mj_step`` on ``urdf`` [s per step], or None when mujoco is not importable."""
    try:
        import mujoco
    except ImportError:
        return None
    model = mujoco.MjModel.from_xml_path(str(urdf))
    model.opt.gravity[:] = [0.0, -GRAVITY, 0.0]  # as the scenario sets it (the URDF cannot)
    model.opt.timestep = 1e-3
    model.opt.integrator = mujoco.mjtIntegrator.mjINT_RK4
    data = mujoco.MjData(model)
    t0 = time.perf_counter()
    for _ in range(n):
        mujoco.mj_step(model, data)
    return (time.perf_counter() - t0) / n


def compiled(sim, steps: int):
    """``vicontrol.simulation.compiled.benchmark(sim, steps)``, or the reason it is not
    available (a string)."""
    try:
        from vicontrol.simulation import compiled as core
    except ImportError:
        return "compiled core not built"
    if not hasattr(core, "benchmark"):
        return "compiled core has no benchmark()"
    try:
        return core.benchmark(sim, steps)
    except Exception as exc:  # noqa: BLE001 - report and go on with the others
        return f"compiled core failed: {type(exc).__name__}: {exc}"


# ------------------------------------------------------------------ the whole process
def whole_process(path: Path) -> float:
    """Wall time [s] of ``vicontrol run PATH --out TMP`` with its figures, as a subprocess."""
    with tempfile.TemporaryDirectory() as tmp:
        cmd = [sys.executable, "-c", "from vicontrol.cli import main; raise SystemExit(main())",
               "run", str(path), "--out", str(Path(tmp) / "run")]
        t0 = time.perf_counter()
        done = subprocess.run(cmd, capture_output=True, text=True, env={**os.environ},
                              check=False)
        wall = time.perf_counter() - t0
    if done.returncode not in (0, 3):  # 3: completed_degraded (Example 2 as printed)
        raise RuntimeError(f"vicontrol run failed ({done.returncode}): {done.stderr[-500:]}")
    return wall


# ------------------------------------------------------------------ the split (optional)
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


def split(path: Path, duration: float) -> None:
    """Print the cost of the Python loop's parts per controller step (an instrumented run)."""
    sim = load(path, duration).build()
    b: dict[str, float] = {}
    timed(sim.true_plant, "integrate", b)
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
    parts = {"plant dynamics (integrator: ABA, FK, contact)": b["integrate"],
             "controller model terms (compute + task_dynamics)": (b["compute_unchecked"]
                                                                  + b["task_dynamics"]),
             "generator": b["step"]}
    if has_fls:
        parts["fuzzy system (basis + adaptive law)"] = b["basis_batch_unchecked"] + b["update"]
        parts["control law without the fuzzy system"] = (b["task_wrench"]
                                                         - b["basis_batch_unchecked"])
    else:
        parts["control law"] = b["task_wrench"]
    parts["recording, limits and loop overhead"] = total - sum(parts.values())
    print(f"  split (instrumented run, {1e6 * total / steps:.1f} us per step in all):")
    for k, v in parts.items():
        print(f"    {k:55s} {1e6 * v / steps:8.1f} us  {100 * v / total:5.1f} %")


# ------------------------------------------------------------------ main
def cpu_model() -> str:
    """The processor's model name (``lscpu``'s "Model name", from /proc/cpuinfo)."""
    try:
        with open("/proc/cpuinfo", encoding="ascii", errors="replace") as fh:
            for line in fh:
                if line.startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or "unknown processor"


def _line(name: str, us: float, ref: float | None) -> None:
    ratio = f"{us / ref:8.2f}x the Python floor" if ref else ""
    print(f"  {name:44s} {us:9.1f} us/step  {ratio}")


def bench_arm(label: str, path: Path, duration: float, repeat: int, two_link: bool,
              show_split: bool) -> dict:
    print(f"\n{label}: {path.relative_to(ROOT)}, {duration:g} s")
    wall, steps, sim = python_loop(path, duration, repeat)
    st = sim.settings
    stages = st.substeps * (4 if st.integrator == "rk4" else 1)
    py_us = 1e6 * wall / steps
    floor_us = 1e6 * floor_per_step(sim.plant, stages)
    out = {"steps": steps, "python_wall_s": wall, "python_us": py_us, "floor_us": floor_us}
    if two_link:
        print(f"  hand-written dynamics against Pinocchio's ABA on the URDF: largest "
              f"difference {check_two_link_dynamics(URDF):.1e} rad/s^2")
    print(f"  {steps} controller steps, {stages} dynamics evaluations per step, "
          f"median of {repeat} runs")
    _line("Python loop (the project's)", py_us, floor_us)
    _line("Pinocchio floor in Python (bare pin calls)", floor_us, floor_us)
    if two_link:
        hw_wall, hw_steps = handwritten_two_link(duration)
        out["handwritten_us"] = 1e6 * hw_wall / hw_steps
        _line("hand-written closed-form numpy loop", out["handwritten_us"], floor_us)
        mj = mujoco_step(URDF)
        if mj is None:
            print("  MuJoCo mj_step: mujoco not importable (pip install mujoco), skipped")
        else:
            out["mujoco_us"] = 1e6 * mj
            _line("MuJoCo mj_step (RK4, same URDF, no control)", out["mujoco_us"], floor_us)
    core = compiled(sim, steps)
    if isinstance(core, str):
        print(f"  compiled loop: {core}")
    else:
        out["compiled_us"] = core["loop_us_per_step"]
        out["compiled_floor_us"] = core["floor_us_per_step"]
        _line("compiled loop", out["compiled_us"], floor_us)
        _line("Pinocchio floor in C++ (timed in the core)", out["compiled_floor_us"], floor_us)
        print(f"  compiled loop / C++ floor: {out['compiled_us'] / out['compiled_floor_us']:.2f}x"
              " (target <= 2x)")
        if "handwritten_us" in out:
            print(f"  compiled loop / hand-written numpy: "
                  f"{out['compiled_us'] / out['handwritten_us']:.3f}x (target <= 0.2x)")
    print(f"  Python loop / Pinocchio floor in Python: {py_us / floor_us:.1f}x")
    if "handwritten_us" in out:
        print(f"  Python loop / hand-written numpy: {py_us / out['handwritten_us']:.2f}x")
        if "mujoco_us" in out:
            ratio = out["handwritten_us"] / out["mujoco_us"]
            print(f"  hand-written numpy / mj_step: {ratio:.1f}x")
    if show_split:
        split(path, duration)
    return out


def main() -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--repeat", type=int, default=3)
    ap.add_argument("--duration", type=float, default=20.0, help="two-link run [s]")
    ap.add_argument("--panda-duration", type=float, default=5.0, help="Panda run [s]")
    ap.add_argument("--no-process", action="store_true", help="skip the whole-process run")
    ap.add_argument("--split", action="store_true", help="time the Python loop's parts")
    args = ap.parse_args()

    print(f"machine: {cpu_model()} ({platform.machine()}), {os.cpu_count()} "
          f"cores, Python {platform.python_version()}, Pinocchio {pin.__version__}, numpy "
          f"{np.__version__}; {time.strftime('%Y-%m-%d %H:%M UTC', time.gmtime())}")
    two = bench_arm("two-link arm, Example 2 (FBAVIC + PBAVITG)", TWO_LINK, args.duration,
                    args.repeat, True, args.split)
    bench_arm("Panda, tilted wall (FBAVIC + PBAVITG)", PANDA, args.panda_duration,
              args.repeat, False, args.split)
    if not args.no_process:
        wall = whole_process(TWO_LINK)
        if "compiled_us" in two:  # the run's default engine, once it exists
            loop, which = 1e-6 * two["compiled_us"] * two["steps"], "compiled"
        else:
            loop, which = two["python_wall_s"], "Python"
        scale = args.duration / 20.0  # the scenario runs 20 s
        loop /= scale
        target = 1.5 * loop + 1.0
        print(f"\nmain job: vicontrol run {TWO_LINK.relative_to(ROOT)} (20 s, figures on) took "
              f"{wall:.2f} s in all; its {which} loop {loop:.2f} s; target 1.5 x loop + 1 s = "
              f"{target:.2f} s: {'met' if wall <= target else 'not met'} "
              f"({wall / loop:.2f}x the loop)")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
