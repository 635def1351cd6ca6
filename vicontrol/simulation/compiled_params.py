"""A built :class:`~vicontrol.simulation.simulator.Simulator` as the plain parameters the
compiled core reads: the models as Pinocchio's text serialisation, every component's numbers,
and what is a function of time only (the desired motion and force, a random disturbance, the
sensor noise in the order the sensor draws it) sampled per controller step."""

from __future__ import annotations

import math

import numpy as np

from vicontrol.controllers.impedance import ImpedanceController
from vicontrol.controllers.limits import RateLimit
from vicontrol.disturbance import (
    ConstantDisturbance,
    NoDisturbance,
    PaperDisturbance,
    SinusoidDisturbance,
    _fit,
)
from vicontrol.environment.duffing import Duffing
from vicontrol.environment.hunt_crossley import HuntCrossley
from vicontrol.environment.linear import LinearSpringDamper
from vicontrol.environment.mesh import ConvexMesh
from vicontrol.environment.solids import Box, Cylinder, Sphere
from vicontrol.environment.surface import Surface
from vicontrol.generators.avitg import AVITG
from vicontrol.generators.constant import ConstantImpedanceGenerator
from vicontrol.generators.pbavitg import PBAVITG
from vicontrol.robot.joints import is_continuous
from vicontrol.sensing import ForceSensor
from vicontrol.trajectory.paths import Constant, Sinusoid


def _trajectory_samples(traj, times: np.ndarray):
    """``X_d, X_d', X_d''`` at every controller time, shape ``(n, m)`` each."""
    if type(traj) is Sinusoid:
        arg = traj.omega * times[:, None] + traj.phase
        s, c = np.sin(arg), np.cos(arg)
        a = traj.amplitude
        return traj.offset + a * s, a * traj.omega * c, -a * traj.omega**2 * s
    if type(traj) is Constant:
        n = times.shape[0]
        return (np.tile(traj.position, (n, 1)), np.zeros((n, traj.dim)),
                np.zeros((n, traj.dim)))
    rows = [traj.sample(float(t)) for t in times]
    return tuple(np.array([r[i] for r in rows], dtype=float).reshape(len(times), -1)
                 for i in range(3))


def _disturbance(sim, n_steps: int) -> dict:
    st, dist, nv = sim.settings, sim.disturbance, sim.plant.nv
    kind = type(dist)
    if kind is NoDisturbance:
        return {"kind": "none"}
    if kind is PaperDisturbance:
        return {"kind": "paper", "amplitude": dist.amplitude, "frequency": dist.frequency}
    if kind is ConstantDisturbance:
        return {"kind": "constant", "values": np.array(_fit("values", dist.values, nv), float)}
    if kind is SinusoidDisturbance:
        return {"kind": "sinusoid",
                "amplitudes": np.array(_fit("amplitudes", dist.amplitudes, nv), float),
                "frequencies": np.array(_fit("frequencies", dist.frequencies, nv), float),
                "phases": np.array(_fit("phases", dist.phases, nv), float)}
    # any other disturbance, a pure function of time: sampled at the integrator's stage times
    period, dt, sub = st.control_period, st.dt, st.substeps
    samples = np.zeros((n_steps * sub * 3, nv))
    for k in range(n_steps - 1):
        t = k * period
        for i in range(sub):
            ti = t + i * dt
            row = (k * sub + i) * 3
            samples[row] = dist.torque(ti, nv)
            if st.integrator == "rk4":
                samples[row + 1] = dist.torque(ti + 0.5 * dt, nv)
                samples[row + 2] = dist.torque(ti + dt, nv)
    return {"kind": "sampled", "samples": samples}


def _generator(sim, q0, v0) -> dict | None:
    gen = sim.generator
    if gen is None:
        return None
    X_d, Xdot_d, _ = sim.trajectory.sample(0.0)
    start = sim.nominal.compute(q0, v0)
    gen.reset(start.X, start.Xdot, X_d, Xdot_d)
    contact = gen.contact
    out = {
        "kind": {ConstantImpedanceGenerator: "constant", AVITG: "avitg",
                 PBAVITG: "pbavitg"}[type(gen)],
        "d": gen.d, "x_e": gen.x_e, "period": gen.period, "force_ramp": gen.force_ramp,
        "phase_start": gen._phase_start, "free_m": gen.free.m_d, "free_b": gen.free.b_d,
        "free_k": gen.free.k_d, "cb": gen._cb, "ck": gen._ck, "c_m": contact.m_d,
        "c_b": contact.b_d, "c_k": contact.k_d, "in_contact": gen._in_contact,
        "law_active": gen._law_active, "E_t": gen._E_t, "Ed_t": gen._Ed_t, "e_n": gen._e_n,
        "ed_n": gen._ed_n, "last_ref": np.array(gen._last_ref, float),
        "last_desired": np.array(gen._last_desired, float),
        "sigma": getattr(gen, "sigma", 0.0), "alpha": getattr(gen, "alpha", 0.0),
        "min_stiffness": getattr(gen, "min_stiffness", 1.0), "a1": 0.0, "a2": 0.0,
        "surface_error": gen.surface_error,
    }
    for name, vectors in (("last_ref", gen._last_ref_vectors),
                          ("last_des", gen._last_desired_vectors)):
        for suffix, x in zip(("_X", "_Xdot", "_Xddot"), vectors, strict=True):
            out[name + suffix] = np.array(x, float)
    if type(gen) is PBAVITG:
        out["a1"], out["a2"] = gen.model.a1, gen.model.a2
    return out


def _surface(surface) -> dict:
    """The surface's parameters; ``record_normal`` is the reference normal the record uses."""
    normal = np.array(surface.normal, float)
    out = {"surface": {Surface: "plane", Sphere: "sphere", Cylinder: "cylinder",
                       Box: "box", ConvexMesh: "mesh"}[type(surface)], "record_normal": normal,
           "normal": normal, "normal_offset": float(normal @ surface.point)}
    if type(surface) is ConvexMesh:  # the same hull and coal query as ConvexMesh builds
        out.update({"vertices": np.array(surface.vertices, float),
                    "faces": np.array(surface.faces, float),
                    "gjk_tolerance": float(surface._request.gjk_tolerance),
                    "epa_tolerance": float(surface._request.epa_tolerance)})
    elif type(surface) is not Surface:
        cyl = type(surface) is Cylinder
        out.update({
            "centre": np.array(surface.centre, float),
            "radius": getattr(surface, "radius", 1.0),
            "length": surface.length if cyl else None,
            "axis": np.array(surface.axis if cyl else (0.0, 0.0, 1.0), float),
            "on_axis": np.array(surface._on_axis if cyl else (1.0, 0.0, 0.0), float),
            "half_extents": np.array(getattr(surface, "half_extents", (1.0, 1.0, 1.0)), float),
            "rotation": np.array(getattr(surface, "rotation", np.eye(3)), float)})
    return out


def _law(law) -> dict:
    if type(law) is ImpedanceController:
        return {"kind": "impedance", "K": law.K, "D": law.D, "zeta": law.zeta,
                "force_feedforward": law.force_feedforward}
    fls, ad = law.fls, law.adaptive
    return {
        "kind": "fbavic", "k_s": law.k_s, "w0": law.w0, "lambda_free": law.lambda_free,
        "lambda_contact": law.lambda_contact, "lambda_contact_motion": law.lambda_contact_motion,
        "robust": law.robust, "robust_width": law.robust_width,
        "model_feedforward": law.model_feedforward, "force_feedforward": law.force_feedforward,
        "contact_error": law.contact_error, "gamma": ad.gamma, "eta": ad.eta,
        "theta_bound": ad.theta_bound, "anti_windup": ad.anti_windup,
        "rule_base": fls.rule_base, "counts": np.array(fls._counts, float),
        "centers": fls._centers, "inv_widths": fls._inv_widths,
        "flat_idx": np.asarray(fls._flat_idx, float),
    }


def _controller(ctrl) -> dict:
    posture = None
    bp = ctrl._posture
    if bp is not None:
        spec = bp.spec
        posture = {"stiffness": spec.stiffness, "damping": spec.damping,
                   "limit_stiffness": spec.limit_stiffness, "target": np.asarray(bp.target, float),
                   "target_q": np.asarray(bp._target_q if bp._model is not None else bp.target,
                                          float),
                   "band": bp.band is not None}
        if bp.band is not None:
            posture["lo_edge"], posture["hi_edge"] = bp.band
    return {
        "sing_threshold": ctrl.singularity.threshold,
        "sing_max_damping": ctrl.singularity.max_damping,
        "limits": [{"kind": "rate", "value": lim.rate} if type(lim) is RateLimit
                   else {"kind": "effort", "value": lim.limit} for lim in ctrl.limits],
        "redundant": ctrl.redundant, "posture": posture, "law": _law(ctrl.law),
    }


def _sensor(sensor: ForceSensor, n_steps: int, period: float) -> dict:
    out = {"perfect": sensor.is_perfect, "noise_std": sensor.noise_std,
           "bias": np.array(sensor.bias, float), "filter": sensor.cutoff_hz is not None,
           "alpha": 1.0}
    if sensor.cutoff_hz is not None:
        out["alpha"] = 1.0 - math.exp(-2.0 * math.pi * sensor.cutoff_hz * period)
    if sensor.noise_std > 0.0:  # the draws of ForceSensor.measure, three per step, in order
        out["noise"] = np.random.default_rng(sensor.seed).standard_normal((n_steps, 3))
    # the torque channel of measure_wrench (rotation task axes only), its own generator
    out["torque_noise_std"] = sensor.torque_noise_std
    out["torque_bias"] = np.array(sensor.torque_bias, float)
    if sensor.torque_noise_std > 0.0:
        out["torque_noise"] = np.random.default_rng([sensor.seed, 1]).standard_normal(
            (n_steps, 3))
    return out


def parameters(sim) -> dict:
    """The plain parameters of ``sim`` for the core (see :func:`unsupported` first)."""
    st, plant, nominal = sim.settings, sim.plant, sim.nominal
    n_steps = st.n_steps
    period = st.control_period
    times = np.arange(n_steps) * period
    R_d = None
    if sim.orientation_at is not None:  # R_d(t) and its rates: functions of time only
        poses = [sim.trajectory.sample_pose(float(t)) for t in times]
        X_d, Xdot_d, Xddot_d = (np.array([p[i] for p in poses], float).reshape(n_steps, -1)
                                for i in range(3))
        R_d = np.array([p[3] for p in poses], float).reshape(n_steps, 9)
        # the reference the generator starts from (the Python loop sets it before its reset)
        nominal.orientation_reference = sim.orientation_at(0.0)
    else:
        X_d, Xdot_d, Xddot_d = _trajectory_samples(sim.trajectory, times)
    f_d = (np.array([sim.desired_force(float(t)) for t in times])
           if callable(sim.force_desired) else np.full(n_steps, sim.desired_force(0.0)))
    model = plant.model
    idx_q, cont = np.zeros(plant.nv), np.zeros(plant.nv)
    for j in range(1, model.njoints):
        joint = model.joints[j]
        idx_q[joint.idx_v], cont[joint.idx_v] = joint.idx_q, float(is_continuous(joint))
    env = None
    if sim.environment is not None:
        law = sim.environment.model
        env = _surface(sim.environment.surface)
        env.update({"tool_radius": float(sim.environment.tool_radius),
                    # as the Python loop decides them: a curved surface followed per step,
                    # or one whose normal is not the fixed force direction
                    "follow": sim.follows_normal,
                    "curved_fixed": sim.fixed_direction_on_a_curve})
        env.update({"model": {Duffing: "duffing", LinearSpringDamper: "linear",
                         HuntCrossley: "hunt_crossley"}[type(law)]})
        env.update({Duffing: lambda: {"a1": law.a1, "a2": law.a2},
                    LinearSpringDamper: lambda: {"k": law.k, "b": law.b},
                    HuntCrossley: lambda: {"k": law.k, "n": law.n, "lam": law.lam}}[type(law)]())
    return {
        "settings": {"n_steps": n_steps, "substeps": st.substeps, "control_period": period,
                     "dt": st.dt, "divergence_bound": st.divergence_bound,
                     "max_force": st.max_force, "max_depth": st.max_depth,
                     "manipulability_warning": st.manipulability_warning,
                     "strict_limits": st.strict_limits, "joint_limits": st.joint_limits,
                     "integrator": st.integrator},
        "plant_model": model.saveToString(), "plant_gravity": np.array(model.gravity.linear),
        "nominal_model": nominal.model.saveToString(),
        "nominal_gravity": np.array(nominal.model.gravity.linear),
        "frame_id": plant.frame_id, "nominal_frame_id": nominal.frame_id,
        "rows": np.array(plant.rows, float), "joint_idx_q": idx_q, "joint_continuous": cont,
        "q0": np.array(sim.q0, float), "v0": np.array(sim.v0, float),
        "lower": np.array(plant.limits.lower, float), "upper": np.array(plant.limits.upper, float),
        "force_direction": np.array(sim.force_direction, float),
        "X_d": X_d, "Xdot_d": Xdot_d, "Xddot_d": Xddot_d, "f_d": f_d, "R_d": R_d,
        "environment": env, "disturbance": _disturbance(sim, n_steps),
        "sensor": {**_sensor(sim.sensor, n_steps, period),
                   # the frame about whose origin the torque is measured (None: the task frame)
                   "frame_id": getattr(sim, "_sensor_frame", None)},
        "controller": _controller(sim.controller),
        "generator": _generator(sim, sim.q0, sim.v0),
    }
