"""Serial chains: the trace form against Newton-Euler, against section 3.2.2, and physical properties."""

import dataclasses

import numpy as np
import pytest
import sympy as sp

from dynlib import (
    codegen,
    kinematics,
    lagrange,
    models,
    newton_euler,
    random_arms,
    robots,
    simulate,
    tables,
    trace_form,
    trajectories,
)
from dynlib.description import Link, SerialChain

CHAINS = [(0, 5, (2,)), (1, 6, ()), (2, 4, (0, 3)), (3, 3, (1,)), (4, 7, (6,))]


# --- trace form against Newton-Euler -------------------------------------------------


@pytest.mark.parametrize("seed, n, prismatic", CHAINS)
def test_trace_form_agrees_with_newton_euler(seed, n, prismatic, random_chain, random_states):
    chain = random_chain(seed, n, prismatic)
    q, qd, qdd = random_states(seed + 100, n)
    by_rnea = newton_euler.inverse_dynamics(chain, q, qd, qdd)
    by_trace = trace_form.inverse_dynamics(chain, q, qd, qdd)
    assert np.max(np.abs(by_rnea - by_trace)) < 1e-10
    assert np.max(np.abs(by_rnea)) > 1.0  # the comparison is not between zeros


@pytest.mark.parametrize("seed, n, prismatic", CHAINS[:3])
def test_mass_matrix_trace_agrees_with_newton_euler(seed, n, prismatic, random_chain, random_states):
    chain = random_chain(seed, n, prismatic)
    q, _, _ = random_states(seed, n)
    assert np.max(np.abs(newton_euler.mass_matrix(chain, q) - trace_form.mass_matrix(chain, q))) < 1e-10


@pytest.mark.parametrize("seed, n, prismatic", CHAINS[:2])
def test_compiled_closed_form_agrees_with_newton_euler(seed, n, prismatic, random_chain, random_states):
    chain = random_chain(seed, n, prismatic)
    q, qd, qdd = random_states(seed + 7, n)
    tau = newton_euler.inverse_dynamics(chain, q, qd, qdd)
    assert np.max(np.abs(codegen.compile_chain(chain).inverse_dynamics(q, qd, qdd) - tau)) < 1e-10
    compiled = codegen.compile_chain(chain)
    one = compiled.mass_matrix(q[0]) @ qdd[0] + compiled.bias(q[0], qd[0])
    assert np.max(np.abs(one - tau[0])) < 1e-10


def test_symbolic_steps_agree_with_numeric_trace_form(random_chain, random_states):
    chain = random_chain(5, n=3, prismatic=(1,))
    q, qd, _ = random_states(5, 3, N=1)
    at = dict(zip(chain.q, q[0])) | dict(zip(chain.qd, qd[0]))
    D, H, c = trace_form.trace_terms(chain, q)
    assert np.allclose(np.array(trace_form.mass_matrix(chain).subs(at), dtype=float), D[0], atol=1e-12)
    assert np.allclose(np.array(trace_form.gravity_terms(chain).subs(at), dtype=float)[:, 0], c[0], atol=1e-12)
    for i, Hi in enumerate(trace_form.velocity_coefficients(chain)):
        assert np.allclose(np.array(Hi.subs(at), dtype=float), H[0, i], atol=1e-12)


def test_U_through_Q_matrices_equals_derivative_of_T(random_chain):
    chain = random_chain(6, n=3, prismatic=(1,))
    at = dict(zip(chain.q, (0.3, -0.7, 1.1)))
    for i in range(1, 4):
        for j in range(1, 4):
            direct = kinematics.frame_transforms(chain)[i].diff(chain.q[j - 1])
            assert np.allclose(np.array((trace_form.U(chain, i, j) - direct).subs(at), dtype=float), 0, atol=1e-12)
            for k in range(1, 4):
                second = direct.diff(chain.q[k - 1])
                assert np.allclose(
                    np.array((trace_form.U2(chain, i, j, k) - second).subs(at), dtype=float), 0, atol=1e-12
                )


def test_lagrange_route_gives_the_trace_form_equations(random_chain):
    """Differentiating L literally (step 5) gives tau = D qdd + h + c."""
    chain = random_chain(8, n=2, prismatic=(1,))
    values = dict(zip(chain.q + chain.qd + chain.qdd, (0.4, 0.2, -1.0, 0.5, 0.3, -2.0)))
    literal = np.array(trace_form.lagrange_equations(chain).subs(values), dtype=float)[:, 0]
    assert np.allclose(
        literal, np.array(trace_form.inverse_dynamics(chain).subs(values), dtype=float)[:, 0], atol=1e-12
    )


def test_link_transform_is_the_chapter_product():
    offset, d, a, alpha = sp.symbols("theta_0 d a alpha")
    chain = SerialChain([Link(dh=(offset, d, a, alpha))])
    theta = offset + chain.q[0]
    rot_z = sp.Matrix(
        [[sp.cos(theta), -sp.sin(theta), 0, 0], [sp.sin(theta), sp.cos(theta), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]
    )
    rot_x = sp.Matrix(
        [[1, 0, 0, 0], [0, sp.cos(alpha), -sp.sin(alpha), 0], [0, sp.sin(alpha), sp.cos(alpha), 0], [0, 0, 0, 1]]
    )
    trans = sp.Matrix([[1, 0, 0, a], [0, 1, 0, 0], [0, 0, 1, d], [0, 0, 0, 1]])
    assert sp.simplify(kinematics.link_transform(chain, 1) - rot_z * trans * rot_x) == sp.zeros(4)


# --- the two-link arm of section 3.2.2 ------------------------------------------------


@pytest.fixture(scope="module")
def two_link():
    """The two-link chain, its trace form derived once for the tests that only read it."""
    return robots.two_link_chain()


def _identically_zero(expr):
    """Whether a trigonometric polynomial (or a matrix of them) is zero for every angle.

    With sin and cos written as exponentials of i times the angles and multiplied out, such an
    expression is a sum of distinct exponentials, zero exactly when every coefficient cancels:
    an exact test, several times cheaper than ``simplify``.
    """
    return sp.expand(sp.sympify(expr).rewrite(sp.exp)) == (sp.zeros(*expr.shape) if hasattr(expr, "shape") else 0)


def test_identically_zero_tells_an_identity_from_a_near_miss():
    a, b = sp.symbols("a b")
    assert _identically_zero(sp.sin(a + b) - sp.sin(a) * sp.cos(b) - sp.cos(a) * sp.sin(b))
    assert _identically_zero(sp.Matrix([sp.sin(a) ** 2 + sp.cos(a) ** 2 - 1, 0]))
    assert not _identically_zero(sp.sin(a + b) - sp.sin(a) * sp.cos(b))
    assert not _identically_zero(sp.Matrix([sp.cos(2 * a) - 2 * sp.cos(a) ** 2]))


def test_two_link_chain_reproduces_section_3_2_2_exactly(two_link):
    chain = two_link
    form = lagrange.manipulator_form(models.two_link_arm())
    theta = dict(zip(chain.q, form.q)) | dict(zip(chain.qd, form.qd))
    qd = sp.Matrix(form.qd)
    velocity = sp.Matrix([(qd.T * Hi * qd)[0] for Hi in trace_form.velocity_coefficients(chain)])
    assert _identically_zero(trace_form.mass_matrix(chain).xreplace(theta) - form.mass_matrix)
    assert _identically_zero(velocity.xreplace(theta) - form.coriolis_matrix * qd)
    assert _identically_zero(trace_form.gravity_terms(chain).xreplace(theta) - form.gravity_terms)


def test_two_link_chain_against_the_printed_coefficients(two_link):
    """The chapter's D_11, D_12, D_122, D_112 + D_121, D_211 and D_1 of section 3.2.2, typed in."""
    chain = two_link
    m1, m2, d1, d2, g = sp.symbols("m1 m2 d1 d2 g")
    _, q2 = chain.q
    q1 = chain.q[0]
    D, H, c = trace_form.mass_matrix(chain), trace_form.velocity_coefficients(chain), trace_form.gravity_terms(chain)
    assert _identically_zero(D[0, 0] - ((m1 + m2) * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * sp.cos(q2)))
    assert _identically_zero(D[0, 1] - m2 * (d2**2 + d1 * d2 * sp.cos(q2)))
    assert _identically_zero(H[0][1, 1] + m2 * d1 * d2 * sp.sin(q2))
    assert _identically_zero(H[0][0, 1] + H[0][1, 0] + 2 * m2 * d1 * d2 * sp.sin(q2))
    assert _identically_zero(H[1][0, 0] - m2 * d1 * d2 * sp.sin(q2))
    assert _identically_zero(c[0] - ((m1 + m2) * g * d1 * sp.sin(q1) + m2 * g * d2 * sp.sin(q1 + q2)))


# --- physical properties ----------------------------------------------------------------


@pytest.mark.parametrize("seed, n, prismatic", CHAINS[:3])
def test_mass_matrix_symmetric_positive_definite(seed, n, prismatic, random_chain, random_states):
    chain = random_chain(seed, n, prismatic)
    q, _, _ = random_states(seed, n, N=20)
    M = newton_euler.mass_matrix(chain, q)
    assert np.max(np.abs(M - np.swapaxes(M, 1, 2))) < 1e-12
    assert np.all(np.linalg.eigvalsh(M) > 0)


@pytest.mark.parametrize("seed, n, prismatic", CHAINS[:3])
def test_mdot_minus_2c_is_skew_symmetric(seed, n, prismatic, random_chain, random_states):
    """C from the Christoffel symbols of M (finite differences) reproduces h, and Mdot - 2C is skew."""
    chain = random_chain(seed, n, prismatic)
    (q,), (qd,), _ = random_states(seed + 1, n, N=1)
    step = 1e-6
    dM = np.array(
        [
            (newton_euler.mass_matrix(chain, q + step * e) - newton_euler.mass_matrix(chain, q - step * e)) / (2 * step)
            for e in np.eye(n)
        ]
    )  # dM[m, i, k] = dM_ik/dq_m
    gamma = 0.5 * (np.einsum("mik->ikm", dM) + np.einsum("kim->ikm", dM) - np.einsum("ikm->ikm", dM))
    C = np.einsum("ikm,m->ik", gamma, qd)
    assert np.allclose(C @ qd, newton_euler.velocity_terms(chain, q, qd), atol=1e-6)
    Mdot = np.einsum("mik,m->ik", dM, qd)
    assert np.max(np.abs((Mdot - 2 * C) + (Mdot - 2 * C).T)) < 1e-6
    assert np.max(np.abs(Mdot - 2 * C)) > 1e-2


@pytest.mark.parametrize("arm", [robots.puma560, lambda: random_arms.random_arm(4, seed=2, prismatic=(0, 3))])
def test_energy_conserved_in_free_simulation(arm):
    chain = arm()
    q0 = np.linspace(0.2, 0.9, chain.n)
    path = simulate.forward_dynamics_trajectory(
        codegen.compile_chain(chain), q0, np.zeros(chain.n), np.linspace(0.0, 1.0, 51)
    )
    energy = newton_euler.energy(chain, path.q, path.qd)
    assert np.ptp(path.q) > 0.05  # it did move
    assert np.ptp(energy) < 1e-6 * max(1.0, np.max(np.abs(energy)))


def test_puma_link1_mass_does_not_enter_the_equations(random_states):
    puma = robots.puma560()
    heavier = SerialChain(
        [dataclasses.replace(puma.links[0], mass=50.0, inertia=np.diag([3.0, 0.35, 4.0]))] + list(puma.links[1:]),
        gravity=puma.gravity,
    )
    q, qd, qdd = random_states(3, 6)
    assert np.allclose(
        newton_euler.inverse_dynamics(puma, q, qd, qdd), newton_euler.inverse_dynamics(heavier, q, qd, qdd), atol=1e-10
    )


def test_stanford_arm_trace_and_rnea_agree(random_states):
    arm = robots.stanford_arm()
    q, qd, qdd = random_states(4, 6)
    q[:, 2] = np.abs(q[:, 2]) * 0.4 + 0.3  # boom extension within its travel
    assert np.allclose(
        newton_euler.inverse_dynamics(arm, q, qd, qdd), trace_form.inverse_dynamics(arm, q, qd, qdd), atol=1e-10, rtol=0
    )


# --- bad input -----------------------------------------------------------------------


@pytest.mark.parametrize(
    "kwargs, message",
    [
        (dict(dh=(0, 0, 1)), "dh must be 4 values"),
        (dict(dh=(0, 0, 1, 0), joint="spherical"), "joint must be 'revolute' or 'prismatic'"),
        (dict(dh=(0, 0, 1, 0), mass=0), "mass: expected a positive value"),
        (dict(dh=(0, 0, 1, 0), mass=-2.0), "mass: expected a positive value"),
        (dict(dh=(0, 0, 1, 0), inertia=np.diag([1.0, 1.0, 3.0])), "triangle inequality"),
        (dict(dh=(0, 0, 1, 0), inertia=[[1, 0.5, 0], [0, 1, 0], [0, 0, 1]]), "symmetric"),
        (dict(dh=(0, 0, 1, 0), inertia=np.diag([1.0, -1.0, 1.0]), physical=False), "positive semi-definite"),
        (dict(dh=(0, 0, 1, 0), com=(1, 2)), "com: expected a 3-vector"),
    ],
)
def test_bad_link_raises_naming_link(kwargs, message):
    with pytest.raises(ValueError, match=message) as info:
        Link(name="elbow", **kwargs)
    assert "link elbow" in str(info.value)


def test_bad_states_raise(random_chain):
    chain = random_chain(0, 3, ())
    with pytest.raises(ValueError, match=r"q: expected shape \(3,\) or \(N, 3\)"):
        newton_euler.inverse_dynamics(chain, np.zeros(4), np.zeros(4), np.zeros(4))
    with pytest.raises(ValueError, match=r"qd: expected the shape \(2, 3\) of q, got \(3,\)"):
        newton_euler.inverse_dynamics(chain, np.zeros((2, 3)), np.zeros(3), np.zeros((2, 3)))
    with pytest.raises(ValueError, match=r"qd, qdd: expected states for q, qd and qdd together, or none"):
        trace_form.inverse_dynamics(chain, np.zeros(3))
    with pytest.raises(ValueError, match="i: expected a link index from 1 to 3"):
        kinematics.link_transform(chain, 4)


def test_symbolic_chain_refuses_numeric_call_naming_link():
    with pytest.raises(ValueError, match=r"link 2 \(forearm\): a depends on the symbol\(s\) d2"):
        newton_euler.inverse_dynamics(robots.two_link_chain().subs({"d1": 1.0}), [0.0, 0.0], [0.0, 0.0], [0.0, 0.0])


# --- torque split and operation counts (section 3.3.2, 3.3.3) ---------------------------


def test_torque_split_of_two_link_arm_is_the_hand_formula_of_section_3_2_2(random_states):
    m1, m2, d1, d2, g = 1.5, 0.8, 0.7, 0.5, 9.81
    arm = robots.two_link_chain().subs({"m1": m1, "m2": m2, "d1": d1, "d2": d2, "g": g})
    q, qd, qdd = random_states(4, 2, N=5)
    inertia_part, velocity_part, gravity_part = newton_euler.torque_split(arm, q, qd, qdd)
    c2, s2 = np.cos(q[:, 1]), np.sin(q[:, 1])
    # Section 3.2.2: D11, D12, D22, the velocity terms D112 = D121 = D122 = -m2 d1 d2 s2, D211 = -D122.
    D11, D12, D22 = (m1 + m2) * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * c2, m2 * (d2**2 + d1 * d2 * c2), m2 * d2**2
    assert inertia_part == pytest.approx(
        np.column_stack([D11 * qdd[:, 0] + D12 * qdd[:, 1], D12 * qdd[:, 0] + D22 * qdd[:, 1]])
    )
    h = m2 * d1 * d2 * s2
    assert velocity_part == pytest.approx(
        np.column_stack([-h * (2 * qd[:, 0] * qd[:, 1] + qd[:, 1] ** 2), h * qd[:, 0] ** 2])
    )
    s1, s12 = np.sin(q[:, 0]), np.sin(q[:, 0] + q[:, 1])
    assert gravity_part == pytest.approx(
        np.column_stack([(m1 + m2) * g * d1 * s1 + m2 * g * d2 * s12, m2 * g * d2 * s12])
    )


def test_torque_split_sums_to_the_trace_form_torques(random_chain, random_states):
    arm = random_chain(5, 4, (1,))
    q, qd, qdd = random_states(6, arm.n)
    assert sum(newton_euler.torque_split(arm, q, qd, qdd)) == pytest.approx(
        trace_form.inverse_dynamics(arm, q, qd, qdd), abs=1e-10
    )
    one = newton_euler.torque_split(arm, q[0], qd[0], qdd[0])
    assert [part.shape for part in one] == [(arm.n,)] * 3


def test_count_operations_counts_by_hand():
    from dynlib.codegen import count_operations

    a, b, c = sp.symbols("a b c")
    # a*b + c: 1 mult, 1 add; (a - b)**2: 1 mult, 1 add; -a*b*c: 2 mult, the sign is free;
    # a**3 / b: a*a*a, then / b: 3 mult.
    assert count_operations([a * b + c]) == (1, 1)
    assert count_operations([(a - b) ** 2, -a * b * c]) == (3, 1)
    assert count_operations([a**3 / b]) == (3, 0)
    assert count_operations([sp.sin(a)]) == (0, 0)


def test_operation_count_of_a_pendulum_and_linear_growth():
    m, l, g = sp.symbols("m l g")
    # tau = l m (g sin q + l qdd): four products and one sum, however it is grouped.
    assert codegen.operation_count(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))) == (4, 1)
    counts = np.array([codegen.operation_count(random_arms.random_arm(n, seed=n)) for n in range(2, 6)])
    assert np.all(np.diff(counts, 2, axis=0) == 0) and np.all(np.diff(counts, axis=0) > 0)


# --- dynlib.robots helpers ------------------------------------------------------------------


def test_joint_move_velocity_and_acceleration_are_derivatives_of_the_path():
    t = np.linspace(0.0, 2.0, 2001)
    q, qd, qdd = trajectories.joint_move([0.0, 1.0], [2.0, -0.5], t, 1.5)
    assert q[0] == pytest.approx([0.0, 1.0]) and q[-1] == pytest.approx([2.0, -0.5])
    moving = t < 1.5 - 1e-9
    assert np.gradient(q, t, axis=0)[1:-1][moving[1:-1]] == pytest.approx(qd[1:-1][moving[1:-1]], abs=1e-5)
    assert np.gradient(qd, t, axis=0)[1:-1][moving[1:-1]] == pytest.approx(qdd[1:-1][moving[1:-1]], abs=1e-4)
    assert np.all(qd[~moving][1:] == 0) and np.all(qdd[~moving][1:] == 0)


@pytest.mark.parametrize(
    "args, message",
    [
        (([0.0], [1.0, 2.0], [0.0], 1.0), "q_end: expected 1 joint values like q_start, got 2"),
        (([0.0], [1.0], [0.0], 0.0), "duration: expected a finite number > 0, got 0.0"),
        (([0.0], [1.0], [0.0], "long"), "duration: expected a finite number > 0, got 'long'"),
        (([0.0], [np.inf], [0.0], 1.0), "q_end: expected finite values"),
        (([0.0], [1.0], [[0.0]], 1.0), "t: expected a one-dimensional list"),
        ((["up"], [1.0], [0.0], 1.0), "q_start: expected a list of numbers, got ['up']"),
    ],
)
def test_joint_move_bad_arguments(args, message):
    with pytest.raises(ValueError) as info:
        trajectories.joint_move(*args)
    assert message in str(info.value)


def test_parameter_table_lists_every_link_with_the_reflected_actuator_inertia():
    rows = tables.parameter_table(robots.puma560()).splitlines()
    assert len(rows) == 2 + 6
    # Joint 1 of the PUMA: motor inertia 200e-6 kg m^2 through a gear ratio of 62.6111.
    assert rows[2].split("|")[-2].strip() == f"{62.6111**2 * 200e-6:.5g}"
    assert [row.split("|")[2].strip() for row in rows[2:]] == ["R"] * 6


# --- a chain is immutable: nothing it remembers can go stale ------------------------


def test_changing_gravity_or_links_is_refused_and_a_new_chain_sees_the_change():
    """The reproduced stale cache: a one-link pendulum keeps G = 9.81 after gravity was 'set' to zero.

    Assignment is refused; a chain built with the new gravity answers with it in every algorithm.
    """
    pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=1.0)], gravity=(9.81, 0, 0))
    assert newton_euler.gravity_terms(pendulum, [np.pi / 2]) == pytest.approx([9.81])
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'gravity'"):
        pendulum.gravity = (0, 0, 0)
    with pytest.raises(dataclasses.FrozenInstanceError, match="cannot assign to field 'links'"):
        pendulum.links = ()
    assert newton_euler.gravity_terms(pendulum, [np.pi / 2]) == pytest.approx([9.81])
    assert trace_form.gravity_terms(pendulum)[0].subs(pendulum.q[0], sp.pi / 2) == pytest.approx(9.81)
    weightless = SerialChain(pendulum.links, gravity=(0, 0, 0))
    q = [np.pi / 2]
    answers = [
        newton_euler.gravity_terms(weightless, q),
        newton_euler.bias(weightless, q, [0.0]),
        newton_euler.inverse_dynamics(weightless, q, [0.0], [0.0]),
        trace_form.inverse_dynamics(weightless, q, [0.0], [0.0]),
        codegen.compile_chain(weightless).inverse_dynamics(q, [0.0], [0.0]),
        codegen.compile_chain(weightless).gravity_terms(q),
    ]
    assert [float(a[0]) for a in answers] == [0.0] * 6
    assert trace_form.gravity_terms(weightless) == sp.zeros(1, 1)
    assert float(newton_euler.potential_energy(weightless, q)) == 0.0
