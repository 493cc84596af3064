"""A class of variants, graded as an instructor grades it: every student of ``ex_3_3_trace_form``
has a variant of their own (which side of its frame the rod lies on, whether joint 1 is revolute
or prismatic, the two-link arm's lengths d1 and d2), and the batch (``dynlib-grade grade
--jobs 2``) must judge each answer against the student's own variant and flag the answers that
fit another student's.

Nothing expected here is read from the key or from the grader's own functions. Each student's
data is worked out from the public rule (SHA-256 of ``exercise:student:param``, its first 8
bytes mod the number of choices or grid points), and each honest answer is the closed form of
that student's variant, derived by hand:

- J_rod = ∫ r rᵀ dm over the rod: diag(m a²/3, 0, 0, m) with ±m a/2 at (1, 4) and (4, 1),
  minus on the negative side (x from -a to 0), plus on the positive side (x from 0 to a);
- dT1: revolute, T1 = Rot(z, q1) Trans(a, 0, 0), so dT1 = [[-s, -c, 0, -a s], [c, -s, 0, a c], 0, 0];
  prismatic, T1 = Trans(0, 0, q1) Trans(a, 0, 0), so dT1 has a single 1, at (3, 4);
- K_rod = ½ Trace(dT1 J dT1ᵀ) q̇1²: revolute, ½ q̇1² ∫ (distance to the axis)² dm, which is
  m a² q̇1²/6 on the negative side (distances 0..a) and 7 m a² q̇1²/6 on the positive side
  (distances a..2a: a² + a² + a²/3 = 7a²/3); prismatic, ½ m q̇1²;
- D11 = (m1 + m2) d1² + m2 d2² + 2 m2 d1 d2 cos q2 with the student's own d1, d2.

Scores: J_rod 3, dT1 2, K_rod 2, D11 2. A copied answer gets what it is worth for the copier's
own variant: J_rod of the other side is the authored mistake "mind which side" (2 points), the
other answers score 0. The flag (``fits_variant_of``) must list exactly the other students of
the batch whose own reference the answer is, by the closed forms above.
"""

import csv
import hashlib
import json
import os
import subprocess
import sys
from collections import Counter
from fractions import Fraction

import nbformat
import pytest

from dynlib.grading.build import answer_notebook, build_key, student_notebook
from dynlib.grading.spec import load_spec_file, student_values

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXERCISE = "ex_3_3_trace_form"
SOURCE = os.path.join(ROOT, "exercises", "src", f"{EXERCISE}.ipynb")
POINTS = {"J_rod": 3, "dT1": 2, "K_rod": 2, "D11": 2}
D_GRID = (Fraction(1, 5), Fraction(2), Fraction(1, 100))  # d1, d2: min, max, step, as the spec says


def _pick(student, name, count):
    digest = hashlib.sha256(f"{EXERCISE}:{student}:{name}".encode()).digest()
    return int.from_bytes(digest[:8], "big") % count


def data(student):
    """The student's data by the public rule (not by the grader's code)."""
    lo, hi, step = D_GRID
    count = int((hi - lo) / step) + 1
    return {
        "lies": ("negative", "positive")[_pick(student, "lies", 2)],
        "joint": ("revolute", "prismatic")[_pick(student, "joint", 2)],
        "d1": lo + step * _pick(student, "d1", count),
        "d2": lo + step * _pick(student, "d2", count),
    }


def kind(question, v):
    """What the reference of ``question`` depends on for data ``v`` (equal kinds, equal references)."""
    if question == "J_rod":
        return v["lies"]
    if question == "dT1":
        return v["joint"]
    if question == "K_rod":
        return "prismatic" if v["joint"] == "prismatic" else v["lies"]
    return (v["d1"], v["d2"])


def j_rod(s):
    return f"J_rod = sp.Matrix([[m*a**2/3, 0, 0, {s}*m*a/2], [0, 0, 0, 0], [0, 0, 0, 0], [{s}*m*a/2, 0, 0, m]])"


def honest(v):
    """The answers of a student with data ``v``, as code written in the student notebook."""
    s = -1 if v["lies"] == "negative" else 1
    revolute = v["joint"] == "revolute"
    d1, d2 = (f"sp.Rational('{d}')" for d in (v["d1"], v["d2"]))
    return {
        "J_rod": j_rod(s),
        "dT1": "dT1 = sp.Matrix([[-sp.sin(q1), -sp.cos(q1), 0, -a*sp.sin(q1)], [sp.cos(q1), -sp.sin(q1), 0, "
        "a*sp.cos(q1)], [0, 0, 0, 0], [0, 0, 0, 0]])"
        if revolute
        else "dT1 = sp.Matrix([[0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 1], [0, 0, 0, 0]])",
        "K_rod": "K_rod = m*qd1**2/2"
        if not revolute
        else ("K_rod = m*a**2*qd1**2/6" if s < 0 else "K_rod = 7*m*a**2*qd1**2/6"),
        "D11": f"D11 = (m1 + m2)*{d1}**2 + m2*{d2}**2 + 2*m2*{d1}*{d2}*sp.cos(q2)",
    }


def _twins(count, prefix):
    """``count`` pairs of ids that share one whole variant (found by the public rule)."""
    seen, pairs, n = {}, [], 0
    while len(pairs) < count:
        student = f"{prefix}{n:05d}"
        v = data(student)
        found = (v["lies"], v["joint"], v["d1"], v["d2"])
        if found in seen:
            pairs.append((seen.pop(found), student))
        else:
            seen[found] = student
        n += 1
    return pairs


def _class():
    """student -> (answers, {question: (points, status, feedback fragment)}, whose answers they are)."""
    honest_ids = [f"h{i:02d}" for i in range(1, 25)]
    table = {s: (honest(data(s)), s) for s in honest_ids}
    for i, copier in enumerate(f"c{i:02d}" for i in range(1, 7)):
        neighbour = honest_ids[(3 * i + 1) % len(honest_ids)]
        table[copier] = (honest(data(neighbour)), neighbour)
    mistakes = {
        "m01": {"K_rod": "K_rod = 2*(" + honest(data("m01"))["K_rod"].split("=", 1)[1] + ")"},
        "m02": {"D11": honest(data("m02"))["D11"].split(" + 2*m2")[0]},  # no cos q2 term
        "m03": {"J_rod": j_rod(1 if data("m03")["lies"] == "negative" else -1)},  # the other side's sign
    }
    for student, wrong in mistakes.items():
        table[student] = ({**honest(data(student)), **wrong}, student)
    (a, b), (c, d) = _twins(2, "t")
    table[a] = table[b] = (honest(data(a)), a)  # b hands in a's answers: the same variant, right for both
    no_cos = {**honest(data(c)), "D11": honest(data(c))["D11"].split(" + 2*m2")[0]}
    table[c] = table[d] = (no_cos, c)  # the same mistake in one shared variant
    return table, mistakes, (a, b, c, d)


def expected(student, table, mistakes, twins):
    """{question: (points, status, kind of the variant it fits or None)} for ``student``."""
    answers, whose = table[student]
    mine, theirs = data(student), data(whose)
    out = {}
    for question in POINTS:
        own_kind = kind(question, mine)
        if student in mistakes and question in mistakes[student]:
            if question == "J_rod":  # the flipped first moment: the other side's reference
                out[question] = (2, "partial", {"negative": "positive", "positive": "negative"}[own_kind])
            else:
                out[question] = (0, "incorrect", None)
            continue
        if student in twins[2:] and question == "D11":
            out[question] = (0, "incorrect", None)
            continue
        fits = kind(question, theirs)
        if fits == own_kind:
            out[question] = (POINTS[question], "correct", None)
        elif question == "J_rod":
            out[question] = (2, "partial", fits)
        else:
            out[question] = (0, "incorrect", fits)
    return out


@pytest.fixture(scope="module")
def graded(tmp_path_factory, exercise_key):
    work = tmp_path_factory.mktemp("variants")
    spec = load_spec_file(os.path.join(ROOT, "exercises", "src", f"{EXERCISE}.yaml")).to_dict()
    key_path = exercise_key(EXERCISE)
    blank = student_notebook(nbformat.read(SOURCE, as_version=4), spec)
    table, mistakes, twins = _class()
    subs = work / "submissions"
    subs.mkdir()
    for student, (answers, _) in table.items():
        nbformat.write(answer_notebook(blank, answers, student_id=student), str(subs / f"{student}.ipynb"))
    out = work / "out"
    command = [sys.executable, "-m", "dynlib.grading.cli", "grade", key_path, str(subs), "--out", str(out)]
    done = subprocess.run([*command, "--jobs", "2"], capture_output=True, text=True, timeout=600)
    assert done.returncode == 0, done.stdout + done.stderr
    results = {}
    for name in os.listdir(out / "submissions"):
        with open(out / "submissions" / name, encoding="utf-8") as handle:
            results[name[: -len(".json")]] = json.load(handle)
    return table, mistakes, twins, results, out


def test_every_verdict_score_and_flag_is_the_expected_one(graded):
    table, mistakes, twins, results, _ = graded
    assert sorted(results) == sorted(table)
    wrong = []
    for student in table:
        result = results[student]
        assert result["status"] == "graded", result
        mine = data(student)
        assert {k: result["params"][k] for k in ("lies", "joint")} == {k: mine[k] for k in ("lies", "joint")}
        assert [Fraction(result["params"][k]) for k in ("d1", "d2")] == [mine["d1"], mine["d2"]]
        for verdict in result["questions"]:
            points, status, fits = expected(student, table, mistakes, twins)[verdict["question"]]
            flagged = sorted(t for t in table if t != student and fits is not None)
            flagged = [t for t in flagged if kind(verdict["question"], data(t)) == fits]
            got = (verdict["points"], verdict["status"], verdict.get("fits_variant_of", []))
            if got != (points, status, flagged):
                wrong.append((student, verdict["question"], got, (points, status, flagged)))
    assert not wrong, wrong[:5]


def test_copies_are_flagged_and_keep_the_marks_of_the_copiers_own_variant(graded):
    table, mistakes, _, results, _ = graded
    copiers = [s for s in table if s.startswith("c")]
    flagged = [s for s in copiers if any(v.get("fits_variant_of") for v in results[s]["questions"])]
    assert flagged == copiers  # each copier's neighbour has another variant somewhere
    for student in copiers:
        neighbour = table[student][1]
        d11 = next(v for v in results[student]["questions"] if v["question"] == "D11")
        assert d11["points"] == 0 and neighbour in d11["fits_variant_of"]
    assert results["m03"]["questions"][0]["fits_variant_of"]  # a sign slip that is the other side's answer
    assert not any(v.get("fits_variant_of") for s in ("m01", "m02") for v in results[s]["questions"])


def test_students_who_share_a_variant_are_never_flagged_as_copies_of_each_other(graded):
    _, _, (a, b, c, d), results, _ = graded
    assert data(a) == data(b) and data(c) == data(d)
    assert results[a]["score"] == results[b]["score"] == 9
    for student, other in ((a, b), (b, a), (c, d), (d, c)):
        for verdict in results[student]["questions"]:
            assert other not in verdict.get("fits_variant_of", []), (student, verdict)
    assert [v["points"] for v in results[c]["questions"]] == [3, 2, 2, 0]


def test_the_gradebook_says_which_questions_fit_another_variant_and_students_never_see_whose(graded):
    table, _, _, results, out = graded
    with open(out / "gradebook.csv", encoding="utf-8") as handle:
        rows = {row["student"]: row for row in csv.DictReader(handle)}
    for student in table:
        copied = [v["question"] for v in results[student]["questions"] if v.get("fits_variant_of")]
        expected_status = "graded" + (f"; fits another's variant: {' '.join(copied)}" if copied else "")
        assert rows[student]["status"] == expected_status
        assert float(rows[student]["total"]) == pytest.approx(results[student]["score"])
        with open(out / "gradescope" / f"{student}.json", encoding="utf-8") as handle:
            shown = handle.read()
        others = [t for t in table if t != student]
        assert not [t for t in others if t in shown], student  # no other student's id reaches a student


def _run(*args):
    done = subprocess.run(
        [sys.executable, "-m", "dynlib.grading.cli", *args], capture_output=True, text=True, timeout=300
    )
    assert done.returncode == 0, done.stdout + done.stderr
    return done


def test_the_report_and_both_exports_of_the_class_show_every_score_and_every_flag(graded, tmp_path):
    """What the instructor does next with this class: the report, then Canvas and Moodle files. The
    roster, as an LMS would give it, leaves out one student who handed in and names one who did not."""
    from bs4 import BeautifulSoup

    table, _, _, results, out = graded
    flagged = {
        (s, v["question"]): v["fits_variant_of"]
        for s in results
        for v in results[s]["questions"]
        if v.get("fits_variant_of")
    }
    assert flagged  # the class has copies; a report without them would prove nothing here
    _run("report", str(out))
    with open(out / "report" / "index.html", encoding="utf-8") as handle:
        page = BeautifulSoup(handle.read(), "html.parser")
    section = page.find(id="copies").find_parent("section")
    rows = set()
    for tr in section.find_all("tr"):
        if tr.th and tr.th.get("scope") == "row":  # student | question | whose variant | answer | points
            cells = [td.get_text(" ", strip=True) for td in tr.find_all("td")]
            rows.add((tr.th.get_text(strip=True), cells[0], cells[1]))
    assert {(s, q, ", ".join(ids)) for (s, q), ids in flagged.items()} == rows
    total_alt = page.find("img")["alt"]  # the first plot: the distribution of total scores
    for score, count in Counter(r["score"] for r in results.values()).items():
        assert f"{score:g} points: {count}" in total_alt, (score, count, total_alt)

    left_out, absent = "h01", "z99"  # on no roster / on the roster, no submission
    students = [left_out, *sorted(set(table) - {left_out})]
    canvas = tmp_path / "canvas-roster.csv"
    lines = ["Student,ID,SIS User ID,SIS Login ID,Section", "    Points Possible,,,,"]
    lines += [f"Name {s},{1000 + i},{s},{s}@uni,A" for i, s in enumerate([*students[1:], absent])]
    canvas.write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
    _run("export", str(out), "--to", "canvas", "--roster", str(canvas), "--out", str(tmp_path / "canvas.csv"))
    with open(tmp_path / "canvas.csv", encoding="utf-8", newline="") as handle:
        written = list(csv.reader(handle))
    assert written[0] == ["Student", "ID", "SIS User ID", "SIS Login ID", "Section", EXERCISE]
    assert written[1][0].strip() == "Points Possible" and float(written[1][5]) == sum(POINTS.values())
    assert {row[2]: float(row[5]) for row in written[2:]} == {s: results[s]["score"] for s in students[1:]}
    with open(tmp_path / "canvas-check.csv", encoding="utf-8", newline="") as handle:
        check = {(row["problem"], row["student"]) for row in csv.DictReader(handle)}
    assert ("not in roster", left_out) in check and ("no submission", absent) in check
    copiers = {s for s, _ in flagged}
    assert {s for kind, s in check if kind == "fits another's variant"} == copiers

    moodle = tmp_path / "moodle-roster.csv"
    rows = ["First name,Last name,ID number,Email address"]
    rows += [f"N{s},L{s},{s},{s}@uni.edu" for s in [*students[1:], absent]]
    moodle.write_text("\r\n".join(rows) + "\r\n", encoding="utf-8")
    _run("export", str(out), "--to", "moodle", "--roster", str(moodle), "--out", str(tmp_path / "moodle.csv"))
    with open(tmp_path / "moodle.csv", encoding="utf-8", newline="") as handle:
        written = list(csv.reader(handle))
    assert written[0] == ["ID number", EXERCISE]
    assert {s: float(g) for s, g in written[1:]} == {s: results[s]["score"] for s in students[1:]}


def test_two_students_of_a_class_of_100_rarely_share_a_variant():
    """131 044 variants (2 sides x 2 joints x 181 x 181 lengths): in 100 ids two share one with a
    chance of about 100*99/2 / 131044 = 4 %; ex_3_2_1_spring_mass has 2 x 381 x 196 = 149 352."""
    for exercise in ("ex_3_3_trace_form", "ex_3_2_1_spring_mass"):
        spec = load_spec_file(os.path.join(ROOT, "exercises", "src", f"{exercise}.yaml")).to_dict()
        variants = {tuple(sorted(student_values(spec["params"], exercise, f"s{i:03d}").items())) for i in range(100)}
        print(f"{exercise}: {len(variants)} distinct variants in 100 student ids")
        assert len(variants) >= 99
    assert [data(f"s{i:03d}") for i in range(3)] == [
        {
            k: v if isinstance(v, str) else Fraction(str(v))
            for k, v in student_values(spec_params(), EXERCISE, f"s{i:03d}").items()
        }
        for i in range(3)
    ]


def spec_params():
    return load_spec_file(os.path.join(ROOT, "exercises", "src", f"{EXERCISE}.yaml")).to_dict()["params"]


# -- the spec's choices, and what a build refuses -------------------------------------------------


def _spec(params, symbols=None):
    return {"id": "ex", "params": params, "questions": [{"name": "I", "kind": "expr", "symbols": symbols or {}}]}


@pytest.mark.parametrize(
    ("params", "symbols", "message"),
    [
        (
            {"axis": {"choose": []}},
            None,
            r"params\.axis: 'choose' must be a non-empty list of distinct words, got \[\]",
        ),
        ({"axis": {"choose": ["x", "x"]}}, None, r"params\.axis: 'choose' must be a non-empty list of distinct words"),
        ({"axis": {"choose": [1, 2]}}, None, r"params\.axis: 'choose' must be a non-empty list of distinct words"),
        ({"axis": {"choose": "xyz"}}, None, r"params\.axis: 'choose' must be a non-empty list"),
        ({"axis": {"choose": ["x"], "min": 1}}, None, r"params\.axis: unknown field 'min' in a choice"),
        (
            {"M": {"choose": ["a", "b"]}},
            {"M": "positive"},
            r"params\.M: a choice is a word, not a symbol, but question 'I'",
        ),
        ({"2x": {"min": 1, "max": 2, "step": 1}}, None, r"params\.2x: a parameter's name must be a Python variable"),
    ],
)
def test_a_bad_choice_is_an_error_naming_the_field(params, symbols, message):
    from dynlib.grading.spec import parse_spec

    with pytest.raises(ValueError, match=message):
        parse_spec(_spec(params, symbols))


def test_a_numeric_param_may_be_a_questions_symbol_and_choices_multiply():
    from dynlib.grading.spec import parse_spec
    from dynlib.grading.variants import MAX_COMBINATIONS, combinations

    spec = parse_spec(_spec({"M": {"min": 1, "max": 2, "step": 1}, "side": {"choose": ["l", "r"]}}, {"M": "positive"}))
    assert combinations(spec["params"]) == [{"side": "l"}, {"side": "r"}]
    many = {f"c{i}": {"choose": ["a", "b"]} for i in range(7)}  # 2**7 = 128 runs of the solution
    assert 2**7 > MAX_COMBINATIONS
    with pytest.raises(ValueError, match=r"params: 128 combinations of choices, more than 64"):
        combinations(many)


TINY = {
    "id": "ex_tiny",
    "params": {"side": {"choose": ["left", "right"]}, "M": {"min": 1, "max": 3, "step": "1/2"}},
    "questions": [
        {"name": "I_tiny", "kind": "expr", "symbols": {"M": "positive", "R": "positive"}},
        {"name": "arr", "kind": "array", "shape": [2]},
        {"name": "f", "kind": "function", "args": [{"name": "q", "shape": [2]}], "pool": 4, "probes": 2},
    ],
}
TINY_CELLS = [
    'import numpy as np\nimport sympy as sp\nfrom dynlib.grading import Checker\ncheck = Checker.load("ex_tiny")',
    "STUDENT_ID = None",
    "mine = check.params(STUDENT_ID)\ns = 1 if mine['side'] == 'left' else -1",
    "# BEGIN SOLUTION\nI_tiny = s * mine['M'] * sp.Symbol('R', positive=True) ** 2\n"
    "arr = np.array([1.0, 2.0]) * s{scale}\n\ndef f(q):\n    return np.asarray(q) * s\n# END SOLUTION",
]


def _tiny(folder, scale=""):
    import yaml

    folder.mkdir()
    (folder / "ex_tiny.yaml").write_text(yaml.safe_dump(TINY), encoding="utf-8")
    cells = [nbformat.v4.new_code_cell(c.replace("{scale}", scale)) for c in TINY_CELLS]
    cells[1].metadata["tags"] = ["student-id"]
    cells[3].metadata["tags"] = ["solution"]
    nbformat.write(nbformat.v4.new_notebook(cells=cells), str(folder / "ex_tiny.ipynb"))
    from dynlib.grading.spec import parse_spec

    return build_key(parse_spec(TINY), str(folder / "ex_tiny.ipynb"))


def test_every_kind_follows_the_choices_and_an_array_cannot_follow_a_number(tmp_path):
    from dynlib.grading.trees import parse, to_sympy

    key = _tiny(tmp_path / "follows")
    by_side = {v["choices"]["side"]: v["references"] for v in key["variants"]}
    assert sorted(by_side) == ["left", "right"]
    for side, sign in (("left", 1), ("right", -1)):
        refs = by_side[side]
        assert str(to_sympy(parse(refs["I_tiny"]["tree"]), {})) == ("M*R**2" if sign > 0 else "-M*R**2")
        assert refs["arr"]["tree"][1:] == [[2], [sign * 1.0, sign * 2.0]]
        for probe in refs["f"]["probes"]:
            assert probe["out"][2] == pytest.approx([sign * x for x in probe["args"][0]])
    assert by_side["left"]["f"]["probes"][0]["args"] == by_side["right"]["f"]["probes"][0]["args"]
    with pytest.raises(ValueError, match=r"question arr \(array\): its reference depends on the numeric param M"):
        _tiny(tmp_path / "refused", scale=" * mine['M']")


def test_an_array_and_a_function_copied_across_a_choice_are_flagged(tmp_path):
    """The copy pass on the results of two students of each side (written here as the batch
    writes them): a copier hands in the other side's array and function."""
    from dynlib.grading.copies import flag_copies
    from dynlib.grading.spec import student_choices

    key = _tiny(tmp_path / "tiny")
    side = {s: student_choices(TINY["params"], "ex_tiny", s)["side"] for s in (f"u{i}" for i in range(40))}
    left, right = [s for s in side if side[s] == "left"][:2], [s for s in side if side[s] == "right"][:2]
    refs = {v["choices"]["side"]: v["references"] for v in key["variants"]}

    def result(student, copied_from):
        theirs = refs[side[copied_from]]
        right_answer = side[student] == side[copied_from]
        probes = [0, 3]
        answers = {"arr": theirs["arr"]["tree"], "f": [theirs["f"]["probes"][i]["out"] for i in probes]}
        status = "correct" if right_answer else "incorrect"
        questions = [{"question": n, "status": status, "points": 0, "answer": answers[n]} for n in ("arr", "f")]
        questions.insert(0, {"question": "I_tiny", "status": "correct", "points": 1, "answer": None})
        params = {"side": side[student], "M": "2"}
        return {
            "student": student,
            "status": "graded",
            "seed": 0,
            "probes": {"f": probes},
            "params": params,
            "questions": questions,
        }

    results = [
        result(left[0], left[0]),
        result(left[1], right[0]),
        result(right[0], right[0]),
        result(right[1], left[1]),
    ]
    flag_copies(key, results)
    fits = {r["student"]: [v.get("fits_variant_of", []) for v in r["questions"]] for r in results}
    assert fits == {
        left[0]: [[], [], []],
        left[1]: [[], sorted(right), sorted(right)],  # the right side's answers: both right-side students
        right[0]: [[], [], []],
        right[1]: [[], sorted(left), sorted(left)],
    }
