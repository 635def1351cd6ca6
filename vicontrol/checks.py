"""Checks of a built scenario before it runs (``vicontrol validate`` and ``vicontrol run``).

Each check takes the built :class:`~vicontrol.simulation.Simulator` and returns warnings (one
sentence each, naming the joint or task axis, the value and a value that would pass), or
raises :class:`~vicontrol.exceptions.ParameterError` with the key path when the scenario cannot
be run as written. :func:`before_running` runs them all; the scenario builder appends its
warnings to the ones ``vicontrol validate`` and ``vicontrol run`` print.

The gain checks: the controller holds its torque over one period ``T``, so a spring ``k`` and
a damper ``b`` acting on one inertia ``m`` form the sampled system

    x[n+1] = x[n] + T v[n] + T^2/(2m) u[n],   v[n+1] = v[n] + T/m u[n],
    u[n] = -k x[n] - b v[n].

With ``a = b T / m`` and ``c = k T^2 / m`` its characteristic polynomial is
``z^2 - (2 - a - c/2) z + (1 - a + c/2)``; by Jury's test it is stable if and only if

    b T / m < 2   (the damping mode, the same bound as explicit Euler on m v' = -b v), and
    k T < 2 b     (the spring mode; a spring without damper is unstable at any T).

Each mode is taken on its own, on one joint (its diagonal inertia ``M_jj``) or one task axis
(``M_x,ii``) of the *nominal* model (what the controller knows) at the initial posture, without
the coupling between them: a warning says a gain is beyond the bound of that one mode, not that
the run will diverge (nor does passing prove stability). Measured on the paper's arm at 1 ms:
the nominal ``M_x,xx = 0.75 kg`` puts the bound on ``k_s`` at 1504 N s/m; the true arm, heavier
(smallest eigenvalue of its ``M_x`` 1.0 kg), still tracks at 2000 and diverges at 3000.
A suggested value is half the bound (for the damping, ``b = m / T``: the damping mode settles
in one period).

The start: the run begins at ``initial.q``, the controller tracks ``X_d(t)`` from ``t = 0``. When
the task point at ``initial.q`` is more than :data:`INITIAL_OFFSET_WARNING` (1 cm) from
``X_d(0)`` on the translational task axes, the first control steps pull the arm onto the path
at once (a jump of the torque and the force): :func:`check_initial_position` warns, giving the
distance in mm. In a contact phase from ``t = 0`` (a desired path inside the surface) the
position along the force direction is force-controlled, so only the offset on the tangent
plane counts. Without ``initial.q`` the start is inverse kinematics to ``X_d(0)`` (no offset).
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.exceptions import ParameterError
from vicontrol.robot.joints import coordinate_units, effort_unit


def sampled_gain_warnings(name: str, stiffness: float, damping: float, inertia: float,
                          period: float, units: tuple[str, str, str], keys: str) -> list[str]:
    """The two bounds of the module docstring for one spring-damper on one inertia.

    Args:
        name: What the gains act on ("joint panda_joint1", "task axis x").
        stiffness: ``k`` [N/m or N m/rad].
        damping: ``b`` [N s/m or N m s/rad].
        inertia: ``m`` [kg or kg m^2].
        period: Controller period ``T`` [s].
        units: Units of ``(stiffness, damping, inertia)``, for the messages.
        keys: Where the gains come from in the scenario.

    Returns:
        One warning per bound that fails (none, one or two).
    """
    k_unit, b_unit, m_unit = units
    out = []
    a = damping * period / inertia
    if a >= 2.0:
        out.append(
            f"{name}: damping {damping:.4g} {b_unit} ({keys}) on the inertia {inertia:.4g} "
            f"{m_unit} at the initial posture gives b T / m = {a:.3g} at the controller period "
            f"T = {period:g} s, unstable (needs < 2): a stable damping is "
            f"{inertia / period:.4g} {b_unit} (b T / m = 1)")
    if stiffness > 0 and stiffness * period >= 2.0 * damping:
        out.append(
            f"{name}: stiffness {stiffness:.4g} {k_unit} ({keys}) with the damping "
            f"{damping:.4g} {b_unit} gives k T = {stiffness * period:.4g} {b_unit} at the "
            f"controller period T = {period:g} s, unstable (needs k T < 2 b): a stable "
            f"stiffness is {damping / period:.4g} {k_unit}")
    return out


def _initial_state(sim):
    """The controller's nominal terms at the simulator's initial state."""
    return sim.nominal.compute(sim.q0, sim.v0)


def check_null_space_gains(sim) -> list[str]:
    """The null-space posture's stiffness and damping against each joint's inertia ``M_jj`` of
    the nominal model at the initial posture (redundant arms only)."""
    controller = sim.controller
    posture = getattr(controller, "posture", None)
    if posture is None:
        return []
    inertia = np.diag(sim.nominal.mass_matrix(sim.q0))
    period = sim.settings.control_period
    out = []
    for j, name in enumerate(sim.nominal.joint_names):
        out += sampled_gain_warnings(
            f"joint {name}", posture.stiffness, posture.damping, float(inertia[j]), period,
            ("N m/rad", "N m s/rad", "kg m^2"),
            "stiffness = controller.null_space.stiffness, "
            "damping = controller.null_space.damping")
    return out


def check_task_gains(sim) -> list[str]:
    """The task law's free-space stiffness and damping (:meth:`TaskLaw.task_gains`) against
    the nominal task inertia ``M_x,ii`` of each task axis at the initial posture."""
    controller = sim.controller
    law = getattr(controller, "law", None)
    if law is None:
        return []
    singularity = controller.singularity
    task_dynamics = sim.nominal.task_dynamics(_initial_state(sim), singularity.threshold,
                                              singularity.max_damping)
    gains = law.task_gains(task_dynamics)
    if gains is None:
        return []
    inertia = np.diag(task_dynamics.M_x)
    period = sim.settings.control_period
    out = []
    for i, axis in enumerate(sim.nominal.task_axes):
        out += sampled_gain_warnings(
            f"task axis {axis}", float(gains.stiffness[i]), float(gains.damping[i]),
            float(inertia[i]), period, ("N/m", "N s/m", "kg"), gains.keys)
    if not out:
        out += coupled_damping_warnings(task_dynamics.M_x, gains, period,
                                        sim.nominal.task_axes)
    return out


def coupled_damping_warnings(M_x, gains, period: float, axes) -> list[str]:
    """The damping bound ``b T / m < 2`` on the task inertia's own directions: the largest
    eigenvalue of ``T M_x^-1 D`` (``D`` the diagonal damping). The per-axis check uses the
    diagonal of ``M_x``, which can be well above its smallest eigenvalue when the axes are
    coupled (a light wrist under rotation axes: the Panda's tool has diagonal terms 0.02 to
    0.2 kg m^2 and an eigenvalue of 0.0065)."""
    M_x = np.asarray(M_x, float)
    damping = np.asarray(gains.damping, float)
    try:
        L = np.linalg.cholesky(np.linalg.inv(M_x))
    except np.linalg.LinAlgError:
        return []
    values, vectors = np.linalg.eigh(L.T @ (damping[:, None] * L))
    a = period * float(values[-1])
    if a < 2.0:
        return []
    direction = L @ vectors[:, -1]
    main = [str(axes[i]) for i in np.argsort(-np.abs(direction))[:2]]
    return [f"task damping on the coupled task inertia: T max eig(M_x^-1 D) = {a:.3g} at the "
            f"controller period T = {period:g} s, unstable (needs < 2), mostly along axes "
            f"{', '.join(main)} ({gains.keys}); lower the damping there by a "
            f"factor {a:.3g} or more"]


def check_posture_inside_limits(sim) -> list[str]:
    """A configured null-space posture must lie inside the joint limits, as ``initial.q``.

    Raises:
        ParameterError: Key path ``null_space.posture[j]`` (the scenario builder adds
            ``controller.``), for the first joint outside its limits.
    """
    posture = getattr(sim.controller, "posture", None)
    if posture is None or posture.posture is None:
        return []
    model = sim.nominal
    target = np.asarray(posture.posture, float)
    lo, hi = model.limits.lower, model.limits.upper
    for j in np.flatnonzero((target < lo) | (target > hi)):
        raise ParameterError(f"posture[{j}]", float(target[j]),
                             inside_limits(model, j, float(target[j])),
                             key_path=f"null_space.posture[{j}]")
    return []


def inside_limits(model, j: int, value: float) -> str:
    """What a position of joint ``j`` must be: ``a position of joint NAME inside its URDF
    limits lo <= q <= hi UNIT`` (m for a prismatic joint, rad otherwise), with the hint of
    :func:`degrees_hint` for ``value``."""
    lo, hi = model.limits.lower[j], model.limits.upper[j]
    unit = coordinate_units(model.model)[j]
    hint = degrees_hint(model, j, value) if unit == "rad" else ""
    return (f"a position of joint {model.joint_names[j]} inside its URDF limits "
            f"{lo:g} <= q <= {hi:g} {unit}{hint}")


def degrees_hint(model, j: int, value: float) -> str:
    """`` (this looks like degrees: ...)`` when ``value`` on revolute joint ``j`` exceeds
    ``2 pi`` in magnitude while its limits lie inside ``+-2 pi``; else ``""``."""
    lo, hi = model.limits.lower[j], model.limits.upper[j]
    turn = 2 * np.pi + 1e-3  # URDFs round 2 pi (6.2832)
    inside = np.isfinite(lo) and np.isfinite(hi) and -turn <= lo and hi <= turn
    if abs(value) > 2 * np.pi and inside:
        return (f" (this looks like degrees: the unit is rad, {value:g} deg = "
                f"{np.radians(value):.4g} rad)")
    return ""


#: Distance [m] between the task point at ``initial.q`` and the desired start ``X_d(0)`` (on
#: the translational task axes) above which :func:`check_initial_position` warns.
INITIAL_OFFSET_WARNING = 0.01


def _start_force_direction(sim, p0):
    """The generator's force direction ``d`` (task vector) and surface position ``x_e`` at the
    start, as the run's first step has them (the local normal at the tool on a curved surface
    with ``follow_normal``), or ``None`` without a generator or an environment."""
    env, generator, rows = sim.environment, sim.generator, sim.plant.rows
    if env is None or generator is None:
        return None
    if sim.follows_normal:  # the tangent plane at the tool, as the first step follows it
        try:
            return (env.force_direction(rows, p0),
                    env.surface_offset(rows, p0) + generator.surface_error)
        except ParameterError:  # a normal off the task axes there: the generator's own
            pass
    return np.asarray(generator.d, float), float(generator.x_e)


def check_initial_position(sim) -> list[str]:
    """Warn when the task point at the initial posture is more than
    :data:`INITIAL_OFFSET_WARNING` from ``X_d(0)`` on the translational task axes (the
    rotation axes are not compared). When the generator's contact phase is on at ``t = 0``
    (``d . X_d(0) >= x_e``: a desired path inside the surface, to press from the start) the
    position along the force direction ``d`` is force-controlled, not tracked: only the offset
    on the tangent plane counts."""
    plant = sim.plant
    linear = [i for i, r in enumerate(plant.rows) if r < 3]
    if not linear:
        return []
    X0 = np.asarray(plant.task_position(sim.q0), float)
    X_d0 = np.asarray(sim.trajectory.sample(0.0)[0], float)
    offset = X0 - X_d0
    along = ""
    start = _start_force_direction(sim, plant.frame_position(sim.q0))
    if start is not None and float(start[0] @ X_d0) >= start[1]:
        d = start[0]
        offset = offset - d * float(d @ offset)
        along = (" on the tangent plane; the contact phase is on at t = 0, so the position "
                 "along the force direction is not compared")
    distance = float(np.linalg.norm(offset[linear]))
    if not distance > INITIAL_OFFSET_WARNING:
        return []
    axes = ", ".join(plant.task_axes[i] for i in linear)
    return [f"initial.q: the task point starts {distance * 1e3:.1f} mm from the desired start "
            f"X_d(0) (|X(q0) - X_d(0)| on the task axes {axes}{along}; X(q0) = "
            f"{np.round(X0[linear], 4).tolist()} m, X_d(0) = "
            f"{np.round(X_d0[linear], 4).tolist()} m), more than "
            f"{INITIAL_OFFSET_WARNING * 1e3:g} mm: the run starts with a jump onto the path; "
            "give an initial.q at X_d(0), or none (inverse kinematics to X_d(0)), or start the "
            "desired motion at X(q0)"]


def surface_normal_warnings(cfg: dict) -> list[str]:
    """A plane's normal given with a length other than one is normalised: say so."""
    surface = (cfg.get("environment") or {}).get("surface") or {}
    normal = surface.get("normal")
    if normal is None:
        return []
    length = float(np.linalg.norm(normal))
    if abs(length - 1.0) <= 1e-6:
        return []
    unit = np.asarray(normal, float) / length
    return [f"environment.surface.normal {list(normal)} has length {length:.6g}; it is used "
            f"normalised, {np.round(unit, 6).tolist()}"]


#: Samples of the ``normal`` target over the run in :func:`check_orientation_target`, and the
#: turn between two of them beyond which it is a jump, not a motion [deg].
TARGET_SAMPLES, TARGET_JUMP_DEG = 400, 20.0


def check_orientation_target(sim) -> list[str]:
    """The ``normal`` orientation target along the run: warn where it jumps, where the nearest
    face of a box, a mesh or a capped cylinder changes under the desired path (an approach
    axis pointing out of the surface is refused when the target is built,
    :meth:`~vicontrol.trajectory.orientation.NormalOrientation.from_config`)."""
    from vicontrol.trajectory.orientation import NormalOrientation

    target = getattr(sim.trajectory, "orientation", None)
    if not isinstance(target, NormalOrientation) or target._fixed is not None:
        return []
    times = np.linspace(0.0, sim.settings.duration, TARGET_SAMPLES)
    rotations = [target.rotation(float(t)) for t in times]
    turns = [math.degrees(math.acos(max(-1.0, min(1.0, (np.trace(b @ a.T) - 1.0) / 2.0))))
             for a, b in zip(rotations, rotations[1:], strict=False)]
    k = int(np.argmax(turns))
    if turns[k] <= TARGET_JUMP_DEG:
        return []
    return [f"desired.orientation: normal on a {target.surface.name}: the target turns "
            f"{turns[k]:.0f} deg between t = {times[k]:.3g} s and {times[k + 1]:.3g} s, where "
            "the nearest face changes under the desired path, with a rate to match; use fixed "
            "or slerp there (docs/task-space.md)"]


def check_gravity_within_effort(sim) -> list[str]:
    """Warn when gravity alone at the initial posture needs more torque than a joint's effort
    limit: the arm cannot hold itself there and the run starts saturated (the true model's
    ``G(q0)`` against the limit the controller applies)."""
    limit = sim.effort_limit()
    if isinstance(limit, str):  # "unlimited"
        return []
    gravity = np.abs(np.asarray(sim.plant.gravity_vector(sim.q0), float))
    units = coordinate_units(sim.plant.model)
    return [f"initial.q: gravity alone needs {gravity[j]:.4g} {effort_unit(units[j])} on joint "
            f"{name} at the initial posture, above its effort limit {limit[j]:.4g} "
            f"{effort_unit(units[j])} (controller.effort_limit, else the URDF's): the arm "
            "cannot hold itself there; start from another posture or give the joint more effort"
            for j, name in enumerate(sim.plant.joint_names) if gravity[j] > limit[j]]


def check_initial_contact(sim) -> list[str]:
    """Warn when the tool starts so deep in the environment that the contact force there (the
    contact law at rest) is above twice the largest of ``F_d`` over the run (a ramped one at
    its top) and 1 N: the run would begin with an impact (a start on the path's first point,
    inside the surface)."""
    env = sim.environment
    if env is None:
        return []
    signed, _ = env.tip_distance_and_normal(sim.plant.frame_position(sim.q0))
    if signed >= 0.0:
        return []
    force = float(env.model.force(-signed, 0.0))
    times = (np.linspace(0.0, sim.settings.duration, 201) if callable(sim.force_desired)
             else [0.0])
    bound = 2.0 * max(max(abs(sim.desired_force(float(t))) for t in times), 1.0)
    if force <= bound:
        return []
    return [f"initial.q: the tool starts {-signed * 1e3:.1f} mm inside the environment, where "
            f"the contact force at rest is {force:.4g} N (more than {bound:g} N, twice the "
            "larger of F_d and 1 N): "
            "the run begins with an impact; start outside the surface (initial.q, or the "
            "desired motion's first point)"]


#: Every check, in the order they run.
CHECKS = (check_posture_inside_limits, check_initial_position, check_initial_contact,
          check_gravity_within_effort, check_null_space_gains, check_task_gains,
          check_orientation_target)


def before_running(sim) -> list[str]:
    """Run every check of :data:`CHECKS` on the built simulator; their warnings, in order."""
    return [warning for check in CHECKS for warning in check(sim)]
