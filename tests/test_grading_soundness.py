"""Sound equivalence: no full marks without evidence over the whole domain.

Every exploit reported in issue 8 is a case here that must NOT get full marks: a term
that vanishes at rounded sample points (``sin(10000*pi*M)``), on nine answers of the
exercises and on an equation; a term that vanishes for small masses; a factor that is 1
for short links; a function that is right only on a predictable pool of hidden inputs.
Each correct form that used to score 0 (a list of lists, a NumPy object array, a 1x1
matrix for a scalar) must now get full marks. The wrong answers are written by hand from
the physics of each exercise; many more are generated at random and must all fail.
"""

import random
import time

import numpy as np
import pytest
import sympy as sp

from dynlib.grading import judge_symbolic, sampling
from dynlib.grading.batch import Batch
from dynlib.grading.build import probe_pool
from dynlib.grading.case import Case, sample_points
from dynlib.grading.checker import public_checks
from dynlib.grading.judge import judge_question
from dynlib.grading.keyed import probe_indices, student_seed
from dynlib.grading.limits import _final, run_limited
from dynlib.grading.results import gradebook_row, write_json
from dynlib.grading.serialize import to_tree
from dynlib.grading.spec import parse_spec

M, R, L, W, H, g, a = sp.symbols("M R L W H g a", positive=True)
m, m1, m2, d1, d2, l = sp.symbols("m m1 m2 d1 d2 l", positive=True)
q, q1, q2, qd1, tau = sp.symbols("q q1 q2 qd1 tau", real=True)
t = sp.Symbol("t", real=True)
theta = sp.Function("theta")(t)
KEY = {"id": "ex", "secret": "5e" * 32}


def question(symbols, kind="expr", **extra):
    raw = {"name": "ans", "kind": kind, "points": 2, "symbols": symbols, **extra}
    return parse_spec({"id": "ex", "questions": [raw]})["questions"][0]


def grade(qq, reference, answer, student="alice", params=None, confirm_seconds=8):
    ref = {"tree": to_tree(reference), "mistakes": []}
    raw = answer if isinstance(answer, list) and answer and isinstance(answer[0], str) else to_tree(answer)
    context = {"seed": student_seed(KEY, student, 0), "params": params or {}}
    items, timed_out = run_limited(judge_question, (qq, ref, raw, context), 20, confirm_seconds)
    return _final(qq, items, timed_out)


DISC = (M * R**2 / 2, {"M": "positive", "R": "positive"})
ROD = (M * L**2 / 3, {"M": "positive", "L": "positive"})
# nine answers of the exercises (chapter 3: disc, rod, box, pendulum, two-link arm, trace form)
ANSWERS = [
    DISC,
    ROD,
    (M * (L**2 + H**2) / 3, {"M": "positive", "L": "positive", "H": "positive"}),
    (-M * W * L / 4, {"M": "positive", "W": "positive", "L": "positive"}),
    (
        m * l**2 * sp.Symbol("thetad", real=True) ** 2 / 2 + m * g * l * sp.cos(q),
        {"m": "positive", "l": "positive", "g": "positive", "thetad": "real", "q": "angle"},
    ),
    (
        (m1 + m2) * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * sp.cos(q2),
        {"m1": "positive", "m2": "positive", "d1": "positive", "d2": "positive", "q2": "angle"},
    ),
    (
        (m1 + m2) * g * d1 * sp.sin(q1) + m2 * g * d2 * sp.sin(q1 + q2),
        {
            "m1": "positive",
            "m2": "positive",
            "d1": "positive",
            "d2": "positive",
            "g": "positive",
            "q1": "angle",
            "q2": "angle",
        },
    ),
    (m * a**2 * qd1**2 / 6, {"m": "positive", "a": "positive", "qd1": "real"}),
    (2 * sp.pi * sp.sqrt(l / g), {"l": "positive", "g": "positive"}),
]


def first_positive(symbols):
    return sp.Symbol(next(n for n, d in symbols.items() if d == "positive"), positive=True)


@pytest.mark.parametrize("reference, symbols", ANSWERS)
def test_a_term_that_vanishes_at_rounded_points_gets_no_marks(reference, symbols):
    x = first_positive(symbols)
    verdict = grade(question(symbols), reference, reference + sp.sin(10000 * sp.pi * x))
    assert verdict["points"] == 0 and verdict["status"] == "incorrect", verdict


def test_the_rounded_point_trick_on_an_equation_gets_no_marks():
    symbols = {"m": "positive", "l": "positive", "g": "positive", "tau": "real", "theta": "function", "t": "real"}
    reference = sp.Eq(tau, m * l**2 * theta.diff(t, 2) + m * g * l * sp.sin(theta))
    cheat = sp.Eq(tau, m * l**2 * theta.diff(t, 2) + m * g * l * sp.sin(theta) + sp.sin(10000 * sp.pi * m))
    assert grade(question(symbols, "equation"), reference, cheat)["points"] == 0


@pytest.mark.parametrize(
    "cheat",
    [
        M * R**2 / 2 + (M / 20) ** 30 * R**2,  # invisible for masses below 5
        M * R**2 / 2 + M**2 * R**2 * (1 + sp.sign(M - 10)),  # zero for masses below 10
        M * R**2 / 2 * (1 + sp.exp(-200 / M)),  # 1 + 1e-40 for masses up to 5
    ],
    ids=["power", "sign", "exp"],
)
def test_a_term_that_vanishes_for_small_masses_gets_no_marks(cheat):
    verdict = grade(question(DISC[1]), DISC[0], cheat)
    assert verdict["points"] == 0, verdict
    assert verdict["status"] in ("incorrect", "needs review")


@pytest.mark.parametrize(
    "cheat",
    [
        M * L**2 / 3 * (L / 10 + 1 + sp.Abs(L / 10 - 1)) / 2,  # max(1, L/10): 1 for links up to 10
        M * L**2 / 3 * (1 + (L / 50) ** 40),  # 1 + 1e-14 for links up to 2
    ],
    ids=["max", "power"],
)
def test_a_factor_that_is_one_for_short_links_gets_no_marks(cheat):
    verdict = grade(question(ROD[1]), ROD[0], cheat)
    assert verdict["points"] == 0, verdict


def test_a_difference_found_only_far_out_is_reported_with_its_point():
    verdict = grade(question(DISC[1]), DISC[0], DISC[0] + (M / 10**4) ** 40)
    assert verdict["status"] == "incorrect"
    text = verdict["feedback"][0]
    assert "whole domain" in text and "at M = " in text
    assert "does not vanish" in verdict["evidence"]


def test_an_unprovable_answer_under_scrutiny_needs_review_not_marks():
    # M**2 - M + 1 > 0 for every real M, so the extra terms are 0, but simplification does not see it
    verdict = grade(question(DISC[1]), DISC[0], DISC[0] + sp.Abs(M**2 - M + 1) - (M**2 - M + 1))
    assert verdict["status"] == "needs review" and verdict["points"] == 0
    assert "Abs" in verdict["feedback"][0] and "instructor" in verdict["feedback"][0]


def test_under_scrutiny_a_symbolic_stage_out_of_time_needs_review(monkeypatch):
    answer = M * sp.Abs(sp.Symbol("R")) ** 2 / 2
    assert grade(question(DISC[1]), DISC[0], answer)["status"] == "correct"  # proved when there is time
    # The symbolic stage made to outlast its 0.2 s (the judge's fork inherits the patch). A budget
    # of 1 ms alone was a race: a judging process that read the first verdict late, on a loaded
    # machine, found the proof already sent.
    real = judge_symbolic.confirm
    monkeypatch.setattr(judge_symbolic, "confirm", lambda *args: time.sleep(60) or real(*args))
    out_of_time = grade(question(DISC[1]), DISC[0], answer, confirm_seconds=0.2)
    assert out_of_time["status"] == "needs review" and out_of_time["points"] == 0
    # an ordinary answer keeps the marks its numeric evidence over the whole domain earned
    plain = grade(question(DISC[1]), DISC[0], M * R * R / 2, confirm_seconds=0.2)
    assert plain["points"] == 2


def test_a_needs_review_verdict_is_flagged_in_the_gradebook(tmp_path):
    result = {
        "student": "alice",
        "score": 0,
        "max_score": 2,
        "status": "graded",
        "questions": [{"question": "I_disc", "points": 0, "status": "needs review"}],
    }
    assert "needs review: I_disc" in gradebook_row(result)["status"]


def test_random_wrong_answers_never_get_full_marks():
    rng = random.Random(2026)
    reference, symbols = ANSWERS[5]  # D11 of the two-link arm
    positive = sorted((s for s in reference.free_symbols if s.is_positive), key=str)
    qq = question(symbols)
    for trial in range(30):
        x = rng.choice(positive)
        kind = trial % 5
        if kind == 0:  # a small extra term
            wrong = reference + sp.Rational(1, rng.randint(10**3, 10**6)) * x ** rng.randint(1, 4)
        elif kind == 1:  # a coefficient slightly off
            wrong = reference * (1 + sp.Rational(1, rng.randint(10**4, 10**7)))
        elif kind == 2:  # a term that only shows for large values
            wrong = reference + (x / rng.randint(20, 60)) ** rng.randint(20, 40)
        elif kind == 3:  # a high-frequency wiggle, zero at every rounded point
            wrong = reference + sp.sin(rng.choice([10**4, 2 * 10**4, 10**5]) * sp.pi * x) / rng.randint(1, 9)
        else:  # an exponent changed
            wrong = reference.subs(x, x ** sp.Rational(rng.randint(11, 13), 12))
        # an exponent drawn as 12/12 gives the reference itself; expand finds that (simplify took
        # 5 of this test's 8 CPU s), and an equal answer it missed would fail the assertion, not pass
        if sp.expand(wrong - reference) == 0:
            continue
        verdict = grade(qq, reference, wrong, student=f"s{trial}")
        assert verdict["points"] < 2, (wrong, verdict)


def test_random_rewrites_of_a_correct_answer_keep_full_marks():
    reference, symbols = ANSWERS[6]  # G_arm, first row
    rewrites = [
        sp.expand(reference),
        sp.factor(reference),
        sp.expand_trig(reference),
        sp.collect(sp.expand(sp.expand_trig(reference)), g),
        reference * (sp.sin(q2) ** 2 + sp.cos(q2) ** 2),
        1.0 * reference,
    ]
    for index, answer in enumerate(rewrites):
        verdict = grade(question(symbols), reference, answer, student=f"s{index}")
        assert verdict["points"] == 2, (answer, verdict)


# -- per student ---------------------------------------------------------------------------


def judge_points(student, symbols=DISC[1]):
    qq = question(symbols)
    return sample_points(Case.of(qq, {"tree": to_tree(DISC[0])}, {"seed": student_seed(KEY, student, 0)}))


def test_sample_points_are_per_student_unrounded_and_cover_decades():
    alice, again, bob = judge_points("alice"), judge_points("alice"), judge_points("bob")
    assert alice == again and alice != bob
    masses = [env["M"] for env in alice]
    assert max(masses) / min(masses) > 1e3, "a positive mass must span several decades"
    assert not any(abs(x * 1e4 - round(x * 1e4)) < 1e-9 for x in masses), "points must not be rounded"
    other_key = {"id": "ex", "secret": "77" * 32}
    stranger = sample_points(
        Case.of(question(DISC[1]), {"tree": to_tree(DISC[0])}, {"seed": student_seed(other_key, "alice", 0)})
    )
    assert stranger != alice, "without the key's secret the points cannot be predicted"


def test_far_points_reach_beyond_the_sample_range():
    envs = sampling.far_points({"M": "positive"}, {}, random.Random(3))
    assert any(env["M"] >= 1e6 for env in envs) and any(env["M"] <= 1e-6 for env in envs)


def test_a_function_right_only_on_a_predictable_pool_scores_nothing():
    spec = {"id": "ex_3_2_2_two_link"}
    qq = question(
        {},
        "function",
        args=[{"name": "q", "shape": [2], "min": -3.1, "max": 3.1}],
        policy={"partial": "probes"},
        tolerance={"rtol": 1e-6, "atol": 1e-8},
    )
    pool = probe_pool(spec, qq, KEY["secret"])
    truth = lambda x: np.array([np.sin(x[0]), np.cos(x[1])])  # noqa: E731
    reference = {"probes": [{"args": p, "out": to_tree(truth(np.array(p[0])))} for p in pool], "mistakes": []}
    # what a student can rebuild: the old pool (seeded by the exercise id), or the pool of a guessed secret
    old = random.Random(f"{spec['id']}:{qq['name']}")
    guesses = [[[round(old.uniform(-3.1, 3.1), 4) for _ in range(2)]] for _ in range(40)]
    guesses += probe_pool(spec, qq, "00" * 32)
    known = {tuple(p[0]) for p in guesses}
    chosen = probe_indices(KEY, "alice", 0, qq["name"], len(pool), 8)
    answers = [to_tree(truth(np.array(pool[i][0])) if tuple(pool[i][0]) in known else np.zeros(2)) for i in chosen]
    verdict = list(judge_question(qq, reference, answers, {"seed": "x", "probes": chosen}))[-1]
    assert verdict["points"] == 0
    honest = [to_tree(truth(np.array(pool[i][0]))) for i in chosen]
    assert list(judge_question(qq, reference, honest, {"seed": "x", "probes": chosen}))[-1]["points"] == 2


def test_each_student_is_called_on_their_own_hidden_inputs(tmp_path):
    pool = [{"args": [[float(i), 0.0]], "out": ["Arr", [2], [0.0, 0.0]]} for i in range(256)]
    key = {
        **KEY,
        "spec": {"id": "ex", "questions": [{"name": "f", "kind": "function", "probes": 8}]},
        "references": {"f": {"probes": pool}},
    }
    write_json(str(tmp_path / "k.json"), key)
    batch = Batch(str(tmp_path / "k.json"), str(tmp_path), str(tmp_path / "out"), log=lambda *_: None)
    alice, bob = batch.probes("alice")["f"], batch.probes("bob")["f"]
    assert alice == batch.probes("alice")["f"] and alice != bob and len(alice) == len(set(alice)) == 8
    assert all(0 <= i < 256 for i in alice + bob)


def test_a_key_without_a_secret_is_refused_with_a_clear_message(tmp_path):
    write_json(str(tmp_path / "old.json"), {"id": "ex", "format": 1, "spec": {"id": "ex", "questions": []}})
    with pytest.raises(ValueError, match="no secret.*rebuild"):
        Batch(str(tmp_path / "old.json"), str(tmp_path), str(tmp_path / "out"), log=lambda *_: None)


# -- feedback ------------------------------------------------------------------------------


def test_a_counterexample_never_shows_another_questions_parameters():
    params = {"M_disc": 3.7, "R_disc": 0.41}
    verdict = grade(question(DISC[1]), DISC[0], M * R**3, params=params)
    text = " ".join(verdict["feedback"])
    assert "at M = " in text
    assert "M_disc" not in text and "3.7" not in text and "0.41" not in text


def test_feedback_is_capped_in_length():
    many = sum(sp.Symbol(f"unknown_symbol_number_{i}") for i in range(300))
    verdict = grade(question(DISC[1]), DISC[0], many)
    text = " ".join(verdict["feedback"])
    assert len(text) < 1000 and "more names" in text


# -- correct forms that used to score 0 -----------------------------------------------------

BOX = sp.Matrix([[M * (L**2 + H**2) / 3, -M * W * L / 4], [-M * W * L / 4, M * (W**2 + H**2) / 3]])
BOX_SYMBOLS = {"M": "positive", "W": "positive", "L": "positive", "H": "positive"}


@pytest.mark.parametrize(
    "answer",
    [
        BOX.tolist(),  # a list of lists
        np.array(BOX.tolist(), dtype=object),  # a NumPy array of SymPy expressions
        sp.ImmutableMatrix(BOX),
    ],
    ids=["list of lists", "object array", "immutable"],
)
def test_a_matrix_in_another_container_gets_full_marks(answer):
    qq = question(BOX_SYMBOLS, "matrix", shape=[2, 2])
    assert grade(qq, BOX, answer)["points"] == 2
    assert public_checks(qq, to_tree(answer))[0][0], "check() must accept it too"


@pytest.mark.parametrize(
    "answer",
    [
        sp.Matrix([DISC[0]]),
        [DISC[0]],
        np.array([DISC[0]], dtype=object),
        np.array([[DISC[0]]], dtype=object),
    ],
    ids=["1x1 matrix", "one-element list", "object array", "1x1 object array"],
)
def test_a_one_element_container_for_a_scalar_gets_full_marks(answer):
    qq = question(DISC[1])
    assert grade(qq, DISC[0], answer)["points"] == 2
    assert public_checks(qq, to_tree(answer))[0][0]


def test_a_one_element_numeric_array_for_a_number_gets_full_marks():
    qq = question({"M_disc": "positive", "R_disc": "positive"}, tolerance={"rtol": 1e-3, "atol": 1e-9})
    reference = sp.Symbol("M_disc", positive=True) * sp.Symbol("R_disc", positive=True) ** 2 / 2
    params = {"M_disc": 3.0, "R_disc": 0.5}
    assert grade(qq, reference, np.array([0.375]), params=params)["points"] == 2
    assert grade(qq, reference, np.array([0.5]), params=params)["points"] == 0


def test_a_greek_capital_mu_is_named_as_a_look_alike():
    verdict = grade(question(DISC[1]), DISC[0], sp.Symbol("\u039c") * R**2 / 2)
    assert verdict["points"] == 0
    assert verdict["feedback"] == [
        "your answer uses \u039c, the Greek capital letter Mu, which looks like M but "
        "is another character; type the Latin letter M"
    ]


def test_an_invisible_character_in_a_name_is_named():
    box = question(BOX_SYMBOLS)
    verdict = grade(box, M * W, M * sp.Symbol("W\u200b"))
    assert verdict["points"] == 0
    text = verdict["feedback"][0]
    assert "invisible character (U+200B ZERO WIDTH SPACE)" in text and "type W again" in text
