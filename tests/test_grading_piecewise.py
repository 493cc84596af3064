"""Answers with functions that jump or switch: floor, ceiling, Max, Min, Mod, Heaviside, sign,
Piecewise. They are judged, not refused: one equal to the reference over the whole domain gets
full marks only with a symbolic proof (made with the symbols' assumptions: a mass is positive);
one that differs on part of the domain, however small, is wrong, with a point where it differs
(the judge samples both sides of every switching point it can solve for); one neither proved nor
refuted is "needs review" with 0 points. The verdicts below are worked out by hand.
"""

import pytest
import sympy as sp

from dynlib.grading.judge import judge_question
from dynlib.grading.keyed import student_seed
from dynlib.grading.limits import _final, run_limited
from dynlib.grading.serialize import to_tree
from dynlib.grading.spec import parse_spec
from dynlib.grading.trees import evaluate, parse

M, R = sp.symbols("M R", positive=True)
x = sp.Symbol("x", real=True)
KEY = {"id": "ex", "secret": "a7" * 32}
DISC = M * R**2 / 2


def question(symbols):
    raw = {"name": "I_disc", "kind": "expr", "points": 2, "symbols": symbols}
    return parse_spec({"id": "ex", "questions": [raw]})["questions"][0]


def grade(answer, reference=DISC, symbols=None, student="alice"):
    qq = question(symbols or {"M": "positive", "R": "positive"})
    ref = {"tree": to_tree(reference), "mistakes": []}
    context = {"seed": student_seed(KEY, student, 0), "params": {}}
    items, timed_out = run_limited(judge_question, (qq, ref, to_tree(answer), context), 20, 15)
    return _final(qq, items, timed_out)


EQUAL = {
    "Max(M, 0)*R**2/2": sp.Max(M, 0, evaluate=False) * R**2 / 2,
    "Min(M, -1) is never chosen": -sp.Min(-M, 1, evaluate=False) * R**2 / 2,
    "Piecewise with the same expression in both branches": sp.Piecewise(
        (M * R**2 / 2, M > 3), (M * R**2 / 2, True), evaluate=False
    ),
    "Heaviside(M) is 1 for a positive mass": sp.Heaviside(M, evaluate=False) * M * R**2 / 2,
    "floor of a number in [0, 1) is 0": M * R**2 / 2 + sp.floor(sp.Rational(1, 2), evaluate=False),
}


@pytest.mark.parametrize("name", EQUAL)
def test_equal_over_the_whole_domain_and_proved_gets_full_marks(name):
    verdict = grade(EQUAL[name])
    assert (verdict["points"], verdict["status"]) == (2, "correct"), verdict
    assert "symbolic" in verdict["evidence"] and "not proved" not in verdict["evidence"]


WRONG = {
    # 0 above M = 2000: outside every sample point's range [1e-3, 1e3], where the old judge looked
    "vanishes for large masses": (sp.Piecewise((DISC, M < 2000), (0, True)), 2000),
    # wrong only for M in [700, 701]: a strip no random sample is likely to hit
    "wrong on a narrow strip": (sp.Piecewise((0, (M > 700) & (M < 701)), (DISC, True)), 700),
    "a floor that is 0 below M = 5000": (DISC + sp.floor(M / 5000), 5000),
    "a Heaviside step at M = 3000": (DISC * (1 + sp.Heaviside(M - 3000)), 3000),
    "Max with a term that wins for large masses": (sp.Max(DISC, M**2 * R**2 / 4000), 2000),
}


@pytest.mark.parametrize("name", WRONG)
def test_differs_on_part_of_the_domain_is_wrong_with_a_point_there(name):
    answer, switch = WRONG[name]
    verdict = grade(answer)
    assert verdict["points"] == 0 and verdict["status"] == "incorrect", verdict
    text = " ".join(verdict["feedback"])
    assert "M = " in text, text  # the counterexample is shown
    shown = float(text.split("M = ")[1].split(",")[0].split(" ")[0])
    assert shown >= switch * 0.999, text  # ... and it lies where the answer is wrong


def test_wrong_at_every_sample_point_is_plain_wrong():
    verdict = grade(sp.floor(M) * R**2 / 2)  # right only at whole masses
    assert (verdict["points"], verdict["status"]) == (0, "incorrect"), verdict


UNDECIDED = {
    # M - floor(M) is Mod(M, 1): equal, but SymPy does not prove it
    "Mod(M, 1) for M - floor(M)": DISC + sp.Mod(M, 1) - M + sp.floor(M),
    # floor(exp(-M)) is 0 for every positive M: equal, SymPy leaves it
    "floor(exp(-M)) is 0": DISC * (1 + sp.floor(sp.exp(-M))),
}


@pytest.mark.parametrize("name", UNDECIDED)
def test_neither_proved_nor_refuted_needs_review(name):
    verdict = grade(UNDECIDED[name])
    assert (verdict["points"], verdict["status"]) == (0, "needs review"), verdict


def test_piecewise_on_a_real_symbol_switching_at_zero():
    q = {"x": "real", "R": "positive"}
    right = sp.Piecewise((x * R, x > 0), (x * R, True))
    assert grade(right, reference=x * R, symbols=q)["status"] == "correct"
    wrong = sp.Piecewise((x * R, x > 0), (-x * R, True))  # |x| R: wrong for every negative x
    assert grade(wrong, reference=x * R, symbols=q)["status"] == "incorrect"


def test_trees_evaluate_the_switching_functions_by_sympys_conventions():
    cases = [
        (sp.floor(x), {"x": -2.5}, -3),
        (sp.ceiling(x), {"x": -2.5}, -2),
        (sp.Mod(x, 3), {"x": -1.0}, 2),  # the sign of the divisor, as SymPy's Mod
        (sp.Heaviside(x), {"x": 0.0}, 0.5),
        (sp.Max(x, 1, -x), {"x": -4.0}, 4),
        (sp.Min(x, 1), {"x": 4.0}, 1),
        (sp.Piecewise((1, x < 0), (2, sp.Eq(x, 0)), (3, True)), {"x": 0.0}, 2),
        (sp.Piecewise((1, (x > 0) & ~(x > 2)), (5, True)), {"x": 2.5}, 5),
    ]
    for expr, env, expected in cases:
        got = evaluate(parse(to_tree(expr)), env)
        assert got == expected, (expr, got)
        assert float(expr.subs({x: env["x"]})) == expected  # SymPy agrees


def test_a_piecewise_without_a_branch_for_a_point_has_no_value_there():
    node = parse(to_tree(sp.Piecewise((x, x > 0))))
    with pytest.raises(ValueError):
        evaluate(node, {"x": -1.0})
