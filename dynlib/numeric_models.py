"""Numbers bound to Lagrange's equations (section 3.2): a numeric model, generated once.

:func:`numeric_model` substitutes numbers for the parameters of a :class:`dynlib.lagrange.ManipulatorForm`
(or a :class:`dynlib.lagrange.LagrangeResult`) and generates, once, fast numeric functions
(:class:`NumericModel`, a :class:`dynlib.generated.GeneratedModel`) for simulation and inverse
dynamics; parameters named in ``free`` stay arguments, bound later by
:meth:`NumericModel.with_parameters` (one model for every position of a slider). Units are SI.
"""

import copy
from collections.abc import Mapping, Sequence

import sympy as sp

from dynlib import checks
from dynlib.generated import GeneratedFunction, GeneratedModel
from dynlib.lagrange import LagrangeResult, ManipulatorForm, coordinates, lagrange_equations, manipulator_form, t  # noqa: F401

#: Largest number of coordinates for which :class:`NumericModel` solves
#: ``M qdd = tau - bias`` symbolically; beyond it a numeric linear solve is cheaper.
CLOSED_FORM_MAX_N = 3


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
    ``forward_dynamics`` (closed form for ``n <= CLOSED_FORM_MAX_N``), ``energy``,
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
        parts = (form.mass_matrix, form.coriolis_matrix, form.gravity_terms, form.dissipation_terms)
        M, C, G, R, K, P = (sp.sympify(e).xreplace(swap) for e in (*parts, form.kinetic_energy, form.potential_energy))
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
    matrices = (form.mass_matrix, form.coriolis_matrix, form.gravity_terms, form.dissipation_terms)
    exprs = [e for matrix in matrices for e in matrix] + [form.kinetic_energy, form.potential_energy]
    states = {s: sp.Dummy() for s in (*form.q, *form.qd, *form.qdd)}
    stripped = [sp.sympify(e).xreplace(states) for e in exprs]
    if any(e.has(t) for e in stripped):
        raise ValueError("form: the model depends explicitly on time t; give time-varying inputs as forces instead")
    needed = set().union(*(e.free_symbols for e in stripped)) - set(states.values())
    free = _resolve_free(free, needed)
    return NumericModel(form, _resolve_parameters(params, needed, free), free)
