"""One question to judge for one student, and what every kind's judging function shares.

A :class:`Case` holds the trusted side: the checked :class:`~dynlib.grading.spec.Question`,
its entry in the key (``tree``, ``mistakes``, ``probes``), this student's parameters and the
random generator of this student's sample points (seeded from the key's secret and the
question's name, so the same student gets the same points on every rerun). The functions
here read an answer the same way for every kind: the early verdicts (unanswered, unreadable,
floats where they are denied), an answer's entries and shape, its values at sample points.

>>> from dynlib.grading.serialize import to_tree
>>> import sympy as sp
>>> case = Case.of({"name": "I", "kind": "expr", "symbols": {"M": "positive"}}, {"tree": to_tree(sp.Symbol("M"))}, {})
>>> len(sample_points(case)), screen(case, parse(["Unanswered"])).status
(32, <Status.UNANSWERED: 'unanswered'>)
"""

import hashlib
import random
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

from . import feedback as fb
from . import sampling
from .spec import Question
from .status import Status
from .trees import Node, TreeError, evaluate, has_op, parse, symbol_names
from .verdict import Verdict


@dataclass(frozen=True)
class Case:
    question: Question
    reference: Mapping[str, Any]  # the key's entry for the question (trusted)
    context: Mapping[str, Any]  # seed, params (name -> number), probes (indices into the pool)
    params: Mapping[str, float]  # this question's parameters only
    rng: random.Random

    @classmethod
    def of(cls, question: "Question | Mapping", reference: Mapping, context: Mapping) -> "Case":
        """The case of ``question`` (checked against the schema when given as a dict)."""
        if not isinstance(question, Question):
            question = Question.from_dict(question)
        # only this question's parameters: another question's values never reach its feedback
        params = {k: float(v) for k, v in context.get("params", {}).items() if k in question.symbols}
        seed_text = f"{context.get('seed', 0)}:{question.name}"
        rng = random.Random(hashlib.sha256(seed_text.encode()).hexdigest())
        return cls(question, reference, context, params, rng)

    @property
    def tol(self) -> dict[str, float]:
        return {"rtol": self.question.tolerance.rtol, "atol": self.question.tolerance.atol}


def verdict(case: Case, points: float, status: Status, messages: Iterable[str], evidence: str = "") -> Verdict:
    """A verdict on the case's question."""
    return Verdict.of(case.question.name, points, case.question.points, status, messages, evidence)


def awarded(case: Case, fraction: float, messages: Iterable[str], evidence: str) -> Verdict:
    """Partial credit, ``fraction`` of the points (rounded): ``partial`` when above 0, else ``incorrect``."""
    points = round(case.question.points * fraction, 4)
    return verdict(case, points, Status.PARTIAL if points else Status.INCORRECT, messages, evidence)


FLOATS_DENIED = (
    "your answer contains floating-point numbers; write exact numbers (e.g. sp.Rational(1, 2) instead of 0.5)"
)


def screen(case: Case, node: Node) -> Verdict | None:
    """The verdict of an answer that is not set, could not be read, or has floats where denied."""
    if node.op == "Unanswered":
        return verdict(case, 0, Status.UNANSWERED, [f"no answer: {case.question.name} is not set"])
    if node.op == "Err":
        return verdict(case, 0, Status.INVALID, [f"could not read your answer: {fb.clean_text(node.value)}"])
    if case.question.policy.floats == "deny" and has_op(node, "Flt"):
        return verdict(case, 0, Status.INCORRECT, [FLOATS_DENIED])
    return None


def entries(node: Node) -> tuple[list[Node] | None, tuple | None]:
    """Flatten an answer into scalar entries and a shape; (None, None) if it has no such form.

    Call :func:`~dynlib.grading.trees.fit_shape` first, so that a list of lists or a 1x1
    matrix is already in the reference's form."""
    if node.op == "Mat":
        return list(node.args), node.value
    if node.op == "List":
        if any(a.op in ("Mat", "List", "Arr") for a in node.args):
            return None, None
        return list(node.args), (len(node.args), 1)
    if node.op in ("Arr", "Unanswered", "Err"):
        return None, None
    return [node], ()


def allowed_names(case: Case) -> set[str]:
    """The names an answer may use: the question's symbols less this student's parameters (numbers)."""
    return set(case.question.symbols) - set(case.params)


def unknown_symbols(case: Case, nodes: list[Node]) -> set[str]:
    used = set().union(*(symbol_names(e) for e in nodes))
    return used - allowed_names(case)


def sympy_symbols(case: Case) -> dict:
    """name -> SymPy symbol with its domain's assumptions (functions left out)."""
    symbols = {name: dom.sympy_symbol(name) for name, dom in case.question.symbols.items()}
    return {name: symbol for name, symbol in symbols.items() if symbol is not None}


def sample_points(case: Case) -> list[dict[str, float]]:
    """Environments over the whole domain, in groups with the 'positive' constants fixed."""
    return sampling.sample_points(case.question.symbols, case.params, case.rng)


def values(node: Node, points: list[dict]) -> list[complex | None]:
    """The node's value at each point (None where it is undefined)."""
    out = []
    for env in points:
        try:
            out.append(evaluate(node, env))
        except (ArithmeticError, ValueError) as err:
            if isinstance(err, TreeError) and "no value" not in str(err):
                raise
            out.append(None)
    return out


def close(case: Case, a: complex | None, r: complex, scale: float) -> bool:
    return a is not None and abs(a - r) <= case.question.tolerance.atol + case.question.tolerance.rtol * scale


def reference_mistakes(case: Case) -> list[tuple[list[Node], Mapping]]:
    """The key's authored mistakes: (entries, the mistake) pairs."""
    return [(entries(parse(m["tree"]))[0], m) for m in case.reference.get("mistakes", [])]


def mistake_verdict(case: Case, mistake: Mapping, evidence: str) -> Verdict:
    """The verdict of an answer that is an authored mistake (its points, at most the question's)."""
    points = min(mistake.get("points", 0), case.question.points)
    return verdict(case, points, Status.PARTIAL if points else Status.INCORRECT, [mistake["feedback"]], evidence)
