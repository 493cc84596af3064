"""dynlib.rnea: the Newton-Euler recursion against hand-derived equations and itself on symbols."""

import numpy as np
import pytest
import sympy as sp

from dynlib import codegen, newton_euler, rnea, trace_form
from dynlib.description import Link, SerialChain


def test_pendulum_by_hand():
    """Point mass m at length l, angle from the downward vertical: tau = m l^2 qdd + m g l sin q."""
    m, l, g = 2.0, 0.7, 9.81
    chain = SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))
    q = np.array([[0.3], [1.2], [-2.0]])
    qd = np.array([[0.5], [-1.0], [3.0]])
    qdd = np.array([[1.0], [0.0], [-0.4]])
    expected = m * l**2 * qdd + m * g * l * np.sin(q)
    assert np.allclose(newton_euler.inverse_dynamics(chain, q, qd, qdd), expected, atol=1e-12)


def test_vertical_slider_by_hand():
    """A prismatic joint along the base z axis, gravity along -z: f = (m + I_a) qdd + m g."""
    chain = SerialChain(
        [
            Link(
                dh=(0.4, 0.1, 0, 0),
                joint="prismatic",
                mass=3.0,
                com=(0.2, 0.1, -0.3),
                inertia=np.diag([0.1, 0.2, 0.25]),
                actuator_inertia=0.5,
            )
        ],
        gravity=(0, 0, -9.81),
    )
    q, qd, qdd = np.array([[0.5], [1.5]]), np.array([[2.0], [-1.0]]), np.array([[1.0], [-3.0]])
    assert np.allclose(newton_euler.inverse_dynamics(chain, q, qd, qdd), 3.5 * qdd + 3.0 * 9.81, atol=1e-12)


def test_two_link_arm_by_hand(random_states):
    """The equations of section 3.2.2 (T_1, T_2 with the corrected velocity terms), numerically."""
    m1, m2, d1, d2, g = 1.5, 0.8, 0.6, 0.4, 9.81
    chain = SerialChain([Link(dh=(0, 0, d1, 0), mass=m1), Link(dh=(0, 0, d2, 0), mass=m2)], gravity=(g, 0, 0))
    q, qd, qdd = random_states(11, 2)
    s1, s2, c2, s12 = np.sin(q[:, 0]), np.sin(q[:, 1]), np.cos(q[:, 1]), np.sin(q[:, 0] + q[:, 1])
    t1, t2 = qd[:, 0], qd[:, 1]
    tau1 = (
        ((m1 + m2) * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * c2) * qdd[:, 0]
        + (m2 * d2**2 + m2 * d1 * d2 * c2) * qdd[:, 1]
        - 2 * m2 * d1 * d2 * s2 * t1 * t2
        - m2 * d1 * d2 * s2 * t2**2
        + (m1 + m2) * g * d1 * s1
        + m2 * g * d2 * s12
    )
    tau2 = (
        (m2 * d2**2 + m2 * d1 * d2 * c2) * qdd[:, 0]
        + m2 * d2**2 * qdd[:, 1]
        + m2 * d1 * d2 * s2 * t1**2
        + m2 * g * d2 * s12
    )
    assert np.allclose(newton_euler.inverse_dynamics(chain, q, qd, qdd), np.stack([tau1, tau2], axis=-1), atol=1e-12)


def test_batch_equals_one_state_at_a_time(random_chain, random_states):
    chain = random_chain(0)
    q, qd, qdd = random_states(1, chain.n)
    batch = newton_euler.inverse_dynamics(chain, q, qd, qdd)
    one_by_one = np.array([newton_euler.inverse_dynamics(chain, a, b, c) for a, b, c in zip(q, qd, qdd)])
    assert one_by_one.shape == batch.shape
    assert np.max(np.abs(batch - one_by_one)) < 1e-12


def test_recursion_on_symbols_equals_numbers(random_chain):
    chain = random_chain(2, n=3, prismatic=(1,))
    p_num, gravity = chain.numeric_parameters
    p_sym = chain.symbolic_parameters
    q, qd, qdd = (sp.symbols(f"{name}0:3") for name in ("q", "v", "a"))
    tau = rnea.recursion(p_sym, q, qd, qdd, tuple(chain.gravity), sp.sin, sp.cos)
    values = dict(zip(q + qd + qdd, (0.1, -0.5, 0.9, 1.0, 2.0, -1.0, 0.3, 0.2, 0.1)))
    numbers = rnea.recursion(p_num, [0.1, -0.5, 0.9], [1.0, 2.0, -1.0], [0.3, 0.2, 0.1], gravity)
    assert np.allclose([float(t.subs(values)) for t in tau], numbers, atol=1e-12)


def test_gravity_terms_are_the_gradient_of_the_potential_energy(random_chain, random_states):
    """c(q) = dP/dq: Newton-Euler's static torques against central differences of P(q) from the frames."""
    chain = random_chain(3)
    q, _, _ = random_states(3, chain.n)
    step = 1e-6
    gradient = np.stack(
        [
            (newton_euler.potential_energy(chain, q + step * e) - newton_euler.potential_energy(chain, q - step * e))
            / (2 * step)
            for e in np.eye(chain.n)
        ],
        axis=-1,
    )
    assert np.allclose(newton_euler.gravity_terms(chain, q), gradient, atol=1e-7)


def test_velocity_terms_are_the_trace_form_h_ikm_sums(random_chain, random_states):
    """h_i = sum_km h_ikm qd_k qd_m with the trace form's h_ikm; bias = h + c."""
    chain = random_chain(4)
    q, qd, _ = random_states(4, chain.n)
    _, H, c = trace_form.trace_terms(chain, q)
    assert np.allclose(newton_euler.velocity_terms(chain, q, qd), np.einsum("nikm,nk,nm->ni", H, qd, qd), atol=1e-10)
    assert np.allclose(newton_euler.bias(chain, q, qd), np.einsum("nikm,nk,nm->ni", H, qd, qd) + c, atol=1e-10)


@pytest.mark.parametrize("seed", [4, 5])
def test_forward_dynamics_inverts_inverse_dynamics(seed, random_chain, random_states):
    chain = random_chain(seed)
    q, qd, qdd = random_states(seed, chain.n)
    tau = newton_euler.inverse_dynamics(chain, q, qd, qdd)
    assert np.allclose(newton_euler.forward_dynamics(chain, q, qd, tau), qdd, atol=1e-9)
    assert np.allclose(codegen.compile_chain(chain).forward_dynamics(q, qd, tau), qdd, atol=1e-9)
