"""The numeric-model protocol, and the one class that generates a model from SymPy expressions.

A *numeric model* of ``M(q) qdd + bias(q, qd) = tau`` is anything with the attributes of
:class:`NumericModelProtocol`: ``n`` and the methods ``mass_matrix``, ``bias``,
``forward_dynamics``, ``inverse_dynamics`` and ``energy``. :mod:`dynlib.simulate` needs exactly
these. Two kinds of model implement it:

- :class:`GeneratedModel`, made once from symbolic ``M``, ``C qd``, ``G``, a dissipative
  force ``R`` and the energies: by :func:`dynlib.numeric_models.numeric_model` (section 3.2) and
  :func:`dynlib.codegen.compile_chain` (section 3.3, the chain's closed form);
- :class:`MatrixModel`, a base class for a hand-written model that gives only
  ``mass_matrix``, ``bias`` and ``energy`` (a test's spring, Pinocchio's algorithms).

Generated functions evaluate one state with plain Python floats (the ``math`` module: the
integrator's case, several times cheaper than NumPy on scalars) and batches ``(N, n)`` with
NumPy. Units are SI.
"""

from collections.abc import Callable, Sequence
from functools import cached_property
from typing import Protocol, runtime_checkable

import numpy as np
import sympy as sp

from dynlib import checks


@runtime_checkable
class NumericModelProtocol(Protocol):
    """What :mod:`dynlib.simulate` needs of a model; shapes ``(n,)`` for one state, ``(N, n)`` for N.

    - ``n``: the number of coordinates;
    - ``mass_matrix(q)`` -> ``(n, n)``: ``M(q)``;
    - ``bias(q, qd)`` -> ``(n,)``: every term that is not ``M qdd`` (``C qd + G + R``);
    - ``forward_dynamics(q, qd, tau)`` -> ``(n,)``: ``qdd`` solving ``M qdd = tau - bias``;
    - ``inverse_dynamics(q, qd, qdd)`` -> ``(n,)``: ``M qdd + bias``;
    - ``energy(q, qd)`` -> ``()``: the total energy ``K + P``.

    >>> class Spring(MatrixModel):
    ...     n = 1
    ...     def mass_matrix(self, q): return np.eye(1)
    ...     def bias(self, q, qd): return np.asarray(q, dtype=float)
    ...     def energy(self, q, qd): return (np.sum(np.square(q), -1) + np.sum(np.square(qd), -1)) / 2
    >>> isinstance(Spring(), NumericModelProtocol), isinstance(object(), NumericModelProtocol)
    (True, False)
    """

    n: int

    def mass_matrix(self, q: np.ndarray) -> np.ndarray: ...

    def bias(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray: ...

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray: ...

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray: ...

    def energy(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray: ...


class MatrixModel:
    """Base for a model written by hand: give ``n``, ``mass_matrix``, ``bias`` and ``energy``.

    ``forward_dynamics`` and ``inverse_dynamics`` follow from ``M`` and the bias, state by state.

    >>> class Spring(MatrixModel):
    ...     n = 1
    ...     def mass_matrix(self, q): return 2.0 * np.eye(1)
    ...     def bias(self, q, qd): return 3.0 * np.asarray(q, dtype=float)
    ...     def energy(self, q, qd): return 0.0
    >>> Spring().forward_dynamics([1.0], [0.0], [0.0]), Spring().inverse_dynamics([1.0], [0.0], [1.0])
    (array([-1.5]), array([5.]))
    """

    n: int

    def forward_dynamics(self, q: np.ndarray, qd: np.ndarray, tau: np.ndarray) -> np.ndarray:
        """``qdd`` solving ``M(q) qdd = tau - bias(q, qd)`` for one state (see the class docstring)."""
        q, qd, tau = (np.array(v) for v in checks.one_state(self.n, q=q, qd=qd, tau=tau))
        return np.linalg.solve(self.mass_matrix(q), tau - self.bias(q, qd))

    def inverse_dynamics(self, q: np.ndarray, qd: np.ndarray, qdd: np.ndarray) -> np.ndarray:
        """``M(q) qdd + bias(q, qd)``, state by state for ``(N, n)`` arrays (see the class docstring)."""
        (q, qd, qdd), one = checks.states(self.n, q=q, qd=qd, qdd=qdd)
        tau = np.array([self.mass_matrix(a) @ b + self.bias(a, v) for a, v, b in zip(q, qd, qdd)])
        return tau[0] if one else tau


def needed_steps(steps: Sequence, outputs: Sequence) -> list:
    """The ``(name, expression)`` steps that ``outputs`` depend on, in evaluation order.

    >>> a, b, x = sp.symbols("a b x")
    >>> needed_steps([(a, sp.sin(x)), (b, sp.cos(x))], [a + 1])
    [(a, sin(x))]
    """
    wanted = set().union(*(sp.sympify(e).free_symbols for e in outputs))
    kept = []
    for name, expr in reversed(steps):
        if name in wanted:
            kept.append((name, expr))
            wanted |= expr.free_symbols
    return kept[::-1]


class GeneratedFunction:
    """Expressions made into one numeric function of ``args``, its result reshaped to ``shape``.

    ``steps`` are ``(name, expression)`` pairs of shared subexpressions, in evaluation
    order, that the expressions use (as :func:`dynlib.codegen.closed_form` names them);
    without them SymPy finds common subexpressions itself. Scalar arguments give one
    result; arrays of one shape ``S`` give results of shape ``S + shape``.

    >>> x, y = sp.symbols("x y")
    >>> f = GeneratedFunction([x + y, x * y], (x, y), (2,))
    >>> f(2.0, 3.0), f(np.array([1.0, 2.0]), np.array([1.0, 1.0]))
    (array([5., 6.]), array([[2., 1.],
           [3., 2.]]))
    """

    def __init__(self, exprs: Sequence, args: Sequence, shape: tuple, steps: Sequence | None = None) -> None:
        self._exprs, self._args, self.shape = list(exprs), tuple(args), shape
        self._steps = None if steps is None else needed_steps(steps, self._exprs)

    def _generate(self, modules):
        steps = self._steps
        cse = True if steps is None else (lambda found: (steps, found))
        return sp.lambdify(self._args, self._exprs, modules=modules, cse=cse)

    # Generated on first use: a model has more functions than most callers need.
    @cached_property
    def scalar(self) -> Callable:
        """The function for one state: plain floats in, a list of floats out."""
        return self._generate("math")

    @cached_property
    def _batch(self):
        return self._generate("numpy")

    def __call__(self, *arrays: object) -> np.ndarray:
        """Evaluate at one state (scalars) or many (arrays of one shape); see the class docstring."""
        if all(np.ndim(a) == 0 for a in arrays):
            return np.array(self.scalar(*(float(a) for a in arrays))).reshape(self.shape)
        batch = np.broadcast(*arrays).shape
        values = [np.broadcast_to(np.asarray(v, dtype=float), batch) for v in self._batch(*arrays)]
        return np.stack(values, axis=-1).reshape(batch + self.shape)


class GeneratedModel:
    """A numeric model generated once from the symbolic ``M``, ``C qd``, ``G``, ``R``, ``K``, ``P``
    (named as the model's methods: ``mass_matrix``, ``velocity_terms``, ...).

    Parameters
    ----------
    q, qd : the coordinate and velocity symbols the expressions are written in
    mass_matrix : n x n, ``M`` (the chapter's ``D_ij``)
    velocity_terms : n x 1, ``C(q, qd) qd`` (the chapter's ``h``)
    gravity_terms : n x 1, ``G(q)`` (the chapter's ``c``)
    kinetic_energy, potential_energy : the energies ``K`` and ``P``
    dissipation_terms : n x 1, ``R(q, qd)``, the force of a dissipation function; zero if None
    parameters : symbols left as arguments, given at each call by :meth:`_values`
    steps : shared subexpressions ``(name, expression)`` the others use, or None
    solve_symbolically : generate ``qdd`` by solving ``M qdd = tau - bias`` symbolically
        (cheap for a few coordinates); otherwise one generated function gives ``M`` and the
        bias together and NumPy solves.

    Every method takes ``(n,)`` arrays for one state or ``(N, n)`` for N states and returns
    arrays of the same leading shape. It implements :class:`NumericModelProtocol`.

    >>> x, v, k = sp.symbols("x v k")
    >>> spring = GeneratedModel((x,), (v,), sp.Matrix([[2]]), sp.Matrix([0]), sp.Matrix([3 * x]),
    ...                         v**2, 3 * x**2 / 2)
    >>> spring.forward_dynamics([1.0], [0.0], [0.0]), float(spring.energy([1.0], [0.0]))
    (array([-1.5]), 1.5)
    """

    def __init__(
        self,
        q: Sequence,
        qd: Sequence,
        mass_matrix: sp.Matrix,
        velocity_terms: sp.Matrix,
        gravity_terms: sp.Matrix,
        kinetic_energy: sp.Expr,
        potential_energy: sp.Expr,
        dissipation_terms: sp.Matrix | None = None,
        parameters: Sequence = (),
        steps: Sequence | None = None,
        solve_symbolically: bool = False,
    ) -> None:
        n = len(q)
        self.n = n
        q, qd, p, M = tuple(q), tuple(qd), tuple(parameters), sp.Matrix(mass_matrix)
        velocity_terms, gravity_terms = sp.Matrix(velocity_terms), sp.Matrix(gravity_terms)
        R = sp.zeros(n, 1) if dissipation_terms is None else sp.Matrix(dissipation_terms)
        bias = velocity_terms + gravity_terms + R
        self._M = GeneratedFunction(M, (*q, *p), (n, n), steps)
        self._velocity = GeneratedFunction(velocity_terms, (*q, *qd, *p), (n,), steps)
        self._gravity = GeneratedFunction(gravity_terms, (*q, *p), (n,), steps)
        self._bias = GeneratedFunction(bias, (*q, *qd, *p), (n,), steps)
        self._K = GeneratedFunction([kinetic_energy], (*q, *qd, *p), (), steps)
        self._P = GeneratedFunction([potential_energy], (*q, *p), (), steps)
        self._M_and_bias = GeneratedFunction([*M, *bias], (*q, *qd, *p), (n * n + n,), steps)
        self._solved = (q, qd, p, M, bias) if solve_symbolically else None

    # Generated on first use, as the functions above: a test or a chapter that never asks for
    # one state's accelerations does not pay for the symbolic solve and its code.
    @cached_property
    def _qdd(self) -> Callable | None:
        """``qdd`` of one state as one generated function of ``(q, qd, tau, parameters)``, or None
        when NumPy solves ``M qdd = tau - bias`` (``solve_symbolically`` false)."""
        if self._solved is None:
            return None
        q, qd, p, M, bias = self._solved
        tau = sp.symbols(f"tau0:{self.n}", cls=sp.Dummy)
        qdd = (M.adjugate() * (sp.Matrix(tau) - bias)) / M.det()
        return sp.lambdify((*q, *qd, *tau, *p), list(qdd), modules="math", cse=True)

    def _values(self) -> tuple:
        """The values of the parameters left as arguments (none here; see NumericModel)."""
        return ()

    def state_rate(self, applied: Callable) -> Callable:
        """The integrator's right-hand side ``f(state, time) = (qd, qdd)``, as one lean function.

        ``state`` is ``(q, qd)`` of ``2 n`` values and ``applied(time, q, qd)`` gives the ``n``
        generalized forces. It does what ``forward_dynamics`` does without checking its arguments
        per call, for :func:`dynlib.simulate.forward_dynamics_trajectory`, which checks them
        once (an integrator calls it thousands of times).

        >>> x, v = sp.symbols("x v")
        >>> spring = GeneratedModel((x,), (v,), sp.Matrix([[2]]), sp.Matrix([0]), sp.Matrix([3 * x]), v**2, 0)
        >>> rate = spring.state_rate(lambda time, q, qd: [1.0])  # 2 qdd = tau - 3 x
        >>> np.array(rate(np.array([1.0, 0.5]), 0.0))
        array([ 0.5, -1. ])
        """
        n, values = self.n, self._values()
        if self._qdd is not None:
            qdd = self._qdd

            def rate(state, time):
                qd = state[n:]
                return [*qd, *qdd(*state, *applied(time, state[:n], qd), *values)]

            return rate
        M_and_bias = self._M_and_bias.scalar

        def rate(state, time):
            q, qd = state[:n], state[n:]
            parts = np.array(M_and_bias(*state, *values))
            return [*qd, *np.linalg.solve(parts[: n * n].reshape(n, n), applied(time, q, qd) - parts[n * n :])]

        return rate

    def _columns(self, **arrays: object) -> list:
        """Check ``(n,)`` or ``(N, n)`` arrays of one shape; return their columns, then the parameter values."""
        columns, shape = [], None
        for name, value in arrays.items():
            try:
                a = np.asarray(value, dtype=float)
            except (TypeError, ValueError):
                raise ValueError(f"{name}: expected numbers, got {value!r}") from None
            if a.ndim not in (1, 2) or a.shape[-1] != self.n or (shape is not None and a.shape != shape):
                raise ValueError(
                    f"{name}: expected shape ({self.n},) or (N, {self.n}), the same for "
                    f"{', '.join(arrays)}, got {a.shape}"
                )
            if not np.all(np.isfinite(a)):
                raise ValueError(f"{name}: expected finite values")
            shape = a.shape
            columns.extend(np.moveaxis(a, -1, 0))
        return [*columns, *self._values()]

    def mass_matrix(self, q: object) -> np.ndarray:
        """``M(q)``: ``(n, n)`` or ``(N, n, n)``. Example in the class docstring."""
        return self._M(*self._columns(q=q))

    def velocity_terms(self, q: object, qd: object) -> np.ndarray:
        """``C(q, qd) qd``, the centripetal and Coriolis forces: ``(n,)`` or ``(N, n)``.

        >>> x, v = sp.symbols("x v")
        >>> GeneratedModel((x,), (v,), sp.Matrix([[1]]), sp.Matrix([v**2]), sp.Matrix([0]), 0, 0).velocity_terms(
        ...     [0.0], [2.0])
        array([4.])
        """
        return self._velocity(*self._columns(q=q, qd=qd))

    def gravity_terms(self, q: object) -> np.ndarray:
        """``G(q)``, the gravity (and spring) forces: ``(n,)`` or ``(N, n)``.

        >>> x, v = sp.symbols("x v")
        >>> GeneratedModel((x,), (v,), sp.Matrix([[1]]), sp.Matrix([0]), sp.Matrix([5 * x]), 0, 0).gravity_terms([2.0])
        array([10.])
        """
        return self._gravity(*self._columns(q=q))

    def bias(self, q: object, qd: object) -> np.ndarray:
        """``C qd + G + R``: everything but ``M qdd``.

        >>> x, v = sp.symbols("x v")
        >>> GeneratedModel((x,), (v,), sp.Matrix([[1]]), sp.Matrix([v]), sp.Matrix([x]), 0, 0).bias([1.0], [2.0])
        array([3.])
        """
        return self._bias(*self._columns(q=q, qd=qd))

    def inverse_dynamics(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """``tau = M(q) qdd + bias(q, qd)``.

        >>> x, v = sp.symbols("x v")
        >>> GeneratedModel((x,), (v,), sp.Matrix([[2]]), sp.Matrix([0]), sp.Matrix([x]), 0, 0).inverse_dynamics(
        ...     [[1.0], [0.0]], [[0.0], [0.0]], [[0.0], [1.0]])
        array([[1.],
               [2.]])
        """
        self._columns(q=q, qd=qd, qdd=qdd)
        return np.einsum("...ij,...j->...i", self.mass_matrix(q), np.asarray(qdd, dtype=float)) + self.bias(q, qd)

    def forward_dynamics(self, q: object, qd: object, tau: object) -> np.ndarray:
        """``qdd`` solving ``M(q) qdd = tau - bias(q, qd)`` (forward dynamics). Example in the class docstring."""
        if np.ndim(q) == 1 and np.ndim(qd) == 1 and np.ndim(tau) == 1:
            # the integrator's call, once per step: kept free of NumPy overhead where possible
            if not len(q) == len(qd) == len(tau) == self.n:
                raise ValueError(f"q, qd, tau: expected {self.n} values each, got {len(q)}, {len(qd)}, {len(tau)}")
            q, qd, tau = checks.one_state(self.n, q=q, qd=qd, tau=tau)
            if self._qdd is not None:
                return np.array(self._qdd(*q, *qd, *tau, *self._values()))
            n = self.n
            values = np.array(self._M_and_bias.scalar(*q, *qd, *self._values()))
            return np.linalg.solve(values[: n * n].reshape(n, n), np.asarray(tau, dtype=float) - values[n * n :])
        self._columns(q=q, qd=qd, tau=tau)
        rhs = np.asarray(tau, dtype=float) - self.bias(q, qd)
        return np.linalg.solve(self.mass_matrix(q), rhs[..., None])[..., 0]

    def kinetic_energy(self, q: object, qd: object) -> np.ndarray:
        """``K``: ``()`` or ``(N,)``.

        >>> x, v = sp.symbols("x v")
        >>> float(GeneratedModel((x,), (v,), sp.Matrix([[2]]), sp.Matrix([0]), sp.Matrix([0]), v**2, 0).kinetic_energy(
        ...     [0.0], [3.0]))
        9.0
        """
        return self._K(*self._columns(q=q, qd=qd))

    def potential_energy(self, q: object) -> np.ndarray:
        """``P``: ``()`` or ``(N,)``.

        >>> x, v = sp.symbols("x v")
        >>> spring = GeneratedModel((x,), (v,), sp.Matrix([[1]]), sp.Matrix([0]), sp.Matrix([x]), 0, x**2 / 2)
        >>> float(spring.potential_energy([2.0]))
        2.0
        """
        return self._P(*self._columns(q=q))

    def energy(self, q: object, qd: object) -> np.ndarray:
        """``K + P``, conserved when no forces act and nothing dissipates. Example in the class docstring."""
        return self.kinetic_energy(q, qd) + self.potential_energy(q)
