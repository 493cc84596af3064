"""The chain formulas written once (dynlib.formulas), held on floats, arrays and SymPy to derivations by hand.

Each number type is checked against an independent derivation: the DH transform as the product of
its four elementary motions, written out here; the two-link arm's potential energy as m g times
the height of each centre of mass, from its planar geometry.
"""

import numpy as np
import pytest
import sympy as sp

from dynlib import codegen, formulas, kinematics, newton_euler, rnea, trace_form
from dynlib.description import Link, SerialChain


def _rot_z(c, s):
    return [[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]]


def _rot_x(c, s):
    return [[1, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]]


def _trans(x, y, z):
    return [[1, 0, 0, x], [0, 1, 0, y], [0, 0, 1, z], [0, 0, 0, 1]]


def _by_hand(theta, d, a, alpha, cos, sin):
    """The textbook's A_i = Rot(z, theta) Trans(0, 0, d) Trans(a, 0, 0) Rot(x, alpha), multiplied out."""
    product = sp.Matrix(_rot_z(cos(theta), sin(theta)))
    for factor in (_trans(0, 0, d), _trans(a, 0, 0), _rot_x(cos(alpha), sin(alpha))):
        product = product * sp.Matrix(factor)
    return product


def test_dh_matrix_on_sympy_is_the_product_of_its_four_motions():
    theta, d, a, alpha = sp.symbols("theta d a alpha")
    ours = sp.Matrix(formulas.dh_matrix(sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha), a, d))
    assert sp.expand(ours - _by_hand(theta, d, a, alpha, sp.cos, sp.sin)) == sp.zeros(4)


def test_dh_matrix_on_floats_and_arrays_is_the_product_of_its_four_motions():
    rng = np.random.default_rng(7)
    theta, d, a, alpha = rng.uniform(-2, 2, size=(4, 5))
    # one state at a time, in floats
    for k in range(5):
        ours = np.array(
            formulas.dh_matrix(np.cos(theta[k]), np.sin(theta[k]), np.cos(alpha[k]), np.sin(alpha[k]), a[k], d[k]),
            dtype=float,
        )
        hand = np.array(_by_hand(theta[k], d[k], a[k], alpha[k], np.cos, np.sin), dtype=float)
        assert np.allclose(ours, hand, rtol=0, atol=1e-14)
    # all five at once: each entry an array over the states (theta and d vary, alpha and a fixed)
    rows = formulas.dh_matrix(np.cos(theta), np.sin(theta), np.cos(0.3), np.sin(0.3), 0.7, d)
    batch = np.array([[np.broadcast_to(entry, 5) for entry in row] for row in rows], dtype=float)  # (4, 4, 5)
    for k in range(5):
        hand = np.array(_by_hand(theta[k], d[k], 0.7, 0.3, np.cos, np.sin), dtype=float)
        assert np.allclose(batch[:, :, k], hand, rtol=0, atol=1e-14)


@pytest.mark.parametrize("revolute", [True, False])
def test_joint_values_put_the_variable_in_theta_or_d(revolute):
    theta, d, q = sp.symbols("theta d q")
    assert formulas.joint_values(revolute, theta, d, q) == ((theta + q, d) if revolute else (theta, d + q))
    assert formulas.joint_values(revolute, 0.5, 0.2, 1.0) == ((1.5, 0.2) if revolute else (0.5, 1.2))
    qs = np.array([0.0, 1.0, -2.0])
    t, dd = formulas.joint_values(revolute, 0.5, 0.2, qs)
    assert np.array_equal(np.broadcast_to(t, 3), 0.5 + qs if revolute else np.full(3, 0.5))
    assert np.array_equal(np.broadcast_to(dd, 3), np.full(3, 0.2) if revolute else 0.2 + qs)


def _two_link_by_hand(q1, q2, l1, l2, s1, s2, cos, sin):
    """Frames of the planar two-link arm written out (rotation by q1, then by q2 after l1), and the
    heights of the centres of mass, s_i behind the far end of link i along it."""
    c1, s1_, c12, s12 = cos(q1), sin(q1), cos(q1 + q2), sin(q1 + q2)
    T1 = [[c1, -s1_, 0, l1 * c1], [s1_, c1, 0, l1 * s1_], [0, 0, 1, 0]]
    T2 = [[c12, -s12, 0, l1 * c1 + l2 * c12], [s12, c12, 0, l1 * s1_ + l2 * s12], [0, 0, 1, 0]]
    heights = [(l1 - s1) * s1_, l1 * s1_ + (l2 - s2) * s12]
    return [T1, T2], heights


def test_potential_energy_is_m_g_height_summed_by_hand_on_sympy():
    q1, q2, l1, l2, s1, s2, m1, m2, g = sp.symbols("q1 q2 l1 l2 s1 s2 m1 m2 g")
    frames, heights = _two_link_by_hand(q1, q2, l1, l2, s1, s2, sp.cos, sp.sin)
    P = formulas.potential_energy([m1, m2], [(-s1, 0, 0), (-s2, 0, 0)], (0, -g, 0), frames)
    assert sp.expand(P - (m1 * g * heights[0] + m2 * g * heights[1])) == 0


def test_potential_energy_is_m_g_height_summed_by_hand_on_floats_and_arrays():
    l1, l2, s1, s2, m1, m2, g = 0.8, 0.6, 0.3, 0.25, 3.0, 2.0, 9.81
    q1, q2 = np.random.default_rng(3).uniform(-3, 3, size=(2, 7))
    coms = [(-s1, 0.0, 0.0), (-s2, 0.0, 0.0)]
    frames, heights = _two_link_by_hand(q1, q2, l1, l2, s1, s2, np.cos, np.sin)  # entries: arrays of 7 states
    P = formulas.potential_energy([m1, m2], coms, (0.0, -g, 0.0), frames)
    assert np.allclose(P, m1 * g * heights[0] + m2 * g * heights[1], rtol=1e-14, atol=1e-14)
    for k in range(7):  # and one float state at a time
        frames_k, heights_k = _two_link_by_hand(q1[k], q2[k], l1, l2, s1, s2, np.cos, np.sin)
        P_k = formulas.potential_energy([m1, m2], coms, (0.0, -g, 0.0), frames_k)
        assert isinstance(P_k, float)
        assert P_k == pytest.approx(m1 * g * heights_k[0] + m2 * g * heights_k[1], rel=1e-14, abs=1e-14)


def test_the_algorithms_share_the_formulas():
    """The symbolic frames, the batch frames, the trace form's P, Newton-Euler's P and the closed form's P
    are one formula each: all equal to the derivations above at random states of the two-link arm."""
    l1, l2, s1, s2, m1, m2, g = 0.8, 0.6, 0.3, 0.25, 3.0, 2.0, 9.81
    chain = SerialChain(
        [Link(dh=(0, 0, l1, 0), mass=m1, com=(-s1, 0, 0)), Link(dh=(0, 0, l2, 0), mass=m2, com=(-s2, 0, 0))],
        gravity=(0, -g, 0),
    )
    q = np.random.default_rng(5).uniform(-3, 3, size=(6, 2))
    frames, heights = _two_link_by_hand(q[:, 0], q[:, 1], l1, l2, s1, s2, np.cos, np.sin)
    by_hand = m1 * g * heights[0] + m2 * g * heights[1]
    T = kinematics.frame_transforms(chain, q)
    assert np.allclose(
        T[:, 2, :3], np.moveaxis([[np.broadcast_to(x, 6) for x in row] for row in frames[1]], -1, 0), rtol=0, atol=1e-14
    )
    assert np.allclose(newton_euler.potential_energy(chain, q), by_hand, rtol=1e-13)
    symbolic = sp.lambdify(chain.q, trace_form.potential_energy(chain))
    assert np.allclose([symbolic(*row) for row in q], by_hand, rtol=1e-13)
    assert np.allclose(codegen.compile_chain(chain).potential_energy(q), by_hand, rtol=1e-13)


def test_the_recursions_frame_change_is_the_dh_rotation_by_hand():
    """Newton-Euler (dynlib.rnea) applies the rotation of A_i, Rot(z, theta) Rot(x, alpha), factor by
    factor instead of through formulas.dh_matrix (fewer multiplications, which section 3.3.3 counts):
    both directions equal the rotation block of the product multiplied out by hand."""
    theta, alpha = 0.7, -1.1
    R = np.array(_by_hand(theta, 0.4, 0.3, alpha, sp.cos, sp.sin)[:3, :3], dtype=float)
    v = (0.2, -0.5, 0.9)
    parts = (np.cos(theta), np.sin(theta), np.cos(alpha), np.sin(alpha))
    assert np.allclose(rnea._to_parent(*parts, v), R @ v, rtol=0, atol=1e-15)
    assert np.allclose(rnea._to_link(*parts, v), R.T @ v, rtol=0, atol=1e-15)


def test_kinetic_energy_is_the_quadratic_form_written_out_on_sympy_and_arrays():
    """K = 1/2 (D11 qd1^2 + 2 D12 qd1 qd2 + D22 qd2^2) for a symmetric 2x2 D, on symbols and on a batch."""
    D11, D12, D22, v1, v2 = sp.symbols("D11 D12 D22 v1 v2")
    by_hand = (D11 * v1**2 + 2 * D12 * v1 * v2 + D22 * v2**2) / 2
    assert sp.expand(formulas.kinetic_energy([[D11, D12], [D12, D22]], [v1, v2]) - by_hand) == 0
    rng = np.random.default_rng(7)
    d11, d12, d22, w1, w2 = rng.uniform(-2, 2, size=(5, 4))
    K = formulas.kinetic_energy([[d11, d12], [d12, d22]], [w1, w2])
    assert np.allclose(K, (d11 * w1**2 + 2 * d12 * w1 * w2 + d22 * w2**2) / 2, rtol=1e-14, atol=0)
