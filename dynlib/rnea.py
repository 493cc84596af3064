"""Recursive Newton-Euler inverse dynamics (Luh, Walker & Paul 1980), vectorized over states.

The recursion of Luh, Walker and Paul, in the chapter's standard DH convention: frame i
sits at the far end of link i and ``A_i = Rot(z, theta_i) Trans(0, 0, d_i) Trans(a_i, 0, 0)
Rot(x, alpha_i)``, so ``R_i = Rot(z, theta_i) Rot(x, alpha_i)`` turns frame-i coordinates
into frame-(i-1) coordinates. Every vector of link i is expressed in frame i:

- forward pass (base to tip): angular velocity ``w_i`` and acceleration ``wd_i``, linear
  acceleration ``vd_i`` of the origin of frame i, and of the centre of mass;
- backward pass (tip to base): the force ``f_i`` and the moment ``n_i`` (about the origin
  of frame i-1) that link i-1 exerts on link i; the joint torque is the component of
  ``n_i`` (revolute) or ``f_i`` (prismatic) along the joint axis ``z_{i-1}``, plus the
  actuator term ``I_ai qdd_i``.

Gravity enters as an upward acceleration of the base, ``vd_0 = -g``.

Each vector is a tuple of three components, and each component is an array over all
states at once (shape ``(N,)``), so one pass of the recursion serves a whole batch. The
same code runs on SymPy expressions: :mod:`dynlib.codegen` calls :func:`recursion` with
symbols to build the closed-form equations, passing a ``let`` hook that names every
intermediate component (shared subexpressions, as a compiler would keep them).
"""

from collections.abc import Callable, Sequence
from dataclasses import dataclass

import numpy as np

from dynlib.formulas import _minus, _mul, _plus, joint_values


@dataclass(frozen=True)
class Parameters:
    """The constants of a chain, one entry per link (0-based), as the recursion needs them.

    ``revolute[i]`` is True for a revolute joint; ``theta[i]``, ``d[i]`` are the DH values
    (joint offsets: the joint variable is added to ``theta`` or ``d``); ``a[i]``;
    ``cos_alpha[i]``, ``sin_alpha[i]``; ``mass[i]``; ``com[i]`` the centre of mass in frame
    i; ``inertia[i]`` the 3x3 tensor about the centre of mass in frame i's axes (nested
    tuples); ``actuator[i]`` the actuator inertia ``I_ai``. Numbers or SymPy expressions.
    """

    revolute: tuple
    theta: tuple
    d: tuple
    a: tuple
    cos_alpha: tuple
    sin_alpha: tuple
    mass: tuple
    com: tuple
    inertia: tuple
    actuator: tuple


def _cross(u, v):
    return (
        _minus(_mul(u[1], v[2]), _mul(u[2], v[1])),
        _minus(_mul(u[2], v[0]), _mul(u[0], v[2])),
        _minus(_mul(u[0], v[1]), _mul(u[1], v[0])),
    )


def _add(*vectors):
    return tuple(_plus(*parts) for parts in zip(*vectors))


def _scale(k, v):
    return tuple(_mul(k, x) for x in v)


def _to_link(c, s, ca, sa, v):
    """``R^T v``: frame-(i-1) coordinates to frame i, with ``R = Rot(z, theta) Rot(x, alpha)``."""
    x, y = _plus(_mul(c, v[0]), _mul(s, v[1])), _minus(_mul(c, v[1]), _mul(s, v[0]))
    return (x, _plus(_mul(ca, y), _mul(sa, v[2])), _minus(_mul(ca, v[2]), _mul(sa, y)))


def _to_parent(c, s, ca, sa, v):
    """``R v``: frame-i coordinates to frame i-1."""
    y, z = _minus(_mul(ca, v[1]), _mul(sa, v[2])), _plus(_mul(sa, v[1]), _mul(ca, v[2]))
    return (_minus(_mul(c, v[0]), _mul(s, y)), _plus(_mul(s, v[0]), _mul(c, y)), z)


def _times(matrix, v):
    return tuple(_plus(*(_mul(matrix[r][k], v[k]) for k in range(3))) for r in range(3))


def _identity(value):
    return value


def recursion(
    p: Parameters,
    q: Sequence,
    qd: Sequence,
    qdd: Sequence,
    gravity: Sequence,
    sin: Callable = np.sin,
    cos: Callable = np.cos,
    let: Callable = _identity,
) -> list:
    """Joint forces of the recursive Newton-Euler algorithm, for any kind of number.

    Parameters
    ----------
    p : Parameters
    q, qd, qdd : sequences of n values (arrays of shape (N,), floats or SymPy expressions)
        Joint positions, velocities and accelerations, one entry per joint.
    gravity : 3 values, the gravitational acceleration in base coordinates (m/s^2).
    sin, cos : the functions to use (NumPy's or SymPy's).
    let : called on every intermediate component; returns what to use in its place.

    Returns
    -------
    list of n joint forces (N m for revolute, N for prismatic joints).

    A point mass of 2 kg at 0.5 m on a horizontal revolute arm holds 2 * 9.81 * 0.5 N m:

    >>> p = Parameters((True,), (0.0,), (0.0,), (0.5,), (1.0,), (0.0,), (2.0,),
    ...                ((0.0, 0.0, 0.0),), (((0.0,) * 3,) * 3,), (0.0,))
    >>> [round(float(t), 6) for t in recursion(p, [0.0], [0.0], [0.0], (0.0, -9.81, 0.0))]
    [9.81]
    """
    n = len(p.mass)
    w = wd = (0, 0, 0)
    vd = tuple(-gk for gk in gravity)
    rotations, offsets, forces, moments = [], [], [], []
    for i in range(n):
        theta, d = joint_values(p.revolute[i], p.theta[i], p.d[i], q[i])
        c, s = let(cos(theta)), let(sin(theta))
        ca, sa = p.cos_alpha[i], p.sin_alpha[i]
        rotation = (c, s, ca, sa)
        offset = tuple(map(let, (p.a[i], _mul(sa, d), _mul(ca, d))))  # origin i seen from origin i-1
        if p.revolute[i]:
            spin = (0, 0, qd[i])
            w_new = tuple(map(let, _to_link(*rotation, _add(w, spin))))
            wd = tuple(map(let, _to_link(*rotation, _add(wd, (0, 0, qdd[i]), _cross(w, spin)))))
            w = w_new
            vd = _add(_to_link(*rotation, vd), _cross(wd, offset), _cross(w, _cross(w, offset)))
        else:
            w = tuple(map(let, _to_link(*rotation, w)))
            wd = tuple(map(let, _to_link(*rotation, wd)))
            slide = _to_link(*rotation, (0, 0, qd[i]))
            vd = _add(
                _to_link(*rotation, _add(vd, (0, 0, qdd[i]))),
                _cross(wd, offset),
                _scale(2, _cross(w, slide)),
                _cross(w, _cross(w, offset)),
            )
        vd = tuple(map(let, vd))
        com = p.com[i]
        # Named before scaling by the mass, so that SymPy does not distribute m over each term.
        acc_com = tuple(map(let, _add(_cross(wd, com), _cross(w, _cross(w, com)), vd)))
        force = tuple(map(let, _scale(p.mass[i], acc_com)))
        inertia = p.inertia[i]
        moment = tuple(
            map(let, _add(_times(inertia, wd), _cross(w, _times(inertia, w)), _cross(_add(offset, com), force)))
        )
        rotations.append(rotation)
        offsets.append(offset)
        forces.append(force)
        moments.append(moment)

    tau = [0] * n
    f = nm = (0, 0, 0)
    for i in reversed(range(n)):
        if i < n - 1:
            f = _to_parent(*rotations[i + 1], f)
            nm = _add(_to_parent(*rotations[i + 1], nm), _cross(offsets[i], f))
        f = tuple(map(let, _add(f, forces[i])))
        nm = tuple(map(let, _add(nm, moments[i])))
        _, _, ca, sa = rotations[i]
        along = nm if p.revolute[i] else f
        tau[i] = let(_plus(_mul(sa, along[1]), _mul(ca, along[2]), _mul(p.actuator[i], qdd[i])))
    return tau


def rnea(p: Parameters, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray, gravity: Sequence) -> np.ndarray:
    """Inverse dynamics by recursive Newton-Euler for a batch of states, with NumPy.

    Parameters
    ----------
    p : Parameters (numbers)
    q, qd, qdd : ndarray, shape (N, n)
    gravity : 3 numbers, m/s^2, in base coordinates

    Returns
    -------
    ndarray, shape (N, n): joint torques (N m) or forces (N).

    >>> p = Parameters((True,), (0.0,), (0.0,), (0.5,), (1.0,), (0.0,), (2.0,),
    ...                ((0.0, 0.0, 0.0),), (((0.0,) * 3,) * 3,), (0.0,))
    >>> rnea(p, np.zeros((2, 1)), np.zeros((2, 1)), np.array([[0.0], [1.0]]), (0, -9.81, 0))
    array([[ 9.81],
           [10.31]])
    """
    tau = recursion(p, q.T, qd.T, qdd.T, tuple(float(g) for g in gravity))
    return np.stack([np.broadcast_to(t, q.shape[:1]) for t in tau], axis=-1)
