"""The equivalence engine, one pitfall at a time, without kernels.

Each test states by hand what a student wrote and what the verdict must be: equivalent
forms get full marks (assumptions, floats, trig identities, absolute values, unevaluated
integrals, scaled equations); wrong ones get the reason (factor, sign, missing term, shape,
symbol names); hostile data is rejected as data.
"""

import math

import pytest
import sympy as sp

from dynlib.grading.judge import judge_question
from dynlib.grading.limits import _final, run_limited
from dynlib.grading.serialize import to_tree
from dynlib.grading.spec import parse_spec
from dynlib.grading.trees import TreeError, evaluate, parse

M, R, L = sp.symbols("M R L", positive=True)
q, t = sp.symbols("q t", real=True)
theta = sp.Function("theta")(t)
m, l, g, tau = sp.symbols("m l g tau", positive=True)


def question(kind="expr", symbols=None, **extra):
    raw = {"name": "ans", "kind": kind, "points": 2, "symbols": symbols or {"M": "positive", "R": "positive"}, **extra}
    return parse_spec({"id": "ex", "questions": [raw]})["questions"][0]


def grade(q, reference, answer, mistakes=(), params=None, seconds=10):
    ref = {
        "tree": to_tree(reference),
        "mistakes": [{"tree": to_tree(tree), "feedback": text, "points": points} for tree, text, points in mistakes],
    }
    raw = answer if isinstance(answer, list) else to_tree(answer)
    items, timed_out = run_limited(judge_question, (q, ref, raw, {"seed": 7, "params": params or {}}), seconds, 3)
    return _final(q, items, timed_out)


DISC = M * R**2 / 2


def test_symbols_without_assumptions_are_the_same_symbols():
    plain_M, plain_R = sp.symbols("M R")
    verdict = grade(question(), DISC, plain_M * plain_R**2 / 2)
    assert verdict["points"] == 2
    assert "symbolic" in verdict["evidence"]


def test_float_coefficients_are_accepted_unless_the_policy_denies_them():
    assert grade(question(), DISC, 0.5 * M * R**2)["points"] == 2
    denied = grade(question(policy={"floats": "deny"}), DISC, 0.5 * M * R**2)
    assert denied["points"] == 0
    assert "floating-point" in denied["feedback"][0]


def test_trig_identity_and_other_factorisation_are_equivalent():
    answer = sp.Mul(M, R, R * (sp.sin(q) ** 2 + sp.cos(q) ** 2), sp.Rational(1, 2), evaluate=False)
    assert grade(question(symbols={"M": "positive", "R": "positive", "q": "angle"}), DISC, answer)["points"] == 2


def test_absolute_value_equals_the_value_on_a_positive_domain():
    assert grade(question(), DISC, M * sp.Abs(R) ** 2 / 2)["points"] == 2
    assert grade(question(), DISC, M * sp.sqrt(sp.Symbol("R") ** 2) * sp.Symbol("R") / 2)["points"] == 2


def test_absolute_value_is_not_the_value_on_a_real_domain():
    qq = question(symbols={"M": "positive", "q": "real"})
    verdict = grade(qq, M * q**2 * q, M * sp.Abs(q) ** 3)
    assert verdict["points"] == 0


def test_unevaluated_integral_is_evaluated_when_allowed_and_refused_when_not():
    r = sp.Symbol("r")
    integral = sp.Integral(2 * M / R**2 * r**3, (r, 0, R))
    assert grade(question(), DISC, integral)["points"] == 2
    refused = grade(question(policy={"unevaluated": "deny"}), DISC, integral)
    assert refused["points"] == 0 and ".doit()" in refused["feedback"][0]


def test_a_factor_and_a_sign_are_named():
    assert grade(question(), DISC, M * R**2)["feedback"] == ["off by a factor of 2"]
    assert grade(question(), DISC, M * R**2 / 4)["feedback"] == ["off by a factor of 1/2"]
    assert "sign error" in grade(question(), DISC, -DISC)["feedback"][0]


def test_a_missing_term_is_named():
    qq = question(symbols={"m": "positive", "l": "positive", "g": "positive", "theta": "function", "t": "real"})
    reference = m * l**2 * theta.diff(t, 2) + m * g * l * sp.sin(theta)
    verdict = grade(qq, reference, m * l**2 * theta.diff(t, 2))
    assert verdict["feedback"][0] == "your answer is missing the terms that contain g"


def test_a_wrong_symbol_name_is_named():
    verdict = grade(question(), DISC, sp.Symbol("m") * R**2 / 2)
    assert verdict["points"] == 0
    assert verdict["feedback"] == ["your answer uses m, expected M"]


def test_counterexample_shows_a_point_and_the_students_value_only():
    verdict = grade(question(), DISC, M * R**3)
    text = verdict["feedback"][0]
    assert "at M = " in text and "your answer is" in text
    # the policy can withhold it
    quiet = grade(question(policy={"counterexample": False}), DISC, M * R**3)
    assert "at M" not in quiet["feedback"][0]


def test_tolerance_accepts_rounding_within_it_and_rejects_beyond():
    loose = question(tolerance={"rtol": 1e-3, "atol": 0})
    assert grade(loose, DISC, 0.5004 * M * R**2)["points"] == 2
    assert grade(loose, DISC, 0.502 * M * R**2)["points"] == 0
    assert grade(question(), DISC, 0.5004 * M * R**2)["points"] == 0  # default is tight


def test_shapes_are_checked_before_values():
    qq = question("matrix", shape=[3, 3])
    verdict = grade(qq, sp.eye(3) * M, sp.Matrix([M, M, M]))
    assert verdict["feedback"] == ["expected a 3x3 matrix, got a 3x1 matrix"]
    scalar = grade(question(), DISC, sp.Matrix([DISC, DISC]))
    assert scalar["feedback"][0].startswith("expected a single expression")


def test_matrix_transpose_and_partial_credit_per_entry():
    A = sp.Matrix([[M, R], [0, M]])
    qq = question("matrix", shape=[2, 2], policy={"partial": "entries"})
    assert grade(qq, A, A.T)["feedback"] == ["your matrix is the transpose of the expected one"]
    half = grade(qq, A, sp.Matrix([[M, 2 * R], [0, M]]))
    # nonzero entries M, R, M: two of three right, the zero entry right -> 2/3 of 2 points
    assert half["points"] == pytest.approx(4 / 3, abs=1e-3)
    assert half["feedback"] == ["entry (1, 2): off by a factor of 2"]
    assert grade(qq, A, sp.zeros(2))["points"] == 0


def test_authored_mistake_gives_its_feedback_and_points():
    verdict = grade(question(), DISC, M * R**2 / 4, mistakes=[(M * R**2 / 4, "moment about a diameter", 0.5)])
    assert verdict["points"] == 0.5 and verdict["feedback"] == ["moment about a diameter"]


def test_equation_is_compared_up_to_a_nonzero_factor_of_the_constants():
    qq = question(
        "equation",
        symbols={"m": "positive", "l": "positive", "g": "positive", "tau": "real", "theta": "function", "t": "real"},
    )
    reference = sp.Eq(tau, m * l**2 * theta.diff(t, 2) + m * g * l * sp.sin(theta))
    scaled = sp.Eq(theta.diff(t, 2) + g / l * sp.sin(theta), tau / (m * l**2))
    assert grade(qq, reference, scaled)["points"] == 2
    assert grade(qq, reference, m * l**2 * theta.diff(t, 2) + m * g * l * sp.sin(theta) - tau)["points"] == 2
    # a factor that depends on the motion is not allowed: it changes the solutions
    bad = sp.Eq(sp.cos(theta) * tau, sp.cos(theta) * (m * l**2 * theta.diff(t, 2) + m * g * l * sp.sin(theta)))
    assert grade(qq, reference, bad)["points"] == 0
    assert grade(qq, reference, sp.Eq(tau, m * g * l * sp.sin(theta)))["points"] == 0


def test_per_student_parameters_make_the_reference_a_number():
    qq = question(symbols={"M": "positive", "R": "positive"}, tolerance={"rtol": 1e-3, "atol": 0})
    verdict = grade(qq, DISC, 3.0 * 0.25 / 2, params={"M": 3.0, "R": 0.5})
    assert verdict["points"] == 2
    assert grade(qq, DISC, 1.0, params={"M": 3.0, "R": 0.5})["points"] == 0
    # symbols are not allowed once the parameters have values
    assert "uses M" in grade(qq, DISC, DISC, params={"M": 3.0, "R": 0.5})["feedback"][0]


def test_proof_required_refuses_a_numeric_only_match():
    qq = question(policy={"proof_required": True})
    assert grade(qq, DISC, M * R**2 / 2)["points"] == 2
    near = sp.Mul(M, R**2, sp.Rational(1, 2) + sp.Float(1e-14), evaluate=False)
    assert grade(qq, DISC, near)["status"] == "unproven"


def test_array_answers_shape_sign_and_partial():
    qq = question("array", symbols={}, shape=[3], policy={"partial": "entries"}, tolerance={"rtol": 1e-6, "atol": 1e-9})
    import numpy as np

    ref = np.array([1.0, 2.0, 3.0])
    assert grade(qq, ref, np.array([1.0, 2.0, 3.0 + 1e-9]))["points"] == 2
    assert "sign error" in grade(qq, ref, -ref)["feedback"][0]
    assert grade(qq, ref, np.array([1.0, 2.0]))["feedback"] == ["expected an array of shape (3,), got (2,)"]
    assert grade(qq, ref, np.array([1.0, 2.0, 4.0]))["points"] == pytest.approx(4 / 3, abs=1e-3)
    assert grade(qq, ref, np.array([[1.0], [2.0], [3.0]]))["points"] == 2  # a column is the same numbers


def test_hostile_trees_are_rejected_as_data():
    bad = [
        ["Fn", "__import__", ["Sym", "os"]],
        ["Pow", ["Int", "1"]],
        ["Int", "12e5"],
        ["Rat", "1", "0"],
        ["Mat", 2, 2, ["Int", "1"]],
        ["Arr", [2], [1.0, "x"]],
        ["Sym", "x" * 1000],
        "M",
        {"op": "Add"},
    ]
    for tree in bad:
        with pytest.raises(TreeError):
            parse(tree)
    deep = ["Sym", "M"]
    for _ in range(400):
        deep = ["Add", deep, ["Int", "1"]]
    with pytest.raises(TreeError):
        parse(deep)


def test_hostile_numbers_cost_nothing_to_evaluate():
    huge = parse(["Pow", ["Int", "9" * 300], ["Pow", ["Int", "9" * 300], ["Int", "9" * 300]]])
    with pytest.raises(ArithmeticError):
        evaluate(huge, {})
    assert evaluate(parse(["Int", "9" * 300]), {}).real == pytest.approx(float("9" * 300))


def test_a_judge_that_runs_out_of_time_scores_zero_with_a_timeout():
    x = sp.Symbol("x")
    slow = [
        "Integral",
        to_tree(sp.exp(sp.sin(x) ** 7 * x**x) * sp.log(1 + x**x)),
        [["Sym", "x"], ["Int", "0"], ["Sym", "R"]],
    ]
    verdict = grade(question(), DISC, slow, seconds=1)
    assert verdict["points"] == 0
    assert verdict["status"] in ("timeout", "invalid")


def test_unanswered_and_unreadable():
    assert grade(question(), DISC, ["Unanswered"])["status"] == "unanswered"
    verdict = grade(question(), DISC, ["Err", "cannot read \x1b[31m red"])
    assert verdict["status"] == "invalid" and "\x1b" not in verdict["feedback"][0]


def test_evaluate_matches_math_for_a_plain_expression():
    node = parse(to_tree(sp.sin(q) * M + sp.exp(R)))
    value = evaluate(node, {"q": 0.3, "M": 2.0, "R": 0.5})
    assert value.real == pytest.approx(math.sin(0.3) * 2 + math.exp(0.5))
