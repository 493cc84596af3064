"""Lagrange's equations (section 3.2), derived symbolically.

Two steps, each returning plain SymPy objects a notebook can display (binding numbers to the
result, for simulation, is :mod:`dynlib.numeric_models`'s job):

1. :func:`lagrange_equations` takes the energies ``K``, ``P``, an optional Rayleigh
   dissipation function (the chapter's ``D``, here the argument ``dissipation``) and the
   applied forces (as virtual work ``W`` or as generalized forces) over generalized
   coordinates ``q_i(t)`` and returns every intermediate quantity of (3.9)-(3.10) in a
   :class:`LagrangeResult`.
2. :func:`linear_form` (spring-mass-damper: mass, damping and stiffness matrices) or
   :func:`manipulator_form` (``M(q) qdd + C(q, qd) qd + G(q) = tau`` and the chapter's
   coefficients ``D_ij``, ``D_ijk``, ``D_i``) rearrange the equations.

Sign convention (the chapter's, section 3.2.1), for every coordinate ``q_i``::

    d/dt dK/dqd_i - dK/dq_i + dD/dqd_i + dP/dq_i = dW/dq_i          (= Q_i)

with ``D`` the dissipation function, which, with ``L = K - P`` (3.9) and ``P``
independent of the velocities, is ``d/dt dL/dqd_i - dL/dq_i + dD/dqd_i = Q_i``: (3.10)
extended by dissipation. In code the dissipation function is always called
``dissipation``: the name ``D`` belongs to the chapter's inertia coefficients ``D_ij``.
``Q_i`` is the generalized force (a force for a linear coordinate, a torque for an
angle); the chapter calls it ``F_i``, ``tau_i`` or ``T_i``.
"""

from collections.abc import Sequence
from dataclasses import dataclass
from typing import NamedTuple

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics.mechanics import dynamicsymbols

#: The time symbol every coordinate depends on (SymPy mechanics' own, so that
#: ``sympy.physics.vector.vlatex`` prints time derivatives as dots).
t = dynamicsymbols._t


def coordinates(names: str) -> tuple:
    """Generalized coordinates: undefined functions of the time :data:`t`.

    Parameters
    ----------
    names : str
        Names separated by spaces or commas, e.g. ``"theta1 theta2"``.

    Returns
    -------
    tuple of sympy expressions ``q_i(t)``, always a tuple, even for one name.

    >>> theta, = coordinates("theta")
    >>> theta
    theta(t)
    >>> theta.diff(t)
    Derivative(theta(t), t)
    """
    found = dynamicsymbols(names, seq=True)
    return tuple(found)


@dataclass(frozen=True)
class LagrangeResult:
    """Every step of Lagrange's equations (3.9)-(3.10) for one system.

    All vectors are ``n x 1`` SymPy matrices, entry ``i`` for coordinate ``q[i]``.

    Attributes
    ----------
    q, qd, qdd : tuple
        The coordinates ``q_i(t)`` and their first and second time derivatives.
    K, P : sympy.Expr
        Kinetic energy, potential energy.
    dissipation : sympy.Expr
        The Rayleigh dissipation function (the chapter's ``D``; 0 if none).
    W : sympy.Expr or None
        Virtual work of the applied forces, or ``None`` if the generalized forces
        were given directly.
    L : sympy.Expr
        The Lagrangian ``K - P`` (3.9).
    dL_dqd, ddt_dL_dqd, dL_dq : sympy.Matrix
        ``dL/dqd_i``, its time derivative ``d/dt dL/dqd_i``, and ``dL/dq_i``.
    dK_dq, dP_dq, ddissipation_dqd : sympy.Matrix
        The chapter's separate terms ``dK/dq_i``, ``dP/dq_i``, ``dD/dqd_i``
        (``dL/dqd_i = dK/dqd_i`` because ``P`` does not depend on velocities).
    Q : sympy.Matrix
        Generalized forces ``dW/dq_i`` (or as given).
    lhs : sympy.Matrix
        ``d/dt dL/dqd_i - dL/dq_i + dD/dqd_i``, expanded.
    equations : tuple of sympy.Eq
        ``Eq(lhs_i, Q_i)``, one per coordinate.

    >>> x, = coordinates("x")
    >>> lagrange_equations(x.diff(t)**2 / 2, 0, [x]).L
    Derivative(x(t), t)**2/2
    """

    q: tuple
    qd: tuple
    qdd: tuple
    K: sp.Expr
    P: sp.Expr
    dissipation: sp.Expr
    W: object
    L: sp.Expr
    dL_dqd: sp.Matrix
    ddt_dL_dqd: sp.Matrix
    dL_dq: sp.Matrix
    dK_dq: sp.Matrix
    dP_dq: sp.Matrix
    ddissipation_dqd: sp.Matrix
    Q: sp.Matrix
    lhs: sp.Matrix
    equations: tuple


def _check_coordinates(q):
    if isinstance(q, sp.Basic) and not isinstance(q, sp.MatrixBase):
        q = [q]
    q = tuple(sp.sympify(qi) for qi in q)
    if not q:
        raise ValueError("q: expected at least one generalized coordinate, got none")
    for i, qi in enumerate(q):
        if not (isinstance(qi, AppliedUndef) and qi.args == (t,)):
            raise ValueError(
                f"q[{i}] = {qi}: a generalized coordinate must be an undefined function of "
                f"time t only, e.g. coordinates('x'); got {type(qi).__name__} {qi}"
            )
    if len(set(q)) != len(q):
        raise ValueError(f"q: coordinates must be distinct, got {q}")
    return q


def _velocities_in(expr, qd):
    return [v for v in qd if expr.has(v)]


def lagrange_equations(
    K: object, P: object, q: object, *, dissipation: object = 0, W: object = None, forces: Sequence | None = None
) -> LagrangeResult:
    """Lagrange's equations (3.10), with dissipation, and every intermediate step.

    For each coordinate ``q_i`` (the chapter's form, section 3.2.1)::

        d/dt dK/dqd_i - dK/dq_i + dD/dqd_i + dP/dq_i = Q_i,   Q_i = dW/dq_i

    Parameters
    ----------
    K : sympy expression
        Kinetic energy in terms of ``q_i(t)`` and their time derivatives.
    P : sympy expression
        Potential energy; it must not depend on velocities.
    q : sequence of ``q_i(t)`` (see :func:`coordinates`), or one of them
        The generalized coordinates, in the order of the equations.
    dissipation : sympy expression, optional
        Rayleigh dissipation function (the chapter's ``D``), e.g. ``c * xd**2 / 2`` for a
        damper ``c``.
    W : sympy expression, optional
        Work of the applied forces written as a function of the coordinates, e.g.
        ``F*x1 - F*x0`` (each force times the displacement of its point of
        application); the generalized forces are ``Q_i = dW/dq_i``, which is right
        when the forces themselves do not depend on the coordinates.
    forces : sequence of sympy expressions, optional
        The generalized forces ``Q_i`` directly (e.g. joint torques ``tau_i``).
        Give ``W`` or ``forces``, not both; with neither, ``Q = 0``.

    Returns
    -------
    LagrangeResult

    Raises
    ------
    ValueError
        If a coordinate is not a function of time only, ``forces`` has the wrong
        length, both ``W`` and ``forces`` are given, or ``P`` depends on a velocity.

    Example: a mass ``m`` on a spring ``k`` pushed by a force ``F``.

    >>> x, = coordinates("x")
    >>> m, k, F = sp.symbols("m k F")
    >>> result = lagrange_equations(m * x.diff(t)**2 / 2, k * x**2 / 2, [x], W=F * x)
    >>> result.equations[0]
    Eq(k*x(t) + m*Derivative(x(t), (t, 2)), F)
    """
    q = _check_coordinates(q)
    n = len(q)
    qd = tuple(qi.diff(t) for qi in q)
    qdd = tuple(qi.diff(t, 2) for qi in q)
    K, P, dissipation = (sp.sympify(e) for e in (K, P, dissipation))
    moving = _velocities_in(P, qd)
    if moving:
        raise ValueError(f"P: the potential energy must not depend on velocities; it contains {moving}")
    if W is not None and forces is not None:
        raise ValueError("give the applied forces either as virtual work W or as forces, not both")
    if forces is not None:
        if isinstance(forces, sp.Basic) and not isinstance(forces, sp.MatrixBase):
            forces = [forces]
        forces = list(forces)
        if len(forces) != n:
            raise ValueError(f"forces: expected {n} generalized forces (one per coordinate), got {len(forces)}")
        Q = sp.Matrix([sp.sympify(f) for f in forces])
    elif W is not None:
        W = sp.sympify(W)
        Q = sp.Matrix([W.diff(qi) for qi in q])
    else:
        Q = sp.zeros(n, 1)

    L = K - P
    dL_dqd = sp.Matrix([L.diff(v) for v in qd])
    ddt_dL_dqd = dL_dqd.diff(t)
    dL_dq = sp.Matrix([L.diff(qi) for qi in q])
    dK_dq = sp.Matrix([K.diff(qi) for qi in q])
    dP_dq = sp.Matrix([P.diff(qi) for qi in q])
    ddissipation_dqd = sp.Matrix([dissipation.diff(v) for v in qd])
    lhs = (ddt_dL_dqd - dL_dq + ddissipation_dqd).applyfunc(sp.expand)
    equations = tuple(sp.Eq(lhs[i], Q[i]) for i in range(n))
    return LagrangeResult(
        q=q,
        qd=qd,
        qdd=qdd,
        K=K,
        P=P,
        dissipation=dissipation,
        W=W,
        L=L,
        dL_dqd=dL_dqd,
        ddt_dL_dqd=ddt_dL_dqd,
        dL_dq=dL_dq,
        dK_dq=dK_dq,
        dP_dq=dP_dq,
        ddissipation_dqd=ddissipation_dqd,
        Q=Q,
        lhs=lhs,
        equations=equations,
    )


class LinearForm(NamedTuple):
    """``mass qdd + damping qd + stiffness q = force`` for a linear system.

    Unpacks as the textbook's ``M, C, K, f`` (``K`` there the stiffness, not the kinetic
    energy; the field names say which).

    >>> LinearForm(sp.eye(1), sp.zeros(1), 2 * sp.eye(1), sp.zeros(1, 1)).stiffness
    Matrix([[2]])
    """

    mass: sp.Matrix
    damping: sp.Matrix
    stiffness: sp.Matrix
    force: sp.Matrix


def linear_form(result: LagrangeResult) -> LinearForm:
    """Mass, damping and stiffness matrices of a linear system.

    Rearranges ``result.lhs = result.Q`` as ``M qdd + C qd + K q = f`` (mass, damping,
    stiffness, force), where ``f``
    collects every term free of the coordinates (applied forces, and gravity when
    the potential energy has a term linear in a coordinate).

    Parameters
    ----------
    result : LagrangeResult

    Returns
    -------
    LinearForm ``(mass, damping, stiffness, force)``: ``n x n``, ``n x n``, ``n x n`` and ``n x 1``.

    Raises
    ------
    ValueError
        If an equation is not linear in the coordinates, velocities and accelerations
        (the message names the coordinate).

    >>> x, = coordinates("x")
    >>> m, c, k, F, g = sp.symbols("m c k F g")
    >>> xd = x.diff(t)
    >>> r = lagrange_equations(m*xd**2/2, k*x**2/2 - m*g*x, [x], dissipation=c*xd**2/2, W=F*x)
    >>> linear_form(r)
    LinearForm(mass=Matrix([[m]]), damping=Matrix([[c]]), stiffness=Matrix([[k]]), force=Matrix([[F + g*m]]))
    """
    residual = result.lhs - result.Q
    states = (result.qdd, result.qd, result.q)
    blocks = [residual.jacobian(list(s)) for s in states]
    every = [v for s in states for v in s]
    for block in blocks:
        for i in range(block.rows):
            for j in range(block.cols):
                if block[i, j].has(*every):
                    raise ValueError(
                        f"equation of {result.q[i]} is not linear in {result.q[j]}, its "
                        f"velocity or acceleration: coefficient {block[i, j]}"
                    )
    at_rest = residual.xreplace({v: 0 for v in every})
    mass, damping, stiffness = blocks
    return LinearForm(mass=mass, damping=damping, stiffness=stiffness, force=(-at_rest).applyfunc(sp.expand))


@dataclass(frozen=True)
class ManipulatorForm:
    """``M(q) qdd + C(q, qd) qd + G(q) + R(q, qd) = tau``, and the chapter's coefficients.

    Attributes
    ----------
    q, qd, qdd : tuple
        Coordinates ``q_i(t)`` and their derivatives.
    mass_matrix : sympy.Matrix, ``n x n``
        ``M``: ``M_ij = d^2 K / dqd_i dqd_j``; the chapter's ``D_ij``.
    christoffel : tuple of n sympy.Matrix, each ``n x n``
        ``christoffel[i][j, k]`` is the Christoffel symbol of the first kind::

            D_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)

        the chapter's ``D_ijk`` (zero-based here), symmetric in ``j, k``. The equation
        of ``q_i`` contains ``sum_j sum_k D_ijk qd_j qd_k``, so a product
        ``qd_j qd_k`` with ``j != k`` appears twice, once with ``D_ijk`` and once
        with ``D_ikj``: the coefficient of the product ``qd_1 qd_2`` in ``tau_1`` is
        ``D_112 + D_121 = 2 D_112``. ``D_ijj`` are centripetal coefficients,
        ``D_ijk`` (``j != k``) Coriolis coefficients.
    coriolis_matrix : sympy.Matrix, ``n x n``
        ``C``: ``C_ij = sum_k D_ijk qd_k``, so ``C qd`` holds all velocity-product terms and
        ``dM/dt - 2 C`` is skew-symmetric.
    gravity_terms : sympy.Matrix, ``n x 1``
        ``G``: ``G_i = dP/dq_i``: gravity (and spring) forces; the chapter's ``D_i``.
    dissipation_terms : sympy.Matrix, ``n x 1``
        ``R``: ``R_i = dD/dqd_i``: dissipative forces of the dissipation function ``D`` (zero
        without one).
    tau : sympy.Matrix, ``n x 1``
        The generalized forces ``Q_i``.
    kinetic_energy, potential_energy : sympy.Expr
        ``K`` and ``P`` (kept for energy checks).

    >>> theta, = coordinates("theta")
    >>> manipulator_form(lagrange_equations(theta.diff(t)**2 / 2, 0, [theta])).mass_matrix
    Matrix([[1]])
    """

    q: tuple
    qd: tuple
    qdd: tuple
    mass_matrix: sp.Matrix
    christoffel: tuple
    coriolis_matrix: sp.Matrix
    gravity_terms: sp.Matrix
    dissipation_terms: sp.Matrix
    tau: sp.Matrix
    kinetic_energy: sp.Expr
    potential_energy: sp.Expr


def _is_zero(expr):
    expr = sp.expand(expr)
    return expr == 0 or sp.simplify(expr) == 0


def manipulator_form(result: LagrangeResult) -> ManipulatorForm:
    """Split Lagrange's equations into the matrix and the chapter's coefficient forms.

    Matrix form ``M(q) qdd + C(q, qd) qd + G(q) + R(q, qd) = tau``; coefficient form
    (section 3.2.2, two-link arm, zero-based indices here)::

        tau_i = sum_j D_ij qdd_j + sum_j sum_k D_ijk qd_j qd_k + D_i

    with ``D_ij = M_ij``, ``D_ijk`` the Christoffel symbols (see
    :class:`ManipulatorForm`) and ``D_i = G_i``. The split is checked: the parts must
    add back to ``result.lhs``.

    Parameters
    ----------
    result : LagrangeResult

    Returns
    -------
    ManipulatorForm

    Raises
    ------
    ValueError
        If the kinetic energy is not a quadratic form in the velocities (a term
        linear in a velocity, or a mass matrix depending on velocities).

    >>> theta, = coordinates("theta")
    >>> m, l, g, tau = sp.symbols("m l g tau")
    >>> r = lagrange_equations(m*l**2*theta.diff(t)**2/2, -m*g*l*sp.cos(theta), [theta], forces=[tau])
    >>> form = manipulator_form(r)
    >>> form.mass_matrix, form.gravity_terms
    (Matrix([[l**2*m]]), Matrix([[g*l*m*sin(theta(t))]]))
    """
    q, qd, qdd, n = result.q, result.qd, result.qdd, len(result.q)
    M = sp.Matrix(n, n, lambda i, j: sp.expand(result.K.diff(qd[i], qd[j])))
    moving = [v for v in qd if any(e.has(v) for e in M)]
    if moving:
        raise ValueError(
            f"K: the mass matrix d2K/dqd2 depends on the velocities {moving}; "
            "the kinetic energy must be quadratic in the velocities"
        )
    christoffel = tuple(
        sp.Matrix(n, n, lambda j, k, i=i: sp.expand((M[i, j].diff(q[k]) + M[i, k].diff(q[j]) - M[j, k].diff(q[i])) / 2))
        for i in range(n)
    )
    C = sp.Matrix(n, n, lambda i, j: sp.expand(sum(christoffel[i][j, k] * qd[k] for k in range(n))))
    G = result.dP_dq.applyfunc(sp.expand)
    R = result.ddissipation_dqd.applyfunc(sp.expand)
    rest = result.lhs - (M * sp.Matrix(qdd) + C * sp.Matrix(qd) + G + R)
    for i in range(n):
        if not _is_zero(rest[i]):
            raise ValueError(
                f"K: the equation of {q[i]} has terms {sp.simplify(rest[i])} that are not "
                "M qdd + C qd; the kinetic energy must be quadratic in the velocities"
            )
    return ManipulatorForm(
        q=q,
        qd=qd,
        qdd=qdd,
        mass_matrix=M,
        christoffel=christoffel,
        coriolis_matrix=C,
        gravity_terms=G,
        dissipation_terms=R,
        tau=result.Q,
        kinetic_energy=result.K,
        potential_energy=result.P,
    )


def chapter_coefficients(form: ManipulatorForm) -> dict:
    """The chapter's coefficients by their printed names, one-based: ``"D11"``, ``"D112"``, ``"D1"``.

    ``"Dij"`` is ``form.mass_matrix[i-1, j-1]``, ``"Dijk"`` is ``form.christoffel[i-1][j-1, k-1]``
    (the convention of :class:`ManipulatorForm`), ``"Di"`` is ``form.gravity_terms[i-1]``. The names
    are unambiguous for up to nine coordinates.

    >>> theta, = coordinates("theta")
    >>> m, l, g = sp.symbols("m l g")
    >>> r = lagrange_equations(m*l**2*theta.diff(t)**2/2, -m*g*l*sp.cos(theta), [theta])
    >>> chapter_coefficients(manipulator_form(r))
    {'D11': l**2*m, 'D111': 0, 'D1': g*l*m*sin(theta(t))}
    """
    n = len(form.q)
    if n > 9:
        raise ValueError(
            f"form: names like 'D123' are ambiguous for {n} > 9 coordinates; "
            "use form.mass_matrix, form.christoffel and form.gravity_terms"
        )
    out = {}
    for i in range(n):
        out.update({f"D{i + 1}{j + 1}": form.mass_matrix[i, j] for j in range(n)})
        out.update({f"D{i + 1}{j + 1}{k + 1}": form.christoffel[i][j, k] for j in range(n) for k in range(n)})
        out[f"D{i + 1}"] = form.gravity_terms[i]
    return out
