"""Turn answers (SymPy objects, NumPy arrays, numbers) into plain JSON-able trees.

This module runs in two places: in the student's kernel, where it packs the named
answers after the notebook has run, and in the instructor's build, where it packs the
reference answers for the key. Only the second use is trusted. Whatever the student's
kernel emits is treated by the judge as untrusted data and validated node by node
(see :mod:`dynlib.grading.trees`), so this code aims to be faithful, not secure.

The tree format and the payload are defined in :mod:`dynlib.grading.wire`.

>>> import sympy as sp
>>> M, R = sp.symbols("M R")
>>> to_tree(M * R**2 / 2)
['Mul', ['Rat', '1', '2'], ['Sym', 'M'], ['Pow', ['Sym', 'R'], ['Int', '2']]]
"""

import json
import math
from collections.abc import Iterable, Mapping
from typing import Any

from .wire import ANSWER_MIME, CONSTANTS, FUNCTIONS, MAX_NODES, RELATIONS, UNANSWERED, error, payload


class _Budget:
    def __init__(self, limit):
        self.left = limit

    def spend(self):
        self.left -= 1
        if self.left < 0:
            raise ValueError(f"answer too large (more than {MAX_NODES} nodes)")


def to_tree(obj: Any, _budget: "_Budget | None" = None) -> list:
    """Return the tree of ``obj``; raise ValueError for objects with no tree form."""
    budget = _budget or _Budget(MAX_NODES)
    budget.spend()
    if obj is Ellipsis or obj is None:
        return list(UNANSWERED)
    if isinstance(obj, bool):
        raise ValueError("a True/False value is not an answer here")
    if isinstance(obj, int):
        return ["Int", str(obj)]
    if isinstance(obj, float):  # includes numpy.float64, whose repr is not a plain number
        return ["Flt", repr(float(obj))]
    if isinstance(obj, (list, tuple)):
        return ["List", *[to_tree(x, budget) for x in obj]]
    numpy_tree = _numpy_tree(obj, budget)
    if numpy_tree is not None:
        return numpy_tree
    return _sympy_tree(obj, budget)


def _numpy_tree(obj, budget):
    """The tree of a NumPy number or array (None for anything else). An array of objects
    (SymPy expressions, say) becomes what it holds: a Matrix when 2-D, a list when 1-D."""
    try:
        import numpy as np
    except ImportError:
        return None
    if isinstance(obj, np.generic) and np.isscalar(obj) and np.issubdtype(type(obj), np.number):
        obj = np.asarray(obj)
    if not isinstance(obj, np.ndarray):
        return None
    if obj.size > MAX_NODES:
        raise ValueError(f"array too large (more than {MAX_NODES} numbers)")
    if obj.dtype == object:
        if obj.ndim == 0:
            return to_tree(obj.item(), budget)
        if obj.ndim == 2:
            return ["Mat", *obj.shape, *[to_tree(x, budget) for x in obj.ravel().tolist()]]
        return ["List", *[to_tree(x, budget) for x in obj.tolist()]]
    if obj.ndim == 0:
        return ["Flt", repr(float(obj))]
    values = np.asarray(obj, dtype=float).ravel().tolist()
    return ["Arr", list(obj.shape), [x if math.isfinite(x) else None for x in values]]


def _sympy_tree(obj, budget):
    import sympy as sp
    from sympy.core.function import AppliedUndef

    if isinstance(obj, sp.MatrixBase):
        rows, cols = obj.shape
        return ["Mat", rows, cols, *[to_tree(x, budget) for x in obj]]
    if isinstance(obj, sp.NDimArray):
        return to_tree(sp.Matrix(obj.tolist()), budget)
    if not isinstance(obj, sp.Basic):
        raise ValueError(f"cannot read an answer of type {type(obj).__name__}")
    if obj in (sp.true, sp.false):
        raise ValueError(f"the answer is {obj}: an equation SymPy decided on its own; is it the equation you meant?")
    if isinstance(obj, sp.Equality):
        return ["Eq", to_tree(obj.lhs, budget), to_tree(obj.rhs, budget)]
    if isinstance(obj, sp.Symbol):
        return ["Sym", obj.name]
    if isinstance(obj, sp.Integer):
        return ["Int", str(int(obj))]
    if isinstance(obj, sp.Rational):
        return ["Rat", str(obj.p), str(obj.q)]
    if isinstance(obj, sp.Float):
        return ["Flt", repr(float(obj))]
    for name in CONSTANTS:
        if obj == getattr(sp, name):
            return ["Const", name]
    if isinstance(obj, (sp.Add, sp.Mul)):
        return [type(obj).__name__, *[to_tree(a, budget) for a in obj.args]]
    if isinstance(obj, sp.Pow):
        return ["Pow", to_tree(obj.base, budget), to_tree(obj.exp, budget)]
    if isinstance(obj, AppliedUndef):
        return ["Undef", obj.func.__name__, *[to_tree(a, budget) for a in obj.args]]
    if isinstance(obj, sp.Derivative):
        counts = [[to_tree(v, budget), int(n)] for v, n in obj.variable_count]
        return ["Der", to_tree(obj.expr, budget), *counts]
    if isinstance(obj, sp.Integral):
        limits = [[to_tree(x, budget) for x in limit] for limit in obj.limits]
        return ["Integral", to_tree(obj.function, budget), *limits]
    if isinstance(obj, sp.Function) and type(obj).__name__ in FUNCTIONS:
        return ["Fn", type(obj).__name__, *[to_tree(a, budget) for a in obj.args]]
    if isinstance(obj, (sp.Max, sp.Min)):
        return ["Fn", type(obj).__name__, *[to_tree(a, budget) for a in obj.args]]
    if isinstance(obj, sp.Piecewise):
        return ["Piecewise", *[[to_tree(e, budget), _condition_tree(c, budget)] for e, c in obj.args]]
    raise ValueError(f"cannot read the SymPy object {type(obj).__name__} in an answer")


def _condition_tree(cond, budget):
    """The tree of a Piecewise condition: ["Rel", op, a, b], ["And" | "Or", ...], ["Not", c], ["Bool", ...]."""
    import sympy as sp

    budget.spend()
    if cond in (sp.true, sp.false):
        return ["Bool", str(bool(cond)).lower()]
    if type(cond).__name__ in RELATIONS:
        return ["Rel", RELATIONS[type(cond).__name__], to_tree(cond.lhs, budget), to_tree(cond.rhs, budget)]
    if isinstance(cond, (sp.And, sp.Or)):
        return [type(cond).__name__, *[_condition_tree(c, budget) for c in cond.args]]
    if isinstance(cond, sp.Not):
        return ["Not", _condition_tree(cond.args[0], budget)]
    raise ValueError(f"cannot read the condition {type(cond).__name__} in a Piecewise")


def pack(value: Any) -> list:
    """``to_tree`` that never raises: a failure becomes an ``["Err", message]`` node."""
    try:
        return to_tree(value)
    except (ValueError, TypeError, RecursionError) as err:
        return error(str(err))


def harvest(
    namespace: Mapping[str, Any],
    names: Iterable[str],
    calls: Mapping[str, list] | None = None,
    student_id_name: str = "STUDENT_ID",
) -> None:
    """Display the named answers (and the results of probe calls) as one JSON output.

    Called by the grader in a last cell it appends to the notebook; ``calls`` maps a
    function's name to a list of argument lists to call it with (inputs the student
    never saw). The runner reads the output with MIME type ``ANSWER_MIME``.
    """
    from IPython.display import display

    answers = {name: pack(namespace.get(name, Ellipsis)) for name in names}
    results = {}
    for name, probes in (calls or {}).items():
        func = namespace.get(name)
        results[name] = [_call(func, args) for args in probes]
    data = payload(answers, results, namespace.get(student_id_name))
    display({ANSWER_MIME: json.dumps(data)}, raw=True)


def _call(func, args):
    if func is None or func is Ellipsis or not callable(func):
        return list(UNANSWERED)
    try:
        import numpy as np

        return pack(np.asarray(func(*[np.array(a, dtype=float) for a in args]), dtype=float))
    except Exception as err:  # the student's function may raise anything
        return error(f"{type(err).__name__}: {str(err)[:150]}")
