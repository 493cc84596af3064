"""Copied answers: wrong for the student's own variant, right for another student's.

When every student has a variant of their own (:mod:`dynlib.grading.variants`), an answer
copied from a neighbour is the neighbour's answer: wrong for the copier's data, right for
the neighbour's. After a batch has judged everyone, :func:`flag_copies` looks, for each
question, at every answer that did not get full marks, and asks whether it is right for
another variant present in the batch. If it is, the question's entry in that student's
result gets ``"fits_variant_of": [<student ids of that variant>]`` and the gradebook's
status says so (:func:`dynlib.grading.results.gradebook_row`). The flag never changes a
score: it is for the instructor to decide. Students who truly share a variant are never
flagged as copies of each other (an answer wrong for one is wrong for the other), and the
flag stays out of every text a student reads (feedback, Gradescope's results).

It has to be cheap at class size, so the judge is not run against every other variant:

1. each variant's reference, and each wrong answer, is evaluated at a few fixed public
   points (the same for every student, :func:`fingerprint`); an equation's values are
   divided, per entry and per group of points, by the largest of them, as the judge
   accepts any non-zero factor of the constants;
2. only a variant whose fingerprint matches the answer's is judged for real
   (:func:`dynlib.grading.judge.judge_question`, in a killable fork as for grading), and
   only a ``correct`` verdict there raises the flag.

Array and function questions (which follow choices only, :mod:`dynlib.grading.build`) have
a handful of variants at most: each is judged directly.

>>> import sympy as sp
>>> from dynlib.grading.serialize import to_tree
>>> q = {"name": "I", "kind": "expr", "symbols": {"M": "positive", "R": "positive"}}
>>> M, R = sp.symbols("M R", positive=True)
>>> half = fingerprint(q, to_tree(M * R**2 / 2), {})
>>> matches(fingerprint(q, to_tree(R * R * M / 2), {}), half), matches(fingerprint(q, to_tree(M * R**2), {}), half)
(True, False)
"""

import hashlib
import json
import random
from collections.abc import Mapping
from typing import Any

from .judge import judge_question
from .keyed import student_seed
from .limits import DEFAULTS, run_limited
from .sampling import sample_points
from .spec import SYMBOLIC
from .status import Status
from .trees import TreeError, evaluate, fit_shape, parse
from .variants import choice_params, student_key

WRONG = (Status.INCORRECT, Status.PARTIAL)
RTOL = 1e-6  # how close two fingerprints must be (looser than any question's tolerance: a filter)


def _points(question: Mapping, params: Mapping[str, float]) -> list[dict[str, float]]:
    rng = random.Random(f"copies:{question['name']}")  # public and fixed: the same for every student
    return sample_points(question.get("symbols", {}), params, rng, groups=2, states=4)


def _entries(node):
    if node.op == "Mat":
        return list(node.args)
    if node.op == "List":
        return list(node.args)
    return [node]


def _residual(node):
    if node.op != "Eq":
        return node
    lhs, rhs = node.args
    return type(node)("Add", (lhs, type(node)("Mul", (type(node)("Int", value="-1"), rhs))))


def fingerprint(question: Mapping, tree: Any, params: Mapping[str, float], shape: tuple | None = None) -> tuple | None:
    """An answer's values at the copy pass's public points, with its shape, or None when it cannot
    be evaluated there; ``shape``: the reference's, to read a list of lists as a matrix."""
    try:
        node = parse(tree)
        if question["kind"] == "expr":
            node = fit_shape(node, ())
        elif shape is not None and question["kind"] == "matrix":
            node = fit_shape(node, tuple(shape))
        points = _points(question, params)
        equation = question["kind"] == "equation"
        out = []
        for entry in _entries(node):
            entry = _residual(entry) if equation else entry
            values = [evaluate(entry, env) for env in points]
            if equation:  # up to a factor: each group of points divided by its largest value
                size = 4
                for start in range(0, len(values), size):
                    group = values[start : start + size]
                    top = max(group, key=abs)
                    values[start : start + size] = [v / top if abs(top) > 1e-12 else 0j for v in group]
            out.append(values)
        return (tuple(node.value) if node.op == "Mat" else len(out), out)
    except (TreeError, ArithmeticError, ValueError, TypeError, RecursionError):
        return None


def matches(found: tuple | None, wanted: tuple | None) -> bool:
    """Whether two fingerprints agree (same shape, every value within RTOL of the largest)."""
    if found is None or wanted is None or found[0] != wanted[0] or len(found[1]) != len(wanted[1]):
        return False
    scale = max((abs(v) for values in wanted[1] for v in values), default=0.0)
    limit = 1e-9 + RTOL * scale
    return all(abs(a - b) <= limit for got, want in zip(found[1], wanted[1]) for a, b in zip(got, want))


def _variant(result: Mapping, question: Mapping) -> tuple:
    """The student's numbers among the question's symbols (with the reference, the variant)."""
    params = result.get("params", {})
    return tuple(sorted((n, str(v)) for n, v in params.items() if n in question.get("symbols", {})))


def _digest(reference: Mapping) -> str:
    return hashlib.sha256(json.dumps(reference, sort_keys=True).encode()).hexdigest()


def _right_for(key, question, reference, answer, result, other, limits) -> bool:
    """Whether the judge's numeric stage finds ``answer`` (of ``result``) right for the variant of
    ``other``: at the student's own sample points, in a killable fork as for grading; the
    symbolic stage is not waited for (a flag is a hint for the instructor, never marks)."""
    context = {
        "seed": student_seed(key, result["student"], result.get("seed", 0)),
        "params": _numbers(other, question),
        "probes": result.get("probes", {}).get(question["name"], []),
    }
    items, _ = run_limited(
        judge_question, (question, reference, answer, context), limits["judge_seconds"], 0, limits["judge_memory_mb"]
    )
    good = [item for item in items if "__error__" not in item]
    return bool(good) and good[0]["status"] == Status.CORRECT


def _numbers(result: Mapping, question: Mapping) -> dict[str, float]:
    from fractions import Fraction

    params = result.get("params", {})
    return {n: float(Fraction(str(v))) for n, v in params.items() if n in question.get("symbols", {})}


def flag_copies(key: Mapping, results: list[dict], limits: Mapping | None = None) -> list[dict]:
    """Set ``fits_variant_of`` on every question entry of ``results`` (in place; an entry with no
    such variant loses the field) and return the results that changed."""
    limits = {**DEFAULTS, **(limits or {})}
    spec = key["spec"]
    names = list(choice_params(spec.get("params", {})))
    graded = [r for r in results if r.get("status") == Status.GRADED]
    found: dict[tuple[str, str], list[str]] = {}
    for index, question in enumerate(spec["questions"]):
        # students whose references are the same (same tree, same numbers) share one variant here
        groups: dict[tuple, list[dict]] = {}
        refs: dict[tuple, Mapping] = {}
        own_of: dict[str, tuple] = {}
        for result in graded:
            try:
                ref = student_key(key, {n: result.get("params", {}).get(n) for n in names})["references"]
            except ValueError:  # a result without this key's choices: it takes no part
                continue
            ref = ref[question["name"]]
            variant = (_digest(ref), _variant(result, question))
            groups.setdefault(variant, []).append(result)
            refs[variant] = ref
            own_of[result["student"]] = variant
        if len(groups) < 2:
            continue
        symbolic = question["kind"] in SYMBOLIC
        prints = {}
        for variant, members in groups.items():
            if symbolic:
                tree = parse(refs[variant]["tree"])
                shape = tuple(tree.value) if tree.op == "Mat" else None
                prints[variant] = (shape, fingerprint(question, refs[variant]["tree"], _numbers(members[0], question)))
        confirmed: dict[tuple, bool] = {}
        for result in graded:
            entry = result["questions"][index]
            answer = entry.get("answer")
            own = own_of.get(result["student"])
            if entry.get("status") not in WRONG or answer is None or own is None:
                continue
            mine: dict = {}  # the answer's fingerprint, per reference shape
            fits = []
            for variant, members in groups.items():
                if variant == own:
                    continue
                if symbolic:
                    shape, wanted = prints[variant]
                    if shape not in mine:
                        mine[shape] = fingerprint(question, answer, _numbers(result, question), shape)
                    if not matches(mine[shape], wanted):
                        continue
                probes = result.get("probes", {}).get(question["name"], [])
                seen = (json.dumps(answer), json.dumps(probes), variant)
                if seen not in confirmed:
                    confirmed[seen] = _right_for(key, question, refs[variant], answer, result, members[0], limits)
                if confirmed[seen]:
                    fits += [m["student"] for m in members]
            if fits:
                found[(result["student"], question["name"])] = sorted(fits)
    changed = []
    for result in results:
        touched = False
        for entry in result.get("questions", []):
            fits = found.get((result.get("student"), entry.get("question")), [])
            if entry.get("fits_variant_of", []) != fits:
                touched = True
                if fits:
                    entry["fits_variant_of"] = fits
                else:
                    entry.pop("fits_variant_of", None)
        if touched:
            changed.append(result)
    return changed
