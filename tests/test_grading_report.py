"""The report after grading and the review round trip.

The report's content is checked on results written here by hand: a small class whose every
count is known by construction (three students give one wrong form in two spellings, two an
authored mistake, ...), in English and in Chinese. The review round trip grades a real folder
(a kernel per submission, as an instructor would), then applies ``reviews.csv`` by running the
grade command again, in-process, with every way of starting a runner made to fail, so that the
test fails if the rerun starts a kernel.
"""

import base64
import csv
import json
import os
import re
import subprocess
import sys

import nbformat
import pytest
import sympy as sp
from bs4 import BeautifulSoup

from dynlib.grading import cli
from dynlib.grading.results import write_json
from dynlib.grading.review import FILE, parse_reviews
from dynlib.grading.serialize import to_tree

M, R = sp.symbols("M R", positive=True)
RIGHT_I = to_tree(M * R**2 / 2)
RIGHT_G = to_tree(sp.Matrix([M * R, M]))
# One wrong form in two spellings: the same canonical form, M R^2.
WRONG_I = to_tree(M * R**2)
WRONG_I_SPELT = ["Mul", ["Sym", "R"], ["Sym", "M"], ["Sym", "R"]]
OTHER_I = to_tree(M * R)
MISTAKE_I = to_tree(M * R**2 / 4)
MISTAKE_FEEDBACK = "a quarter, not a half: the disc's mass is spread over its area"
REVIEW_I = ["Mul", ["Rat", "1", "2"], ["Fn", "Abs", ["Sym", "M"]], ["Pow", ["Sym", "R"], ["Int", "2"]]]
COPY_G = to_tree(sp.Matrix([2 * M * R, M]))
POINTS = {"I_disc": 2, "G": 2, "tau": 4}


def entry(question, points, status, answer=None, feedback=(), **more):
    found = {
        "question": question,
        "points": points,
        "max_points": POINTS[question],
        "status": status,
        "feedback": list(feedback),
        "evidence": "",
        **more,
    }
    if answer is not None:
        found["answer"] = answer
    return found


def result(student, questions, status="graded", language="en", message=""):
    return {
        "student": student,
        "exercise": "ex_demo",
        "score": sum(q["points"] for q in questions),
        "max_score": sum(POINTS.values()),
        "status": status,
        "message": message,
        "language": language,
        "questions": questions,
    }


def right(student, language="en"):
    return result(
        student,
        [entry("I_disc", 2, "correct", RIGHT_I), entry("G", 2, "correct", RIGHT_G), entry("tau", 4, "correct")],
        language=language,
    )


def with_i(student, i_entry, language="en"):
    return result(student, [i_entry, entry("G", 2, "correct", RIGHT_G), entry("tau", 4, "correct")], language=language)


def class_results(language="en"):
    """The class, and what it must show (counted here, by construction)."""
    failed = [entry(q, 0, "kernel died", feedback=["the kernel died"]) for q in POINTS]
    timed = [entry(q, 0, "timeout", feedback=["the notebook ran out of time"]) for q in POINTS]
    results = [
        right("a1", language),
        right("a2", language),
        right("a3", language),
        with_i("b1", entry("I_disc", 0, "incorrect", WRONG_I, ["off by a factor of 2"]), language),
        with_i("b2", entry("I_disc", 0, "incorrect", WRONG_I, ["off by a factor of 2"]), language),
        with_i("b3", entry("I_disc", 0, "incorrect", WRONG_I_SPELT, ["off by a factor of 2"]), language),
        with_i("c1", entry("I_disc", 0, "incorrect", OTHER_I, ["not equivalent"]), language),
        with_i("d1", entry("I_disc", 1, "partial", MISTAKE_I, [MISTAKE_FEEDBACK], mistake=0), language),
        with_i("d2", entry("I_disc", 1, "partial", MISTAKE_I, [MISTAKE_FEEDBACK], mistake=0), language),
        with_i(
            "e1", entry("I_disc", 0, "needs review", REVIEW_I, ["uses Abs, which the reference does not"]), language
        ),
        result("f1", failed, status="kernel died", language=language, message="the kernel died"),
        result("f2", timed, status="timeout", language=language, message="the notebook ran out of time"),
        result(
            "g1",
            [
                entry("I_disc", 2, "correct", RIGHT_I),
                entry("G", 0, "incorrect", COPY_G, ["not equivalent"], fits_variant_of=["a2"]),
                entry("tau", 0, "timeout", feedback=["checking your answer took longer than the grader allows"]),
            ],
            language=language,
        ),
    ]
    # totals by hand: a1-a3 8; b1-b3, c1, e1 6; d1, d2 7; f1, f2 0; g1 2
    expected = {"totals": {8: 3, 6: 5, 7: 2, 0: 2, 2: 1}}
    expected["I_disc"] = {2: 4, 0: 7, 1: 2}  # a1-a3, g1 | b1-b3, c1, e1, f1, f2 | d1, d2
    expected["wrong_I"] = [(3, {"b1", "b2", "b3"}), (1, {"c1"})]
    return results, expected


def write_results(folder, results):
    for found in results:
        write_json(os.path.join(folder, "submissions", f"{found['student']}.json"), found)


def report(folder, *extra):
    assert cli.main(["report", str(folder), *extra]) == 0
    with open(os.path.join(folder, "report", "index.html"), encoding="utf-8") as handle:
        return BeautifulSoup(handle.read(), "html.parser")


def svg_of(image):
    return base64.b64decode(image["src"].split(",", 1)[1]).decode()


def section(page, key):
    return page.find("section", attrs={"aria-labelledby": key})


def alt_counts(alt):
    """{points: count} from a chart's text alternative (either language)."""
    return {float(p): int(c) for p, c in re.findall(r"(\d+(?:\.\d+)?) (?:points|分)[:：] ?(\d+)", alt)}


@pytest.fixture(scope="module")
def english(tmp_path_factory):
    """The report of ``class_results()``, made once for the tests that read it."""
    folder = tmp_path_factory.mktemp("english")
    results, expected = class_results()
    write_results(folder, results)
    return report(folder), expected, folder


def test_the_page_is_one_offline_file_in_english(english):
    page, _, folder = english
    assert page.html["lang"] == "en"
    assert sorted(os.listdir(folder / "report")) == ["index.html", "reviews-todo.csv"]
    for tag in page.find_all(["img", "script", "link"]):
        source = tag.get("src") or tag.get("href") or ""
        assert source.startswith("data:image/svg+xml;base64,"), source  # nothing to fetch
    assert page.find("main") and page.find("nav") and page.find("header") and page.find("footer")
    assert page.h1.get_text().startswith("Grading report: ex_demo")


def test_score_distributions_are_plotted_with_their_counts(english):
    page, expected, _ = english
    images = page.find_all("img")
    assert len(images) == 1 + len(POINTS)  # the totals, then one per question
    assert alt_counts(images[0]["alt"]) == expected["totals"]
    assert "13 submissions" in images[0]["alt"]
    assert alt_counts(images[1]["alt"]) == expected["I_disc"]
    for image in images:
        assert "<svg" in svg_of(image) and "NotoSansCJK" not in svg_of(image)  # English: Matplotlib's own font


def test_wrong_forms_are_grouped_by_canonical_form_and_typeset(english):
    page, expected, _ = english
    tables = {t.caption.get_text(): t for t in page.find_all("table")}
    wrong = tables["Other wrong forms of I_disc"]
    rows = wrong.tbody.find_all("tr")
    found = [(int(r.find_all("td")[1].get_text()), set(r.find_all("td")[2].get_text().split(", "))) for r in rows]
    assert found == expected["wrong_I"]
    assert rows[0].find("math") is not None and rows[0].find("msup") is not None  # M R^2, typeset
    authored = tables["Authored mistakes on I_disc"]
    (row,) = authored.tbody.find_all("tr")
    assert row.th.get_text() == MISTAKE_FEEDBACK and row.find_all("td")[1].get_text() == "2"
    assert row.find("mfrac") is not None  # M R^2 / 4


def test_review_queue_failures_and_copies_are_listed(english):
    page, _, folder = english
    queue = section(page, "review").tbody.find_all("tr")
    assert [r.th.get_text() for r in queue] == ["e1"]
    assert "|" in queue[0].find("math").get_text()  # |M|, as written
    assert "not decided" in queue[0].get_text()
    failures = section(page, "failures")
    students = [r.th.get_text() for r in failures.find_all("tbody")[0].find_all("tr")]
    assert students == ["f1", "f2"]
    assert "kernel died" in failures.get_text() and "timeout" in failures.get_text()
    assert [r.th.get_text() for r in failures.find_all("tbody")[1].find_all("tr")] == ["g1"]  # tau timed out
    copies = section(page, "copies").tbody.find_all("tr")
    assert [(r.th.get_text(), r.find_all("td")[1].get_text()) for r in copies] == [("g1", "a2")]
    with open(folder / "report" / "reviews-todo.csv", encoding="utf-8") as handle:
        assert list(csv.reader(handle)) == [
            ["student", "question", "decision", "points", "note"],
            ["e1", "I_disc", "", "", ""],
        ]


def test_the_page_is_in_chinese_for_a_chinese_class(tmp_path):
    results, expected = class_results(language="zh_CN")
    write_results(tmp_path, results)
    page = report(tmp_path)
    assert page.html["lang"] == "zh-CN"
    assert page.h1.get_text() == "评分报告：ex_demo"
    assert [h.get_text() for h in page.find_all("h2")] == [
        "分数",
        "各题情况",
        "待复核",
        "已应用的决定",
        "超时与内核故障",
        "符合其他学生变体的答案",
    ]
    images = page.find_all("img")
    assert images[0]["alt"].startswith("总分的柱状图")
    assert alt_counts(images[0]["alt"]) == expected["totals"]
    assert "尚未决定" in section(page, "review").get_text()
    # the labels' Chinese glyphs come from dynlib's own font (drawn as paths: no font needed to show them)
    assert "NotoSansCJKscdynlib-Regular-" in svg_of(images[0]) and "<svg" in svg_of(images[0])
    # an English class asked for in Chinese, and the other way round
    english = report(tmp_path, "--language", "en")
    assert english.html["lang"] == "en" and english.h1.get_text().startswith("Grading report")


def test_hostile_names_are_escaped(tmp_path):
    results, _ = class_results()
    results[3]["questions"][0]["answer"] = ["Add", ["Sym", "<script>alert(1)</script>"], ["Sym", "M"]]
    write_results(tmp_path, results)
    page = report(tmp_path)
    assert page.find("script") is None
    assert "<script>alert(1)</script>" in page.get_text()  # shown as text, inside the math


def test_no_results_is_a_clear_error(tmp_path, capsys):
    assert cli.main(["report", str(tmp_path)]) == 1
    err = capsys.readouterr().err
    assert "results_dir: expected graded results in" in err and "run dynlib-grade grade first" in err


# -- reviews.csv -----------------------------------------------------------------------------


def test_a_bad_line_is_an_error_naming_it():
    students, points = {"alice", "bob"}, {"I_disc": 2, "G": 2}
    header = "student,question,decision,points,note\n"
    for line, message in [
        ("carol,I_disc,accept,,", "line 3: no submission of a student 'carol'"),
        ("bob,J,accept,,", "line 3: no question 'J'"),
        ("bob,G,accept,2.5,", "line 3: points must be between 0 and 2"),
        ("bob,G,accept,-1,", "line 3: points must be between 0 and 2"),
        ("bob,G,accept,two,", "line 3: points must be a number"),
        ("bob,G,maybe,,", "line 3: decision must be accept or reject"),
        ("bob,G,reject,1,", "line 3: a rejected answer gets 0 points"),
        ("alice,I_disc,reject,,", "line 3: a second decision on I_disc of 'alice' (the first is on line 2)"),
    ]:
        with pytest.raises(ValueError, match=re.escape(message)):
            parse_reviews(header + "alice,I_disc,accept,,\n" + line + "\n", students, points, "reviews.csv")
    with pytest.raises(ValueError, match="line 1: expected the columns"):
        parse_reviews("name,question\n", students, points)
    found = parse_reviews(header + "alice,I_disc,,,\nbob,G,accept,1.5,half\n", students, points)
    assert list(found) == [("bob", "G")] and found["bob", "G"].points == 1.5  # an empty decision: undecided


def test_a_row_with_a_comma_outside_quotes_is_an_error():
    text = "student,question,decision,points,note\nbob,G,accept,,zero, really\n"
    with pytest.raises(ValueError, match=re.escape("line 2: 6 cells, but the header has 5 columns")):
        parse_reviews(text, {"bob"}, {"G": 2})


# -- the round trip: grade, decide, grade again without a kernel -------------------------------


@pytest.fixture(scope="module")
def graded(tmp_path_factory, two_link_key):
    """A real batch: an honest notebook, one whose G_arm is right but written with Mod and floor
    (equal, not provable: needs review) and one with G_arm's sign wrong."""
    from class_submissions import G_RIGHT, RIGHT, student_blank

    from dynlib.grading.build import answer_notebook

    work = tmp_path_factory.mktemp("review")
    subs = work / "submissions"
    subs.mkdir()
    review = G_RIGHT.replace("*s(q1) +", "*s(q1) + sp.Mod(m1, 1) - m1 + sp.floor(m1) +")
    wrong = G_RIGHT.replace("= sp.Matrix([", "= -sp.Matrix([")
    blank = student_blank()
    for name, answers in {"honest": {}, "review": {"G_arm": review}, "wrong": {"G_arm": wrong}}.items():
        nbformat.write(answer_notebook(blank, {**RIGHT, **answers}, student_id=name), str(subs / f"{name}.ipynb"))
    out = work / "out"
    done = subprocess.run(
        [sys.executable, "-m", "dynlib.grading.cli", "grade", two_link_key, str(subs), "--out", str(out)],
        cwd="/",
        capture_output=True,
        text=True,
        timeout=600,
    )
    assert done.returncode == 0, done.stderr[-2000:]
    return {"key": two_link_key, "subs": subs, "out": out}


def stored(out, student):
    with open(out / "submissions" / f"{student}.json", encoding="utf-8") as handle:
        return json.load(handle)


def gradebook(out):
    with open(out / "gradebook.csv", encoding="utf-8") as handle:
        return {row["student"]: row for row in csv.DictReader(handle)}


@pytest.fixture
def no_kernel(monkeypatch):
    """Every way the batch starts a runner (and so a kernel) fails the test; returns the list of
    runner command lines seen (it must stay empty)."""
    from dynlib.grading import batch, runner

    launched = []
    real_popen = subprocess.Popen

    def popen(args, *rest, **options):
        if "dynlib.grading.runner" in " ".join(map(str, args)):
            launched.append(args)
            raise AssertionError(f"a runner was started: {args}")
        return real_popen(args, *rest, **options)

    def refuse(*args, **options):
        launched.append(args)
        raise AssertionError("a kernel was to be started")

    monkeypatch.setattr(batch.subprocess, "Popen", popen)
    monkeypatch.setattr(batch._Worker, "submit", refuse)
    monkeypatch.setattr(runner, "run", refuse)
    return launched


def regrade(graded):
    return cli.main(["grade", graded["key"], str(graded["subs"]), "--out", str(graded["out"])])


def test_decisions_are_applied_without_a_kernel_and_shown(graded, no_kernel, capsys):
    out = graded["out"]
    before = stored(out, "review")
    (g_arm,) = [q for q in before["questions"] if q["question"] == "G_arm"]
    assert g_arm["status"] == "needs review" and g_arm["points"] == 0 and "answer" in g_arm
    assert gradebook(out)["review"]["status"] == "graded; needs review: G_arm"
    note = "Mod(m1, 1) - m1 + floor(m1) is 0, so this is right"
    (out / FILE).write_text(
        "student,question,decision,points,note\n"
        f'review,G_arm,accept,,"{note}"\n'
        "wrong,G_arm,accept,0.5,half a point for the magnitude\n",
        encoding="utf-8",
    )
    assert "2 decisions in reviews.csv are not applied yet" in section(report(out), "decisions").get_text()
    assert regrade(graded) == 0
    assert no_kernel == []
    assert "0 submissions to grade" in capsys.readouterr().out
    after = stored(out, "review")
    (g_arm,) = [q for q in after["questions"] if q["question"] == "G_arm"]
    assert (g_arm["points"], g_arm["status"]) == (2, "correct")
    assert g_arm["judge"]["status"] == "needs review" and g_arm["judge"]["points"] == 0
    assert g_arm["judge"]["feedback"] == [q for q in before["questions"] if q["question"] == "G_arm"][0]["feedback"]
    assert g_arm["review"] == {"decision": "accept", "points": 2, "note": note, "line": 2}
    assert after["score"] == 9 and after["sha256"] == before["sha256"]
    assert stored(out, "wrong")["score"] == 7.5
    book = gradebook(out)
    assert (book["review"]["G_arm"], book["review"]["total"], book["review"]["status"]) == (
        "2.0",
        "9.0",
        "graded; reviewed: G_arm",
    )
    assert (book["wrong"]["G_arm"], book["wrong"]["total"]) == ("0.5", "7.5")
    assert book["honest"]["status"] == "graded"
    with open(out / "gradescope" / "review.json", encoding="utf-8") as handle:
        scope = json.load(handle)
    (test,) = [t for t in scope["tests"] if t["name"] == "G_arm"]
    assert scope["score"] == 9 and test["score"] == 2 and note in test["output"]
    assert "reviewed by the instructor: accepted (2 of 2 points)" in test["output"]
    page = report(out)
    decided = {r.th.get_text(): r.get_text(" ") for r in section(page, "decisions").tbody.find_all("tr")}
    assert set(decided) == {"review", "wrong"}
    assert "not applied yet" not in section(page, "decisions").get_text()
    assert "judged needs review, 0 points" in decided["review"] and "accepted: 2 of 2 points" in decided["review"]
    assert "accepted: 0.5 of 2 points (half a point for the magnitude)" in decided["wrong"]
    (queued,) = section(page, "review").tbody.find_all("tr")
    assert queued.th.get_text() == "review" and queued.find("math") is not None and note in queued.get_text()
    with open(out / "report" / "reviews-todo.csv", encoding="utf-8") as handle:
        assert len(list(csv.reader(handle))) == 1  # nothing is left to decide

    # a decision taken back: the judge's own verdict again
    (out / FILE).write_text("student,question,decision,points,note\n", encoding="utf-8")
    assert regrade(graded) == 0 and no_kernel == []
    assert stored(out, "review")["questions"] == before["questions"]
    assert gradebook(out)["review"]["status"] == "graded; needs review: G_arm"


def test_a_wrong_decision_stops_the_grade_command_before_anything(graded, no_kernel, capsys):
    out = graded["out"]
    keep = (out / FILE).read_text(encoding="utf-8") if (out / FILE).exists() else None
    before = {s: stored(out, s) for s in ("honest", "review", "wrong")}
    try:
        for row, message in [
            ("mallory,G_arm,accept,,", "reviews.csv line 2: no submission of a student 'mallory'"),
            ("review,H_arm,accept,,", "reviews.csv line 2: no question 'H_arm'"),
            ("review,G_arm,accept,3,", "reviews.csv line 2: points must be between 0 and 2"),
        ]:
            (out / FILE).write_text("student,question,decision,points,note\n" + row + "\n", encoding="utf-8")
            assert regrade(graded) == 1
            assert message in capsys.readouterr().err
            assert {s: stored(out, s) for s in before} == before
    finally:
        if keep is None:
            (out / FILE).unlink()
        else:
            (out / FILE).write_text(keep, encoding="utf-8")
    assert no_kernel == []
