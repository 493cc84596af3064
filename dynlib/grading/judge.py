"""The equivalence engine: is a student's answer the reference answer, in any form?

Decision by numbers over the whole domain, then by symbols. Both sides are evaluated
at 32 unrounded random points spread over each symbol's whole declared domain, drawn
per student from the key's secret (:mod:`dynlib.grading.sampling`); an answer that
differs anywhere (beyond the question's tolerance) is wrong. One that agrees everywhere
goes to the symbolic stage (:mod:`dynlib.grading.symbolic`) under a time limit set by the
caller (:mod:`dynlib.grading.limits`): proved equal, or equal within the tolerance, it
gets full marks; a difference that does not vanish makes it wrong, with the point where
it does not. An answer under *scrutiny* (it uses a function the reference does not use,
such as ``Abs`` or ``sign``, a rapidly varying ``sin(10000*pi*M)``, or a huge power) gets
full marks only when proved, else status ``needs review`` (0 points, flagged for the
instructor); so does one whose symbolic stage runs out of time. An ordinary answer that
simplification cannot settle, but that also agrees in 40-digit arithmetic far out in the
domain, keeps its marks. Shapes are checked before values; an equation of motion may
differ from the reference by a non-zero factor that depends only on the physical
constants (the ``positive`` symbols).

When an answer is wrong the judge looks for the reason a student can act on: a
constant factor or a sign, terms missing (the answer equals the reference with one
symbol set to zero), a transposed matrix, an authored mistake from the spec (which may
carry partial points), or a symbol the question does not define.

Symbols are matched by *name*: an answer built from ``Symbol('M')`` without
assumptions is compared with a reference built from ``Symbol('M', positive=True)``.

:data:`JUDGES` holds one judging function per question kind: ``expr``, ``matrix`` and
``equation`` in :mod:`dynlib.grading.judge_symbolic`, ``array`` and ``function`` in
:mod:`dynlib.grading.judge_numeric`. Each is pure (what it yields depends only on its
arguments) and takes a :class:`~dynlib.grading.case.Case` and the raw answer tree, so a test
can call one on a tree in milliseconds, with no kernel. :func:`judge_question` is what the
grading process runs in a killable fork (:mod:`dynlib.grading.limits`): it yields one verdict
(numeric) and, if it can, a second (symbolically confirmed) one, as dicts.

>>> from dynlib.grading.serialize import to_tree
>>> import sympy as sp
>>> M, R = sp.symbols("M R", positive=True)
>>> q = {"name": "I_disc", "kind": "expr", "points": 2, "symbols": {"M": "positive", "R": "positive"},
...      "policy": {"floats": "allow", "unevaluated": "allow", "proof_required": False,
...                 "counterexample": True, "partial": "none"},
...      "properties": [], "tolerance": {"rtol": 1e-7, "atol": 1e-10}, "mistakes": []}
>>> ref = {"tree": to_tree(M * R**2 / 2), "mistakes": []}
>>> m, r = sp.symbols("M R")  # no assumptions: still the same symbols by name
>>> verdicts = list(judge_question(q, ref, to_tree(m * r * r / 2), {"seed": 1}))
>>> verdicts[-1]["points"], verdicts[-1]["evidence"]
(2, 'numeric (32 points) and symbolic')
>>> v = list(judge_question(q, ref, to_tree(m * r**2), {"seed": 1}))[-1]
>>> v["points"], v["feedback"]
(0, ['off by a factor of 2'])
"""

from collections.abc import Callable, Iterator, Mapping
from typing import Any

from . import feedback as fb
from .case import Case, verdict
from .judge_numeric import judge_array, judge_function
from .judge_symbolic import judge_equation, judge_expr, judge_matrix
from .spec import KINDS
from .status import Status
from .trees import TreeError
from .verdict import Verdict

JUDGES: dict[str, Callable[[Case, Any], Iterator[Verdict]]] = {
    "expr": judge_expr,
    "matrix": judge_matrix,
    "equation": judge_equation,
    "array": judge_array,
    "function": judge_function,
}
if tuple(JUDGES) != KINDS:
    raise ImportError("dynlib.grading.judge has no judging function for a kind of question")


def judge(case: Case, answer: Any) -> Iterator[Verdict]:
    """The verdicts on ``answer`` (raw, untrusted) by its question's kind; an answer whose data
    is not a valid tree is ``invalid``."""
    try:
        yield from JUDGES[case.question.kind](case, answer)
    except TreeError as err:
        yield verdict(case, 0, Status.INVALID, [f"could not read your answer: {fb.clean_text(err)}"])


def judge_question(question: Mapping, reference: Mapping, answer: Any, context: Mapping) -> Iterator[dict]:
    """Yield verdict dicts for one question; the last one yielded is the best evidence.

    ``question`` is a question of a checked spec (its dict form, as keys store it);
    ``reference`` comes from the key (trusted); ``answer`` is raw untrusted data (a tree,
    or for a ``function`` question the list of probe results); ``context`` holds the
    grading ``seed``, per-student ``params`` (name -> number) and, for functions, the
    ``probes`` (indices into the reference probe pool) that were called.
    """
    for found in judge(Case.of(question, reference, context), answer):
        yield found.to_dict()
