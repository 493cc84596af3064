"""The named systems of section 3.2, as symbolic models built with :mod:`dynlib.lagrange`.

- :func:`spring_mass_damper`: Fig 3-5, a mass ``M1`` hanging from a support ``M0`` on a
  spring ``k`` and damper ``c``, pushed apart by a force ``F`` (section 3.2.1);
- :func:`simple_pendulum`: Fig 3-6, a point mass ``m`` on a massless rod ``l``
  (section 3.2.2, part 1);
- :func:`two_link_arm`: Fig 3-7, point masses ``m1, m2`` at the ends of links of
  lengths ``d1, d2`` (section 3.2.2, part 2).

Each returns a :class:`dynlib.lagrange.LagrangeResult`. The kinematics
(:func:`pendulum_position`, :func:`two_link_positions`) and the energy of a point mass
(:func:`point_kinetic_energy`) they are built from are public too, for notebooks that
derive the same models step by step. Parameters are plain SymPy symbols (no
assumptions), so ``sympy.symbols("m l g")`` in a notebook gives the same symbols.
Conventions (``book/notation.md``): in the planar examples ``y`` points up and angles
are measured from the downward vertical, counter-clockwise positive; in the
spring-mass-damper the coordinates ``x0, x1`` point down, along gravity.
"""

import numpy as np
import sympy as sp
from scipy.special import ellipk

from dynlib import checks
from dynlib.lagrange import LagrangeResult, coordinates, lagrange_equations, t


def point_kinetic_energy(mass: object, x: sp.Expr, y: sp.Expr) -> sp.Expr:
    """Kinetic energy ``mass (xd^2 + yd^2) / 2`` of a point mass at ``(x(t), y(t))`` in the plane.

    ``x`` and ``y`` are expressions in the coordinates ``q_i(t)``; the result is expanded
    and passed through ``trigsimp``, so that ``cos^2 + sin^2`` collapses.

    >>> theta, = coordinates("theta")
    >>> m, l = sp.symbols("m l")
    >>> point_kinetic_energy(m, *pendulum_position(theta, l))
    l**2*m*Derivative(theta(t), t)**2/2
    """
    mass = checks.positive_scalar("mass", mass)
    x, y = checks.real_scalar("x", x), checks.real_scalar("y", y)
    return sp.trigsimp(sp.expand(mass * (x.diff(t) ** 2 + y.diff(t) ** 2) / 2))


def spring_mass_damper(free_support: bool = False) -> LagrangeResult:
    """Fig 3-5: Lagrange's equations of the spring-mass-damper, in either choice of coordinates.

    Energies as in section 3.2.1, with the damping coefficient ``c`` that the
    printed dissipation function omits (see the errata)::

        K = M1 x1d^2 / 2 + M0 x0d^2 / 2
        P = k (x1 - x0)^2 / 2 - M1 g x1 - M0 g x0
        D = c (x1d - x0d)^2 / 2
        W = F x1 - F x0

    Parameters
    ----------
    free_support : bool
        ``False`` (case 1): the support is fixed, ``x0 = 0``, and ``x1`` is the only
        coordinate. ``True`` (case 2): ``x1`` and ``x0`` are both coordinates, in that order.

    Returns
    -------
    LagrangeResult
        With symbols ``M1, M0, k, c, g, F`` (``M0`` only in case 2).

    >>> spring_mass_damper().equations[0]
    Eq(-M1*g + M1*Derivative(x1(t), (t, 2)) + c*Derivative(x1(t), t) + k*x1(t), F)
    """
    M0, M1, k, c, g, F = sp.symbols("M0 M1 k c g F")
    if free_support:
        x1, x0 = coordinates("x1 x0")
        q = [x1, x0]
    else:
        (x1,) = coordinates("x1")
        x0 = sp.Integer(0)
        q = [x1]
    K = M1 * x1.diff(t) ** 2 / 2 + M0 * x0.diff(t) ** 2 / 2
    P = k * (x1 - x0) ** 2 / 2 - M1 * g * x1 - M0 * g * x0
    D = c * (x1.diff(t) - x0.diff(t)) ** 2 / 2
    return lagrange_equations(K, P, q, dissipation=D, W=F * x1 - F * x0)


def pendulum_position(theta: sp.Expr, l: object) -> tuple[sp.Expr, sp.Expr]:
    """Position of the pendulum's mass, ``(l sin(theta), -l cos(theta))``, as a SymPy 2x1 matrix.

    (Numeric positions for drawing: :func:`dynlib.animate.arm_points`, same convention.)

    >>> theta = sp.Symbol("theta")
    >>> pendulum_position(theta, 2).T
    Matrix([[2*sin(theta), -2*cos(theta)]])
    """
    theta, l = checks.real_scalar("theta", theta), checks.positive_scalar("l", l)
    return sp.Matrix([l * sp.sin(theta), -l * sp.cos(theta)])


def simple_pendulum() -> LagrangeResult:
    """Fig 3-6: the simple pendulum, a mass ``m`` at the end of a massless rod ``l``.

    Coordinate ``theta`` from the downward vertical; the potential energy is zero at
    the pivot (``P = m g y``); a torque ``tau`` acts at the pivot. The result is
    ``m l^2 thetadd + m g l sin(theta) = tau``.

    Returns
    -------
    LagrangeResult
        With symbols ``m, l, g, tau``.

    >>> simple_pendulum().equations[0]
    Eq(g*l*m*sin(theta(t)) + l**2*m*Derivative(theta(t), (t, 2)), tau)
    """
    m, l, g, tau = sp.symbols("m l g tau")
    (theta,) = coordinates("theta")
    x, y = pendulum_position(theta, l)
    return lagrange_equations(point_kinetic_energy(m, x, y), m * g * y, [theta], forces=[tau])


def pendulum_period(amplitude: float, l: float, g: float) -> float:
    """Exact period (s) of the undamped simple pendulum released at rest from ``amplitude`` (rad).

    ``T = 4 sqrt(l / g) K(sin^2(amplitude / 2))`` with ``K`` the complete elliptic
    integral of the first kind in SciPy's parameter convention (``scipy.special.ellipk(m)``,
    ``m = k^2``). For small amplitudes it tends to ``2 pi sqrt(l / g)``; it grows without
    bound as the amplitude approaches ``pi`` (the upright position).

    Parameters
    ----------
    amplitude : float or array_like
        Release angle from the downward vertical, rad, with ``0 <= |amplitude| < pi``.
    l, g : float
        Rod length (m) and gravity (m/s^2), both > 0.

    >>> round(float(pendulum_period(1e-8, 1.0, 9.81) / (2 * np.pi / np.sqrt(9.81))), 12)
    1.0
    >>> round(float(pendulum_period(np.pi / 2, 1.0, 1.0)), 6)
    7.416299
    """
    try:
        amplitude = np.asarray(amplitude, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"amplitude: expected angles in rad, got {amplitude!r}") from None
    if not np.all(np.isfinite(amplitude) & (np.abs(amplitude) < np.pi)):
        raise ValueError(f"amplitude: expected finite angles with |amplitude| < pi rad, got {amplitude}")
    l, g = checks.positive_number("l", l), checks.positive_number("g", g)
    return 4 * np.sqrt(l / g) * ellipk(np.sin(amplitude / 2) ** 2)


def two_link_positions(theta1: sp.Expr, theta2: sp.Expr, d1: object, d2: object) -> tuple:
    """Elbow and tip positions of the two-link arm of Fig 3-7, as SymPy 2x1 matrices.

    ``elbow = (d1 sin theta1, -d1 cos theta1)``, ``tip = elbow + (d2 sin(theta1 + theta2),
    -d2 cos(theta1 + theta2))``: ``theta1`` from the downward vertical, ``theta2`` relative
    to link 1 (numerically: :func:`dynlib.animate.arm_points`).

    >>> elbow, tip = two_link_positions(0, sp.pi / 2, 1, sp.Rational(1, 2))
    >>> elbow.T, tip.T
    (Matrix([[0, -1]]), Matrix([[1/2, -1]]))
    """
    theta1, theta2 = checks.real_scalar("theta1", theta1), checks.real_scalar("theta2", theta2)
    d1, d2 = checks.positive_scalar("d1", d1), checks.positive_scalar("d2", d2)
    elbow = pendulum_position(theta1, d1)
    return elbow, elbow + pendulum_position(theta1 + theta2, d2)


def two_link_arm() -> LagrangeResult:
    """Fig 3-7: the two-link arm with point masses ``m1, m2`` at the link ends.

    Coordinates ``theta1`` (link 1 from the downward vertical) and ``theta2`` (link 2
    relative to link 1); link lengths ``d1, d2`` (the chapter also writes ``l1, l2``);
    potential energy zero at the shoulder; joint torques ``tau1, tau2`` (the chapter's
    ``T1, T2``).

    Returns
    -------
    LagrangeResult
        With symbols ``m1, m2, d1, d2, g, tau1, tau2``.

    >>> arm = two_link_arm()
    >>> arm.K.coeff(sp.cos(arm.q[1]))
    d1*d2*m2*Derivative(theta1(t), t)**2 + d1*d2*m2*Derivative(theta1(t), t)*Derivative(theta2(t), t)
    """
    m1, m2, d1, d2, g, tau1, tau2 = sp.symbols("m1 m2 d1 d2 g tau1 tau2")
    theta1, theta2 = coordinates("theta1 theta2")
    elbow, tip = two_link_positions(theta1, theta2, d1, d2)
    K = sp.expand(point_kinetic_energy(m1, *elbow) + point_kinetic_energy(m2, *tip))
    P = m1 * g * elbow[1] + m2 * g * tip[1]
    return lagrange_equations(K, P, [theta1, theta2], forces=[tau1, tau2])
