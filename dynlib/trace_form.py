"""Section 3.3.1: the chapter's Lagrange-Euler trace form, step by step, with one-based indices.

The five steps of the chapter, symbolically (every index one-based, as printed):

1. velocities through ``U_ij = dT_i/dq_j = A_1 ... A_{j-1} Q_j A_j ... A_i``
   (:func:`U`, :func:`point_velocity`);
2. kinetic energy ``K_i = 1/2 sum_j sum_k Trace(U_ij J_i U_ik^T) qd_j qd_k`` with the
   pseudo-inertia ``J_i`` (:func:`kinetic_energy`);
3. potential energy ``P = -sum_i m_i g^T T_i r_i`` (:func:`potential_energy`);
4. the Lagrangian ``L = K - P`` (:func:`lagrangian`);
5. the equations ``tau_i = sum_k D_ik qdd_k + sum_k sum_m h_ikm qd_k qd_m + c_i``
   (:func:`inverse_dynamics`) with the mass matrix :func:`mass_matrix` (``D_ik``), the
   velocity coefficients :func:`velocity_coefficients` (``h_ikm``) and the gravity terms
   :func:`gravity_terms` (``c_i``).

:func:`trace_terms` evaluates the same coefficients numerically for a batch of states
(zero-based array axes), by the same traces. All functions take a
:class:`dynlib.description.SerialChain`.
"""

import numpy as np
import sympy as sp

from dynlib import checks, formulas, inertia
from dynlib.description import PRISMATIC, REVOLUTE, Link, SerialChain  # noqa: F401  (Link: for the doctests)
from dynlib.kinematics import frame_transforms, link_index, link_transform

# Q_j of the chapter's method: dA_j/dq_j = Q_j A_j for the two joint types.
_Q = {
    REVOLUTE: sp.ImmutableMatrix([[0, -1, 0, 0], [1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0]]),
    PRISMATIC: sp.ImmutableMatrix([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0]]),
}


def Q(chain: SerialChain, j: int) -> sp.Matrix:
    """The chapter's ``Q_j``: ``dA_j/dq_j = Q_j A_j``.

    A prismatic joint moves along z, so its ``Q`` picks the translation entry:

    >>> Q(SerialChain([Link(dh=(0, 0, 0, 0), joint="prismatic")]), 1)
    Matrix([
    [0, 0, 0, 0],
    [0, 0, 0, 0],
    [0, 0, 0, 1],
    [0, 0, 0, 0]])
    """
    return sp.Matrix(_Q[chain.links[link_index(chain, j, "j") - 1].joint])


def _span(chain, j, i):
    """``A_j A_{j+1} ... A_i`` (identity if j > i)."""
    out = sp.eye(4)
    for k in range(j, i + 1):
        out = out * link_transform(chain, k)
    return out


def U(chain: SerialChain, i: int, j: int) -> sp.Matrix:
    """``U_ij = dT_i/dq_j = A_1 ... A_{j-1} Q_j A_j ... A_i`` for ``j <= i``, zero for ``j > i``.

    >>> U(SerialChain([Link(dh=(0, 0, 1, 0))]), 1, 1)
    Matrix([
    [-sin(q_1), -cos(q_1), 0, -sin(q_1)],
    [ cos(q_1), -sin(q_1), 0,  cos(q_1)],
    [        0,         0, 0,         0],
    [        0,         0, 0,         0]])
    """
    i, j = link_index(chain, i), link_index(chain, j, "j")
    if j > i:
        return sp.zeros(4)
    return chain.remember(("U", i, j), lambda: frame_transforms(chain)[j - 1] * Q(chain, j) * _span(chain, j, i))


def U2(chain: SerialChain, i: int, j: int, k: int) -> sp.Matrix:
    """``U_ijk = d^2 T_i / dq_j dq_k`` (symmetric in j, k; zero if j or k exceeds i).

    Turning a unit link twice over moves its tip back towards the axis:

    >>> U2(SerialChain([Link(dh=(0, 0, 1, 0))]), 1, 1, 1)[:2, 3].T
    Matrix([[-cos(q_1), -sin(q_1)]])
    """
    i, j, k = link_index(chain, i), link_index(chain, j, "j"), link_index(chain, k, "k")
    if max(j, k) > i:
        return sp.zeros(4)
    a, b = min(j, k), max(j, k)
    return chain.remember(
        ("U2", i, a, b),
        lambda: (
            frame_transforms(chain)[a - 1] * Q(chain, a) * _span(chain, a, b - 1) * Q(chain, b) * _span(chain, b, i)
        ),
    )


def pseudo_inertia(chain: SerialChain, i: int) -> sp.Matrix:
    """Link i's 4x4 pseudo-inertia ``J_i = integral of r r^T dm`` in frame i (the chapter's ``I_i``).

    :func:`dynlib.inertia.pseudo_inertia` of the link's mass, centre of mass and tensor, computed
    once per chain description (the one door to a chain's ``J_i``). A point mass halfway
    along the link (frame 1 is at its far end): the last column is ``m c`` and ``m``.

    >>> m, l = sp.symbols("m l")
    >>> pseudo_inertia(SerialChain([Link(dh=(0, 0, l, 0), mass=m, com=(-l / 2, 0, 0))]), 1)[:, 3].T
    Matrix([[-l*m/2, 0, 0, m]])
    """
    i = link_index(chain, i)
    link = chain.links[i - 1]
    J = chain.remember(
        ("J", i),
        lambda: sp.ImmutableMatrix(inertia.pseudo_inertia(link.mass, link.com, link.inertia, triangle=link.physical)),
    )
    return sp.Matrix(J)


def point_velocity(chain: SerialChain, i: int, r: object) -> sp.Matrix:
    """Step 1: base-frame velocity ``v = (sum_j U_ij qd_j) r`` of the point ``r`` of link i.

    ``r`` is the point's position in frame i (3 values, or 4 homogeneous); returns the
    homogeneous 4x1 velocity (fourth entry 0).

    >>> point_velocity(SerialChain([Link(dh=(0, 0, 1, 0))]), 1, (0, 0, 0)).T
    Matrix([[-qdot_1*sin(q_1), qdot_1*cos(q_1), 0, 0]])
    """
    i = link_index(chain, i)
    r = _homogeneous_point(r)
    return sum((U(chain, i, j) * chain.qd[j - 1] for j in range(1, i + 1)), sp.zeros(4)) * r


def _homogeneous_point(r):
    """``r`` (3 values, or 4 homogeneous) as a 4x1 column of real scalars."""
    try:
        size = len(r)
    except TypeError:
        size = None
    if size == 3:
        return checks.vector3("r", r).col_join(sp.Matrix([1]))
    if size == 4 and not isinstance(r, str):
        return sp.Matrix([checks.real_scalar("r", entry) for entry in r])
    raise ValueError(f"r: expected 3 values (or 4 homogeneous), got {r!r}")


def _trace(chain, X, i, Y):
    """``Trace(X J_i Y^T)``."""
    return (X * pseudo_inertia(chain, i) * Y.T).trace()


def kinetic_energy(chain: SerialChain, i: int | None = None) -> sp.Expr:
    """Step 2: ``K_i = 1/2 sum_j sum_k Trace(U_ij J_i U_ik^T) qd_j qd_k`` of link i, or (no i)
    the whole chain's with its actuators, ``K_t = sum_i K_i + 1/2 sum_i I_ai qd_i**2``.

    >>> m, l, Ia = sp.symbols("m l I_a")
    >>> sp.trigsimp(kinetic_energy(SerialChain([Link(dh=(0, 0, l, 0), mass=m, actuator_inertia=Ia)])))
    I_a*qdot_1**2/2 + l**2*m*qdot_1**2/2
    """
    if i is None:
        actuators = sum(link.actuator_inertia * v**2 for link, v in zip(chain.links, chain.qd)) / 2
        return sum(kinetic_energy(chain, i) for i in range(1, chain.n + 1)) + actuators
    i = link_index(chain, i)
    return (
        sum(
            _trace(chain, U(chain, i, j), i, U(chain, i, k)) * chain.qd[j - 1] * chain.qd[k - 1]
            for j in range(1, i + 1)
            for k in range(1, i + 1)
        )
        / 2
    )


def _potential(chain, frames):
    """:func:`dynlib.formulas.potential_energy` of the links ``frames`` names (one-based), ``{j: X_j}``."""
    links = [chain.links[j - 1] for j in frames]
    return formulas.potential_energy(
        [link.mass for link in links],
        [tuple(link.com) for link in links],
        tuple(chain.gravity),
        [X.tolist() for X in frames.values()],
    )


def potential_energy(chain: SerialChain) -> sp.Expr:
    """Step 3: ``P = -sum_i m_i g^T T_i r_i`` (zero at the base origin), ``g^T = [g_x, g_y, g_z, 0]``.

    >>> m, l, g = sp.symbols("m l g")
    >>> potential_energy(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(0, -g, 0)))
    g*l*m*sin(q_1)
    """
    return sp.sympify(_potential(chain, dict(enumerate(frame_transforms(chain)[1:], start=1))))


def lagrangian(chain: SerialChain) -> sp.Expr:
    """Step 4, the Lagrangian ``L = K_t - P``.

    >>> m, l, g = sp.symbols("m l g")
    >>> sp.trigsimp(lagrangian(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))))
    l*m*(g*cos(q_1) + l*qdot_1**2/2)
    """
    return kinetic_energy(chain) - potential_energy(chain)


def time_derivative(chain: SerialChain, expr: sp.Expr) -> sp.Expr:
    """``d/dt`` of an expression in ``q, qd`` by the chain rule: ``sum dE/dq qd + dE/dqd qdd``.

    >>> chain = SerialChain([Link(dh=(0, 0, 1, 0))])
    >>> time_derivative(chain, chain.qd[0] * sp.cos(chain.q[0]))
    qddot_1*cos(q_1) - qdot_1**2*sin(q_1)
    """
    return sum(sp.diff(expr, a) * b for a, b in zip(chain.q + chain.qd, chain.qd + chain.qdd))


def lagrange_equations(chain: SerialChain) -> sp.Matrix:
    """Step 5 done literally: ``d/dt dL/dqd_i - dL/dq_i`` for each joint, an n x 1 matrix.

    >>> m, l, g = sp.symbols("m l g")
    >>> sp.simplify(lagrange_equations(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))))
    Matrix([[l*m*(g*sin(q_1) + l*qddot_1)]])
    """
    L = lagrangian(chain)
    return sp.Matrix([time_derivative(chain, sp.diff(L, v)) - sp.diff(L, x) for x, v in zip(chain.q, chain.qd)])


def mass_matrix(chain: SerialChain, q: object = None) -> sp.Matrix | np.ndarray:
    """The mass matrix ``D`` (the chapter's inertia coefficients, ``M`` of section 3.2) by the trace form.

    ``D_ik = sum_{j=max(i,k)}^n Trace(U_jk J_j U_ji^T) + delta_ik I_ai``. Without ``q``: an
    n x n SymPy matrix in the joint symbols ``q_1 ... q_n``. With states ``q`` of shape (n,) or
    (N, n): its numbers, (n, n) or (N, n, n), by the same traces (:func:`trace_terms`).

    Two unit point masses on unit links: ``D_11 = 3 + 2 cos(q_2)``, as in section 3.2.2.

    >>> two = SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))])
    >>> sp.trigsimp(mass_matrix(two))
    Matrix([
    [2*cos(q_2) + 3, cos(q_2) + 1],
    [  cos(q_2) + 1,            1]])
    >>> mass_matrix(two, [0.0, np.pi / 2]).round(12)
    array([[3., 1.],
           [1., 1.]])
    """
    if q is not None:
        (q,), one = checks.states(chain.n, q=q)
        D = np.concatenate([trace_terms(chain, block)[0] for (block,) in _blocks(q)])
        return D[0] if one else D
    n = chain.n

    def entry(i, k):
        links = sum(_trace(chain, U(chain, j, k + 1), j, U(chain, j, i + 1)) for j in range(max(i, k) + 1, n + 1))
        return links + (chain.links[i].actuator_inertia if i == k else 0)

    return sp.Matrix(n, n, entry)


def velocity_coefficients(chain: SerialChain) -> list[sp.Matrix]:
    """``H[i-1][k-1, m-1] = h_ikm = sum_{j=max(i,k,m)}^n Trace(U_jkm J_j U_ji^T)``.

    A list of n symmetric n x n matrices, one per joint; the velocity term of joint i is
    ``h_i = qd^T H[i-1] qd``.

    >>> two = SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))])
    >>> sp.trigsimp(velocity_coefficients(two)[1])
    Matrix([
    [sin(q_2), 0],
    [       0, 0]])
    """
    n = chain.n
    return [
        sp.Matrix(
            n,
            n,
            lambda k, m, i=i: sum(
                _trace(chain, U2(chain, j, k + 1, m + 1), j, U(chain, j, i)) for j in range(max(i, k + 1, m + 1), n + 1)
            ),
        )
        for i in range(1, n + 1)
    ]


def gravity_terms(chain: SerialChain, q: object = None) -> sp.Matrix | np.ndarray:
    """The gravity terms ``c`` (the chapter's ``c_i``, ``G`` of section 3.2) by the trace form.

    ``c_i = -sum_{j=i}^n m_j g^T U_ji r_j``. Without ``q``: an n x 1 SymPy matrix in
    ``q_1 ... q_n``; with states ``q`` of shape (n,) or (N, n): its numbers, (n,) or (N, n).

    With gravity along the base x axis, the pendulum's angle is measured from the downward
    vertical:

    >>> m, l, g = sp.symbols("m l g")
    >>> gravity_terms(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0)))
    Matrix([[g*l*m*sin(q_1)]])
    >>> gravity_terms(SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0)), [np.pi / 2])
    array([19.62])
    """
    if q is not None:
        (q,), one = checks.states(chain.n, q=q)
        c = np.concatenate([trace_terms(chain, block)[2] for (block,) in _blocks(q)])
        return c[0] if one else c
    # c_i = dP/dq_i: the potential energy's sum with dT_j/dq_i = U_ji in place of T_j
    return sp.Matrix(
        [_potential(chain, {j: U(chain, j, i) for j in range(i, chain.n + 1)}) for i in range(1, chain.n + 1)]
    )


def inverse_dynamics(
    chain: SerialChain, q: object = None, qd: object = None, qdd: object = None
) -> sp.Matrix | np.ndarray:
    """Joint torques (forces for prismatic joints) ``tau = D qdd + h + c`` by the trace form, (3.26).

    ``tau_i = sum_k D_ik qdd_k + sum_k sum_m h_ikm qd_k qd_m + c_i``. Without states: an n x 1
    SymPy matrix in the joint symbols ``q, qd, qdd`` (the chapter's equations of motion). With
    states ``q, qd, qdd`` of shape (n,) or (N, n), all three: the numbers, (n,) or (N, n), N m or N.

    >>> m, l, g = sp.symbols("m l g")
    >>> sp.trigsimp(inverse_dynamics(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))))
    Matrix([[l*m*(g*sin(q_1) + l*qddot_1)]])
    >>> slider = SerialChain([Link(dh=(0, 0, 0, 0), joint="P", mass=2.0)], gravity=(0, 0, -9.81))
    >>> inverse_dynamics(slider, [[0.1], [0.2]], [[0.0], [1.0]], [[1.0], [0.0]])
    array([[21.62],
           [19.62]])
    """
    given = [name for name, value in (("q", q), ("qd", qd), ("qdd", qdd)) if value is not None]
    if given and len(given) < 3:
        missing = ", ".join(name for name in ("q", "qd", "qdd") if name not in given)
        raise ValueError(f"{missing}: expected states for q, qd and qdd together, or none (symbolic); got {given}")
    if given:
        (q, qd, qdd), one = checks.states(chain.n, q=q, qd=qd, qdd=qdd)
        parts = []
        for q_, qd_, qdd_ in _blocks(q, qd, qdd):
            D, H, c = trace_terms(chain, q_)
            parts.append(np.einsum("nik,nk->ni", D, qdd_) + np.einsum("nikm,nk,nm->ni", H, qd_, qd_) + c)
        tau = np.concatenate(parts)
        return tau[0] if one else tau
    qd = sp.Matrix(chain.qd)
    velocity = sp.Matrix([(qd.T * Hi * qd)[0] for Hi in velocity_coefficients(chain)])
    return mass_matrix(chain) * sp.Matrix(chain.qdd) + velocity + gravity_terms(chain)


# --- numerically, for a batch of states ---------------------------------------------------

#: States per block in the numeric trace form, whose U_ijk array grows as N n^3.
BLOCK = 256


def _pseudo_inertias(chain):
    return chain.remember(
        "J numeric", lambda: np.array([np.array(pseudo_inertia(chain, i), dtype=float) for i in range(1, chain.n + 1)])
    )


def _U_arrays(chain, q):
    """``U[:, j, k] = U_{j+1, k+1}`` and ``U2[:, j, k, m]``, zero where a derivative index exceeds j."""
    T = frame_transforms(chain, q)
    n = chain.n
    Qs = np.array([np.array(_Q[link.joint], dtype=float) for link in chain.links])
    # dT_j/dq_k = Delta_k T_j with Delta_k = T_{k-1} Q_k T_{k-1}^{-1}: the chapter's U_jk.
    Delta = T[:, :-1] @ Qs @ np.linalg.inv(T[:, :-1])
    below = np.tril(np.ones((n, n)))  # below[j, k] = 1 when k <= j
    U_ = np.einsum("nkab,njbc->njkac", Delta, T[:, 1:]) * below[None, :, :, None, None]
    first = np.minimum.outer(np.arange(n), np.arange(n))
    last = np.maximum.outer(np.arange(n), np.arange(n))
    pairs = Delta[:, first] @ Delta[:, last]  # Delta_min(k,m) Delta_max(k,m)
    mask = (last[None, :, :] <= np.arange(n)[:, None, None]).astype(float)
    U2_ = np.einsum("nkmab,njbc->njkmac", pairs, T[:, 1:]) * mask[None, :, :, :, None, None]
    return U_, U2_


def trace_terms(chain: SerialChain, q: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The chapter's coefficients numerically, by the trace form: ``D, H, c`` for states ``q``.

    ``D[:, i, k] = D_ik``, ``H[:, i, k, m] = h_ikm``, ``c[:, i] = c_i`` (zero-based axes),
    with ``q`` of shape (N, n) (or (n,)); shapes (N, n, n), (N, n, n, n), (N, n).

    >>> two = SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))])
    >>> D, H, c = trace_terms(two, [[0.0, np.pi / 2]])
    >>> float(H[0, 0, 1, 1].round(12)), float(H[0, 1, 0, 0].round(12))  # h_122, h_211
    (-1.0, 1.0)
    """
    (q,), _ = checks.states(chain.n, q=q)
    U_, U2_ = _U_arrays(chain, q)
    J = _pseudo_inertias(chain)
    p, g = chain.numeric_parameters
    D = np.einsum("njkab,jbc,njiac->nik", U_, J, U_, optimize=True) + np.diag(p.actuator)
    H = np.einsum("njkmab,jbc,njiac->nikm", U2_, J, U_, optimize=True)
    # c_i = dP/dq_i: the potential energy's sum with dT_j/dq_i = U_ji in place of T_j (as symbolically)
    frames = np.moveaxis(U_, 0, -1)  # frames[j, i][r][k]: an array over the states
    c = np.stack(
        [
            np.broadcast_to(formulas.potential_energy(p.mass[i:], p.com[i:], g, frames[i:, i]), (len(q),))
            for i in range(chain.n)
        ],
        axis=-1,
    )
    return D, H, c


def _blocks(*arrays):
    return zip(*(np.array_split(a, max(1, len(a) // BLOCK)) for a in arrays))
