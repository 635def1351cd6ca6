"""Safety checks of the loop: each raises :class:`SimulationStopped` with a reason, or warns.

The simulator catches the exception once and records the reason; the record up to the stop is
kept. Reasons (the ``stop_reason`` of a result): ``non_finite_torque``, ``torque_limit``,
``contact_force_limit``, ``penetration_limit``, ``divergence``, ``non_finite_state``,
``joint_limit``.
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.exceptions import SimulationStopped
from vicontrol.robot.joints import coordinate_units, effort_unit


def all_finite(x) -> bool:
    """``np.isfinite(x).all()`` for a short vector, in plain floats (cheaper than two numpy
    calls on a few entries)."""
    return all(map(math.isfinite, np.asarray(x).tolist()))


class SafetyChecks:
    """The checks of one run, with the warnings they collected.

    Args:
        settings: The run's :class:`~vicontrol.simulation.settings.SimulationSettings`.
        model: The plant's model (joint names and limits).
        warnings: The list warnings are appended to.
    """

    def __init__(self, settings, model, warnings: list[str]):
        self.settings = settings
        self.joint_names = model.joint_names
        self.units = coordinate_units(model.model)
        self.lower, self.upper = model.limits.lower, model.limits.upper
        self._limits = list(zip(self.lower.tolist(), self.upper.tolist(), strict=True))
        self.warnings = warnings
        self._warned_joints: set[int] = set()
        self._warned_manipulability = False

    def torque_commanded(self, k: int, t: float, tau_cmd: np.ndarray) -> None:
        """Before recording: the controller's torque is finite."""
        if not all_finite(tau_cmd):
            j = int(np.where(~np.isfinite(tau_cmd))[0][0])
            raise SimulationStopped(
                "non_finite_torque",
                f"controller returned a non-finite torque at step {k} (t = {t:.4f} s): joint "
                f"{j} ({self.joint_names[j]}) = {tau_cmd[j]!r}")

    def after_control(self, k: int, t: float, output, force: float, depth: float,
                      task_error: np.ndarray) -> None:
        """After recording a step: manipulability, clipping, force, depth and divergence."""
        st = self.settings
        info = output.info
        if not self._warned_manipulability and st.manipulability_warning is not None:
            mu = info.get("manipulability")
            if mu is not None and mu < st.manipulability_warning:
                self._warned_manipulability = True
                self.warnings.append(
                    f"manipulability {mu:.3g} below manipulability_warning = "
                    f"{st.manipulability_warning:g} at t = {t:.4f} s (near a singularity; "
                    f"task-space damping {info.get('damping', 0.0):.3g})")
        if st.strict_limits and output.saturated.any():
            j = int(np.where(output.saturated)[0][0])
            raise SimulationStopped(
                "torque_limit",
                f"torque of joint {j} ({self.joint_names[j]}) clipped at step {k} (t = {t:.4f} "
                f"s): commanded {output.tau_cmd[j]:.6g} N m, applied {output.tau[j]:.6g} N m "
                "(strict_limits: true)")
        if st.max_force is not None and force > st.max_force:
            raise SimulationStopped(
                "contact_force_limit",
                f"contact force {force:.4g} N above max_force = {st.max_force:g} N at "
                f"t = {t:.4f} s")
        if st.max_depth is not None and depth > st.max_depth:
            raise SimulationStopped(
                "penetration_limit",
                f"penetration {depth:.4g} m above max_depth = {st.max_depth:g} m (the contact "
                f"model's valid range) at t = {t:.4f} s")
        err = math.sqrt(float(task_error @ task_error))
        if err > st.divergence_bound:
            raise SimulationStopped(
                "divergence",
                f"task error |X - X_r| = {err:.4g} m above divergence_bound = "
                f"{st.divergence_bound:g} m at t = {t:.4f} s")

    def after_integration(self, t_next: float, t: float, q: np.ndarray, v: np.ndarray) -> None:
        """After integrating to ``t_next``: a finite state inside the joint limits."""
        if not (all_finite(q) and all_finite(v)):
            raise SimulationStopped("non_finite_state",
                                    f"the state became non-finite after t = {t:.4f} s")
        policy = self.settings.joint_limits
        if policy == "ignore" or not self._outside_limits(q):
            return
        lo, hi = self.lower, self.upper
        j = int(np.where((q < lo) | (q > hi))[0][0])
        msg = (f"joint {j} ({self.joint_names[j]}) at {q[j]:.4f} {self.units[j]} left its URDF "
               f"limits [{lo[j]:g}, {hi[j]:g}] at t = {t_next:.4f} s")
        if policy == "stop":
            raise SimulationStopped("joint_limit", msg)
        if j not in self._warned_joints:
            self._warned_joints.add(j)
            self.warnings.append(msg)

    def _outside_limits(self, q: np.ndarray) -> bool:
        """Whether any finite ``q[j]`` has ``(q - lo) (hi - q) < 0``: the test of the numpy
        expression, in plain floats (the same products, one joint at a time)."""
        for x, (lo, hi) in zip(q.tolist(), self._limits, strict=True):
            if (x - lo) * (hi - x) < 0.0:
                return True
        return False


def _percent(pct: float) -> str:
    """A share of the run in % to one decimal, or to two digits below 0.1 % (a Panda run that
    saturates 0.02 % of the time does not read "0.0 %")."""
    return f"{pct:.1f}" if pct == 0.0 or pct >= 0.1 else f"{pct:.2g}"


def degradation(settings, model, signals: dict) -> tuple[str, str]:
    """The actuator verdict of a completed run: ``(why, note)``. ``why`` says why the run is
    degraded (saturated longer than tolerated, or above a velocity limit), naming the joint,
    ``""`` when it is not; ``note`` says how long a run that is not degraded by it still
    saturated (within the tolerance), ``""`` when it never did."""
    from vicontrol.simulation.metrics import actuator_metrics

    t = signals["t"]
    if t.size == 0:
        return "", ""
    m = actuator_metrics(t, signals["tau_commanded"], signals["tau_applied"],
                         signals["saturated"], signals["v"], model.limits.velocity)
    units = coordinate_units(model.model)
    j = int(np.argmax(m["saturated_time_pct_per_joint"]))
    saturation = (
        f"torque saturated {_percent(m['saturated_time_pct'])} % of the time (tolerated: "
        f"{settings.saturation_tolerance_pct:g} %), most on joint {j} "
        f"({model.joint_names[j]}, {_percent(m['saturated_time_pct_per_joint'][j])} %, peak "
        f"commanded {m['torque_commanded_peak_nm_per_joint'][j]:.4g} "
        f"{effort_unit(units[j])})")
    reasons, note = [], ""
    if m["saturated_time_pct"] > settings.saturation_tolerance_pct:
        reasons.append(saturation)
    elif m["saturated_time_pct"] > 0.0:
        note = f"within the tolerance: {saturation}"
    if m["velocity_limit_breaches"] > settings.velocity_breaches_tolerated:
        j = int(np.argmax(m["velocity_limit_breaches_per_joint"]))
        reasons.append(
            f"{m['velocity_limit_breaches']} velocity-limit breaches (tolerated: "
            f"{settings.velocity_breaches_tolerated}), first joint {j} "
            f"({model.joint_names[j]}, limit {model.limits.velocity[j]:g} "
            f"{units[j]}/s)")
    return "; ".join(reasons), note
