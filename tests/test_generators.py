"""Reference generators with an ideal inner loop (the arm follows X_r exactly), 1-D along x."""

import numpy as np
import pytest

from vicontrol.environment import Duffing, LinearSpringDamper
from vicontrol.exceptions import StabilityError
from vicontrol.generators import (
    AVITG,
    PBAVITG,
    ConstantImpedanceGenerator,
    Impedance,
    routh_bound,
)
from vicontrol.generators.base import NormalMotion

LAM = 1e-3
X_E = 1.0
TUNED = Impedance(1.0, 40.0, 400.0)


def run_ideal(gen, env_model, x_e_true, f_d, T, x_d=lambda t: (1.2, 0.0, 0.0), x0=0.99,
              t_step=None, f_d2=None):
    """Drive ``gen`` with an ideal inner loop: the measured force is the true force at X_r."""
    gen.reset([x0], [0.0], [x_d(0.0)[0]], [x_d(0.0)[1]])
    x_r = x0
    out = []
    for k in range(int(round(T / LAM))):
        t = k * LAM
        fd = f_d2 if (t_step is not None and t >= t_step) else f_d
        f = env_model.force(max(x_r - x_e_true, 0.0), 0.0)
        p, v, a = x_d(t)
        ref = gen.step(t, np.array([p]), np.array([v]), np.array([a]), fd, f)
        x_r = float(ref.X[0])
        out.append((t, f, x_r, ref.in_contact, float(ref.Xdot[0]), float(ref.Xddot[0])))
    return np.array(out)


def eq26_response(m, b, k, alpha, lam, c0, t):
    """Solution of lam m c''' + lam b c'' + lam k (1 - alpha) c' + k alpha c = 0 (Eq. 26)."""
    A = np.array([[0, 1, 0], [0, 0, 1],
                  [-k * alpha / (lam * m), -k * (1 - alpha) / m, -b / m]])
    w, V = np.linalg.eig(A)
    coef = np.linalg.solve(V, c0)
    return np.real((V[0] * coef) @ np.exp(np.outer(w, t)))


def test_pbavitg_small_step_matches_eq26():
    """A small step of f_d on a linear wall: the force error follows the ODE of Eq. (26)."""
    k_env = 2000.0
    env = Duffing(k_env, 0.0)  # linear: the generator's model is exact
    gen = PBAVITG([1.0], X_E, LAM, Duffing(k_env, 0.0), contact=TUNED, alpha=0.02)
    f0, delta, t_step = 5.0, 0.05, 9.0
    out = run_ideal(gen, env, X_E, f0, 11.0, t_step=t_step, f_d2=f0 + delta)
    t, f = out[:, 0], out[:, 1]
    sel = t >= t_step
    tt = t[sel] - t_step
    c = f[sel] - (f0 + delta)
    assert abs(c[0] + delta) < 1e-3 * delta  # settled before the step
    m, b, kd = TUNED.m_d, TUNED.b_d, TUNED.k_d
    model = eq26_response(m, b, kd, 0.02, LAM, np.array([-delta, 0.0, kd * delta / m]), tt)
    err = np.max(np.abs(c - model))
    assert err < 0.05 * delta, f"max deviation {err / delta:.3%} of the step"
    assert abs(c[-1]) < 1e-3 * delta


@pytest.mark.parametrize("scale, xe_err", [(0.7, 0.0), (1.3, 0.0), (0.7, 0.003), (1.3, 0.003),
                                           (1.0, -0.003)])
def test_pbavitg_zero_steady_state_error_with_model_mismatch(scale, xe_err):
    gen_model = Duffing.from_paper(2.0)
    true = Duffing(gen_model.a1 * scale, gen_model.a2 * scale)
    gen = PBAVITG([1.0], X_E, LAM, gen_model, contact=TUNED, alpha=0.02)
    f_d = 5.0
    out = run_ideal(gen, true, X_E + xe_err, f_d, 8.0)
    assert out[-1, 3]  # in contact
    assert abs(out[-1, 1] - f_d) < 1e-3 * f_d


def test_pbavitg_paper_parameters_barely_damped():
    """The printed contact parameters (1, 1, 1, alpha = 0.0009) leave a slow oscillation."""
    gen = PBAVITG([1.0], X_E, LAM, Duffing.from_paper(2.0), alpha=0.0009)
    out = run_ideal(gen, Duffing.from_paper(2.0), X_E, 5.0, 30.0)
    f = out[:, 1]
    assert f.max() > 1.5 * 5.0  # overshoot above 50 %
    assert abs(f[-1] - 5.0) > 0.05 * 5.0  # not settled after 30 s


def test_pbavitg_switching_is_continuous():
    """Entering and leaving contact does not make X_r or X_r' jump.

    Leaving: the changes of X_r and X_r' over the switching period are those of the integrated
    velocity and acceleration. Entering: the contact law takes over the reference depth,
    velocity at the model surface: first an approach (the free impedance pulls the depth to
    where the force law may start), then the force law from the depth and velocity it takes
    over (f_r = f(D), f_r' = g x_r'), with Phi = 0.
    """
    gen = PBAVITG([1.0], X_E, LAM, Duffing.from_paper(2.0), contact=TUNED, alpha=0.02)

    def x_d(t):  # in and out of the wall
        return 1.0 + 0.3 * np.sin(2 * t), 0.6 * np.cos(2 * t), -1.2 * np.sin(2 * t)

    out = run_ideal(gen, Duffing.from_paper(2.0), X_E, 5.0, 4.0, x_d=x_d, x0=1.0)
    phase = out[:, 3].astype(bool)
    switches = np.where(np.diff(phase.astype(int)) != 0)[0]
    exits = [i for i in switches if phase[i] and not phase[i + 1]]
    entries = [i for i in switches if not phase[i] and phase[i + 1]]
    assert exits and entries
    for i in switches:
        vmax = max(abs(out[i, 4]), abs(out[i + 1, 4]))
        amax = max(abs(out[i, 5]), abs(out[i + 1, 5]))
        assert abs(out[i + 1, 2] - out[i, 2]) <= LAM * vmax + LAM**2 * amax + 1e-9
    for i in exits:
        amax = max(abs(out[i, 5]), abs(out[i + 1, 5]))
        assert abs(out[i + 1, 4] - out[i, 4]) <= LAM * amax * 1.01 + 1e-9
    # the entry map: from the reference to force space and back
    model, f_d = Duffing.from_paper(2.0), 5.0
    for x_r, xd_r, xdd_r in [(1.0004, 0.6, -0.3), (1.003, -0.2, 2.0), (1.02, 0.05, 0.0)]:
        gen._enter_contact(NormalMotion(x_r, xd_r, xdd_r), f_d, 0.0)
        assert gen._approach and X_E + gen._D == x_r and gen._Dd == xd_r
        gen._start_force_law(f_d, 0.0)
        D = model.depth_for_force(gen._f)
        assert X_E + D == pytest.approx(x_r, abs=1e-12)
        assert gen._fd / gen._g(D) == pytest.approx(xd_r, rel=1e-12)
        assert gen._phi == 0.0
    # the hand-over depth: where k_d (f_d - f(D)) = f_d g(D)
    D_h = gen._handover_depth(f_d)
    assert TUNED.k_d * (f_d - model.force(D_h)) == pytest.approx(f_d * gen._g(D_h), rel=1e-6)


def test_avitg_force_error_shrinks_on_linear_spring():
    k_env = 250.0
    env = LinearSpringDamper(k_env)
    gen = AVITG([1.0], X_E, LAM, contact=Impedance(1.0, 40.0, 0.0), sigma=0.02)
    out = run_ideal(gen, env, X_E, 5.0, 10.0)
    err = np.abs(out[:, 1] - 5.0)
    first = np.argmax(out[:, 3])
    assert err[first] > 4.0
    assert err[-1] < 1e-3 * 5.0
    # and it shrinks: the error envelope over the last seconds is far below the first second
    n = int(1.0 / LAM)
    assert err[-n:].max() < 0.01 * err[first:first + n].max()


def test_constant_generator_steady_state_follows_impedance():
    """Constant impedance: k_d (x_d - x_r) = f - f_d at rest, so the force error stays."""
    env = LinearSpringDamper(250.0)
    gen = ConstantImpedanceGenerator([1.0], X_E, LAM, contact=Impedance(1.0, 40.0, 400.0))
    out = run_ideal(gen, env, X_E, 5.0, 5.0)
    x_r, f = out[-1, 2], out[-1, 1]
    assert 400.0 * (1.2 - x_r) == pytest.approx(f - 5.0, rel=1e-3)


@pytest.mark.parametrize("cls, name", [(PBAVITG, "alpha"), (AVITG, "sigma")])
def test_routh_bound(cls, name):
    imp = Impedance(1.0, 1.0, 1.0)
    bound = routh_bound(imp.m_d, imp.b_d, LAM)
    assert bound == pytest.approx(LAM / (LAM + 1.0))
    extra = {"contact_model": Duffing.from_paper(2.0)} if cls is PBAVITG else {}
    cls([1.0], X_E, LAM, contact=imp, **{name: bound * 0.999}, **extra)
    with pytest.raises(StabilityError) as err:
        cls([1.0], X_E, LAM, contact=imp, **{name: bound * 1.001}, **extra)
    msg = str(err.value)
    assert f"{bound:.6g}" in msg and "m_d = 1" in msg and "b_d = 1" in msg and name in msg
    with pytest.raises(StabilityError):
        cls([1.0], X_E, LAM, contact=imp, **{name: 0.0}, **extra)
    gen = cls([1.0], X_E, LAM, contact=imp, **{name: bound * 2}, allow_unstable=True, **extra)
    assert gen.warnings and "allow_unstable" in gen.warnings[0]


def test_avitg_refuses_zero_contact_damping_its_adaptation_divides_by():
    """AVITG's Phi -= sigma Delta f / b_d: b_d = 0 is refused when built (it divided by zero
    at the first contact step in the Python loop and gave NaN in the core)."""
    import vicontrol as vc
    from vicontrol.exceptions import ConfigError, ParameterError
    from vicontrol.generators.avitg import AVITG
    from vicontrol.generators.base import Impedance

    from .helpers import PAPER

    with pytest.raises(ParameterError, match=r"contact\.b_d.*b_d > 0.*divides by it"):
        AVITG([1.0], X_E, LAM, contact=Impedance(1.0, 0.0, 0.0), allow_unstable=True)
    scenario = vc.load_scenario(PAPER / "example1_avitg.yaml")
    with pytest.raises(ConfigError, match=r"generator\.contact\.b_d"):
        scenario.with_overrides({"generator.contact.b_d": 0.0,
                                 "generator.allow_unstable": True}).build()
