"""The compiled core and the Python loop give the same record on every shipped scenario.

Each scenario runs on both engines (``simulation.engine: python`` and ``compiled``); every
recorded signal must agree to ``RTOL`` relative to the signal's largest magnitude over the run,
NaN where the other has NaN, flags exactly; the status, stop reason, stop message and warnings
must be the same. The short runs (``SHORT`` seconds) run always; the full lengths are ``slow``.

Tolerance: both engines do the same IEEE operations in the same order wherever the code allows
(element-wise vector arithmetic is bit-identical); they differ only in the summation order of
matrix products and dot products (OpenBLAS against Eigen), a few ulps per step. Those grow
through the closed loop; measured on the short runs the worst signal agrees to 3e-10 of its
scale (the PBAVITG diagnostic ``gen_M_d_t``, which divides by a reference acceleration near
zero), every other to 4e-11, so ``RTOL = 1e-9``. Over the full 20 s runs the differences grow
as the closed loop amplifies them: measured, the worst is 1.8e-6 (``tau_commanded`` of the tuned
AVITG Example 1, whose arm passes near the singularity where the damped task-space inverse is
active, ``ctrl_damping`` > 0, and amplifies the rounding), every run of the paper's Example 2
and of the arms stays below 1e-6, so the slow test allows ``RTOL_FULL = 1e-5``; the
diagnostics of Eq. (17) (which divide by quantities that cross zero) and the ``saturated``
flags (a clip decided by a rounding) are compared where both engines define them.

The core runs every shipped scenario: a fallback to the Python loop fails the test. The full
runs take the compiled run from the session's ``full_run`` (the tests of the metric tables and
of the actuator verdicts read the same run), so only the Python reference is simulated here,
once per distinct run: four files of the Example 1 2x2 are the Example 1 scenarios under
another name (``helpers.distinct_runs``; a test below checks that this is all it leaves out).
"""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from tests.helpers import distinct_runs
from tools.record_metrics import scenario_files
from vicontrol import load_scenario
from vicontrol.simulation import compiled

ROOT = Path(__file__).resolve().parents[1]
SHORT = 0.5
RTOL = 1e-9
RTOL_FULL = 1e-5
#: Signals that divide by quantities crossing zero (the online M_d(t), B_d(t), K_d(t) of Eq. 17,
#: AVITG's B_d(t)): compared where both engines define them, with the tolerance of the full runs.
DIAGNOSTICS = ("gen_M_d_t", "gen_B_d_t", "gen_K_d_t")

@pytest.fixture(autouse=True, scope="module")
def _core_built():
    # `pip install -e .` builds the core: without it the install is broken, not the test
    assert compiled.available(), compiled.UNAVAILABLE


def _run(rel: str, engine: str, duration: float | None):
    scenario = load_scenario(str(ROOT / rel))
    if duration is not None:
        scenario.config["simulation"]["duration"] = duration
    scenario.config["simulation"]["engine"] = engine
    return scenario.build().run()


def _compare(a, b, rtol: float, lenient=()) -> dict[str, float]:
    """Largest relative difference per signal above ``rtol``, and the mismatches."""
    assert sorted(a.signals) == sorted(b.signals)
    bad = {}
    for name, x in a.signals.items():
        y = b.signals[name]
        assert x.shape == y.shape, (name, x.shape, y.shape)
        if x.dtype == bool:
            if name not in lenient and not np.array_equal(x, y):
                bad[name] = float(np.mean(x != y))
            continue
        nan_x, nan_y = np.isnan(x), np.isnan(y)
        both = ~(nan_x | nan_y)
        if name not in lenient and not np.array_equal(nan_x, nan_y):
            bad[name + " (NaN)"] = float(np.mean(nan_x != nan_y))
        if not both.any():
            continue
        scale = max(float(np.max(np.abs(x[both]))), 1e-300)
        err = float(np.max(np.abs(x[both] - y[both]))) / scale
        if err > rtol:
            bad[name] = err
    return bad


def _check(rel: str, duration: float | None, rtol: float, lenient=(), compiled_run=None):
    a = _run(rel, "python", duration)
    b = _run(rel, "compiled", duration) if compiled_run is None else compiled_run
    assert a.meta["engine"] == "python"
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert (a.status, a.stop_reason, a.stop_message) == (b.status, b.stop_reason, b.stop_message)
    assert a.warnings == b.warnings
    assert _compare(a, b, rtol, lenient) == {}


@pytest.mark.parametrize("rel", scenario_files())
def test_short_runs_agree(rel):
    _check(rel, SHORT, RTOL)


def test_only_renamed_copies_are_left_out_of_the_full_runs():
    """Every shipped file is a full run below, or one of the four 2x2 cells that simulate an
    Example 1 scenario as it is (same generator, wall and parameters)."""
    left_out = sorted(set(scenario_files()) - set(FULL_RUNS))
    assert left_out == [f"configs/paper/example1_2x2/{cell}_{s}.yaml"
                        for cell in ("avitg_linear", "pbavitg_duffing") for s in ("paper", "tuned")]
    assert len(FULL_RUNS) == len(set(FULL_RUNS)) == len(scenario_files()) - 4


#: One file per distinct run, the Example 1 scenarios kept under their own names.
FULL_RUNS = distinct_runs(sorted(scenario_files(), key=lambda rel: "/example1_2x2/" in rel))


@pytest.mark.slow
@pytest.mark.parametrize("rel", FULL_RUNS)
def test_full_runs_agree(rel, full_run):
    _check(rel, None, RTOL_FULL, lenient=DIAGNOSTICS + ("saturated",),
           compiled_run=full_run(ROOT / rel))


@pytest.mark.parametrize("rel, radius", [("configs/arms/ur5/sphere/impedance.yaml", 0.01),
                                         ("configs/arms/panda/pose/fbavic.yaml", 0.005)])
def test_a_tool_radius_agrees(rel, radius):
    """A ball-ended tip (no shipped scenario has one) on a sphere followed per step and on a
    plane: the same record on both engines, and the tip in contact during the run."""
    runs = []
    for engine in ("python", "compiled"):
        scenario = load_scenario(str(ROOT / rel))
        scenario.config["simulation"].update(duration=SHORT, engine=engine)
        scenario.config["environment"]["tool_radius"] = radius
        runs.append(scenario.build().run())
    a, b = runs
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert (a.status, a.warnings) == (b.status, b.warnings)
    assert float(np.max(a.signals["depth"])) > 0.0
    assert _compare(a, b, RTOL) == {}


@pytest.mark.parametrize("frame", [None, "panda_link8"], ids=["at the tcp", "at the flange"])
def test_a_noisy_six_axis_sensor_agrees(frame):
    """The sensor's torque channel (its own noise generator, a bias) with force noise through
    the one filter, on the 6-D task: the noise is drawn beforehand in the sensor's order, so
    both engines record the same measured wrench; at the flange (``sensing.frame``) the torque
    is measured about the flange's origin and moved back to the tcp by the lever arm."""
    runs = []
    for engine in ("python", "compiled"):
        scenario = load_scenario(str(ROOT / "configs/arms/panda/pose/impedance.yaml"))
        scenario.config["simulation"].update(duration=SHORT, engine=engine)
        scenario.config["sensing"] = {"noise_std": 0.3, "bias": [0.05, 0.0, -0.02],
                                      "torque_noise_std": 0.02, "torque_bias": [0.01, 0.0, 0.0],
                                      "cutoff_hz": 80.0, "seed": 7, "frame": frame}
        runs.append(scenario.build().run())
    a, b = runs
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert (a.status, a.warnings) == (b.status, b.warnings)
    rotation = [i for i, axis in enumerate(a.meta["task_axes"]) if axis.startswith("r")]
    torque = a.signals["force_task_measured"][:, rotation]
    assert torque[0, 0] != 0.0 and float(np.std(torque[:, 1])) > 0.0  # bias, noise measured
    assert _compare(a, b, RTOL) == {}


def test_a_core_built_for_another_pinocchio_is_refused_naming_both_versions():
    """The check made on import: the core's Pinocchio against the installed one."""
    import pinocchio as pin

    assert compiled.version_mismatch(pin.__version__, pin.__version__) is None
    why = compiled.version_mismatch("3.9.0", pin.__version__)
    assert why == (f"the compiled core was built against Pinocchio 3.9.0 but Pinocchio "
                   f"{pin.__version__} is installed; rebuild it with `pip install -e .`")
    assert compiled._core.pinocchio_version == pin.__version__  # this build is usable


def test_the_import_refuses_a_core_of_another_pinocchio_and_runs_python(monkeypatch):
    """The guard on import itself: with another Pinocchio installed (faked), the module
    refuses the core, and a run takes the Python loop naming both versions; the module is
    imported again as it was afterwards."""
    import importlib

    import pinocchio as pin

    real = pin.__version__
    monkeypatch.setattr(pin, "__version__", "9.9.9")
    try:
        importlib.reload(compiled)
        assert not compiled.available() and "Pinocchio 9.9.9 is installed" in compiled.UNAVAILABLE
        assert f"built against Pinocchio {real}" in compiled.UNAVAILABLE
        with pytest.warns(RuntimeWarning, match="9.9.9"):
            result = _run("configs/paper/example2_fbavic.yaml", "compiled", 0.01)
        assert result.meta["engine"] == "python"
        assert "Pinocchio 9.9.9" in result.meta["engine_fallback"]
    finally:
        monkeypatch.undo()
        importlib.reload(compiled)
    assert compiled.available() and compiled.UNAVAILABLE is None


def test_python_engine_is_the_reference_loop():
    """``engine: python`` runs the Python loop without a fallback note."""
    result = _run("configs/paper/example2_fbavic.yaml", "python", 0.01)
    assert result.meta["engine"] == "python" and "engine_fallback" not in result.meta


def test_a_per_step_callback_falls_back_to_python():
    scenario = load_scenario(str(ROOT / "configs/paper/example2_fbavic.yaml"))
    scenario.config["simulation"]["duration"] = 0.01
    seen = []
    result = scenario.build().run(callback=lambda t, q: seen.append(t))
    assert result.meta["engine"] == "python" and "callback" in result.meta["engine_fallback"]
    assert len(seen) == len(result.signals["t"]) == 11
    assert any("callback" in w for w in result.warnings)


def test_benchmark_reports_the_loop_and_the_floor():
    scenario = load_scenario(str(ROOT / "configs/paper/example2_fbavic.yaml"))
    scenario.config["simulation"]["duration"] = 0.05
    out = compiled.benchmark(scenario.build(), 20)
    assert out["steps"] == 20
    assert out["loop_us_per_step"] > 0 and out["floor_us_per_step"] > 0


def _continuous_pair(engine: str):
    """An arm with a continuous shoulder (nq = 4, nv = 3) on two task axes, so the null-space
    posture (its error by pin.difference) acts too, following a circle past +-pi."""
    from vicontrol import RobotModel, SimulationSettings, Simulator
    from vicontrol.controllers.impedance import ImpedanceController
    from vicontrol.trajectory.paths import Sinusoid

    urdf = ROOT / "tests" / "fixtures" / "continuous_shoulder_arm.urdf"
    plant = RobotModel.from_urdf(urdf, "tool", ("x", "y"))
    nominal = RobotModel.from_urdf(urdf, "tool", ("x", "y"))
    circle = Sinusoid(amplitude=[0.5, 0.5], omega=2.5, phase=[np.pi / 2, 0.0])
    q0 = plant.inverse_kinematics(circle.sample(0.0)[0], plant.configuration([0.0, 0.5, 0.8]))
    settings = SimulationSettings(duration=1.6, engine=engine, joint_limits="warn")
    return Simulator(plant, nominal, ImpedanceController(nominal, stiffness=3000.0), circle,
                     settings=settings, q0=q0).run()


def test_continuous_joints_agree():
    a, b = _continuous_pair("python"), _continuous_pair("compiled")
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert a.status == b.status and a.warnings == b.warnings
    assert _compare(a, b, RTOL) == {}


def test_missing_core_falls_back_with_one_warning(monkeypatch):
    """Without the core the Python loop runs; the record and one warning line say why."""
    monkeypatch.setattr(compiled, "_core", None)
    monkeypatch.setattr(compiled, "UNAVAILABLE", "the compiled core is missing (test); build "
                        "it with `pip install -e .`")
    monkeypatch.setattr(compiled, "_warned", False)
    scenario = load_scenario(str(ROOT / "configs/paper/example2_fbavic.yaml"))
    scenario.config["simulation"]["duration"] = 0.01
    with pytest.warns(RuntimeWarning, match="pip install -e") as record:
        first = scenario.build().run()
        second = scenario.build().run()
    assert len(record) == 1
    for result in (first, second):
        assert result.meta["engine"] == "python"
        assert "pip install -e ." in result.meta["engine_fallback"]
        assert any(w.startswith("engine: ran the Python loop") for w in result.warnings)


@pytest.mark.parametrize("engine", ["python", "compiled"])
def test_a_stop_check_interrupts_both_engines_alike(engine):
    """A ``KeyboardInterrupt`` from ``stop_check`` (how ``vicontrol run`` acts on SIGTERM)
    ends the run ``interrupted`` with the samples so far; the compiled loop looks every 64
    steps, so a stop asked at step 0 is seen at step 0 by both."""
    scenario = load_scenario(str(ROOT / "configs/paper/example2_fbavic.yaml"))
    scenario.config["simulation"].update(duration=0.2, engine=engine)
    calls = []

    def stop_check():
        calls.append(1)
        raise KeyboardInterrupt

    result = scenario.build().run(stop_check=stop_check)
    assert result.meta["engine"] == engine
    assert (result.status, result.stop_reason) == ("interrupted", "keyboard_interrupt")
    assert result.stop_message == "interrupted by the user at step 0"
    assert len(result.signals["t"]) == 1 and len(calls) == 1


def test_a_non_finite_state_on_continuous_joints_stops_both_engines_alike():
    """A torque disturbance of 1e300 on the Kinova (continuous joints): the state becomes NaN
    at once; both engines stop with `non_finite_state` and the same record (the Python loop
    raised on the NaN (cos, sin) pair before, the core stopped cleanly)."""
    runs = []
    for engine in ("python", "compiled"):
        scenario = load_scenario(str(ROOT / "configs/arms/kinova/impedance.yaml"))
        scenario.config["simulation"].update(duration=0.05, engine=engine)
        scenario.config["disturbance"] = {"type": "constant", "values": 1.0e300}
        runs.append(scenario.build().run())
    a, b = runs
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert (a.status, a.stop_reason) == ("stopped", "non_finite_state")
    assert (a.status, a.stop_reason, a.stop_message) == (b.status, b.stop_reason, b.stop_message)
    assert _compare(a, b, RTOL) == {}


@pytest.mark.parametrize("rel", ["configs/arms/ur5/sphere/fbavic.yaml",
                                 "configs/arms/panda/impedance.yaml"])
def test_a_convex_mesh_agrees(rel):
    """The UR5 ball as an icosphere mesh (320 faces, the normal followed per step, 6-D) and
    the Panda's table as a box mesh: the core asks coal the same distance query as
    ConvexMesh, so both engines record the same run, in contact."""
    from .test_surfaces import _box_mesh, _icosphere

    runs = []
    for engine in ("python", "compiled"):
        scenario = load_scenario(str(ROOT / rel))
        scenario.config["simulation"].update(duration=SHORT, engine=engine)
        surface = scenario.config["environment"]["surface"]
        if surface.get("type") == "sphere":
            v, f = _icosphere(2)
            mesh = {"vertices": (v * surface["radius"]).tolist(), "faces": f.tolist(),
                    "position": surface["centre"], "reference_point": surface["reference_point"]}
        else:  # the table: a slab under the plane, its top face on the plane
            point = np.asarray(surface["point"], float)
            normal = np.asarray(surface["normal"], float) / np.linalg.norm(surface["normal"])
            v, f = _box_mesh(np.array([0.6, 0.6, 0.05]))
            R = _rotation_onto_z(normal)
            mesh = {"vertices": (v @ R.T + point - 0.05 * normal).tolist(), "faces": f.tolist(),
                    "reference_point": point.tolist()}
        scenario.config["environment"]["surface"] = {
            "type": "mesh", "file": None, "rpy": [0.0, 0.0, 0.0],
            "position": mesh.pop("position", [0.0, 0.0, 0.0]), **mesh}
        runs.append(scenario.build().run())
    a, b = runs
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert (a.status, a.stop_reason, a.warnings) == (b.status, b.stop_reason, b.warnings)
    assert float(np.max(a.signals["depth"])) > 0.0
    assert _compare(a, b, RTOL) == {}


def _rotation_onto_z(normal) -> np.ndarray:
    """A rotation taking the world z axis onto ``normal``."""
    from vicontrol.trajectory.orientation import smallest_rotation

    return smallest_rotation([0.0, 0.0, 1.0], normal)


def test_a_force_limit_on_a_ball_with_a_fixed_force_direction_stops_both_engines_alike():
    """``max_force`` bounds the contact force itself, along the local normal, also where the
    recorded ``force_normal`` is its component along a fixed direction (a curved surface with
    ``follow_normal: false``): both engines stop at the same step with the same message (the
    compiled run once ended in an EngineMismatch error; found by a fuzzer of the two engines)."""
    runs = []
    for engine in ("python", "compiled"):
        scenario = load_scenario(str(ROOT / "configs/arms/ur5/sphere/impedance.yaml"))
        scenario.config["simulation"].update(duration=SHORT, engine=engine, max_force=10.0)
        scenario.config["environment"]["follow_normal"] = False
        runs.append(scenario.build().run())
    a, b = runs
    assert b.meta["engine"] == "compiled", b.meta.get("engine_fallback")
    assert (a.status, a.stop_reason) == ("stopped", "contact_force_limit")
    assert (a.status, a.stop_reason, a.stop_message) == (b.status, b.stop_reason, b.stop_message)
    assert a.warnings == b.warnings
    assert _compare(a, b, RTOL) == {}
    # the force checked is the contact force, above the fixed direction's component
    assert float(a.signals["force_normal"][-1]) < 10.0 < float(
        np.linalg.norm(a.signals["force_task"][-1]))
