"""Each kind's judging function, called on an answer tree as data: no kernel, no fork, and the
numeric verdict in milliseconds. The trees are written by hand in the wire format
(dynlib/grading/wire.py), and each expected verdict is worked out by hand in its comment."""

import time

import pytest

from dynlib.grading.case import Case
from dynlib.grading.judge import JUDGES, judge
from dynlib.grading.spec import KINDS
from dynlib.grading.status import Status

HALF_M_R2 = ["Mul", ["Rat", "1", "2"], ["Sym", "M"], ["Pow", ["Sym", "R"], ["Int", "2"]]]  # M R^2 / 2
M_R2 = ["Mul", ["Sym", "M"], ["Pow", ["Sym", "R"], ["Int", "2"]]]  # M R^2
DISC = {"name": "I_disc", "kind": "expr", "points": 2, "symbols": {"M": "positive", "R": "positive"}}


def first(kind_question, reference, answer, context=None):
    """The first verdict of the question's kind's judging function, and the seconds it took."""
    case = Case.of(kind_question, reference, context or {"seed": 3})
    began = time.perf_counter()
    verdict = next(JUDGES[case.question.kind](case, answer))
    return verdict, time.perf_counter() - began


def test_every_kind_has_its_judging_function():
    assert set(JUDGES) == set(KINDS) == {"expr", "matrix", "equation", "array", "function"}


def test_an_expression_is_judged_numerically_in_milliseconds():
    # M R^2 against M R^2 / 2: a factor of 2 at every point, so 0 of 2 points and that message
    verdict, seconds = first(DISC, {"tree": HALF_M_R2}, M_R2)
    assert (verdict.points, verdict.status, verdict.feedback) == (0, Status.INCORRECT, ("off by a factor of 2",))
    assert seconds < 0.05, seconds
    # R^2 M / 2 written another way: equal at all 32 sample points, full marks before any proof
    same = ["Mul", ["Pow", ["Sym", "R"], ["Int", "2"]], ["Sym", "M"], ["Pow", ["Int", "2"], ["Int", "-1"]]]
    verdict, seconds = first(DISC, {"tree": HALF_M_R2}, same)
    assert (verdict.points, verdict.status, verdict.evidence) == (2, Status.CORRECT, "numeric (32 points)")
    assert seconds < 0.05, seconds


def test_a_matrix_gets_credit_per_entry():
    # diag(M, M) against diag(M, 2M) with credit per entry: entry (2,2) wrong by 1/2, both
    # diagonal entries non-zero, both zeros right: 1/2 * 1 of 3 points
    question = {"name": "I", "kind": "matrix", "points": 3, "shape": [2, 2], "symbols": {"M": "positive"}}
    question["policy"] = {"partial": "entries"}
    reference = ["Mat", 2, 2, ["Sym", "M"], ["Int", "0"], ["Int", "0"], ["Mul", ["Int", "2"], ["Sym", "M"]]]
    answer = ["Mat", 2, 2, ["Sym", "M"], ["Int", "0"], ["Int", "0"], ["Sym", "M"]]
    verdict, _ = first(question, {"tree": reference}, answer)
    assert (verdict.points, verdict.status) == (1.5, Status.PARTIAL)
    assert verdict.feedback == ("entry (2, 2): off by a factor of 1/2",)


def test_an_equation_may_carry_a_factor_of_the_constants():
    # m x'' + k x = 0 against (m x'' + k x) * 3 m = 0: the factor 3 m depends on a constant only
    x2 = ["Der", ["Undef", "x", ["Sym", "t"]], [["Sym", "t"], 2]]
    lhs = ["Add", ["Mul", ["Sym", "m"], x2], ["Mul", ["Sym", "k"], ["Undef", "x", ["Sym", "t"]]]]
    question = {"name": "eom", "kind": "equation", "symbols": {"m": "positive", "k": "positive", "x": "function"}}
    question["symbols"]["t"] = "real"
    scaled = ["Eq", ["Mul", ["Int", "3"], ["Sym", "m"], lhs], ["Int", "0"]]
    verdict, seconds = first(question, {"tree": ["Eq", lhs, ["Int", "0"]]}, scaled)
    assert (verdict.points, verdict.status) == (1, Status.CORRECT)
    assert seconds < 0.05, seconds


def test_an_array_and_a_function_are_judged_whole_in_milliseconds():
    question = {"name": "tau", "kind": "array", "points": 2}
    verdict, seconds = first(question, {"tree": ["Arr", [2], [1.0, -2.0]]}, ["Arr", [2], [-1.0, 2.0]])
    assert verdict.feedback == ("a sign error: your answer is the negative of the expected one",)
    assert seconds < 0.05, seconds
    # two hidden inputs, the student's function right on the second only: 1 of 2 probes, 2 of 4 points
    question = {"name": "f", "kind": "function", "points": 4, "policy": {"partial": "probes"}}
    question["args"] = [{"name": "q", "shape": [1]}]
    pool = [{"args": [[0.5]], "out": ["Arr", [1], [1.0]]}, {"args": [[0.25]], "out": ["Arr", [1], [0.5]]}]
    calls = [["Arr", [1], [0.0]], ["Arr", [1], [0.5]]]
    verdict, seconds = first(question, {"probes": pool}, calls, {"seed": 3, "probes": [0, 1]})
    assert (verdict.points, verdict.status) == (2, Status.PARTIAL)
    assert verdict.feedback[0] == "1 of 2 hidden test inputs correct"
    assert "(for q=[0.5])" in verdict.feedback[1]
    assert seconds < 0.05, seconds


@pytest.mark.parametrize("kind", ["expr", "array"])
def test_data_that_is_not_a_tree_is_invalid_whatever_the_kind(kind):
    case = Case.of({"name": "a", "kind": kind}, {"tree": ["Int", "1"]}, {})
    (verdict,) = judge(case, ["Pow", ["Int", "2"]])  # a power with one argument
    assert verdict.status == Status.INVALID and verdict.points == 0
