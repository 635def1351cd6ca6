"""Performance metrics of recorded runs: force tracking, position tracking and torques.

Pure numpy functions on recorded signals sampled at times ``t`` [s] (strictly increasing, not
necessarily uniform). Every returned value is a plain Python ``float``, ``int``, ``list`` or
``dict`` (JSON-serialisable); ``nan`` marks a value that is undefined (no contact phase, an
empty mask, a percentage of a zero desired force, a response that never settles).

Conventions:

* A *contact phase* is a maximal run ``[start, stop)`` of samples where the desired-contact mask
  is true (:func:`contact_phases`).
* The force error is ``f - F_d`` (positive when pressing too hard).
* RMS values are sample means (uniform sampling assumed); integrals (IAE) use the trapezoid rule
  over the samples of a phase.
"""

from __future__ import annotations

import math

import numpy as np

from vicontrol.exceptions import ParameterError

NAN = float("nan")

#: Keys of the per-phase force metrics (also the top-level keys for the first phase).
PHASE_FORCE_KEYS = (
    "force_desired_n",
    "force_overshoot_pct",
    "force_settling_time_s",
    "force_settling_time_5pct_s",
    "force_steady_state_error_n",
    "force_steady_state_error_pct",
)


def contact_phases(mask) -> list[tuple[int, int]]:
    """Maximal runs ``[start, stop)`` of sample indices where ``mask`` is true.

    Args:
        mask: Boolean array of shape ``(N,)``.

    Returns:
        List of ``(start, stop)`` index pairs (Python ints), in time order.
    """
    m = np.asarray(mask, dtype=bool).ravel()
    if m.size == 0:
        return []
    d = np.diff(np.concatenate(([0], m.astype(np.int8), [0])))
    starts = np.flatnonzero(d == 1)
    stops = np.flatnonzero(d == -1)
    return [(int(a), int(b)) for a, b in zip(starts, stops, strict=True)]


def _settling_time(t: np.ndarray, err: np.ndarray, tol: float) -> float:
    """Time from ``t[0]`` until ``|err| <= tol`` for the rest of the samples (nan if never)."""
    outside = np.flatnonzero(np.abs(err) > tol)
    if outside.size == 0:
        return 0.0
    last = int(outside[-1])
    if last == len(t) - 1:
        return NAN
    return float(t[last + 1] - t[0])


def _trapz(y: np.ndarray, x: np.ndarray) -> float:
    if len(x) < 2:
        return 0.0
    return float(np.sum(0.5 * (y[1:] + y[:-1]) * np.diff(x)))


def _phase_force(t, f, f_d, start, stop, ss_window) -> dict:
    tp, fp = t[start:stop], f[start:stop]
    F_d = float(f_d[stop - 1])  # the phase's target (f_d may ramp up to it)
    err = fp - F_d
    pct_ok = F_d != 0.0
    out = {
        "start_s": float(tp[0]),
        "stop_s": float(tp[-1]),
        "start_index": int(start),
        "stop_index": int(stop),
        "force_desired_n": F_d,
    }
    touched = np.flatnonzero(fp > 0.0)
    if touched.size and F_d > 0.0:
        out["force_overshoot_pct"] = float(max(0.0, float(np.max(fp[touched[0]:])) - F_d) / F_d
                                           * 100.0)
    else:
        out["force_overshoot_pct"] = NAN
    if pct_ok:
        out["force_settling_time_s"] = _settling_time(tp, err, 0.02 * abs(F_d))
        out["force_settling_time_5pct_s"] = _settling_time(tp, err, 0.05 * abs(F_d))
    else:
        out["force_settling_time_s"] = NAN
        out["force_settling_time_5pct_s"] = NAN
    ss = tp >= tp[-1] - ss_window
    sse = float(np.mean(err[ss]))
    out["force_steady_state_error_n"] = sse
    out["force_steady_state_error_pct"] = 100.0 * sse / F_d if pct_ok else NAN
    out["force_rms_error_n"] = float(np.sqrt(np.mean(err * err)))
    out["force_iae_n_s"] = _trapz(np.abs(f[start:stop] - f_d[start:stop]), tp)
    out["force_peak_n"] = float(np.max(fp))
    return out


def _check_1d(name: str, value, n: int | None = None) -> np.ndarray:
    a = np.asarray(value)
    if a.ndim != 1 or (n is not None and a.shape[0] != n):
        want = f"a 1-D array of length {n}" if n is not None else "a 1-D array"
        raise ParameterError(name, a.shape, want)
    return a


def _check_t(t) -> np.ndarray:
    t = _check_1d("t", np.asarray(t, dtype=float))
    if t.size and (not np.all(np.isfinite(t)) or np.any(np.diff(t) <= 0)):
        raise ParameterError("t", "non-increasing or non-finite times", "strictly increasing [s]")
    return t


def force_metrics(t, f, f_d, phase_mask, ss_window: float = 1.0) -> dict:
    """Force-tracking metrics over the desired contact phases.

    The top-level ``PHASE_FORCE_KEYS`` are those of the FIRST contact phase:

    * ``force_desired_n``: ``F_d``, the desired force at the end of the phase (its target,
      which a ramped ``f_d`` reaches; for a constant ``f_d`` simply its value) [N];
    * ``force_overshoot_pct``: ``max(0, max f - F_d) / F_d * 100`` over the phase from the first
      sample with ``f > 0`` (nan if ``F_d <= 0`` or the force never becomes positive);
    * ``force_settling_time_s`` / ``force_settling_time_5pct_s``: time from the phase start
      until ``|f - F_d| <= 2 % (5 %) of |F_d|`` for the rest of the phase [s]; ``0`` if always
      inside, nan if the last sample is still outside (never settles) or ``F_d = 0``;
    * ``force_steady_state_error_n``: mean of ``f - F_d`` over the last ``ss_window`` seconds
      of the phase (the whole phase if shorter), signed [N]; ``..._pct`` is ``100 * that / F_d``.

    Aggregated over all phases: ``force_rms_error_n`` (RMS of ``f - f_d`` over all contact
    samples) [N], ``force_iae_n_s`` (sum over phases of the trapezoid integral of
    ``|f - f_d|``) [N s], ``n_contact_phases``. ``force_peak_n`` is ``max f`` over the WHOLE
    record (impacts before the desired phase count) [N]. ``phases`` lists one dict per phase
    with the per-phase keys plus ``force_rms_error_n``, ``force_iae_n_s``, ``force_peak_n``
    (within the phase), ``start_s``, ``stop_s`` (time of the first and last sample of the
    phase), ``start_index`` and ``stop_index`` (``[start, stop)``).

    Args:
        t: Sample times, shape ``(N,)``, strictly increasing [s].
        f: Measured or true normal contact force, shape ``(N,)`` [N].
        f_d: Desired normal force, shape ``(N,)`` [N].
        phase_mask: Boolean, shape ``(N,)``: true where contact is desired.
        ss_window: Length of the steady-state window at the end of a phase [s], ``> 0``.

    Returns:
        A JSON-serialisable dict (nan for undefined values).
    """
    t = _check_t(t)
    n = t.shape[0]
    f = _check_1d("f", np.asarray(f, dtype=float), n)
    f_d = _check_1d("f_d", np.broadcast_to(np.asarray(f_d, dtype=float), (n,)), n)
    mask = _check_1d("phase_mask", np.asarray(phase_mask, dtype=bool), n)
    if not (math.isfinite(ss_window) and ss_window > 0):
        raise ParameterError("ss_window", ss_window, "a finite number > 0 [s]")
    phases = [_phase_force(t, f, f_d, a, b, ss_window) for a, b in contact_phases(mask)]
    out: dict = {k: NAN for k in PHASE_FORCE_KEYS}
    if phases:
        for k in PHASE_FORCE_KEYS:
            out[k] = phases[0][k]
        err = (f - f_d)[mask]
        out["force_rms_error_n"] = float(np.sqrt(np.mean(err * err)))
        out["force_iae_n_s"] = float(sum(p["force_iae_n_s"] for p in phases))
    else:
        out["force_rms_error_n"] = NAN
        out["force_iae_n_s"] = NAN
    out["force_peak_n"] = float(np.max(f)) if n else NAN
    out["n_contact_phases"] = len(phases)
    out["phases"] = phases
    return out


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e * e))) if e.size else NAN


def position_metrics(t, X, X_d, axis_names, free_mask=None, contact_mask=None) -> dict:
    """Position-tracking errors ``X - X_d`` per task axis.

    Args:
        t: Sample times, shape ``(N,)`` [s].
        X: Task positions, shape ``(N, n_axes)`` (or ``(N,)`` for one axis) [m].
        X_d: Desired task positions, same shape as ``X`` [m].
        axis_names: ``n_axes`` names (e.g. ``["x", "z"]``), the keys of the result.
        free_mask: Boolean ``(N,)``, true in free space (``None``: no sample).
        contact_mask: Boolean ``(N,)``, true in contact (``None``: no sample).

    Returns:
        ``{name: {"rms_error_m", "rms_error_free_m", "rms_error_contact_m",
        "max_abs_error_m"}}`` [m]; nan where the mask (or the record) is empty.
    """
    t = _check_t(t)
    n = t.shape[0]
    X = np.asarray(X, dtype=float)
    X_d = np.asarray(X_d, dtype=float)
    if X.ndim == 1:
        X = X[:, None]
    if X_d.ndim == 1:
        X_d = X_d[:, None]
    names = [str(a) for a in axis_names]
    if X.shape != (n, len(names)):
        raise ParameterError("X", X.shape, f"shape ({n}, {len(names)}) (samples, axis_names)")
    if X_d.shape != X.shape:
        raise ParameterError("X_d", X_d.shape, f"the shape of X, {X.shape}")
    masks = []
    for name, m in (("free_mask", free_mask), ("contact_mask", contact_mask)):
        masks.append(np.zeros(n, bool) if m is None
                     else _check_1d(name, np.asarray(m, dtype=bool), n))
    E = X - X_d
    out = {}
    for j, name in enumerate(names):
        e = E[:, j]
        out[name] = {
            "rms_error_m": _rms(e),
            "rms_error_free_m": _rms(e[masks[0]]),
            "rms_error_contact_m": _rms(e[masks[1]]),
            "max_abs_error_m": float(np.max(np.abs(e))) if e.size else NAN,
        }
    return out


def orientation_metrics(angle, contact_mask) -> dict:
    """Orientation error over the contact phases: ``orientation_error_max_deg`` and
    ``orientation_rms_error_deg`` [deg] of the angle of ``log3(R_d R^T)`` per sample ``angle``
    [rad] (nan without a contact sample).
    """
    angle = np.asarray(angle, dtype=float)
    mask = _check_1d("contact_mask", np.asarray(contact_mask, dtype=bool), angle.shape[0])
    a = np.degrees(angle[mask])
    return {"orientation_error_max_deg": float(np.max(np.abs(a))) if a.size else NAN,
            "orientation_rms_error_deg": _rms(a)}


def motion_metrics(X, X_d, direction, contact_mask) -> dict:
    """The error of the motion task in contact: ``X - X_d`` (translational task axes) less its
    part along the force direction, whose axis the force controls. On a plane, or a curved
    surface with a fixed force direction, it is one direction; on a curved surface followed
    per step it turns with the local normal, and the world axes' errors then mix in the error
    along it (``position.<axis>.rms_error_contact_m`` of the UR5's ball: 1.5 mm on x where
    this is 0.34 mm).

    Args:
        X, X_d: Task positions and their desired values on the translational axes, shape
            ``(N, k)`` [m].
        direction: The force direction, shape ``(k,)`` (fixed) or ``(N, k)`` (per sample:
            the direction of the true contact force; a sample without force is not counted).
        contact_mask: Boolean ``(N,)``: the samples to count (the contact phases).

    Returns:
        ``position_motion_rms_error_contact_m`` and ``position_motion_max_error_contact_m``
        [m] (nan without a sample to count).
    """
    E = np.asarray(X, float) - np.asarray(X_d, float)
    mask = _check_1d("contact_mask", np.asarray(contact_mask, dtype=bool), E.shape[0])
    D = np.broadcast_to(np.asarray(direction, float), E.shape)
    norm = np.linalg.norm(D, axis=1)
    use = mask & (norm > 0.0)
    if not use.any():
        return {"position_motion_rms_error_contact_m": NAN,
                "position_motion_max_error_contact_m": NAN}
    n = D[use] / norm[use, None]
    motion = E[use] - n * np.sum(E[use] * n, axis=1)[:, None]
    size = np.linalg.norm(motion, axis=1)
    return {"position_motion_rms_error_contact_m": _rms(size),
            "position_motion_max_error_contact_m": float(np.max(size))}


def torque_metrics(t, tau, saturated=None) -> dict:
    """Joint-torque metrics: peaks, saturation and total variation (chattering).

    Args:
        t: Sample times, shape ``(N,)`` [s].
        tau: Commanded (applied) joint torques, shape ``(N, n_joints)`` [N m].
        saturated: Boolean, shape ``(N, n_joints)`` or ``(N,)``: true where a joint (any joint)
            hit its limit; ``None`` means never.

    Returns:
        ``torque_peak_nm`` (max ``|tau|`` over all samples and joints) [N m],
        ``torque_peak_per_joint_nm`` (list) [N m], ``saturated_fraction`` (fraction of samples
        with any joint saturated) [-], ``torque_total_variation_nm_per_s``
        (``sum_k sum_j |tau[k+1, j] - tau[k, j]|`` divided by ``t[-1] - t[0]``) [N m/s]; nan
        for an empty record (and the total variation for fewer than two samples).
    """
    t = _check_t(t)
    n = t.shape[0]
    tau = np.asarray(tau, dtype=float)
    if tau.ndim == 1:
        tau = tau[:, None]
    if tau.ndim != 2 or tau.shape[0] != n:
        raise ParameterError("tau", tau.shape, f"shape ({n}, n_joints)")
    if saturated is None:
        sat_any = np.zeros(n, bool)
    else:
        sat = np.asarray(saturated, dtype=bool)
        if sat.shape not in ((n,), tau.shape):
            raise ParameterError("saturated", sat.shape, f"shape ({n},) or {tau.shape}")
        sat_any = sat if sat.ndim == 1 else sat.any(axis=1)
    if n == 0:
        return {
            "torque_peak_nm": NAN,
            "torque_peak_per_joint_nm": [NAN] * tau.shape[1],
            "saturated_fraction": NAN,
            "torque_total_variation_nm_per_s": NAN,
        }
    peak_j = np.max(np.abs(tau), axis=0)
    duration = float(t[-1] - t[0])
    tv = float(np.sum(np.abs(np.diff(tau, axis=0)))) / duration if n >= 2 else NAN
    return {
        "torque_peak_nm": float(np.max(peak_j)),
        "torque_peak_per_joint_nm": [float(v) for v in peak_j],
        "saturated_fraction": float(np.mean(sat_any)),
        "torque_total_variation_nm_per_s": tv,
    }


def _episodes(flags: np.ndarray) -> tuple[int, int]:
    """``(number of runs of True, length of the longest run)`` of a 1-D boolean array."""
    if flags.size == 0 or not flags.any():
        return 0, 0
    padded = np.concatenate(([False], flags, [False]))
    edges = np.flatnonzero(np.diff(padded.astype(np.int8)))
    lengths = edges[1::2] - edges[::2]
    return int(lengths.size), int(lengths.max())


def actuator_metrics(t, tau_commanded, tau_applied, saturated, velocity,
                     velocity_limit) -> dict:
    """What the actuators were asked for and gave: torque peaks, saturation, velocity breaches.

    Each sample stands for one controller period (``t[1] - t[0]``).

    Args:
        t: Sample times, shape ``(N,)`` [s].
        tau_commanded: Torque the controller asked for, shape ``(N, n_joints)`` [N m].
        tau_applied: Torque after the limits, same shape [N m].
        saturated: True where a joint was clipped, same shape.
        velocity: Joint velocities, same shape [rad/s].
        velocity_limit: Per-joint velocity limits, shape ``(n_joints,)`` [rad/s] (inf: none).

    Returns:
        ``torque_commanded_peak_nm``, ``torque_applied_peak_nm`` [N m], ``saturated_time_s``
        [s] and ``saturated_time_pct`` [%] (time with any joint clipped),
        ``saturation_longest_episode_s`` [s], ``velocity_limit_breaches`` (number of episodes
        with a joint above its velocity limit), each with a ``_per_joint`` list beside it.
    """
    t = _check_t(t)
    n = t.shape[0]
    cmd = np.asarray(tau_commanded, float).reshape(n, -1)
    applied = np.asarray(tau_applied, float).reshape(n, -1)
    sat = np.asarray(saturated, bool).reshape(n, -1)
    v = np.asarray(velocity, float).reshape(n, -1)
    nj = cmd.shape[1]
    limit = np.broadcast_to(np.asarray(velocity_limit, float), (nj,))
    period = float(t[1] - t[0]) if n >= 2 else 0.0
    if n == 0:
        peak_cmd = peak_applied = np.full(nj, NAN)
    else:
        peak_cmd, peak_applied = np.max(np.abs(cmd), axis=0), np.max(np.abs(applied), axis=0)
    breach = np.abs(v) > limit
    sat_joint = [_episodes(sat[:, j]) for j in range(nj)]
    breach_joint = [_episodes(breach[:, j])[0] for j in range(nj)]
    sat_any = sat.any(axis=1)
    share = (lambda count: 100.0 * count / n) if n else (lambda count: NAN)
    return {
        "torque_commanded_peak_nm": float(np.max(peak_cmd)) if nj else NAN,
        "torque_commanded_peak_nm_per_joint": [float(x) for x in peak_cmd],
        "torque_applied_peak_nm": float(np.max(peak_applied)) if nj else NAN,
        "torque_applied_peak_nm_per_joint": [float(x) for x in peak_applied],
        "saturated_time_s": float(sat_any.sum()) * period,
        "saturated_time_s_per_joint": [float(sat[:, j].sum()) * period for j in range(nj)],
        "saturated_time_pct": share(float(sat_any.sum())),
        "saturated_time_pct_per_joint": [share(float(sat[:, j].sum())) for j in range(nj)],
        "saturation_longest_episode_s": _episodes(sat_any)[1] * period,
        "saturation_longest_episode_s_per_joint": [e[1] * period for e in sat_joint],
        "velocity_limit_breaches": int(sum(breach_joint)),
        "velocity_limit_breaches_per_joint": breach_joint,
    }
