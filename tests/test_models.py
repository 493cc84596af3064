"""dynlib.models: the systems of section 3.2 against Newton's laws and hand derivations."""

import numpy as np
import pytest
import sympy as sp

from dynlib import animate, lagrange, models, numeric_models
from dynlib.lagrange import t

m, l, g, tau = sp.symbols("m l g tau")
m1, m2, d1, d2, tau1, tau2 = sp.symbols("m1 m2 d1 d2 tau1 tau2")
M0, M1, k, c, F = sp.symbols("M0 M1 k c F")


def _zero(expr):
    """Zero for every value of the symbols: with sin and cos as exponentials and multiplied out,
    a trigonometric polynomial is zero exactly when it expands to 0 (exact, and cheaper than
    ``simplify``); anything else still gets ``simplify``."""
    return sp.expand(sp.sympify(expr).rewrite(sp.exp)) == 0 or sp.simplify(sp.expand(expr)) == 0


def _moment_z(r, f):
    """z component of r x f for planar vectors."""
    return r[0] * f[1] - r[1] * f[0]


@pytest.fixture(scope="module")
def arm():
    return models.two_link_arm()


def test_pendulum_against_newton():
    result = models.simple_pendulum()
    (theta,) = result.q
    r = sp.Matrix([l * sp.sin(theta), -l * sp.cos(theta)])
    a = r.diff(t, 2)
    # Newton along the tangent e_theta: rod tension has no component there, gravity
    # gives -m g sin(theta), the pivot torque acts as a tangential force tau / l.
    e_theta = sp.Matrix([sp.cos(theta), sp.sin(theta)])
    newton_tau = l * (m * (a.T * e_theta)[0] + m * g * sp.sin(theta))
    assert _zero(result.lhs[0] - newton_tau)
    assert result.Q[0] == tau


def test_pendulum_matches_chapter_print():
    result = models.simple_pendulum()
    (theta,) = result.q
    thd = theta.diff(t)
    assert _zero(result.K - m * l**2 * thd**2 / 2)
    assert _zero(result.P + m * g * l * sp.cos(theta))
    assert _zero(result.ddt_dL_dqd[0] - m * l**2 * theta.diff(t, 2))
    assert _zero(result.dL_dq[0] + m * g * l * sp.sin(theta))


def test_two_link_against_newton(arm):
    th1, th2 = arm.q
    gravity = sp.Matrix([0, -g])
    r1 = sp.Matrix([d1 * sp.sin(th1), -d1 * sp.cos(th1)])
    r2 = r1 + sp.Matrix([d2 * sp.sin(th1 + th2), -d2 * sp.cos(th1 + th2)])
    # Each massless link passes on force and moment; a joint's torque balances the
    # moment, about that joint, of m a - m g of every point mass beyond it.
    need1 = m1 * r1.diff(t, 2) - m1 * gravity
    need2 = m2 * r2.diff(t, 2) - m2 * gravity
    newton_tau1 = _moment_z(r1, need1) + _moment_z(r2, need2)
    newton_tau2 = _moment_z(r2 - r1, need2)
    assert _zero(arm.lhs[0] - newton_tau1)
    assert _zero(arm.lhs[1] - newton_tau2)
    assert list(arm.Q) == [tau1, tau2]


def test_two_link_energies_match_chapter_print(arm):
    th1, th2 = arm.q
    w1, w2 = th1.diff(t), th2.diff(t)
    K_printed = (
        (m1 + m2) * d1**2 * w1**2 / 2 + m2 * d2**2 * (w1 + w2) ** 2 / 2 + m2 * d1 * d2 * sp.cos(th2) * (w1**2 + w1 * w2)
    )
    P_printed = -(m1 + m2) * g * d1 * sp.cos(th1) - m2 * g * d2 * sp.cos(th1 + th2)
    assert _zero(arm.K - K_printed)
    assert _zero(arm.P - P_printed)


def test_two_link_coefficients_by_hand(arm):
    th1, th2 = arm.q
    s2, c2 = sp.sin(th2), sp.cos(th2)
    D = lagrange.chapter_coefficients(lagrange.manipulator_form(arm))
    expected = {
        "D11": (m1 + m2) * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * c2,
        "D12": m2 * (d2**2 + d1 * d2 * c2),
        "D21": m2 * (d2**2 + d1 * d2 * c2),
        "D22": m2 * d2**2,
        "D111": 0,
        "D122": -m2 * d1 * d2 * s2,
        "D211": m2 * d1 * d2 * s2,
        "D222": 0,
        "D112": -m2 * d1 * d2 * s2,
        "D121": -m2 * d1 * d2 * s2,
        "D212": 0,
        "D221": 0,
        "D1": (m1 + m2) * g * d1 * sp.sin(th1) + m2 * g * d2 * sp.sin(th1 + th2),
        "D2": m2 * g * d2 * sp.sin(th1 + th2),
    }
    assert set(D) == set(expected)
    for name, value in expected.items():
        assert _zero(D[name] - value), name


def test_two_link_mdot_minus_2c_skew(arm):
    form = lagrange.manipulator_form(arm)
    N = form.mass_matrix.diff(t) - 2 * form.coriolis_matrix
    assert all(_zero(e) for e in N + N.T)


def test_spring_mass_fixed_support_by_hand():
    result = models.spring_mass_damper()
    (x1,) = result.q
    expected = M1 * x1.diff(t, 2) + c * x1.diff(t) + k * x1 - M1 * g - F
    assert _zero(result.lhs[0] - result.Q[0] - expected)
    Mm, C, K, f = lagrange.linear_form(result)
    assert (Mm, C, K, f) == (sp.Matrix([[M1]]), sp.Matrix([[c]]), sp.Matrix([[k]]), sp.Matrix([F + M1 * g]))


def test_spring_mass_free_support_by_hand():
    result = models.spring_mass_damper(free_support=True)
    x1, x0 = result.q
    rel, reld = x1 - x0, x1.diff(t) - x0.diff(t)
    # forces on each mass, down positive: spring/damper pull them together, F pushes apart
    eq1 = M1 * x1.diff(t, 2) - (-k * rel - c * reld + M1 * g + F)
    eq0 = M0 * x0.diff(t, 2) - (k * rel + c * reld + M0 * g - F)
    assert _zero(result.lhs[0] - result.Q[0] - eq1)
    assert _zero(result.lhs[1] - result.Q[1] - eq0)
    Mm, C, K, f = lagrange.linear_form(result)
    assert Mm == sp.diag(M1, M0)
    assert C == sp.Matrix([[c, -c], [-c, c]])
    assert K == sp.Matrix([[k, -k], [-k, k]])
    assert f == sp.Matrix([F + M1 * g, -F + M0 * g])


def test_positions_agree_with_the_drawing_convention():
    """The model's kinematics and dynlib.animate's drawings must put the masses in the same place."""
    s1, s2 = sp.symbols("s1 s2")
    elbow, tip = models.two_link_positions(s1, s2, 0.8, 0.5)
    for angles in ([0.4, -1.1], [2.5, 0.3]):
        drawn = animate.arm_points(angles, [0.8, 0.5])
        values = dict(zip((s1, s2), angles))
        assert np.allclose(drawn[1], np.array(elbow.subs(values), dtype=float).ravel())
        assert np.allclose(drawn[2], np.array(tip.subs(values), dtype=float).ravel())
        bob = models.pendulum_position(s1, 0.8).subs(values)
        assert np.allclose(animate.arm_points(angles[:1], [0.8])[1], np.array(bob, dtype=float).ravel())


def test_pendulum_period_against_series_and_known_value():
    # T / T0 = 1 + a^2/16 + 11 a^4/3072 + O(a^6), the classical series
    a = 0.2
    series = 1 + a**2 / 16 + 11 * a**4 / 3072
    small = 2 * np.pi * np.sqrt(0.5 / 9.81)
    assert models.pendulum_period(a, 0.5, 9.81) / small == pytest.approx(series, rel=1e-6)
    # released horizontally: T = 4 K(1/2) sqrt(l/g), K(1/2) = 1.8540746773013719 (tables)
    assert models.pendulum_period(np.pi / 2, 1.0, 1.0) == pytest.approx(4 * 1.8540746773013719, rel=1e-14)


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(amplitude=np.pi), r"amplitude: expected finite angles with \|amplitude\| < pi"),
        (dict(l=0.0), r"l: expected a finite number > 0, got 0.0"),
        (dict(g=-9.81), r"g: expected a finite number > 0"),
    ],
)
def test_pendulum_period_bad_input(kwargs, message):
    args = dict(amplitude=1.0, l=1.0, g=9.81) | kwargs
    with pytest.raises(ValueError, match=message):
        models.pendulum_period(**args)


def test_two_link_mass_matrix_positive_definite_with_hand_determinant(arm):
    params = {"m1": 1.3, "m2": 0.7, "d1": 0.9, "d2": 0.6, "g": 9.81}
    model = numeric_models.numeric_model(arm, params)
    q = np.random.default_rng(7).uniform(-np.pi, np.pi, size=(40, 2))
    M = model.mass_matrix(q)
    assert np.allclose(M, np.swapaxes(M, 1, 2))
    assert np.all(np.linalg.eigvalsh(M) > 0)
    # by hand: det M = m1 m2 d1^2 d2^2 + m2^2 d1^2 d2^2 sin^2(theta2)
    p = params
    det = p["d1"] ** 2 * p["d2"] ** 2 * p["m2"] * (p["m1"] + p["m2"] * np.sin(q[:, 1]) ** 2)
    assert np.allclose(np.linalg.det(M), det, rtol=1e-12)


def test_point_kinetic_energy_in_polar_coordinates():
    # a point at radius r(t), angle phi(t): K = m (rd^2 + r^2 phid^2) / 2, the textbook polar form
    r, phi = lagrange.coordinates("r phi")
    K = models.point_kinetic_energy(m, r * sp.cos(phi), r * sp.sin(phi))
    assert _zero(K - m * (r.diff(t) ** 2 + r**2 * phi.diff(t) ** 2) / 2)
    assert not K.has(sp.sin, sp.cos)  # cos^2 + sin^2 collapsed
