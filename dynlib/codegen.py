"""Section 3.3.3: a chain's equations in closed form, compiled to numeric code, and their cost.

:func:`closed_form` runs the Newton-Euler recursion (:func:`dynlib.rnea.recursion`) on
symbols and names every intermediate result once (:class:`Tape`, as a compiler keeps
temporaries), giving ``D(q)``, ``h(q, qd)`` and ``c(q)`` of ``tau = D qdd + h + c``;
nothing is expanded or simplified, so the cost grows like ``n^2``. :func:`compile_chain`
makes them a :class:`CompiledChain` (a :class:`dynlib.generated.GeneratedModel`);
:func:`count_operations` and :func:`operation_count` count the arithmetic of one evaluation,
for the comparison of methods in section 3.3.3.
"""

from collections.abc import Callable, Iterable, Sequence
from dataclasses import dataclass
from functools import cached_property

import numpy as np
import sympy as sp

from dynlib import checks, formulas, rnea
from dynlib.description import Link, SerialChain  # noqa: F401  (Link: for the doctests)
from dynlib.generated import GeneratedModel, needed_steps


class Tape:
    """Names each intermediate result once (dummies x0, x1, ...), as a compiler keeps temporaries.

    Call it on an expression to get its name (atoms and negated atoms are kept as they are).

    >>> x = sp.Symbol("x")
    >>> tape = Tape()
    >>> a = tape(sp.sin(x) * x)
    >>> a == tape(x * sp.sin(x)), tape(x), len(tape.steps)
    (True, x, 1)
    """

    def __init__(self) -> None:
        self.steps: list = []
        self._names: dict = {}

    def __call__(self, expr: object) -> sp.Expr:
        """The name of ``expr`` (a new one the first time it is seen)."""
        expr = sp.sympify(expr)
        if expr.is_Atom or (expr.is_Mul and len(expr.args) == 2 and expr.args[0] == -1 and expr.args[1].is_Atom):
            return expr
        if expr not in self._names:
            name = sp.Dummy(f"x{len(self.steps)}")  # a Dummy never clashes with a parameter
            self._names[expr] = name
            self.steps.append((name, expr))
        return self._names[expr]

    def needed_by(self, outputs: Iterable) -> list:
        """The steps the outputs depend on, in evaluation order.

        >>> x = sp.Symbol("x")
        >>> tape = Tape()
        >>> used, unused = tape(sp.sin(x)), tape(sp.cos(x))
        >>> [expr for _, expr in tape.needed_by([used + 1])]
        [sin(x)]
        """
        return needed_steps(self.steps, outputs)


@dataclass(frozen=True)
class ClosedForm:
    """``tau = D qdd + h + c`` in closed form, with shared subexpressions named ``steps``.

    ``mass_matrix`` (the chapter's ``D``, n x n), ``velocity_terms`` (the vector of ``h_i``)
    and ``gravity_terms`` (``c``, both n x 1) are SymPy matrices in the joint symbols ``q``,
    ``qd`` and the names of ``steps``, a list of ``(name, expression)`` pairs in evaluation
    order; ``kinetic_energy`` and ``potential_energy`` are the energies in the same names
    (the names of the free functions and of :class:`dynlib.generated.GeneratedModel`).
    :meth:`explicit` substitutes the steps back.

    >>> m, l, g = sp.symbols("m l g")
    >>> form = closed_form(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0)))
    >>> form.mass_matrix.shape, form.velocity_terms.shape, form.gravity_terms.shape
    ((1, 1), (1, 1), (1, 1))
    """

    q: tuple
    qd: tuple
    mass_matrix: sp.Matrix
    velocity_terms: sp.Matrix
    gravity_terms: sp.Matrix
    kinetic_energy: sp.Expr
    potential_energy: sp.Expr
    steps: list

    def explicit(self) -> tuple[sp.Matrix, sp.Matrix, sp.Matrix]:
        """``(D, h, c)``, i.e. the mass matrix, velocity terms and gravity terms, with every step
        substituted: plain expressions in ``q, qd`` (small chains only).

        >>> m, l, g = sp.symbols("m l g")
        >>> form = closed_form(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0)))
        >>> [sp.simplify(e) for e in form.explicit()]
        [Matrix([[l**2*m]]), Matrix([[0]]), Matrix([[g*l*m*sin(q_1)]])]
        """
        values = {}
        for name, expr in self.steps:
            values[name] = expr.xreplace(values)
        return tuple(m.xreplace(values) for m in (self.mass_matrix, self.velocity_terms, self.gravity_terms))


def _potential(p, q, gravity, tape):
    """``P = -sum_i m_i g^T T_i r_i`` (:func:`dynlib.formulas.potential_energy`), every entry of the frames named."""
    T, frames = sp.eye(4), []
    for i in range(len(p.mass)):
        theta, d = formulas.joint_values(p.revolute[i], p.theta[i], p.d[i], q[i])
        A = formulas.dh_matrix(tape(sp.cos(theta)), tape(sp.sin(theta)), p.cos_alpha[i], p.sin_alpha[i], p.a[i], d)
        T = (T * sp.Matrix(A)).applyfunc(tape)
        frames.append(T.tolist())
    return tape(formulas.potential_energy(p.mass, p.com, gravity, frames))


def closed_form(chain: SerialChain) -> ClosedForm:
    """``D(q)``, ``h(q, qd)``, ``c(q)`` and the energies for symbolic joint variables.

    Built by the Newton-Euler recursion on symbols (``c``: ``qd = qdd = 0``; ``h``: no
    gravity, ``qdd = 0``; column k of ``D``: only ``qdd_k = 1``), every intermediate result
    named once. Computed once per chain description. Example in :class:`ClosedForm`.
    """

    def build():
        tape, n = Tape(), chain.n
        p = chain.symbolic_parameters
        zero, none = [0] * n, (0, 0, 0)
        q, qd = chain.q, chain.qd
        c = rnea.recursion(p, q, zero, zero, tuple(chain.gravity), sp.sin, sp.cos, tape)
        h = rnea.recursion(p, q, qd, zero, none, sp.sin, sp.cos, tape)
        columns = [
            rnea.recursion(p, q, zero, [int(j == k) for j in range(n)], none, sp.sin, sp.cos, tape) for k in range(n)
        ]
        D = sp.Matrix(n, n, lambda i, k: columns[max(i, k)][min(i, k)])  # symmetric by construction
        kinetic = tape(formulas.kinetic_energy(D.tolist(), qd))
        potential = _potential(p, q, tuple(chain.gravity), tape)
        outputs = [*D, *h, *c, kinetic, potential]
        return ClosedForm(q, qd, D, sp.Matrix(h), sp.Matrix(c), kinetic, potential, tape.needed_by(outputs))

    return chain.remember("closed form", build)


def closed_form_torques(chain: SerialChain) -> tuple[sp.Matrix, list]:
    """``tau(q, qd, qdd)`` in closed form: one Newton-Euler pass on symbols, intermediate results named.

    Returns ``(tau, steps)``: an n x 1 matrix in ``q, qd, qdd`` and the names of ``steps``,
    the ``(name, expression)`` pairs defining those names, in evaluation order. Constants
    fold as the recursion runs (a zero offset, a right-angle twist).

    >>> m, l, g = sp.symbols("m l g")
    >>> chain = SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))
    >>> tau, steps = closed_form_torques(chain)
    >>> values = {}
    >>> for name, expr in steps:
    ...     values[name] = expr.xreplace(values)
    >>> sp.factor(sp.simplify(tau[0].xreplace(values)))
    l*m*(g*sin(q_1) + l*qddot_1)
    """

    def build():
        tape = Tape()
        tau = rnea.recursion(
            chain.symbolic_parameters, chain.q, chain.qd, chain.qdd, tuple(chain.gravity), sp.sin, sp.cos, tape
        )
        return sp.Matrix(tau), tape.needed_by(tau)

    return chain.remember("closed form torques", build)


def count_operations(expressions: Iterable) -> tuple[int, int]:
    """``(multiplications, additions)`` needed to evaluate ``expressions`` as written.

    A product of k factors costs k - 1 multiplications, an integer power ``x**k`` costs
    k - 1 (a square is one multiplication), a division one multiplication; a sum of k terms
    costs k - 1 additions, subtractions included. Changes of sign and function calls
    (``sin``, ``cos``) are free. Nothing is simplified first: the count is that of the
    expressions as given (SymPy's ``count_ops``).

    >>> a, b, c = sp.symbols("a b c")
    >>> count_operations([a * b + c, (a - b)**2, -a * b * c])
    (4, 2)
    """
    expressions = [sp.sympify(expr) for expr in expressions]
    ops = sp.sympify(sp.count_ops(expressions, visual=True))
    counts = {str(op): int(k) for op, k in ops.as_coefficients_dict().items()}
    # count_ops counts x**k as one POW whatever k is; a higher power needs k - 1 products.
    extra_powers = sum(
        int(e.exp) - 2
        for expr in expressions
        for e in sp.preorder_traversal(expr)
        if e.is_Pow and e.exp.is_Integer and e.exp > 2
    )
    return (
        counts.get("MUL", 0) + counts.get("DIV", 0) + counts.get("POW", 0) + extra_powers,
        counts.get("ADD", 0) + counts.get("SUB", 0),
    )


def operation_count(chain: SerialChain) -> tuple[int, int]:
    """``(multiplications, additions)`` of one inverse-dynamics evaluation in closed form.

    Counts the arithmetic of :func:`closed_form_torques` with :func:`count_operations`:
    every named intermediate result and the torques, so shared work is counted once. The
    sines and cosines of the joint angles are not counted. Section 3.3.3 compares the
    count with the published ones.

    >>> m, l, g = sp.symbols("m l g")
    >>> operation_count(SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0)))
    (4, 1)
    """
    tau, steps = closed_form_torques(chain)
    return count_operations([expr for _, expr in steps] + list(tau))


def solve_on_tape(D: sp.Matrix, b: Sequence, tape: Tape) -> list:
    """``x`` solving ``D x = b`` for a symmetric positive definite ``D``, by ``L diag(d) L^T``, every step named.

    Straight-line code without pivoting (a mass matrix needs none): about ``n^3 / 6``
    multiply-adds for the factors and ``n^2`` for the two substitutions.

    >>> a, b, c, u, v = sp.symbols("a b c u v")
    >>> tape = Tape()
    >>> x = solve_on_tape(sp.Matrix([[a, b], [b, c]]), [u, v], tape)
    >>> values = {}
    >>> for name, expr in tape.steps:
    ...     values[name] = expr.xreplace(values)
    >>> [sp.simplify(xi.xreplace(values) - answer) for xi, answer in zip(x, [(c*u - b*v) / (a*c - b**2),
    ...                                                                      (a*v - b*u) / (a*c - b**2)])]
    [0, 0]
    """
    n = len(b)
    L = [[0] * n for _ in range(n)]
    d = [0] * n
    for i in range(n):
        for j in range(i):
            L[i][j] = tape((D[i, j] - sum(L[i][k] * L[j][k] * d[k] for k in range(j))) / d[j])
        d[i] = tape(D[i, i] - sum(L[i][k] ** 2 * d[k] for k in range(i)))
    y = []
    for i in range(n):
        y.append(tape(b[i] - sum(L[i][k] * y[k] for k in range(i))))
    x = [0] * n
    for i in reversed(range(n)):
        x[i] = tape(y[i] / d[i] - sum(L[k][i] * x[k] for k in range(i + 1, n)))
    return x


class CompiledChain(GeneratedModel):
    """A chain's closed form (:func:`closed_form`) as a :class:`dynlib.generated.GeneratedModel`.

    Adds :meth:`terms` (``D, h, c`` at once) and a batched :meth:`inverse_dynamics` generated
    from one symbolic Newton-Euler pass (:func:`closed_form_torques`); the acceleration of one
    state is one generated function, the closed form followed by :func:`solve_on_tape`.
    Needs numeric parameters.

    >>> pendulum = compile_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0)))
    >>> pendulum.terms([np.pi / 2], [1.0])
    (array([[0.5]]), array([0.]), array([9.81]))
    >>> pendulum.forward_dynamics([np.pi / 2], [0.0], [9.81])
    array([0.])
    """

    def __init__(self, chain: SerialChain) -> None:
        _ = chain.numeric_parameters  # fail early, naming the link, if a parameter is still symbolic
        form = closed_form(chain)
        super().__init__(
            form.q,
            form.qd,
            form.mass_matrix,
            form.velocity_terms,
            form.gravity_terms,
            form.kinetic_energy,
            form.potential_energy,
            steps=form.steps,
        )
        self._chain, self._sizes = chain, (chain.n * chain.n, chain.n * chain.n + chain.n)

    # Each function is generated on first use (printing SymPy's code is most of the cost of a
    # chain): a caller that only asks for torques does not pay for the accelerations' code.
    @cached_property
    def _terms(self) -> Callable:
        form = closed_form(self._chain)
        terms = [*form.mass_matrix, *form.velocity_terms, *form.gravity_terms]
        return _flat_function(terms, (*form.q, *form.qd), form.steps)

    @cached_property
    def _torques(self) -> Callable:
        chain = self._chain
        tau, tau_steps = closed_form_torques(chain)
        return _flat_function(list(tau), (*chain.q, *chain.qd, *chain.qdd), tau_steps)

    @cached_property
    def _qdd(self) -> Callable:
        """``qdd`` of one state, ``D`` solved on the tape (:func:`solve_on_tape`), as one function."""
        form, tape = closed_form(self._chain), Tape()
        tau = sp.symbols(f"tau_1:{self.n + 1}")
        bias = form.velocity_terms + form.gravity_terms
        qdd = solve_on_tape(form.mass_matrix, [t - b for t, b in zip(tau, bias)], tape)
        return sp.lambdify(
            (*form.q, *form.qd, *tau),
            qdd,
            modules="math",
            cse=lambda found: (needed_steps(form.steps + tape.steps, qdd), found),
        )

    def terms(self, q: object, qd: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``(D, h, c)`` for one state (arrays (n, n), (n,), (n,)) or many ((N, ...)). See the class docstring."""
        (q, qd), one = checks.states(self.n, q=q, qd=qd)
        flat = self._terms(np.concatenate((q, qd), axis=1))
        n, (a, b) = self.n, self._sizes
        D, h, c = flat[:, :a].reshape(-1, n, n), flat[:, a:b], flat[:, b:]
        return (D[0], h[0], c[0]) if one else (D, h, c)

    def inverse_dynamics(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """``tau`` from the closed-form Newton-Euler pass, for ``(n,)`` or ``(N, n)`` states.

        >>> pendulum = compile_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0)))
        >>> pendulum.inverse_dynamics([np.pi / 2], [0.0], [1.0])
        array([10.31])
        """
        (q, qd, qdd), one = checks.states(self.n, q=q, qd=qd, qdd=qdd)
        tau = self._torques(np.concatenate((q, qd, qdd), axis=1))
        return tau[0] if one else tau


def _flat_function(exprs, args, steps):
    """``f(X)``: the expressions at each row of ``X`` (one column per argument), shape (N, len(exprs))."""
    function = sp.lambdify(args, exprs, modules="numpy", cse=lambda found: (list(steps), found))

    def evaluate(X):
        columns = np.ascontiguousarray(X.T)  # one row per argument
        return np.stack([np.broadcast_to(np.asarray(v, dtype=float), (len(X),)) for v in function(*columns)], axis=-1)

    return evaluate


def compile_chain(chain: SerialChain) -> CompiledChain:
    """The chain's closed form as fast numeric functions, generated once per chain description.

    >>> compile_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)])).mass_matrix([0.0])
    array([[0.5]])
    """
    return chain.remember("compiled", lambda: CompiledChain(chain))
