"""Kinematics of a serial chain: the DH link transforms ``A_i`` and the frames ``T_i``.

``T_i = A_1 ... A_i`` maps homogeneous frame-i coordinates to the base frame {0} (standard DH,
:mod:`dynlib.description`). Symbolic functions take one-based link indices, as the chapter;
:func:`frame_transforms` gives every frame, symbolically or numerically for a batch of states.
"""

import numpy as np
import sympy as sp

from dynlib import checks, formulas
from dynlib.description import Link, SerialChain  # noqa: F401  (Link: for the doctests)


def link_index(chain: SerialChain, i: object, what: str = "i", low: int = 1) -> int:
    """Check a one-based link index (as in the chapter), from ``low`` to ``n``.

    >>> chain = SerialChain([Link(dh=(0, 0, 1, 0))])
    >>> link_index(chain, 1)
    1
    >>> link_index(chain, 0)
    Traceback (most recent call last):
    ...
    ValueError: i: expected a link index from 1 to 1 (one-based, as in the chapter), got 0
    """
    if not (isinstance(i, (int, np.integer, sp.Integer)) and low <= i <= chain.n):
        raise ValueError(
            f"{what}: expected a link index from {low} to {chain.n} (one-based, as in the chapter), got {i!r}"
        )
    return int(i)


def dh_table(chain: SerialChain) -> sp.Matrix:
    """The DH table with the joint variables in place: rows ``(theta_i, d_i, a_i, alpha_i)``.

    >>> l = sp.Symbol("l")
    >>> dh_table(SerialChain([Link(dh=(0, 0, l, 0))]))
    Matrix([[q_1, 0, l, 0]])
    """
    rows = []
    for link, qi in zip(chain.links, chain.q):
        theta, d, a, alpha = link.dh
        rows.append([*formulas.joint_values(link.revolute, theta, d, qi), a, alpha])
    return sp.Matrix(rows)


def link_transform(chain: SerialChain, i: int) -> sp.Matrix:
    """``A_i = Rot(z, theta_i) Trans(0, 0, d_i) Trans(a_i, 0, 0) Rot(x, alpha_i)``, frame i in frame
    i-1, symbolic in ``q_i`` (one-based i; :func:`dynlib.formulas.dh_matrix` of row i of :func:`dh_table`).

    >>> link_transform(SerialChain([Link(dh=(0, 0, 1, 0))]), 1)
    Matrix([
    [cos(q_1), -sin(q_1), 0, cos(q_1)],
    [sin(q_1),  cos(q_1), 0, sin(q_1)],
    [       0,         0, 1,        0],
    [       0,         0, 0,        1]])
    >>> link_transform(SerialChain([Link(dh=(0, 0, 0, 0), joint="P")]), 1)[2, 3]
    q_1
    """
    i = link_index(chain, i)

    def build():
        theta, d, a, alpha = dh_table(chain).row(i - 1)
        return sp.Matrix(formulas.dh_matrix(sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha), a, d))

    return chain.remember(("A", i), build)


def _frame(chain, i):
    """``T_i = A_1 A_2 ... A_i`` symbolically (one-based i, checked by the caller); ``T_0 = E``."""
    return chain.remember(("T", i), lambda: sp.eye(4) if i == 0 else _frame(chain, i - 1) * link_transform(chain, i))


def frame_transforms(chain: SerialChain, q: object = None) -> tuple | np.ndarray:
    """The frames ``T_0 ... T_n`` (``T_i = A_1 A_2 ... A_i``, frame i in the base frame; ``T_0 = E``).

    Without ``q``: a tuple of n + 1 SymPy matrices in the joint symbols, so ``frame_transforms(chain)[i]``
    is the chapter's ``T_i``. With states ``q`` of shape (n,) or (N, n): their numbers, an array of
    shape (n + 1, 4, 4) or (N, n + 1, 4, 4).

    >>> two = SerialChain([Link(dh=(0, 0, 1, 0))] * 2)
    >>> sp.trigsimp(frame_transforms(two)[2][0, 3])
    cos(q_1) + cos(q_1 + q_2)
    >>> frame_transforms(two, [np.pi / 2, 0.0])[2][:3, 3].round(12) + 0.0
    array([0., 2., 0.])
    """
    if q is None:
        return tuple(_frame(chain, i) for i in range(chain.n + 1))
    (q,), one = checks.states(chain.n, q=q)
    T = _numeric_frames(chain, q)
    return T[0] if one else T


def _numeric_frames(chain, q):
    """:func:`frame_transforms` of checked states ``q`` of shape (N, n)."""
    p, _ = chain.numeric_parameters
    N = len(q)
    T = np.empty((N, chain.n + 1, 4, 4))
    T[:, 0] = np.eye(4)
    A = np.empty((N, 4, 4))
    for i in range(chain.n):
        theta, d = formulas.joint_values(p.revolute[i], p.theta[i], p.d[i], q[:, i])
        rows = formulas.dh_matrix(np.cos(theta), np.sin(theta), p.cos_alpha[i], p.sin_alpha[i], p.a[i], d)
        for r, row in enumerate(rows):
            for k, entry in enumerate(row):
                A[:, r, k] = entry
        T[:, i + 1] = T[:, i] @ A
    return T
