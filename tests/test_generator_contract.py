"""The contract every reference generator of the registry keeps, 1-D along the force direction.

Each generator of ``vicontrol.generators.GENERATORS`` is built from its own schema and driven
through a contact entry and a contact exit with an ideal inner loop (the arm is at ``X_r``, the
measured force is the wall's force at ``X_r``), at several approach speeds, on a soft Duffing wall
(the paper's, stiffness 8 N/m at the surface) and on two linear walls. No test here draws random
numbers.
"""

from __future__ import annotations

import math
from types import SimpleNamespace

import numpy as np
import pytest

from vicontrol.environment import Duffing
from vicontrol.exceptions import StabilityError
from vicontrol.generators import GENERATORS, Impedance, routh_bound

LAM = 1e-3
X_E = 1.0
IMPEDANCES = {"paper": Impedance(1.0, 1.0, 1.0), "tuned": Impedance(1.0, 60.0, 900.0)}
WALLS = {"duffing_paper": Duffing.from_paper(2.0), "linear_250": Duffing(250.0, 0.0),
         "linear_5000": Duffing(5000.0, 0.0)}
SPEEDS = (0.05, 0.5, 2.0)
#: time before the desired path crosses the surface, and the length of the contact phase [s]
T_BEFORE, T_CONTACT = 0.05, 1.0


def integral_gain_key(cls) -> str | None:
    """The schema key of a generator's force-error integrator gain (Eq. 27), if it has one."""
    keys = [k for k in ("alpha", "sigma") if k in cls.SCHEMA.fields]
    return keys[0] if keys else None


def build(name: str, wall: Duffing, imp: Impedance, gain_factor: float = 0.5):
    """A generator from its schema, with ``imp`` in contact and its integral gain at
    ``gain_factor`` times the Routh bound."""
    cls = GENERATORS[name]
    contact_keys = cls.SCHEMA.fields["contact"].fields
    section = {"contact": {k: getattr(imp, k) for k in contact_keys}}
    key = integral_gain_key(cls)
    if key is not None:
        section[key] = gain_factor * routh_bound(imp.m_d, imp.b_d, LAM)
    cfg = cls.SCHEMA.validate(section)
    context = SimpleNamespace(force_direction=np.array([1.0]), period=LAM,
                              environment=SimpleNamespace(model=wall),
                              surface_offset=lambda c: X_E + c["surface_error"])
    return cls.from_config(cfg, context)


def desired(speed: float):
    """``x_d(t) = x_e + A sin(w (t - T_BEFORE))``, crossing the surface at ``speed`` at
    ``T_BEFORE`` and coming back after ``T_CONTACT``; returns ``x_d`` and its derivative
    bounds ``max |x_d''|, max |x_d'''|``."""
    w = math.pi / T_CONTACT
    amp = speed / w

    def x_d(t):
        p = w * (t - T_BEFORE)
        return (X_E + amp * math.sin(p), amp * w * math.cos(p), -amp * w * w * math.sin(p))

    return x_d, amp * w * w, amp * w**3


def drive(gen, wall: Duffing, x_d, f_d: float, T: float, saturated=lambda k: False):
    """Ideal inner loop; rows ``t, x_d, xd_d, x_r, xd_r, xdd_r, f, phase, phi, b_d, k_d``
    (the last two: the impedance in use)."""
    p0, v0, _ = x_d(0.0)
    gen.reset([p0], [v0], [p0], [v0])
    x_r, rows = p0, []
    for k in range(int(round(T / LAM))):
        t = k * LAM
        f = wall.force(max(x_r - X_E, 0.0), 0.0)
        p, v, a = x_d(t)
        ref = gen.step(t, np.array([p]), np.array([v]), np.array([a]), f_d, f,
                       actuator_saturated=saturated(k))
        x_r = float(ref.X[0])
        rows.append((t, p, v, x_r, float(ref.Xdot[0]), float(ref.Xddot[0]), f,
                     float(ref.in_contact), ref.info.get("phi", math.nan),
                     ref.info["b_d"], ref.info["k_d"]))
    return np.array(rows)


def impedance_bounds(gen):
    """``m_min, b_max, k_max`` over the generator's free and contact impedances."""
    imps = [gen.free, gen.contact]
    return (min(i.m_d for i in imps), max(i.b_d for i in imps), max(i.k_d for i in imps))


def model_acceleration_bound(gen, f_d: float, f: float, speed: float, n_steps: int) -> float:
    """What mapping a force law through the generator's own contact model adds to the
    reference acceleration ``n_steps`` after the switch [m/s^2] (0 without a model).

    ``x_r'' = (f_r'' - g' x_r'^2) / g`` with ``g >= a_1``: each step of ``Phi`` changes
    ``f_r''`` by at most ``k_d alpha (f_d + f) / m_d``, and the curvature term is at most
    ``max_D (g' / g) x_r'^2 = sqrt(3 a_2 / a_1) x_r'^2`` (taken twice: the state taken over and
    the state after the step).
    """
    model = getattr(gen, "model", None)
    if model is None:
        return 0.0
    imp = gen.contact
    integrator = n_steps * imp.k_d * gen.alpha * (f_d + f) / (imp.m_d * model.a1)
    return integrator + 2.0 * math.sqrt(3.0 * model.a2 / model.a1) * speed**2


@pytest.mark.parametrize("f_d", [5.0, 50.0])
@pytest.mark.parametrize("imp_name", sorted(IMPEDANCES))
@pytest.mark.parametrize("wall_name", sorted(WALLS))
@pytest.mark.parametrize("speed", SPEEDS)
@pytest.mark.parametrize("name", sorted(GENERATORS))
def test_no_jump_at_contact_entry_and_exit(name, speed, wall_name, imp_name, f_d):
    """``X_r`` and ``X_r'`` are continuous through entry and exit; ``X_r''`` is the backward
    difference of ``X_r'``.

    Derivation of the bounds. Every law integrates, along ``d``, ``v_{k+1} = v_k + lambda
    a_{k+1}``, ``x_{k+1} = x_k + lambda v_{k+1}`` (semi-implicit Euler); a law written in the
    error ``e = x_d - x_r`` does so in ``e`` and samples ``x_d``, which adds at most
    ``lambda^2 J / 2`` to the velocity step and ``lambda^2 A_d / 2`` to the position step
    (``A_d = max |x_d''|``, ``J = max |x_d'''|``, Taylor). PBAVITG integrates in force space
    and maps back, which adds ``lambda^2 |a|`` to the position step. So, with ``C`` a bound
    of ``|a|`` over the steps around the switch,

        |x_r''(k) - (x_r'(k) - x_r'(k-1)) / lambda| <= lambda J / 2,
        |dX_r'| <= lambda C + lambda^2 J / 2,
        |dX_r| <= lambda |X_r'(k)| + lambda^2 (2 C + A_d / 2 + J lambda / 2).

    Continuity means that ``C`` is what the laws can do from the state they take over,
    whatever the step size: ``C = A_d + |x_r''(k)| + (f_d + f + b_max V + k_max P) / m_min
    + C_model``, the impedance ``m E'' + b E' + k E = Delta f`` with ``|Delta f| <= f_d + f``
    over both impedances of the generator, ``V = max(|E'|, |X_r'|)`` (AVITG damps the
    reference velocity itself), ``P = max(|E|, D(f_d))`` (PBAVITG's approach pulls the depth
    towards at most the depth of ``f_d``), and ``C_model`` (:func:`model_acceleration_bound`)
    what the generator's contact model adds. The steps checked are the phase switch and the
    two after it, and the same at every change of the impedance in use (PBAVITG starts its
    approach when the reference reaches its model surface, and its force law later).
    PBAVITG with ``Phi`` started at 0 broke this: it put ``k_d f_d / m_d`` into ``f_r''``,
    5600 m/s^2 in ``x_r''`` for the tuned set at 50 N at the surface of the paper's wall.
    """
    gen = build(name, WALLS[wall_name], IMPEDANCES[imp_name])
    x_d, acc_d, jerk_d = desired(speed)
    out = drive(gen, WALLS[wall_name], x_d, f_d, T_BEFORE + T_CONTACT + 0.1)
    _, p_d, v_d, x_r, v_r, a_r, f, phase, _, b_used, k_used = out.T
    phase_switches = np.flatnonzero(np.diff(phase) != 0)
    kinds = [("entry" if phase[i + 1] else "exit") for i in phase_switches]
    assert kinds == ["entry", "exit"], kinds
    law = np.stack([phase, b_used, k_used], axis=1)
    switches = np.flatnonzero(np.any(np.diff(law, axis=0) != 0, axis=1))  # and hand-overs
    m_min, b_max, k_max = impedance_bounds(gen)
    depth_fd = WALLS[wall_name].depth_for_force(f_d)
    tol = 1e-9
    for k in switches:  # k: last step before the switch
        for j in range(k, k + 3):
            e, ed = p_d[j] - x_r[j], v_d[j] - v_r[j]
            c_acc = (acc_d + abs(a_r[k])
                     + (f_d + f[j + 1] + b_max * max(abs(ed), abs(v_r[j]))
                        + k_max * max(abs(e), depth_fd)) / m_min
                     + model_acceleration_bound(gen, f_d, f[j + 1], abs(v_r[j]), j + 1 - k))
            a_s = abs(a_r[j + 1])
            assert a_s <= c_acc, f"step {j}: acceleration {a_s:.4g} above {c_acc:.4g}"
            dv = abs(v_r[j + 1] - v_r[j])
            assert dv <= LAM * c_acc + LAM**2 * jerk_d / 2 + tol, f"velocity jump {dv:.4g}"
            dx = abs(x_r[j + 1] - x_r[j])
            assert dx <= (LAM * abs(v_r[j])
                          + LAM**2 * (2 * c_acc + acc_d / 2 + LAM * jerk_d / 2) + tol)
    backward = np.diff(v_r) / LAM
    mismatch = np.max(np.abs(a_r[1:] - backward))
    assert mismatch <= LAM * jerk_d / 2 * 1.01 + 1e-9 * (1 + np.max(np.abs(a_r)))


def _routh_generators():
    return sorted(n for n, cls in GENERATORS.items() if integral_gain_key(cls))


@pytest.mark.parametrize("imp_name", sorted(IMPEDANCES))
@pytest.mark.parametrize("name", _routh_generators())
def test_routh_check_refuses_above_and_accepts_below(name, imp_name):
    """Eq. (27): ``0 < gain < lambda b_d / (lambda b_d + m_d)``."""
    wall, imp = WALLS["duffing_paper"], IMPEDANCES[imp_name]
    with pytest.raises(StabilityError):
        build(name, wall, imp, gain_factor=1.01)
    gen = build(name, wall, imp, gain_factor=0.99)
    assert gen.warnings == []


def _integrating_generators():
    return sorted(n for n, cls in GENERATORS.items() if "phi" in cls.info_keys)


@pytest.mark.parametrize("name", _integrating_generators())
def test_phi_holds_while_the_actuator_saturates(name):
    """With ``actuator_saturated=True`` for N steps in contact, ``Phi`` does not change; it
    integrates again afterwards."""
    wall, first, n_hold = WALLS["duffing_paper"], 150, 200
    gen = build(name, wall, IMPEDANCES["tuned"])
    x_d, _, _ = desired(0.5)
    out = drive(gen, wall, x_d, 50.0, 0.5,
                saturated=lambda k: first <= k < first + n_hold)
    phase, phi = out[:, 7], out[:, 8]
    assert phase[first - 1] == 1.0  # in contact before the hold
    held = phi[first - 1:first + n_hold]
    assert np.all(held == held[0])
    assert np.any(phi[first + n_hold:] != held[0])
    assert np.any(np.diff(phi[first - 50:first]) != 0)  # it was integrating before
