"""Answer trees as math a browser shows offline: presentation MathML, and a canonical form to group by.

MathML is what Chromium, Firefox and Safari render natively (MathML Core), so a report needs no
script, font or network to show it, and screen readers read it as math. SymPy's presentation
printer writes it (:func:`sympy.printing.mathml.mathml`). An answer tree is untrusted data (a
student's kernel made it): it is read only through :func:`dynlib.grading.trees.parse`, rebuilt
with SymPy's own evaluation and simplified in a forked process with a time and memory limit
(:func:`dynlib.grading.limits.run_limited`), since a hostile ``2**(10**100)`` evaluated would never
end. The printer writes names and ``<`` as they are; so symbol names other than plain
identifiers are printed as placeholders and put back escaped, and the printer's text is escaped
outside its own tags.

:func:`typeset` gives ``written`` (the answer as SymPy reads it, not simplified: what a
reviewer judges), ``canonical`` (simplified, entry by entry) and ``key`` (the canonical form's
``srepr``: two answers with the same key are the same wrong form).

>>> found = typeset(["Mul", ["Sym", "R"], ["Sym", "M"], ["Sym", "R"]])
>>> found["written"]
'<math><mrow><mi>M</mi><mo>&InvisibleTimes;</mo><msup><mi>R</mi><mn>2</mn></msup></mrow></math>'
>>> typeset(["Sym", "<b>"])["written"]
'<math><mi>&lt;b&gt;</mi></math>'
"""

import html
import json
import re
from typing import Any

from .limits import run_limited
from .trees import TreeError, parse, to_sympy

TYPESET_SECONDS = 10  # for each answer: the written form, then its canonical form
TYPESET_MEMORY_MB = 2048
SAFE_NAME = re.compile(r"[A-Za-z][A-Za-z0-9_]{0,63}\Z")
PLACEHOLDER = "dynlibname"
_TOKENS = re.compile(r"(</?[a-z]+(?:\s[^<>]*)?>)|(&#?\w+;)|([^<>&]+)|([<>&])")


def typeset(tree: Any) -> dict:
    """``{"written", "canonical", "key"}`` for an answer tree; ``written`` and ``canonical`` are
    None where the tree cannot be read or typeset in time, and ``key`` is then its JSON text."""
    items, _ = run_limited(_forms, (tree,), TYPESET_SECONDS, TYPESET_SECONDS, TYPESET_MEMORY_MB)
    found = {"written": None, "canonical": None, "key": json.dumps(tree, sort_keys=True)}
    for item in items:
        if "__error__" not in item:
            found.update(item)
    return found


def _forms(tree):
    import sympy as sp

    renamed, names = _rename(tree)
    expr = _evaluated(_rebuild(parse(renamed)))
    yield {"written": _mathml(expr, names)}
    canonical = _canonical(expr)
    key = sp.srepr(canonical)
    for placeholder, name in names.items():  # two different names must not share a key
        key = key.replace(repr(placeholder), repr(name))
    yield {"canonical": _mathml(canonical, names), "key": key}


def _rename(tree):
    """The tree with every name that is not a plain identifier replaced by a placeholder, and
    {placeholder: name}."""
    names, taken = {}, set()

    def walk(data):
        if isinstance(data, list):
            if len(data) >= 2 and data[0] in ("Sym", "Undef") and isinstance(data[1], str):
                taken.add(data[1])
            for item in data:
                walk(item)

    walk(tree)

    def swap(data):
        if not isinstance(data, list):
            return data
        if len(data) >= 2 and data[0] in ("Sym", "Undef") and isinstance(data[1], str) and not SAFE_NAME.match(data[1]):
            name = data[1]
            placeholder = next((p for p, n in names.items() if n == name), None) or _fresh(len(names), taken)
            names[placeholder] = name
            return [data[0], placeholder, *[swap(x) for x in data[2:]]]
        return [swap(x) for x in data]

    return swap(tree), names


def _fresh(index, taken):
    while True:
        letters, n = "", index
        while True:
            letters = chr(ord("a") + n % 26) + letters
            n //= 26
            if not n:
                break
        candidate = PLACEHOLDER + letters
        if candidate not in taken:
            return candidate
        index += 1


def _rebuild(node):
    import sympy as sp

    if node.op == "Arr":
        shape, values = node.value
        numbers = [sp.Float(x, 6) for x in values]
        if len(shape) <= 1:
            return sp.Matrix(numbers)
        if len(shape) == 2:
            return sp.Matrix(shape[0], shape[1], numbers)
        raise TreeError("an array of more than two dimensions")
    if node.op in ("Unanswered", "Err"):
        raise TreeError("no answer")
    built = to_sympy(node, {})
    return sp.Tuple(*built) if isinstance(built, list) else built


def _evaluated(expr):
    """``expr`` (built unevaluated) rebuilt with SymPy's automatic evaluation."""
    import sympy as sp

    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(_evaluated)
    if not getattr(expr, "args", ()):
        return expr
    return expr.func(*[_evaluated(a) for a in expr.args])


def _canonical(expr):
    import sympy as sp

    if isinstance(expr, sp.MatrixBase):
        return expr.applyfunc(_canonical)
    if isinstance(expr, sp.Tuple):
        return sp.Tuple(*[_canonical(e) for e in expr])
    if isinstance(expr, sp.Equality):
        return sp.Eq(sp.simplify(expr.lhs - expr.rhs), 0, evaluate=False)
    return sp.simplify(expr)


def _mathml(expr, names):
    from sympy.printing.mathml import mathml

    text = _escaped(mathml(expr, printer="presentation"))
    for placeholder, name in names.items():
        text = text.replace(f"<mi>{placeholder}</mi>", f"<mi>{html.escape(name)}</mi>")
    return f"<math>{text}</math>"


def _escaped(text):
    """The printer's output with every ``<``, ``>`` and ``&`` of its text escaped (it writes
    ``<mo><</mo>`` for a comparison); its tags and character references are kept."""
    out = []
    for tag, reference, plain, sign in _TOKENS.findall(text):
        out.append(tag or reference or plain or html.escape(sign))
    return "".join(out)
