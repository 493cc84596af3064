"""dynlib.lagrange: hand-derived small systems, the matrix and coefficient forms, numeric models."""

import numpy as np
import pytest
import sympy as sp

from dynlib import lagrange, numeric_models
from dynlib.lagrange import coordinates, t


def _zero(expr):
    return sp.simplify(sp.expand(expr)) == 0


@pytest.fixture(scope="module")
def cart_pendulum():
    """A cart x with a pendulum theta hanging from it: M(q) not constant, coupled."""
    x, theta = coordinates("x theta")
    mc, m, l, g = sp.symbols("mc m l g")
    px, py = x + l * sp.sin(theta), -l * sp.cos(theta)
    K = mc * x.diff(t) ** 2 / 2 + m * (px.diff(t) ** 2 + py.diff(t) ** 2) / 2
    return lagrange.lagrange_equations(K, m * g * py, [x, theta], forces=sp.symbols("f tau"))


def test_spring_with_damper_matches_hand_equation():
    (x,) = coordinates("x")
    m, c, k, F = sp.symbols("m c k F")
    xd = x.diff(t)
    r = lagrange.lagrange_equations(m * xd**2 / 2, k * x**2 / 2, x, dissipation=c * xd**2 / 2, W=F * x)
    assert _zero(r.lhs[0] - (m * x.diff(t, 2) + c * xd + k * x))
    assert r.Q[0] == F
    assert r.L == m * xd**2 / 2 - k * x**2 / 2
    assert r.dL_dqd[0] == m * xd
    assert r.ddt_dL_dqd[0] == m * x.diff(t, 2)
    assert r.dL_dq[0] == -k * x
    assert r.ddissipation_dqd[0] == c * xd


def test_chapter_terms_add_up_to_lhs(cart_pendulum):
    r = cart_pendulum
    chapter = r.ddt_dL_dqd - r.dK_dq + r.ddissipation_dqd + r.dP_dq
    assert all(_zero(e) for e in chapter - r.lhs)


def test_cart_pendulum_mass_matrix_by_hand(cart_pendulum):
    x, theta = cart_pendulum.q
    mc, m, l = sp.symbols("mc m l")
    expected = sp.Matrix([[mc + m, m * l * sp.cos(theta)], [m * l * sp.cos(theta), m * l**2]])
    form = lagrange.manipulator_form(cart_pendulum)
    assert all(_zero(e) for e in form.mass_matrix - expected)
    # the only velocity term: -m l sin(theta) thetad^2 in the cart's equation
    assert all(
        _zero(e)
        for e in form.coriolis_matrix * sp.Matrix(form.qd) - sp.Matrix([-m * l * sp.sin(theta) * theta.diff(t) ** 2, 0])
    )


def test_coefficient_form_reassembles_the_equations(cart_pendulum):
    form = lagrange.manipulator_form(cart_pendulum)
    D = lagrange.chapter_coefficients(form)
    qd, qdd, n = form.qd, form.qdd, 2
    for i in range(n):
        rebuilt = sum(D[f"D{i + 1}{j + 1}"] * qdd[j] for j in range(n))
        rebuilt += sum(D[f"D{i + 1}{j + 1}{k + 1}"] * qd[j] * qd[k] for j in range(n) for k in range(n))
        rebuilt += D[f"D{i + 1}"]
        assert _zero(rebuilt - cart_pendulum.lhs[i])
        for j in range(n):
            for k in range(n):
                assert D[f"D{i + 1}{j + 1}{k + 1}"] == D[f"D{i + 1}{k + 1}{j + 1}"]


def test_mdot_minus_2c_is_skew_symmetric(cart_pendulum):
    form = lagrange.manipulator_form(cart_pendulum)
    N = form.mass_matrix.diff(t) - 2 * form.coriolis_matrix
    assert all(_zero(e) for e in N + N.T)


def test_linear_form_of_two_springs_in_series():
    x1, x2 = coordinates("x1 x2")
    m1, m2, k1, k2, F = sp.symbols("m1 m2 k1 k2 F")
    K = (m1 * x1.diff(t) ** 2 + m2 * x2.diff(t) ** 2) / 2
    P = (k1 * x1**2 + k2 * (x2 - x1) ** 2) / 2
    M, C, Kmat, f = lagrange.linear_form(lagrange.lagrange_equations(K, P, [x1, x2], W=F * x2))
    assert M == sp.diag(m1, m2)
    assert C == sp.zeros(2, 2)
    assert Kmat == sp.Matrix([[k1 + k2, -k2], [-k2, k2]])
    assert f == sp.Matrix([0, F])


def test_numeric_model_matches_symbolic(cart_pendulum):
    values = {"mc": 2.0, "m": 0.7, "l": 0.9, "g": 9.81}
    model = numeric_models.numeric_model(cart_pendulum, values)
    form = lagrange.manipulator_form(cart_pendulum)
    rng = np.random.default_rng(3)
    q, qd, qdd = rng.normal(size=(3, 5, 2))
    tau = model.inverse_dynamics(q, qd, qdd)
    subs = {sp.Symbol(k): v for k, v in values.items()}
    for s in range(5):
        state = {**dict(zip(form.qdd, qdd[s])), **dict(zip(form.qd, qd[s])), **dict(zip(form.q, q[s]))}
        expected = cart_pendulum.lhs.xreplace(state).xreplace(subs)
        assert np.allclose(tau[s], np.array(expected, dtype=float).ravel(), rtol=1e-12)
        assert np.allclose(model.forward_dynamics(q[s], qd[s], tau[s]), qdd[s], rtol=1e-10)
    assert np.allclose(model.forward_dynamics(q, qd, tau), qdd, rtol=1e-10)


def test_numeric_mass_matrix_symmetric_positive_definite(cart_pendulum):
    model = numeric_models.numeric_model(cart_pendulum, {"mc": 2.0, "m": 0.7, "l": 0.9, "g": 9.81})
    q = np.random.default_rng(4).uniform(-np.pi, np.pi, size=(50, 2))
    M = model.mass_matrix(q)
    assert M.shape == (50, 2, 2)
    assert np.allclose(M, np.swapaxes(M, 1, 2))
    assert np.all(np.linalg.eigvalsh(M) > 0)


def test_numeric_energy_is_kinetic_plus_potential(cart_pendulum):
    model = numeric_models.numeric_model(cart_pendulum, {"mc": 2.0, "m": 0.7, "l": 0.9, "g": 9.81})
    q, qd = np.array([0.3, 0.4]), np.array([1.0, -2.0])
    # by hand: cart speed 1, bob velocity (xd + l cos(th) thd, l sin(th) thd)
    bob = np.array([1.0 + 0.9 * np.cos(0.4) * -2.0, 0.9 * np.sin(0.4) * -2.0])
    expected = 0.5 * 2.0 * 1.0 + 0.5 * 0.7 * bob @ bob - 0.7 * 9.81 * 0.9 * np.cos(0.4)
    assert model.energy(q, qd) == pytest.approx(expected, rel=1e-12)


@pytest.mark.parametrize(
    "bad, message",
    [
        (sp.Symbol("x"), r"q\[0\] = x: a generalized coordinate must be an undefined function of time"),
        (sp.Function("x")(t, sp.Symbol("s")), r"q\[0\] = x\(t, s\)"),
        (sp.sin(t), r"q\[0\] = sin\(t\)"),
    ],
)
def test_coordinate_not_a_function_of_time(bad, message):
    with pytest.raises(ValueError, match=message):
        lagrange.lagrange_equations(sp.Integer(0), sp.Integer(0), [bad])


def test_bad_force_inputs():
    x, y = coordinates("x y")
    with pytest.raises(ValueError, match="forces: expected 2 generalized forces"):
        lagrange.lagrange_equations(x.diff(t) ** 2, 0, [x, y], forces=[1])
    with pytest.raises(ValueError, match="either as virtual work W or as forces"):
        lagrange.lagrange_equations(x.diff(t) ** 2, 0, [x], W=x, forces=[1])
    with pytest.raises(ValueError, match="P: the potential energy must not depend on velocities"):
        lagrange.lagrange_equations(0, x.diff(t) * x, [x])
    with pytest.raises(ValueError, match="q: coordinates must be distinct"):
        lagrange.lagrange_equations(0, 0, [x, x])


def test_nonlinear_system_has_no_linear_form(cart_pendulum):
    with pytest.raises(ValueError, match=r"equation of x\(t\) is not linear in theta\(t\)"):
        lagrange.linear_form(cart_pendulum)


def test_velocity_linear_kinetic_energy_is_rejected():
    (x,) = coordinates("x")
    with pytest.raises(ValueError, match="kinetic energy must be quadratic in the velocities"):
        lagrange.manipulator_form(lagrange.lagrange_equations(x.diff(t) ** 2 / 2 + x * x.diff(t) ** 3, 0, [x]))


def test_numeric_model_parameter_errors(cart_pendulum):
    with pytest.raises(ValueError, match=r"no value for the parameter\(s\) \['g', 'l'\]"):
        numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1})
    with pytest.raises(ValueError, match="'L' is not a parameter of the model"):
        numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1, "l": 1, "g": 1, "L": 2})
    with pytest.raises(ValueError, match="params: g: expected a finite number, got nan"):
        numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1, "l": 1, "g": float("nan")})


def test_time_dependent_model_is_rejected():
    (x,) = coordinates("x")
    r = lagrange.lagrange_equations(x.diff(t) ** 2 / 2, sp.cos(t) * x**2, [x])
    with pytest.raises(ValueError, match="depends explicitly on time"):
        numeric_models.numeric_model(r, {})


def test_numeric_model_shape_errors(cart_pendulum):
    model = numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1, "l": 1, "g": 1})
    with pytest.raises(ValueError, match=r"q: expected shape \(2,\) or \(N, 2\), the same for q, got \(3,\)"):
        model.mass_matrix([0.0, 0.0, 0.0])
    with pytest.raises(
        ValueError, match=r"qd: expected shape \(2,\) or \(N, 2\), the same for q, qd, qdd, got \(4, 2\)"
    ):
        model.inverse_dynamics(np.zeros((5, 2)), np.zeros((4, 2)), np.zeros((5, 2)))
    with pytest.raises(ValueError, match=r"q, qd, tau: expected 2 values each, got 2, 2, 1"):
        model.forward_dynamics(np.zeros(2), np.zeros(2), np.zeros(1))


CART_VALUES = {"mc": 2.0, "m": 0.7, "l": 0.9, "g": 9.81}


@pytest.mark.parametrize("free", [("l",), ("m", "g"), ("g", "mc", "l", "m")])
def test_free_parameters_give_the_model_built_with_those_values(cart_pendulum, free):
    rng = np.random.default_rng(11)
    fixed = {name: v for name, v in CART_VALUES.items() if name not in free}
    open_model = numeric_models.numeric_model(cart_pendulum, fixed, free=free)
    for _ in range(3):
        values = {name: rng.uniform(0.5, 3.0) for name in free}
        bound = open_model.with_parameters(**values)
        substituted = numeric_models.numeric_model(cart_pendulum, {**fixed, **values})
        q, qd, qdd = rng.normal(size=(3, 6, 2))
        tau = substituted.inverse_dynamics(q, qd, qdd)
        for method, args in [
            ("mass_matrix", (q,)),
            ("coriolis_matrix", (q, qd)),
            ("gravity_terms", (q,)),
            ("velocity_terms", (q, qd)),
            ("bias", (q, qd)),
            ("inverse_dynamics", (q, qd, qdd)),
            ("forward_dynamics", (q, qd, tau)),
            ("energy", (q, qd)),
        ]:
            expected = getattr(substituted, method)(*args)
            assert np.allclose(getattr(bound, method)(*args), expected, rtol=1e-12, atol=1e-12), method
            one = tuple(a[0] for a in args)
            assert np.allclose(
                getattr(bound, method)(*one), getattr(substituted, method)(*one), rtol=1e-12, atol=1e-12
            ), method
        assert bound.parameters == substituted.parameters


def test_free_length_mass_matrix_by_hand(cart_pendulum):
    model = numeric_models.numeric_model(cart_pendulum, {"mc": 2.0, "m": 0.5, "g": 9.81}, free="l")
    theta = 0.6
    for l in (0.3, 1.7):
        expected = [[2.5, 0.5 * l * np.cos(theta)], [0.5 * l * np.cos(theta), 0.5 * l**2]]
        assert np.allclose(model.with_parameters(l=l).mass_matrix([0.0, theta]), expected, rtol=1e-14)


def test_binding_values_leaves_the_free_model_unchanged(cart_pendulum):
    model = numeric_models.numeric_model(cart_pendulum, {"mc": 2.0, "m": 0.7, "g": 9.81}, free=["l"])
    short, long = model.with_parameters(l=0.5), model.with_parameters(l=2.0)
    q = [0.0, 0.3]
    assert short.mass_matrix(q)[1, 1] == pytest.approx(0.7 * 0.25)
    assert long.mass_matrix(q)[1, 1] == pytest.approx(0.7 * 4.0)
    assert model.free == ("l",) and sp.Symbol("l") not in model.parameters
    assert long.with_parameters(l=0.5).mass_matrix(q) == pytest.approx(short.mass_matrix(q))
    with pytest.raises(
        ValueError,
        match=r"model: the free parameters \['l'\] have no values; use "
        r"model.with_parameters\(l=...\)",
    ):
        model.mass_matrix(q)
    with pytest.raises(ValueError, match=r"free parameters \['l'\] have no values"):
        model.forward_dynamics(np.zeros(2), np.zeros(2), np.zeros(2))


def test_free_parameter_errors_name_the_parameters(cart_pendulum):
    with pytest.raises(
        ValueError,
        match=r"free: \['L', 'mass'\] are not parameters of the model; its "
        r"parameters are \['g', 'l', 'm', 'mc'\]",
    ):
        numeric_models.numeric_model(cart_pendulum, CART_VALUES, free=("L", "m", "mass"))
    with pytest.raises(ValueError, match=r"free: \['l'\] named more than once"):
        numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1, "g": 1}, free=("l", "l"))
    with pytest.raises(ValueError, match="params: 'l' is also in free"):
        numeric_models.numeric_model(cart_pendulum, CART_VALUES, free=("l",))
    with pytest.raises(
        ValueError, match=r"no value for the parameter\(s\) \['g'\] \(give them, or list them in free\)"
    ):
        numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1}, free=("l",))
    model = numeric_models.numeric_model(cart_pendulum, {"mc": 1, "m": 1}, free=("l", "g"))
    with pytest.raises(
        ValueError,
        match=r"with_parameters: \['L'\] are not free parameters of the model; its "
        r"free parameters are \['l', 'g'\]",
    ):
        model.with_parameters(l=1.0, g=9.81, L=2.0)
    with pytest.raises(ValueError, match=r"with_parameters: no value for the free parameter\(s\) \['g'\]"):
        model.with_parameters(l=1.0)
    with pytest.raises(ValueError, match="with_parameters: g: expected a finite number, got inf"):
        model.with_parameters(l=1.0, g=float("inf"))
    with pytest.raises(ValueError, match="with_parameters: l: expected a finite number, got 'long'"):
        model.with_parameters(l="long", g=9.81)
