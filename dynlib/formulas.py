"""A chain's formulas, each written once, for floats, NumPy arrays and SymPy expressions alike.

The kinematics (:mod:`dynlib.kinematics`), the chapter's trace form (:mod:`dynlib.trace_form`),
the Newton-Euler recursion (:mod:`dynlib.rnea`), its chain-level numerics
(:mod:`dynlib.newton_euler`) and the closed form (:mod:`dynlib.codegen`) all call these, so a
formula cannot drift between them:

- :func:`joint_values`: where the joint variable goes, ``theta_i + q_i`` (revolute) or
  ``d_i + q_i`` (prismatic);
- :func:`dh_matrix`: the link transform ``A_i = Rot(z, theta_i) Trans(0, 0, d_i)
  Trans(a_i, 0, 0) Rot(x, alpha_i)`` (standard DH, as in the chapter), from the cosines and
  sines of its angles;
- :func:`potential_energy`: ``P = -sum_i m_i g^T T_i r_i`` with ``r_i`` the centre of mass of
  link i in frame i (homogeneous) and ``g^T = [g_x, g_y, g_z, 0]``;
- :func:`kinetic_energy`: ``K = 1/2 qd^T D qd`` from the mass matrix ``D``.

Each works entry by entry with ``+``, ``-`` and ``*`` only: an entry may be a Python or NumPy
float, an array over a batch of states (shape ``(N,)``), or a SymPy expression. A matrix is a
sequence of rows (``M[r][k]``): a SymPy matrix's ``tolist()``, or a NumPy array whose first two
axes are the matrix's. Additions of 0 and multiplications by 0 and 1 are skipped when these are
plain constants (a zero offset, a right-angle twist, a gravity along one axis), so the numbers
do no work the geometry makes unnecessary, as SymPy does on symbols.
"""

from collections.abc import Sequence

import numpy as np


def _constant(x, value):
    return not isinstance(x, np.ndarray) and x == value


def _mul(a, b):
    if _constant(a, 0) or _constant(b, 0):
        return 0
    if _constant(a, 1):
        return b
    if _constant(b, 1):
        return a
    return a * b


def _plus(*terms):
    kept = [t for t in terms if not _constant(t, 0)]
    if not kept:
        return 0
    total = kept[0]
    for term in kept[1:]:
        total = total + term
    return total


def _minus(a, b):
    if _constant(b, 0):
        return a
    if _constant(a, 0):
        return -b
    return a - b


def joint_values(revolute: bool, theta: object, d: object, q: object) -> tuple:
    """``(theta, d)`` of a link with its joint variable in place: ``theta + q`` or ``d + q``.

    ``theta`` and ``d`` are the DH offsets (their values at ``q = 0``); ``revolute`` is True for a
    revolute joint, False for a prismatic one.

    >>> joint_values(True, 0.5, 0.2, 1.0), joint_values(False, 0.5, 0.2, 1.0)
    ((1.5, 0.2), (0.5, 1.2))
    >>> import sympy as sp
    >>> joint_values(True, 0, sp.Symbol("d"), sp.Symbol("q"))
    (q, d)
    """
    return (_plus(theta, q), d) if revolute else (theta, _plus(d, q))


def dh_matrix(
    cos_theta: object, sin_theta: object, cos_alpha: object, sin_alpha: object, a: object, d: object
) -> tuple:
    """``A = Rot(z, theta) Trans(0, 0, d) Trans(a, 0, 0) Rot(x, alpha)`` as four rows of four entries.

    Written out (``c, s`` for ``theta``, ``ca, sa`` for ``alpha``)::

        [c, -s ca,  s sa, a c]
        [s,  c ca, -c sa, a s]
        [0,    sa,    ca,   d]
        [0,     0,     0,   1]

    >>> import sympy as sp
    >>> c, s, a, d = sp.symbols("c s a d")
    >>> sp.Matrix(dh_matrix(c, s, 1, 0, a, d))  # alpha = 0
    Matrix([
    [c, -s, 0, a*c],
    [s,  c, 0, a*s],
    [0,  0, 1,   d],
    [0,  0, 0,   1]])
    """
    c, s, ca, sa = cos_theta, sin_theta, cos_alpha, sin_alpha
    return ((c, -s * ca, s * sa, a * c), (s, c * ca, -c * sa, a * s), (0, sa, ca, d), (0, 0, 0, 1))


def potential_energy(mass: Sequence, com: Sequence, gravity: Sequence, frames: Sequence) -> object:
    """``P = -sum_i m_i g^T T_i [r_i; 1]``: the chain's potential energy, zero at the base origin.

    ``mass[i]`` and ``com[i]`` (3 values, frame i) are link i's; ``gravity`` is the vector g
    (3 values, base coordinates); ``frames[i]`` is ``T_i`` (at least its top three rows, each of
    four entries). Given the derivatives ``dT_j/dq_i`` as frames instead, the same sum is the
    gravity term ``c_i`` of the chapter's equations (3.3.1).

    A point mass of 2 kg, 0.5 m along x, with gravity along -x: ``P = 2 * 9.81 * 0.5``.

    >>> identity = [[1.0, 0.0, 0.0, 0.0], [0.0, 1.0, 0.0, 0.0], [0.0, 0.0, 1.0, 0.0]]
    >>> float(potential_energy([2.0], [(0.5, 0.0, 0.0)], (-9.81, 0.0, 0.0), [identity]))
    9.81
    """
    total = 0
    for m, r, T in zip(mass, com, frames):
        moment = (*(_mul(m, x) for x in r), m)  # m_i [r_i; 1], the last column of the pseudo-inertia
        row = [_plus(*(_mul(gravity[j], T[j][k]) for j in range(3))) for k in range(4)]  # g^T T_i
        total = _minus(total, _plus(*(_mul(row[k], moment[k]) for k in range(4))))
    return total


def kinetic_energy(mass_matrix: Sequence, qd: Sequence) -> object:
    """``K = 1/2 qd^T D qd``: the kinetic energy from the mass matrix ``D`` (n rows of n entries).

    Summed as ``1/2 sum_k (sum_i qd_i D_ik) qd_k``, the order of SymPy's ``(qd^T D) qd``. Two
    unit masses, one moving at 2 m/s: ``K = 2``.

    >>> float(kinetic_energy([[1.0, 0.0], [0.0, 1.0]], [2.0, 0.0]))
    2.0
    """
    n = len(qd)
    row = [_plus(*(_mul(qd[i], mass_matrix[i][k]) for i in range(n))) for k in range(n)]  # qd^T D
    return _plus(*(_mul(row[k], qd[k]) for k in range(n))) / 2
