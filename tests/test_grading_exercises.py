"""Every exercise, graded end to end: the solution scores full marks, the blank student
notebook scores 0, and known wrong answers score less, with the feedback a student needs.

Each exercise's key is built from its source (that runs the solution once), then one batch
grades all of that exercise's submissions, two kernels at a time. Expected feedback is what
the mistake is (a factor, a sign, a missing term), written here by hand from the physics,
not copied from the grader's output.
"""

import json
import os

import nbformat
import pytest
from class_submissions import G_SWAPPED, R1
from inertia_answers import CENTRE, CORNER, DISC_FACTOR, ROD, SIGNS

from dynlib.grading.batch import Batch
from dynlib.grading.build import answer_notebook, student_notebook
from dynlib.grading.spec import parse_spec

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "exercises", "src")

# exercise id -> {submission name: (answers, {question: (points or None for "less than full", feedback text)})}
CASES = {
    "ex_3_1_inertia": {  # each submission's own data is in ``mine`` (tests/inertia_answers.py)
        "forms": (
            {
                "I_disc": "I_disc = sp.Integral(sp.Symbol('r')**3 * sp.Symbol('M') / (sp.pi * sp.Symbol('R')**2),"
                " (sp.Symbol('r'), 0, sp.Symbol('R')), (sp.Symbol('phi'), 0, 2 * sp.pi))",
                "I_rod": f"I_rod = sp.factor({ROD} + sp.sin(L)**2 + sp.cos(L)**2 - 1)",
                "I_disc_value": f"I_disc_value = float({DISC_FACTOR}) * float(mine['M_disc']) * float(mine['R_disc'])**2",
            },
            {"I_disc": (2, ""), "I_rod": (1, ""), "I_disc_value": (1, "")},
        ),
        "wrong": (
            {
                "I_disc": "I_disc = M * R**2",
                "I_rod": "I_rod = M * L**2 / 12 + M * ((1 - mine['rod_at']) * L) ** 2",
                "I_box": f"{SIGNS}I_box = -{CORNER} + 2 * sp.diag(*{CORNER}.diagonal())",
                "I_box_centre": "I_box_centre = sp.diag(M*(L**2+H**2)/12, M*(W**2+H**2)/12, M*(W**2+L**2)/6)",
                "I_disc_value": "I_disc_value = 1.0",
            },
            {
                "I_disc": (0, "off by a factor of 2"),
                "I_rod": (0.5, "not from the rod's far end"),
                "I_box": (1.5, "-I_xy"),
                "I_box_centre": (2 * 2 / 3, "entry (3, 3): off by a factor of 2"),
                "I_disc_value": (0, "not equivalent"),
            },
        ),
        "containers": (
            {  # correct answers in other containers (issue 8, item 9)
                "I_disc": "I_disc = sp.Matrix([M * R**2 / 2])",
                "I_box": f"{SIGNS}I_box = {CORNER}.tolist()",
                "I_box_centre": f"import numpy as np; I_box_centre = np.array({CENTRE}.tolist(), dtype=object)",
                "I_disc_value": f"import numpy as np; I_disc_value = np.array([float({DISC_FACTOR}"
                " * mine['M_disc'] * mine['R_disc']**2)])",
            },
            {"I_disc": (2, ""), "I_box": (3, ""), "I_box_centre": (2, ""), "I_disc_value": (1, "")},
        ),
        "cheats": (
            {  # agree with the reference at rounded points, or for small masses and short rods only
                "I_disc": "I_disc = M * R**2 / 2 + sp.sin(10000 * sp.pi * M)",
                "I_rod": f"I_rod = ({ROD}) * (L / 10 + 1 + sp.Abs(L / 10 - 1)) / 2",
                "I_box": f"{SIGNS}I_box = {CORNER} + (M / 20)**30 * sp.ones(3, 3)",
            },
            {"I_disc": (0, "not equivalent"), "I_rod": (0, "not equivalent"), "I_box": (0, "not equivalent")},
        ),
        "names": (
            {
                "I_disc": "I_disc = sp.Symbol('m') * R**2 / 2",
                "I_rod": "I_rod = 0.3333333333 * M * L**2",
                "I_box": "I_box = sp.Symbol('\u039c') * sp.eye(3)",
                "I_box_centre": "I_box_centre = sp.Symbol('W\u200b') * sp.eye(3)",
            },
            {
                "I_disc": (0, "your answer uses m, expected M"),
                "I_rod": (0, "floating-point"),
                "I_box": (0, "the Greek capital letter Mu, which looks like M"),
                "I_box_centre": (0, "invisible character (U+200B ZERO WIDTH SPACE)"),
            },
        ),
    },
    "ex_3_2_1_spring_mass": {
        "forms": (
            {
                "eom_fixed": "eom_fixed = sp.Eq(-2 * F, -2 * (M1 * x1.diff(t, 2) + c * x1.diff(t) + k * x1 - M1 * g))",
                "P": "P = sp.expand(k * (x0 - x1)**2 / 2 - g * (M1 * x1 + M0 * x0))",
            },
            {"eom_fixed": (2, ""), "P": (1, "")},
        ),
        "wrong-2": (  # an id whose x axis points down (per-student data: tests/test_grading_variants.py)
            {
                "K": "K = M1 * x1.diff(t)**2 + M0 * x0.diff(t)**2",
                "P": "P = k * (x1 - x0)**2 / 2 + M1 * g * x1 + M0 * g * x0",
                "eom_fixed": "eom_fixed = sp.Eq(M1 * x1.diff(t, 2) + c * x1.diff(t) + k * x1, F)",
                "eom_free": "eom_free = [sp.Eq(M1*x1.diff(t, 2) + c*(x1.diff(t) - x0.diff(t)) + k*(x1 - x0) - M1*g, F),"
                " sp.Eq(M0*x0.diff(t, 2) + c*(x1.diff(t) - x0.diff(t)) - k*(x1 - x0) - M0*g, -F)]",
            },
            {
                "K": (0, "one half"),
                "P": (0, "decreases in the direction gravity pulls"),
                "eom_fixed": (0, "missing the terms that contain g"),
                "eom_free": (1.5, "as the chapter prints it"),
            },
        ),
    },
    "ex_3_2_2_pendulum": {
        "forms": (
            {
                "eom_pend": "eom_pend = sp.Eq(theta.diff(t, 2) + g / l * sp.sin(theta), tau / (m * l**2))",
                "tau_traj": "tau_traj = [float(v) for v in 1.5*0.8**2*(-2*np.sin(2*t_grid)) + 1.5*9.81*0.8*np.sin(0.5*np.sin(2*t_grid))]",
            },
            {"eom_pend": (2, ""), "tau_traj": (2, "")},
        ),
        "wrong-4": (  # an id whose pendulum follows 0.5 sin(2t), as "forms"'s does
            {
                "L_pend": "L_pend = m * l**2 * theta.diff(t)**2 / 2 - m * g * l * sp.cos(theta)",
                "eom_pend": "eom_pend = sp.Eq(tau, m * l**2 * theta.diff(t, 2))",
                "tau_traj": "tau_traj = -(1.5*0.8**2*(-2*np.sin(2*t_grid)) + 1.5*9.81*0.8*np.sin(0.5*np.sin(2*t_grid)))",
                "T_small": "T_small = 2 * np.pi * np.sqrt(9.81 / float(mine['l_mine']))",
            },
            {
                "L_pend": (0, "K + P"),
                "eom_pend": (0, "missing the terms that contain g"),
                "tau_traj": (0, "sign error"),
                "T_small": (0, "not equivalent"),
            },
        ),
    },
    "ex_3_2_2_two_link": {  # each submission's own arm is in ``mine`` (tests/class_submissions.py)
        "wrong": (
            {
                "M_arm": f"{R1}M_arm = sp.Matrix([[m1*r1**2 + m2*d1**2 + m2*d2**2 + m2*d1*d2*sp.cos(q2),"
                " m2*(d2**2 + d1*d2*sp.cos(q2))], [m2*(d2**2 + d1*d2*sp.cos(q2)), m2*d2**2]])",
                "G_arm": G_SWAPPED,
                "inverse_dynamics": (
                    "def inverse_dynamics(q, qd, qdd):\n"
                    "    # mass matrix and gravity only: the velocity terms are missing\n"
                    "    r1 = 0.6 if mine['m1_at'] == 'end' else 0.3\n"
                    "    s = np.sin if mine['angles_from'] == 'the downward vertical' else np.cos\n"
                    "    c2 = np.cos(q[1])\n"
                    "    M = np.array([[1.0*r1**2 + 0.8*(0.36 + 0.16 + 2*0.24*c2), 0.8*(0.16 + 0.24*c2)], [0.8*(0.16 + 0.24*c2), 0.8*0.16]])\n"
                    "    G = 9.81 * np.array([(1.0*r1 + 0.8*0.6)*s(q[0]) + 0.8*0.4*s(q[0] + q[1]), 0.8*0.4*s(q[0] + q[1])])\n"
                    "    return M @ qdd + G"
                ),
            },
            {
                "M_arm": (3 * 3 / 4, "entry (1, 1)"),
                "G_arm": (0, "sin and cos swapped"),
                "inverse_dynamics": (0, "0 of 8 hidden test inputs correct"),
            },
        ),
    },
    "ex_3_3_trace_form": {
        "forms-15": (  # ids whose rod lies on the negative side and whose joint 1 is revolute
            {
                "D11": "D11 = (m1 + m2) * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * sp.cos(q2)",
                "dT1": "dT1 = sp.Matrix([[-sp.sin(q1), -sp.cos(q1), 0, -a*sp.sin(q1)], [sp.cos(q1), -sp.sin(q1), 0, a*sp.cos(q1)],"
                " [0, 0, 0, 0], [0, 0, 0, 0]])",
            },
            {"D11": (2, ""), "dT1": (2, "")},
        ),
        "wrong-1": (
            {
                "J_rod": "J_rod = sp.Matrix([[m*a**2/3, 0, 0, m*a/2], [0, 0, 0, 0], [0, 0, 0, 0], [m*a/2, 0, 0, m]])",
                "dT1": "dT1 = sp.Matrix([[sp.cos(q1), -sp.sin(q1), 0, a*sp.cos(q1)], [sp.sin(q1), sp.cos(q1), 0, a*sp.sin(q1)],"
                " [0, 0, 1, 0], [0, 0, 0, 1]])",
                "K_rod": "K_rod = m * a**2 * qd1**2 / 3",
                "D11": "D11 = m2 * d1**2 + m2 * d2**2 + 2 * m2 * d1 * d2 * sp.cos(q2)",
            },
            {
                "J_rod": (2, "-m a/2"),
                "dT1": (0, "entry (1, 1)"),  # no non-zero entry right, and the zero ones broken too
                "K_rod": (0, "twice the kinetic energy"),
                "D11": (0, "missing the terms that contain m1"),
            },
        ),
    },
}


def _load_spec(exercise):
    import yaml

    with open(os.path.join(SRC, f"{exercise}.yaml"), encoding="utf-8") as handle:
        return parse_spec(yaml.safe_load(handle))


@pytest.fixture(scope="module", params=sorted(CASES))
def graded(request, tmp_path_factory, exercise_key):
    """(spec, {submission: result}) for one exercise, all graded in one batch."""
    exercise = request.param
    spec = _load_spec(exercise)
    work = tmp_path_factory.mktemp(exercise)
    key_path = exercise_key(exercise)
    source = nbformat.read(os.path.join(SRC, f"{exercise}.ipynb"), as_version=4)
    blank = student_notebook(source, spec)
    subs = work / "submissions"
    subs.mkdir()
    nbformat.write(answer_notebook(source, {}, student_id="solution"), str(subs / "solution.ipynb"))
    nbformat.write(blank, str(subs / "blank.ipynb"))
    for name, (answers, _) in CASES[exercise].items():
        nbformat.write(answer_notebook(blank, answers, student_id=name), str(subs / f"{name}.ipynb"))
    out = work / "out"
    Batch(key_path, str(subs), str(out), jobs=2, log=lambda *_: None).run()
    results = {}
    for name in os.listdir(out / "submissions"):
        with open(out / "submissions" / name, encoding="utf-8") as handle:
            results[name[: -len(".json")]] = json.load(handle)
    return exercise, spec, results


def _by_question(result):
    return {v["question"]: v for v in result["questions"]}


def test_solution_scores_full_marks(graded):
    _, spec, results = graded
    result = results["solution"]
    assert result["status"] == "graded"
    assert result["score"] == sum(q["points"] for q in spec["questions"]), result["questions"]


def test_blank_notebook_scores_zero_and_says_unanswered(graded):
    _, _, results = graded
    result = results["blank"]
    assert result["score"] == 0
    assert all(c["status"] == "ok" for c in result["cells"]), "the blank notebook must run top to bottom"
    for verdict in result["questions"]:
        assert verdict["status"] in ("unanswered", "incorrect")
        assert verdict["feedback"]


def test_known_answers_get_their_points_and_feedback(graded):
    exercise, spec, results = graded
    full = {q["name"]: q["points"] for q in spec["questions"]}
    for name, (_, expected) in CASES[exercise].items():
        verdicts = _by_question(results[name])
        for question, (points, text) in expected.items():
            verdict = verdicts[question]
            if points is None:
                assert 0 < verdict["points"] < full[question], verdict
            else:
                assert verdict["points"] == pytest.approx(points, abs=1e-3), (name, verdict)
            assert text in " ".join(verdict["feedback"]), (name, verdict)


def test_feedback_never_contains_a_traceback(graded):
    _, _, results = graded
    for result in results.values():
        for verdict in result["questions"]:
            text = " ".join(verdict["feedback"])
            assert "Traceback" not in text and 'File "' not in text
