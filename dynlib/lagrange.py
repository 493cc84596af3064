"""Lagrange's equations (section 3.2), symbolically, and numeric functions made from them.

Three steps, each returning plain SymPy objects a notebook can display:

1. :func:`lagrange_equations` takes the energies ``K``, ``P``, an optional Rayleigh
   dissipation function (the chapter's ``D``, here the argument ``dissipation``) and the
   applied forces (as virtual work ``W`` or as generalized forces) over generalized
   coordinates ``q_i(t)`` and returns every intermediate quantity of (3.9)-(3.10) in a
   :class:`LagrangeResult`.
2. :func:`linear_form` (spring-mass-damper: mass, damping and stiffness matrices) or
   :func:`manipulator_form` (``M(q) qdd + C(q, qd) qd + G(q) = tau`` and the chapter's
   coefficients ``D_ij``, ``D_ijk``, ``D_i``) rearrange the equations.
3. :func:`numeric_model` substitutes numbers for the parameters and generates, once,
   fast numeric functions (:class:`NumericModel`, a :class:`dynlib.generated.GeneratedModel`)
   for simulation and inverse dynamics;
   parameters named in ``free`` stay arguments, bound later by
   :meth:`NumericModel.with_parameters` (one model for every position of a slider).

Sign convention (the chapter's, section 3.2.1), for every coordinate ``q_i``::

    d/dt dK/dqd_i - dK/dq_i + dD/dqd_i + dP/dq_i = dW/dq_i          (= Q_i)

with ``D`` the dissipation function, which, with ``L = K - P`` (3.9) and ``P``
independent of the velocities, is ``d/dt dL/dqd_i - dL/dq_i + dD/dqd_i = Q_i``: (3.10)
extended by dissipation. In code the dissipation function is always called
``dissipation``: the name ``D`` belongs to the chapter's inertia coefficients ``D_ij``.
``Q_i`` is the generalized force (a force for a linear coordinate, a torque for an
angle); the chapter calls it ``F_i``, ``tau_i`` or ``T_i``.
"""

import copy
from collections.abc import Mapping, Sequence
from dataclasses import dataclass
from typing import NamedTuple

import sympy as sp
from sympy.core.function import AppliedUndef
from sympy.physics.mechanics import dynamicsymbols

from dynlib import checks
from dynlib.generated import GeneratedFunction, GeneratedModel

#: The time symbol every coordinate depends on (SymPy mechanics' own, so that
#: ``sympy.physics.vector.vlatex`` prints time derivatives as dots).
t = dynamicsymbols._t

#: Largest number of coordinates for which :class:`NumericModel` solves
#: ``M qdd = tau - bias`` symbolically; beyond it a numeric linear solve is cheaper.
CLOSED_FORM_MAX_N = 3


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
    M : sympy.Matrix, ``n x n``
        Mass matrix ``M_ij = d^2 K / dqd_i dqd_j``; the chapter's ``D_ij``.
    christoffel : tuple of n sympy.Matrix, each ``n x n``
        ``christoffel[i][j, k]`` is the Christoffel symbol of the first kind::

            D_ijk = 1/2 (dM_ij/dq_k + dM_ik/dq_j - dM_jk/dq_i)

        the chapter's ``D_ijk`` (zero-based here), symmetric in ``j, k``. The equation
        of ``q_i`` contains ``sum_j sum_k D_ijk qd_j qd_k``, so a product
        ``qd_j qd_k`` with ``j != k`` appears twice, once with ``D_ijk`` and once
        with ``D_ikj``: the coefficient of the product ``qd_1 qd_2`` in ``tau_1`` is
        ``D_112 + D_121 = 2 D_112``. ``D_ijj`` are centripetal coefficients,
        ``D_ijk`` (``j != k``) Coriolis coefficients.
    C : sympy.Matrix, ``n x n``
        ``C_ij = sum_k D_ijk qd_k``, so ``C qd`` holds all velocity-product terms and
        ``dM/dt - 2 C`` is skew-symmetric.
    G : sympy.Matrix, ``n x 1``
        ``G_i = dP/dq_i``: gravity (and spring) forces; the chapter's ``D_i``.
    R : sympy.Matrix, ``n x 1``
        ``R_i = dD/dqd_i``: dissipative forces of the dissipation function ``D`` (zero
        without one).
    tau : sympy.Matrix, ``n x 1``
        The generalized forces ``Q_i``.
    K, P : sympy.Expr
        Kinetic and potential energy (kept for energy checks).

    >>> theta, = coordinates("theta")
    >>> manipulator_form(lagrange_equations(theta.diff(t)**2 / 2, 0, [theta])).M
    Matrix([[1]])
    """

    q: tuple
    qd: tuple
    qdd: tuple
    M: sp.Matrix
    christoffel: tuple
    C: sp.Matrix
    G: sp.Matrix
    R: sp.Matrix
    tau: sp.Matrix
    K: sp.Expr
    P: sp.Expr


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
    >>> form.M, form.G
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
        q=q, qd=qd, qdd=qdd, M=M, christoffel=christoffel, C=C, G=G, R=R, tau=result.Q, K=result.K, P=result.P
    )


def chapter_coefficients(form: ManipulatorForm) -> dict:
    """The chapter's coefficients by their printed names, one-based: ``"D11"``, ``"D112"``, ``"D1"``.

    ``"Dij"`` is ``M[i-1, j-1]``, ``"Dijk"`` is ``form.christoffel[i-1][j-1, k-1]``
    (the convention of :class:`ManipulatorForm`), ``"Di"`` is ``G[i-1]``. The names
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
            f"form: names like 'D123' are ambiguous for {n} > 9 coordinates; use form.M, form.christoffel and form.G"
        )
    out = {}
    for i in range(n):
        out.update({f"D{i + 1}{j + 1}": form.M[i, j] for j in range(n)})
        out.update({f"D{i + 1}{j + 1}{k + 1}": form.christoffel[i][j, k] for j in range(n) for k in range(n)})
        out[f"D{i + 1}"] = form.G[i]
    return out


def _resolve_free(free, needed):
    """The symbols named by ``free`` (names or symbols), in the order given."""
    if isinstance(free, (str, sp.Symbol)):
        free = [free]
    names = [key if isinstance(key, str) else getattr(key, "name", repr(key)) for key in free]
    by_name = {s.name: s for s in needed}
    unknown = [name for name in names if name not in by_name]
    if unknown:
        raise ValueError(f"free: {unknown} are not parameters of the model; its parameters are {sorted(by_name)}")
    repeated = sorted({name for name in names if names.count(name) > 1})
    if repeated:
        raise ValueError(f"free: {repeated} named more than once")
    return tuple(by_name[name] for name in names)


def _resolve_parameters(params, needed, free=()):
    """Map user keys (symbols or their names) to the model's symbols, checking both ways."""
    by_name = {s.name: s for s in needed}
    free_names = {s.name for s in free}
    values = {}
    for key, value in params.items():
        name = key if isinstance(key, str) else getattr(key, "name", None)
        if name in free_names:
            raise ValueError(f"params: {name!r} is also in free; a parameter gets a value or stays free, not both")
        symbol = by_name.get(name)
        if symbol is None or (not isinstance(key, str) and key != symbol):
            raise ValueError(f"params: {key!r} is not a parameter of the model; its parameters are {sorted(by_name)}")
        values[symbol] = checks.finite_number(f"params: {key}", value)
    missing = sorted(s.name for s in needed if s not in values and s.name not in free_names)
    if missing:
        raise ValueError(f"params: no value for the parameter(s) {missing} (give them, or list them in free)")
    return values


class NumericModel(GeneratedModel):
    """Numeric functions of a :class:`ManipulatorForm`, generated once by :func:`numeric_model`.

    A :class:`dynlib.generated.GeneratedModel` (so every method takes ``(n,)`` arrays for one
    state or ``(N, n)`` for N states: ``mass_matrix``, ``velocity_terms`` (``C qd``),
    ``gravity_terms`` (``G``), ``bias`` (``C qd + G + R``), ``inverse_dynamics``,
    ``acceleration`` (closed form for ``n <= CLOSED_FORM_MAX_N``), ``energy``,
    ``kinetic_energy``, ``potential_energy``), with :meth:`coriolis_matrix` ``C(q, qd)``.

    Attributes ``n`` (number of coordinates), ``names`` (coordinate names),
    ``parameters`` (symbol -> value, for every parameter that has a value) and ``free``
    (names of the parameters left free) describe the model.

    Free parameters are arguments of the generated functions. A model with free
    parameters answers no question until :meth:`with_parameters` gives them values; it
    returns a new model that shares the generated functions, so binding new values
    (a slider move) costs microseconds, not a new code generation. Example in
    :func:`numeric_model`.
    """

    def __init__(self, form: ManipulatorForm, values: Mapping, free: Sequence = ()) -> None:
        n = len(form.q)
        self.names = tuple(qi.func.__name__ for qi in form.q)
        self.parameters = dict(values)
        self.free = tuple(s.name for s in free)
        self._free_symbols = tuple(free)
        self._bound = None if free else ()
        q = sp.symbols(f"q0:{n}", cls=sp.Dummy)
        qd = sp.symbols(f"qd0:{n}", cls=sp.Dummy)
        swap = {**dict(zip(form.qd, qd)), **dict(zip(form.q, q))}
        swap.update({s: sp.Float(v) for s, v in values.items()})
        M, C, G, R, K, P = (sp.sympify(e).xreplace(swap) for e in (form.M, form.C, form.G, form.R, form.K, form.P))
        super().__init__(
            q,
            qd,
            M,
            C * sp.Matrix(qd),
            G,
            K,
            P,
            dissipation_terms=R,
            parameters=self._free_symbols,
            solve_symbolically=n <= CLOSED_FORM_MAX_N,
        )
        self._C = GeneratedFunction(C, (*q, *qd, *self._free_symbols), (n, n))

    def with_parameters(self, **values: float) -> "NumericModel":
        """The same model with values (SI units) for its free parameters, as keyword arguments.

        Every free parameter needs a value; the model itself is left unchanged.

        >>> theta, = coordinates("theta")
        >>> m, l, g = sp.symbols("m l g")
        >>> r = lagrange_equations(m*l**2*theta.diff(t)**2/2, -m*g*l*sp.cos(theta), [theta])
        >>> numeric_model(r, {"m": 2.0, "g": 9.81}, free=["l"]).with_parameters(l=2.0).mass_matrix([0.0])
        array([[8.]])

        Raises
        ------
        ValueError
            If a name is not a free parameter, a free parameter has no value, or a value
            is not a finite number.
        """
        unknown = sorted(set(values) - set(self.free))
        if unknown:
            raise ValueError(
                f"with_parameters: {unknown} are not free parameters of the model; its free "
                f"parameters are {list(self.free)}"
            )
        missing = [name for name in self.free if name not in values]
        if missing:
            raise ValueError(f"with_parameters: no value for the free parameter(s) {missing}")
        bound = copy.copy(self)
        bound._bound = tuple(checks.finite_number(f"with_parameters: {name}", values[name]) for name in self.free)
        bound.parameters = {**self.parameters, **dict(zip(self._free_symbols, bound._bound))}
        return bound

    def _values(self) -> tuple:
        if self._bound is None:
            calls = ", ".join(f"{name}=..." for name in self.free)
            raise ValueError(
                f"model: the free parameters {list(self.free)} have no values; use model.with_parameters({calls})"
            )
        return self._bound

    def coriolis_matrix(self, q: object, qd: object) -> object:
        """``C(q, qd)``, ``(n, n)`` or ``(N, n, n)``, with ``C_ij = sum_k D_ijk qd_k``.

        >>> import numpy as np
        >>> from dynlib import models
        >>> arm = numeric_model(models.two_link_arm(), {"m1": 1, "m2": 1, "d1": 1, "d2": 1, "g": 9.81})
        >>> arm.coriolis_matrix([0.0, np.pi / 2], [1.0, 0.0]).round(12) + 0.0
        array([[ 0., -1.],
               [ 1.,  0.]])
        """
        return self._C(*self._columns(q=q, qd=qd))

    def __repr__(self):
        free = f", free {list(self.free)}" if self.free else ""
        return f"<NumericModel of {list(self.names)}{free}>"


def numeric_model(form: ManipulatorForm | LagrangeResult, params: Mapping, free: Sequence = ()) -> NumericModel:
    """Generate the numeric functions of a system once, with the parameters substituted.

    Parameters
    ----------
    form : ManipulatorForm or LagrangeResult
        The symbolic model (a :class:`LagrangeResult` is first passed through
        :func:`manipulator_form`). The generalized forces ``form.tau`` are not
        used: applied forces are given numerically when simulating.
    params : mapping
        A value (SI units) for every symbol of ``M``, ``C``, ``G``, ``R``, ``K``,
        ``P`` that is not in ``free``; keys are the symbols or their names.
    free : sequence of str or sympy.Symbol, optional
        Parameters to leave free: they become arguments of the generated functions,
        given later, as often as needed, with :meth:`NumericModel.with_parameters`.

    Returns
    -------
    NumericModel

    Raises
    ------
    ValueError
        If a parameter has neither a value nor a place in ``free``, a key or a free
        name is not a parameter of the model (the message names it), a parameter is
        both given and free, a value is not finite, or the model depends explicitly
        on time.

    >>> import numpy as np
    >>> theta, = coordinates("theta")
    >>> m, l, g = sp.symbols("m l g")
    >>> r = lagrange_equations(m*l**2*theta.diff(t)**2/2, -m*g*l*sp.cos(theta), [theta])
    >>> pendulum = numeric_model(r, {"m": 2.0, "l": 0.5, "g": 9.81})
    >>> pendulum.mass_matrix([0.3])
    array([[0.5]])
    >>> pendulum.inverse_dynamics([[0.0], [np.pi / 2]], [[0.0], [0.0]], [[1.0], [0.0]])
    array([[0.5 ],
           [9.81]])

    The rod's length left free, then given:

    >>> any_length = numeric_model(r, {"m": 2.0, "g": 9.81}, free=["l"])
    >>> any_length
    <NumericModel of ['theta'], free ['l']>
    >>> any_length.with_parameters(l=0.5).mass_matrix([0.3])
    array([[0.5]])
    >>> any_length.with_parameters(l=2.0).mass_matrix([0.3])
    array([[8.]])
    """
    if isinstance(form, LagrangeResult):
        form = manipulator_form(form)
    if not isinstance(form, ManipulatorForm):
        raise ValueError(f"form: expected a ManipulatorForm or LagrangeResult, got {type(form).__name__}")
    exprs = [*form.M, *form.C, *form.G, *form.R, form.K, form.P]
    states = {s: sp.Dummy() for s in (*form.q, *form.qd, *form.qdd)}
    stripped = [sp.sympify(e).xreplace(states) for e in exprs]
    if any(e.has(t) for e in stripped):
        raise ValueError("form: the model depends explicitly on time t; give time-varying inputs as forces instead")
    needed = set().union(*(e.free_symbols for e in stripped)) - set(states.values())
    free = _resolve_free(free, needed)
    return NumericModel(form, _resolve_parameters(params, needed, free), free)
