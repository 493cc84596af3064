"""Formative feedback in the student's notebook, from public information only.

``check(name, value)`` looks at the form of an answer (is it a matrix of the right
shape? does it use only the question's symbols? is it symmetric? is the function
callable with the stated arguments?) and says what it sees. It never holds the
reference answer, so a ``check`` that passes does not mean the answer is right; the
grader decides that later, outside the notebook.

>>> import sympy as sp
>>> check = Checker({"id": "ex", "params": {}, "questions": [{"name": "I_disc", "kind": "expr",
...     "symbols": {"M": "positive", "R": "positive"}, "policy": {"floats": "allow", "unevaluated": "allow"}}]})
>>> check("I_disc", sp.Symbol("m") * sp.Symbol("R")**2 / 2)
I_disc: ✗ your answer uses m, expected M
>>> check("I_disc", sp.Symbol("M") * sp.Symbol("R")**2 / 2)
I_disc: ✓ a single expression in M, R (form only: correctness is decided when graded)

The checker speaks the student's language (:func:`dynlib.grading.i18n.resolve`): an explicit
``language``, else ``$DYNLIB_LANGUAGE``, else the marker of the notebook the kernel runs:

>>> Checker(check.public, language="zh_CN")("I_disc", sp.Symbol("m") * sp.Symbol("R")**2 / 2)
I_disc: ✗ 你的答案用了 m，应为 M
"""

import json
import os
import random
from collections.abc import Mapping
from fractions import Fraction
from typing import Any

from . import feedback as fb
from .domain import Domain
from .i18n import resolve, running_notebook, say, translate
from .serialize import pack
from .spec import Arg, load_spec_file, public_path, public_spec, student_values
from .trees import TreeError, evaluate, fit_shape, has_op, parse, symbol_names
from .variants import build_file, combinations

PLACEHOLDER_ID = "your-id"


def public_sample(args: list[Mapping], seed: int = 0) -> list[list[float]]:
    """Inputs for trying a student's function: one per declared argument, public and fixed."""
    rng = random.Random(seed)
    return [[round(rng.uniform(a.low, a.high), 3) for _ in range(a.shape[0])] for a in map(Arg.of, args)]


class Checker:
    """The ``check`` object of one exercise notebook (``check = Checker.load("ex_3_1_inertia")``)."""

    def __init__(self, public: Mapping, language: str | None = None, build_choices: Mapping | None = None):
        self.public = public
        self.questions = {q["name"]: q for q in public["questions"]}
        self.language = resolve(language, running_notebook())
        # the combination of choices a build runs the solution with (dynlib.grading.variants)
        params = public.get("params", {})
        self.build_choices = dict(build_choices or combinations(params)[0])
        for name, word in self.build_choices.items():
            if word not in params.get(name, {}).get("choose", ()):
                raise ValueError(f"build_choices: {name}={word!r} is not one of the spec's choices")

    @classmethod
    def load(cls, exercise_id: str, folder: str = ".", language: str | None = None) -> "Checker":
        """The checker of an exercise: from ``<id>.yaml`` beside the notebook (the instructor's
        source), else ``<id>.public.json`` beside it (as the grader places it), else the copy in
        the package; it speaks ``language`` (``"zh_CN"``, ``"en"``; by default the notebook's)."""
        source = os.path.join(folder, f"{exercise_id}.yaml")
        if os.path.exists(source):
            chosen = os.path.join(folder, build_file(exercise_id))
            choices = None
            if os.path.exists(chosen):
                with open(chosen, encoding="utf-8") as handle:
                    choices = json.load(handle)
            return cls(public_spec(load_spec_file(source).to_dict()), language, choices)
        for path in (os.path.join(folder, f"{exercise_id}.public.json"), public_path(exercise_id)):
            if os.path.exists(path):
                with open(path, encoding="utf-8") as handle:
                    return cls(json.load(handle), language)
        raise ValueError(f"exercise_id: no exercise {exercise_id!r} (is dynlib up to date?)")

    def params(self, student_id: str | None) -> dict:
        """This student's data: numbers as exact Rationals, choices as words. With ``student_id``
        None (the instructor's copy), numbers are symbols and choices are those of the
        combination the build runs (else each choice's first word).

        >>> check = Checker({"id": "ex", "questions": [], "params": {"M": {"min": 1, "max": 2, "step": 1},
        ...     "axis": {"choose": ["x", "y"]}}})
        >>> check.params(None), check.params("alice")
        ({'M': M, 'axis': 'x'}, {'M': 2, 'axis': 'y'})
        >>> Checker(check.public, build_choices={"axis": "w"})
        Traceback (most recent call last):
        ...
        ValueError: build_choices: axis='w' is not one of the spec's choices
        """
        import sympy as sp

        names = self.public.get("params", {})
        if student_id is None:
            return {
                name: self.build_choices[name] if "choose" in p else sp.Symbol(name, positive=True)
                for name, p in names.items()
            }
        if not isinstance(student_id, str) or not student_id.strip():
            raise ValueError(f"STUDENT_ID: expected your student id as a string, got {student_id!r}")
        if student_id == PLACEHOLDER_ID:
            message = (
                "STUDENT_ID is still the placeholder: these are sample values, not yours. "
                "Set STUDENT_ID to your student id and run the notebook again."
            )
            print(translate(message, self.language))
        return student_values(names, self.public["id"], student_id)

    def tell(self, sentence: str, values: Mapping) -> None:
        """Print ``sentence`` (a catalogued format string, ``"your disc: {M} kg"``) in the notebook's
        language, filled with ``values`` (choices translated as words, numbers as decimals). In
        the instructor's copy a number is still its symbol: it is shown as the range it is drawn
        from, for a reader of the instructor's book.

        >>> check = Checker({"id": "ex", "questions": [], "params": {"M": {"min": 1, "max": 9, "step": "1/10"}}},
        ...     language="en")
        >>> check.tell("your body is a {body}", {"body": "rod"})
        your body is a rod
        >>> check.tell("your disc: {M} kg", check.params(None))
        your disc: (a number of your own, 1 to 9) kg
        """
        shown = {name: self._shown(name, value) for name, value in values.items()}
        print(say(sentence, self.language, **shown))

    def _shown(self, name: str, value: Any) -> str:
        if isinstance(value, str):
            return translate(value, self.language)
        grid = self.public.get("params", {}).get(name, {})
        if getattr(value, "is_Symbol", False) and "min" in grid:
            low, high = (_decimal(Fraction(str(grid[k]))) for k in ("min", "max"))
            return say("(a number of your own, {low} to {high})", self.language, low=low, high=high)
        return _decimal(value)

    def __call__(self, name: str, value: Any) -> None:
        question = self.questions.get(name)
        if question is None:
            text = f"this exercise has no question called {name!r} (questions: {', '.join(self.questions)})"
            print(f"{name}: ✗ {translate(text, self.language)}")
            return
        if question["kind"] == "function":
            lines = check_function(question, value)
        else:
            lines = public_checks(question, pack(value))
        for good, text in lines:
            print(f"{name}: {'✓' if good else '✗'} {translate(text, self.language)}")


def _decimal(value: Any) -> str:
    """A number as a student reads it: ``0.35``, not ``7/20`` (a symbol stays its name)."""
    try:
        return f"{float(value):g}"
    except TypeError:
        return str(value)


def check_function(question: Mapping, func: Any) -> list[tuple[bool, str]]:
    if func is Ellipsis or func is None:
        return [(False, "not answered yet")]
    if not callable(func):
        return [(False, f"expected a function, got {type(func).__name__}")]
    import numpy as np

    try:
        out = np.asarray(func(*[np.array(a) for a in public_sample(question["args"])]), dtype=float)
    except Exception as err:  # report the student's own error in a sentence
        return [(False, f"calling it on a sample input raised {type(err).__name__}: {fb.clean_text(err, 120)}")]
    return public_checks(question, pack(out))


def public_checks(question: Mapping, tree: Any) -> list[tuple[bool, str]]:
    """(ok, message) pairs about the form of an answer tree; never about its correctness."""
    try:
        node = parse(tree)
    except TreeError as err:
        return [(False, f"cannot be read: {err}")]
    if node.op == "Unanswered":
        return [(False, "not answered yet")]
    if node.op == "Err":
        return [(False, f"cannot be read: {fb.clean_text(node.value)}")]
    kind = question["kind"]
    if kind in ("array", "function"):
        return _numeric_checks(question, node)
    problems = []
    shape = question.get("shape")
    if kind == "expr":
        node = fit_shape(node, ())
    elif kind == "matrix" and shape:
        node = fit_shape(node, tuple(shape))
    if kind == "matrix":
        if node.op != "Mat":
            return [(False, f"expected a {shape[0]}x{shape[1]} SymPy Matrix, got {_describe(node)}")]
        if shape and list(node.value) != list(shape):
            return [(False, f"expected a {shape[0]}x{shape[1]} matrix, got {node.value[0]}x{node.value[1]}")]
    elif kind == "expr" and node.op in ("Mat", "List", "Arr", "Eq"):
        return [(False, f"expected a single expression, got {_describe(node)}")]
    elif kind == "equation" and shape:
        count = {"Mat": node.value[0] if node.op == "Mat" and node.value[1] == 1 else None, "List": len(node.args)}.get(
            node.op, 1
        )
        if count != shape[0]:
            return [(False, f"expected {shape[0]} equations (a list of sp.Eq), got {_describe(node)}")]
    allowed = set(question.get("symbols", {}))
    used = symbol_names(node)
    problems += [(False, m) for m in fb.symbol_feedback(used - allowed, allowed, used)]
    policy = question.get("policy", {})
    if has_op(node, "Flt") and policy.get("floats") == "deny":
        problems.append((False, "contains floating-point numbers; write exact ones (sp.Rational(1, 2), not 0.5)"))
    if has_op(node, "Integral"):
        if policy.get("unevaluated") == "deny":
            problems.append((False, "contains an unevaluated integral; call .doit()"))
    if "symmetric" in question.get("properties", []) and node.op == "Mat" and not problems:
        if not _numerically_symmetric(node, question):
            problems.append((False, "is not symmetric, but it should be"))
    if problems:
        return problems
    names = ", ".join(sorted(used)) or "no symbols"
    what = {"expr": "a single expression", "matrix": "a matrix", "equation": "an equation"}[kind]
    return [(True, f"{what} in {names} (form only: correctness is decided when graded)")]


def _numeric_checks(question, node):
    if node.op != "Arr":
        return [(False, f"expected numbers (a NumPy array), got {_describe(node)}")]
    shape, values = node.value
    expected = question.get("shape")
    if expected and tuple(n for n in shape if n != 1) != tuple(n for n in expected if n != 1):
        return [(False, f"expected an array of shape {tuple(expected)}, got {tuple(shape)}")]
    if any(v != v for v in values):
        return [(False, "contains NaN or infinite values")]
    return [(True, f"numbers of shape {tuple(shape)} (form only: correctness is decided when graded)")]


def _describe(node):
    if node.op == "Mat":
        return f"a {node.value[0]}x{node.value[1]} matrix"
    if node.op == "List":
        return f"a list of {len(node.args)}"
    return {"Arr": "a NumPy array", "Eq": "one equation"}.get(node.op, "a single expression")


def _numerically_symmetric(node, question):
    rows, cols = node.value
    if rows != cols:
        return False
    rng = random.Random(1)
    env = {}
    for name, dom in question.get("symbols", {}).items():
        for variable in Domain.of(dom).variables(name):
            env[variable] = rng.uniform(0.5, 1.5)
    try:
        values = [evaluate(e, env) for e in node.args]
    except (ArithmeticError, ValueError):
        return True  # cannot tell; say nothing
    return all(
        abs(values[i * cols + j] - values[j * cols + i]) <= 1e-9 * (1 + abs(values[i * cols + j]))
        for i in range(rows)
        for j in range(i)
    )
