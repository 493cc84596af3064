"""Kinematics of a serial chain: the DH link transforms ``A_i`` and the frames ``T_i``.

``T_i = A_1 ... A_i`` maps homogeneous frame-i coordinates to the base frame {0} (standard DH,
:mod:`dynlib.description`). Symbolic functions take one-based link indices, as the chapter;
:func:`transforms` evaluates every frame numerically for a batch of states.
"""

import numpy as np
import sympy as sp

from dynlib import checks
from dynlib.description import ChainDescription, Link  # noqa: F401  (Link: for the doctests)


def dh_transform(theta: object, d: object, a: object, alpha: object) -> sp.Matrix:
    """``A = Rot(z, theta) Trans(0, 0, d) Trans(a, 0, 0) Rot(x, alpha)``, a 4x4 SymPy matrix.

    >>> dh_transform(sp.Symbol("theta"), 0, 1, 0)
    Matrix([
    [cos(theta), -sin(theta), 0, cos(theta)],
    [sin(theta),  cos(theta), 0, sin(theta)],
    [         0,           0, 1,          0],
    [         0,           0, 0,          1]])
    """
    theta, d, a, alpha = (checks.real_scalar(k, v) for k, v in zip(("theta", "d", "a", "alpha"), (theta, d, a, alpha)))
    c, s, ca, sa = sp.cos(theta), sp.sin(theta), sp.cos(alpha), sp.sin(alpha)
    return sp.Matrix([[c, -s * ca, s * sa, a * c], [s, c * ca, -c * sa, a * s], [0, sa, ca, d], [0, 0, 0, 1]])


def link_index(chain: ChainDescription, i: object, what: str = "i", low: int = 1) -> int:
    """Check a one-based link index (as in the chapter), from ``low`` to ``n``.

    >>> chain = ChainDescription.build([Link(dh=(0, 0, 1, 0))])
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


def dh_table(chain: ChainDescription) -> sp.Matrix:
    """The DH table with the joint variables in place: rows ``(theta_i, d_i, a_i, alpha_i)``.

    >>> l = sp.Symbol("l")
    >>> dh_table(ChainDescription.build([Link(dh=(0, 0, l, 0))]))
    Matrix([[q_1, 0, l, 0]])
    """
    rows = []
    for link, qi in zip(chain.links, chain.q):
        theta, d, a, alpha = link.dh
        rows.append([theta + qi, d, a, alpha] if link.revolute else [theta, d + qi, a, alpha])
    return sp.Matrix(rows)


def link_transform(chain: ChainDescription, i: int) -> sp.Matrix:
    """``A_i``, frame i in frame i-1, symbolic in ``q_i`` (one-based i).

    >>> link_transform(ChainDescription.build([Link(dh=(0, 0, 0, 0), joint="P")]), 1)[2, 3]
    q_1
    """
    i = link_index(chain, i)
    return chain.remember(("A", i), lambda: dh_transform(*dh_table(chain).row(i - 1)))


def frame_transform(chain: ChainDescription, i: int) -> sp.Matrix:
    """``T_i = A_1 A_2 ... A_i``, frame i in the base frame; ``T_0`` is the identity.

    >>> two = ChainDescription.build([Link(dh=(0, 0, 1, 0))] * 2)
    >>> sp.trigsimp(frame_transform(two, 2)[0, 3])
    cos(q_1) + cos(q_1 + q_2)
    """
    i = link_index(chain, i, low=0)
    return chain.remember(
        ("T", i), lambda: sp.eye(4) if i == 0 else frame_transform(chain, i - 1) * link_transform(chain, i)
    )


def transforms(chain: ChainDescription, q: object) -> np.ndarray:
    """``T_0 ... T_n`` numerically: shape (N, n + 1, 4, 4), or (n + 1, 4, 4) for one state ``(n,)``.

    >>> pendulum = ChainDescription.build([Link(dh=(0, 0, 1, 0))])
    >>> transforms(pendulum, [np.pi / 2])[1][:3, 3].round(12) + 0.0
    array([0., 1., 0.])
    """
    (q,), one = checks.states(chain.n, q=q)
    T = batch_transforms(chain, q)
    return T[0] if one else T


def batch_transforms(chain: ChainDescription, q: np.ndarray) -> np.ndarray:
    """:func:`transforms` for checked states of shape (N, n), without the checks (for algorithms).

    >>> batch_transforms(ChainDescription.build([Link(dh=(0, 0, 1, 0))]), np.zeros((2, 1))).shape
    (2, 2, 4, 4)
    """
    p, _ = chain.numeric_parameters
    N = len(q)
    T = np.empty((N, chain.n + 1, 4, 4))
    T[:, 0] = np.eye(4)
    for i in range(chain.n):
        theta = p.theta[i] + (q[:, i] if p.revolute[i] else 0.0)
        d = p.d[i] + (0.0 if p.revolute[i] else q[:, i])
        c, s = np.cos(theta) * np.ones(N), np.sin(theta) * np.ones(N)
        ca, sa = p.cos_alpha[i], p.sin_alpha[i]
        A = np.zeros((N, 4, 4))
        A[:, 0] = np.stack([c, -s * ca, s * sa, p.a[i] * c], axis=-1)
        A[:, 1] = np.stack([s, c * ca, -c * sa, p.a[i] * s], axis=-1)
        A[:, 2, 1], A[:, 2, 2], A[:, 2, 3], A[:, 3, 3] = sa, ca, d, 1.0
        T[:, i + 1] = T[:, i] @ A
    return T
