"""Read untrusted answer trees: validate, evaluate numerically, rebuild as SymPy.

The judge never calls ``eval``, ``sympify`` or ``pickle`` on anything from a student's
kernel. A tree (format in :mod:`dynlib.grading.wire`) is first checked node by
node against a whitelist with limits on size, depth, name length and digits
(:func:`parse`); the resulting :class:`Node` objects are then either evaluated with
plain complex arithmetic (:func:`evaluate`) or rebuilt into SymPy with
``evaluate=False`` (:func:`to_sympy`), so that a hostile ``2**(10**100)`` costs nothing
until the time-limited symbolic step.

>>> node = parse(["Mul", ["Rat", "1", "2"], ["Sym", "M"], ["Pow", ["Sym", "R"], ["Int", "2"]]])
>>> evaluate(node, {"M": 2.0, "R": 3.0})
(9+0j)
>>> sorted(symbol_names(node))
['M', 'R']
"""

import cmath
import math
import re
from collections.abc import Iterator, Mapping
from dataclasses import dataclass
from typing import Any

from .domain import derivative_name
from .wire import (
    CONSTANTS,
    FUNCTIONS,
    MAX_DEPTH,
    MAX_DIGITS,
    MAX_ERROR,
    MAX_FLOAT_TEXT,
    MAX_MATRIX,
    MAX_NAME,
    MAX_NODES,
    OPERATORS,
    SEVERAL,
    UNARY,
)

_INT = re.compile(rf"-?\d{{1,{MAX_DIGITS}}}\Z")
_FLOAT = re.compile(r"-?(\d+\.?\d*([eE][-+]?\d+)?|inf|nan)\Z")

# The value of each function of the wire format, in complex arithmetic.
UNARY_VALUES = {
    "sin": cmath.sin,
    "cos": cmath.cos,
    "tan": cmath.tan,
    "cot": lambda z: 1 / cmath.tan(z),
    "sec": lambda z: 1 / cmath.cos(z),
    "csc": lambda z: 1 / cmath.sin(z),
    "asin": cmath.asin,
    "acos": cmath.acos,
    "atan": cmath.atan,
    "sinh": cmath.sinh,
    "cosh": cmath.cosh,
    "tanh": cmath.tanh,
    "exp": cmath.exp,
    "log": cmath.log,
    "Abs": lambda z: complex(abs(z)),
    "sign": lambda z: z / abs(z) if z != 0 else 0j,
    "re": lambda z: complex(z.real),
    "im": lambda z: complex(z.imag),
    "conjugate": lambda z: z.conjugate(),
    "floor": lambda z: complex(math.floor(z.real), math.floor(z.imag)),
    "ceiling": lambda z: complex(math.ceil(z.real), math.ceil(z.imag)),
}


def _real(z):
    """The real number ``z`` stands for; ValueError if it is not real (a comparison needs one)."""
    if abs(z.imag) > 1e-12 * max(1.0, abs(z.real)):
        raise ValueError("a comparison of numbers that are not real")
    return z.real


def _heaviside(z, at_zero=0.5 + 0j):
    x = _real(z)
    return complex(1.0 if x > 0 else 0.0) if x != 0 else at_zero


def _mod(a, b):
    x, y = _real(a), _real(b)
    if y == 0:
        raise ZeroDivisionError("Mod by zero")
    return complex(x - y * math.floor(x / y))  # SymPy's Mod: the sign of the divisor


SEVERAL_VALUES = {
    "atan2": lambda y, x: complex(math.atan2(_real(y), _real(x))),
    "Mod": _mod,
    "Heaviside": _heaviside,
    "Max": lambda *zs: complex(max(_real(z) for z in zs)),
    "Min": lambda *zs: complex(min(_real(z) for z in zs)),
}
# The functions that switch or jump: an answer using them where the reference does not is under scrutiny.
SWITCHING = ("floor", "ceiling", "Heaviside", "Max", "Min", "Mod", "sign", "Abs", "Piecewise")
COMPARISONS = {
    "<": lambda x, y: x < y,
    "<=": lambda x, y: x <= y,
    ">": lambda x, y: x > y,
    ">=": lambda x, y: x >= y,
    "==": lambda x, y: x == y,
    "!=": lambda x, y: x != y,
}
CONSTANT_VALUES = {"pi": complex(math.pi), "E": complex(math.e), "I": 1j}
if (set(UNARY_VALUES), set(SEVERAL_VALUES), set(COMPARISONS), set(CONSTANT_VALUES)) != (
    set(UNARY),
    set(SEVERAL),
    set(OPERATORS),
    set(CONSTANTS),
):
    raise ImportError("dynlib.grading.trees has no value for a function, operator or constant of the wire format")


class TreeError(ValueError):
    """The data is not a valid answer tree (the message says what was wrong)."""


@dataclass(frozen=True)
class Node:
    op: str
    args: tuple = ()
    value: object = None  # name, number text, shape or list of floats, per op


def parse(data: Any) -> Node:
    """Validate raw JSON data and return the root :class:`Node`; raise TreeError."""
    counter = [0]
    return _parse(data, 0, counter)


def _parse(data, depth, counter):
    counter[0] += 1
    if counter[0] > MAX_NODES:
        raise TreeError(f"answer too large (more than {MAX_NODES} nodes)")
    if depth > MAX_DEPTH:
        raise TreeError("answer nested too deeply")
    if not isinstance(data, list) or not data or not isinstance(data[0], str):
        raise TreeError("malformed answer data")
    op, rest = data[0], data[1:]
    sub = lambda items: tuple(_parse(x, depth + 1, counter) for x in items)  # noqa: E731
    if op in ("Unanswered",) and not rest:
        return Node(op)
    if op == "Err" and len(rest) == 1 and isinstance(rest[0], str):
        return Node(op, value=rest[0][:MAX_ERROR])
    if op == "Sym" and len(rest) == 1:
        return Node(op, value=_name(rest[0]))
    if op == "Int" and len(rest) == 1 and isinstance(rest[0], str) and _INT.match(rest[0]):
        return Node(op, value=rest[0])
    if op == "Rat" and len(rest) == 2 and all(isinstance(x, str) and _INT.match(x) for x in rest):
        if rest[1].lstrip("-") == "0" * len(rest[1].lstrip("-")):
            raise TreeError("a rational with zero denominator")
        return Node(op, value=(rest[0], rest[1]))
    if (
        op == "Flt"
        and len(rest) == 1
        and isinstance(rest[0], str)
        and len(rest[0]) <= MAX_FLOAT_TEXT
        and _FLOAT.match(rest[0])
    ):
        return Node(op, value=rest[0])
    if op == "Const" and len(rest) == 1 and rest[0] in CONSTANTS:
        return Node(op, value=rest[0])
    if op in ("Add", "Mul") and rest:
        return Node(op, sub(rest))
    if op in ("Pow", "Eq") and len(rest) == 2:
        return Node(op, sub(rest))
    if op == "Fn" and len(rest) >= 2 and isinstance(rest[0], str):
        name = rest[0]
        fewest, most = SEVERAL.get(name, (1, 1))
        if name not in FUNCTIONS or not fewest <= len(rest) - 1 <= most:
            raise TreeError(f"function {name[:MAX_NAME]!r} is not allowed in an answer")
        return Node(op, sub(rest[1:]), value=name)
    if op == "Piecewise" and rest:
        if not all(isinstance(pair, list) and len(pair) == 2 for pair in rest) or len(rest) > MAX_MATRIX:
            raise TreeError("malformed Piecewise")
        return Node(
            op,
            tuple(
                x
                for pair in rest
                for x in (_parse(pair[0], depth + 1, counter), _condition(pair[1], depth + 1, counter))
            ),
        )
    if op == "Undef" and len(rest) >= 2:
        return Node(op, sub(rest[1:]), value=_name(rest[0]))
    if op == "Der" and len(rest) >= 2:
        counts = []
        for item in rest[1:]:
            if not (
                isinstance(item, list)
                and len(item) == 2
                and isinstance(item[1], int)
                and not isinstance(item[1], bool)
                and 0 < item[1] <= 10
            ):
                raise TreeError("malformed derivative")
            counts.append((_parse(item[0], depth + 1, counter), item[1]))
        if any(v.op != "Sym" for v, _ in counts):
            raise TreeError("a derivative must be taken with respect to a symbol")
        return Node(op, (_parse(rest[0], depth + 1, counter),), value=tuple(counts))
    if op == "Integral" and len(rest) >= 2:
        limits = []
        for item in rest[1:]:
            if not (isinstance(item, list) and len(item) in (1, 3)):
                raise TreeError("malformed integral limits")
            limits.append(sub(item))
        return Node(op, (_parse(rest[0], depth + 1, counter),), value=tuple(limits))
    if op == "Mat" and len(rest) >= 2:
        rows, cols = rest[0], rest[1]
        if not all(isinstance(x, int) and not isinstance(x, bool) and 0 <= x <= MAX_MATRIX for x in (rows, cols)):
            raise TreeError("malformed matrix shape")
        if len(rest) - 2 != rows * cols:
            raise TreeError("matrix entries do not match its shape")
        return Node(op, sub(rest[2:]), value=(rows, cols))
    if op == "Arr" and len(rest) == 2:
        return _parse_array(rest[0], rest[1])
    if op == "List":
        return Node(op, sub(rest))
    raise TreeError(f"node {op[:MAX_NAME]!r} is not allowed in an answer")


def _condition(data, depth, counter):
    """A Piecewise condition: a comparison, And/Or/Not of conditions, or true/false."""
    counter[0] += 1
    if counter[0] > MAX_NODES or depth > MAX_DEPTH:
        raise TreeError("answer too large or nested too deeply")
    if not isinstance(data, list) or not data:
        raise TreeError("malformed condition")
    op, rest = data[0], data[1:]
    if op == "Rel" and len(rest) == 3 and rest[0] in OPERATORS:
        return Node(op, (_parse(rest[1], depth + 1, counter), _parse(rest[2], depth + 1, counter)), value=rest[0])
    if op in ("And", "Or") and rest:
        return Node(op, tuple(_condition(c, depth + 1, counter) for c in rest))
    if op == "Not" and len(rest) == 1:
        return Node(op, (_condition(rest[0], depth + 1, counter),))
    if op == "Bool" and len(rest) == 1 and rest[0] in ("true", "false"):
        return Node(op, value=rest[0])
    raise TreeError(f"condition {str(op)[:MAX_NAME]!r} is not allowed in an answer")


def _name(raw):
    if not isinstance(raw, str) or not 0 < len(raw) <= MAX_NAME:
        raise TreeError("malformed symbol name")
    return raw


def _parse_array(shape, values):
    if not (
        isinstance(shape, list)
        and len(shape) <= 4
        and all(isinstance(n, int) and not isinstance(n, bool) and 0 <= n <= MAX_NODES for n in shape)
    ):
        raise TreeError("malformed array shape")
    size = math.prod(shape)
    if not isinstance(values, list) or len(values) != size or size > MAX_NODES:
        raise TreeError("array values do not match its shape")
    clean = []
    for x in values:
        if x is None:
            clean.append(math.nan)
        elif isinstance(x, (int, float)) and not isinstance(x, bool):
            clean.append(float(x))
        else:
            raise TreeError("array values must be numbers")
    return Node("Arr", value=(tuple(shape), tuple(clean)))


def fit_shape(node: Node, shape: tuple) -> Node:
    """The answer in the form of a reference of ``shape``, when it is the same thing written another way.

    For a scalar (``shape == ()``): a 1x1 Matrix, a one-element list or a one-element
    array becomes its element. For a matrix ``(rows, cols)``: a list of ``rows`` lists of
    ``cols`` entries, a flat list for a column or a row, or a numeric array of that shape
    (size-one axes aside) becomes a ``Mat``. Anything else is returned unchanged, for the
    judge to say what it is.

    >>> fit_shape(parse(["List", ["List", ["Int", "1"], ["Int", "2"]], ["List", ["Int", "3"], ["Int", "4"]]]), (2, 2)).value
    (2, 2)
    >>> fit_shape(parse(["Mat", 1, 1, ["Sym", "M"]]), ()).value
    'M'
    """
    if shape == ():
        while (node.op == "Mat" and tuple(node.value) == (1, 1)) or (node.op == "List" and len(node.args) == 1):
            node = node.args[0]
        if node.op == "Arr" and len(node.value[1]) == 1:
            return Node("Flt", value=repr(node.value[1][0]))
        return node
    rows, cols = shape
    if (
        node.op == "List"
        and len(node.args) == rows
        and all(a.op == "List" and len(a.args) == cols and not any(_is_container(x) for x in a.args) for a in node.args)
    ):
        return Node("Mat", tuple(x for a in node.args for x in a.args), value=(rows, cols))
    if (
        node.op == "List"
        and 1 in (rows, cols)
        and len(node.args) == rows * cols
        and not any(_is_container(x) for x in node.args)
    ):
        return Node("Mat", node.args, value=(rows, cols))
    if node.op == "Arr" and tuple(n for n in node.value[0] if n != 1) == tuple(n for n in shape if n != 1):
        return Node("Mat", tuple(Node("Flt", value=repr(x)) for x in node.value[1]), value=(rows, cols))
    return node


def _is_container(node):
    return node.op in ("Mat", "List", "Arr")


def walk(node: Node) -> Iterator[Node]:
    """Yield every node of the tree, root first."""
    stack = [node]
    while stack:
        item = stack.pop()
        yield item
        stack.extend(item.args)
        if item.op == "Der":
            stack.extend(v for v, _ in item.value)
        if item.op == "Integral":
            stack.extend(x for limit in item.value for x in limit)


def symbol_names(node: Node) -> set[str]:
    """Names of the free symbols and undefined functions a tree uses.

    The variable of a definite integral is bound, not free: ``Integral(r**3, (r, 0, R))``
    uses only ``R``.
    """
    if node.op in ("Sym", "Undef"):
        names = {node.value}
    else:
        names = set()
    for arg in node.args:
        names |= symbol_names(arg)
    if node.op == "Der":
        names |= {v.value for v, _ in node.value}
    if node.op == "Integral":
        for limit in node.value:
            names.discard(limit[0].value if limit[0].op == "Sym" else None)
            for bound in limit[1:]:
                names |= symbol_names(bound)
    return names


def has_op(node: Node, *ops: str) -> bool:
    return any(n.op in ops for n in walk(node))


def evaluate(node: Node, env: Mapping[str, float]) -> complex:
    """Evaluate a scalar tree at the point ``env`` (name -> number) as a complex number.

    Undefined functions such as ``theta(t)`` take the value ``env["theta"]``; their time
    derivatives ``env["theta'"]``, ``env["theta''"]``. Raise ArithmeticError or
    ValueError where the value is undefined or overflows; TreeError for a node that
    has no numeric value (an unevaluated integral, a matrix inside a sum).
    """
    op = node.op
    if op == "Sym" or op == "Undef":
        if node.value not in env:
            raise TreeError(f"no value for {node.value}")
        return complex(env[node.value])
    if op == "Int":
        return complex(float(int(node.value)))
    if op == "Rat":
        return complex(int(node.value[0]) / int(node.value[1]))
    if op == "Flt":
        return complex(float(node.value))
    if op == "Const":
        return CONSTANT_VALUES[node.value]
    if op == "Add":
        return _finite(sum(evaluate(a, env) for a in node.args))
    if op == "Mul":
        result = 1 + 0j
        for a in node.args:
            result = _finite(result * evaluate(a, env))
        return result
    if op == "Pow":
        base, exp = (evaluate(a, env) for a in node.args)
        if base == 0 and exp.real < 0:
            raise ZeroDivisionError("0 to a negative power")
        return _finite(base**exp)
    if op == "Fn":
        values = [evaluate(a, env) for a in node.args]
        if node.value in SEVERAL_VALUES:
            return _finite(SEVERAL_VALUES[node.value](*values))
        return _finite(UNARY_VALUES[node.value](*values))
    if op == "Piecewise":
        for value, condition in zip(node.args[::2], node.args[1::2]):
            if holds(condition, env):
                return evaluate(value, env)
        raise ValueError("no branch of the Piecewise holds here")
    if op == "Der":
        inner = node.args[0]
        if inner.op == "Undef" and len(node.value) == 1:
            order = node.value[0][1]
            key = derivative_name(inner.value, order)
            if key in env:
                return complex(env[key])
        raise TreeError("an unevaluated derivative (call .doit())")
    if op == "Integral":
        raise TreeError("an unevaluated integral (call .doit())")
    raise TreeError(f"a {op} where a single value was expected")


def holds(condition: Node, env: Mapping[str, float]) -> bool:
    """Whether a Piecewise condition holds at ``env`` (a comparison of non-real values raises ValueError)."""
    op = condition.op
    if op == "Rel":
        a, b = (_real(evaluate(x, env)) for x in condition.args)
        return COMPARISONS[condition.value](a, b)
    if op == "And":
        return all(holds(c, env) for c in condition.args)
    if op == "Or":
        return any(holds(c, env) for c in condition.args)
    if op == "Not":
        return not holds(condition.args[0], env)
    if op == "Bool":
        return condition.value == "true"
    raise TreeError(f"a {op} where a condition was expected")


def _finite(z):
    if not (math.isfinite(z.real) and math.isfinite(z.imag)):
        raise OverflowError("value is not finite")
    return z


def to_sympy(node: Node, symbols: Mapping[str, Any]) -> Any:
    """Rebuild a tree as a SymPy object, unevaluated; ``symbols`` maps name -> Symbol.

    Names missing from ``symbols`` become plain Symbols. Undefined functions are made
    with ``sympy.Function(name)``; functions come from a fixed table. A List becomes a
    Python list.
    """
    import sympy as sp

    table = {name: getattr(sp, name) for name in FUNCTIONS}
    relations = {
        "<": sp.StrictLessThan,
        "<=": sp.LessThan,
        ">": sp.StrictGreaterThan,
        ">=": sp.GreaterThan,
        "==": sp.Eq,
        "!=": sp.Ne,
    }

    def build(n):
        op = n.op
        if op == "Sym":
            return symbols.get(n.value) or sp.Symbol(n.value)
        if op == "Int":
            return sp.Integer(int(n.value))
        if op == "Rat":
            return sp.Rational(int(n.value[0]), int(n.value[1]))
        if op == "Flt":
            return sp.Float(float(n.value))
        if op == "Const":
            return getattr(sp, n.value)
        if op == "Add":
            return sp.Add(*[build(a) for a in n.args], evaluate=False)
        if op == "Mul":
            return sp.Mul(*[build(a) for a in n.args], evaluate=False)
        if op == "Pow":
            return sp.Pow(build(n.args[0]), build(n.args[1]), evaluate=False)
        if op == "Fn":
            return table[n.value](*[build(a) for a in n.args], evaluate=False)
        if op == "Piecewise":
            pairs = [(build(v), build(c)) for v, c in zip(n.args[::2], n.args[1::2])]
            return sp.Piecewise(*pairs, evaluate=False)
        if op == "Rel":
            return relations[n.value](build(n.args[0]), build(n.args[1]), evaluate=False)
        if op in ("And", "Or"):
            return getattr(sp, op)(*[build(a) for a in n.args], evaluate=False)
        if op == "Not":
            return sp.Not(build(n.args[0]), evaluate=False)
        if op == "Bool":
            return sp.true if n.value == "true" else sp.false
        if op == "Undef":
            return sp.Function(n.value)(*[build(a) for a in n.args])
        if op == "Der":
            return sp.Derivative(build(n.args[0]), *[(build(v), k) for v, k in n.value])
        if op == "Integral":
            return sp.Integral(build(n.args[0]), *[tuple(build(x) for x in lim) for lim in n.value])
        if op == "Eq":
            return sp.Eq(build(n.args[0]), build(n.args[1]), evaluate=False)
        if op == "Mat":
            rows, cols = n.value
            return sp.Matrix(rows, cols, [build(a) for a in n.args])
        if op == "List":
            return [build(a) for a in n.args]
        raise TreeError(f"a {op} cannot be rebuilt as a SymPy expression")

    return build(node)
