"""A batch end to end through the command line: results per submission, the gradebook, the
Gradescope file, resuming after an interruption, and a student's own `validate`."""

import csv
import json
import os
import time

import nbformat
import pytest
import yaml

from dynlib.grading import batch, limits
from dynlib.grading.build import answer_notebook, student_notebook
from dynlib.grading.cli import main
from dynlib.grading.sandbox import capabilities
from dynlib.grading.spec import parse_spec

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
SRC = os.path.join(ROOT, "exercises", "src")
EXERCISE = "ex_3_2_2_pendulum"


@pytest.fixture(scope="module")
def setup(tmp_path_factory, exercise_key):
    work = tmp_path_factory.mktemp("batch")
    with open(os.path.join(SRC, f"{EXERCISE}.yaml"), encoding="utf-8") as handle:
        spec = parse_spec(yaml.safe_load(handle))
    key = exercise_key(EXERCISE)
    source = nbformat.read(os.path.join(SRC, f"{EXERCISE}.ipynb"), as_version=4)
    subs = work / "subs"
    (subs / "bob").mkdir(parents=True)
    nbformat.write(answer_notebook(source, {}, student_id="alice"), str(subs / "alice.ipynb"))
    blank = student_notebook(source, spec)
    nbformat.write(
        answer_notebook(
            blank, {"L_pend": "L_pend = m*l**2*theta.diff(t)**2/2 + m*g*l*sp.cos(theta)"}, student_id="bob"
        ),
        str(subs / "bob" / "submission.ipynb"),
    )
    out = work / "out"
    assert main(["grade", key, str(subs), "--out", str(out)]) == 0
    return {"work": work, "key": key, "subs": subs, "out": out, "spec": spec, "blank": blank}


def result(setup, student):
    with open(setup["out"] / "submissions" / f"{student}.json", encoding="utf-8") as handle:
        return json.load(handle)


def test_result_records_scores_versions_hash_and_seed(setup):
    alice = result(setup, "alice")
    assert alice["score"] == alice["max_score"] == 6
    assert alice["versions"]["sympy"] == sp_version()
    assert len(alice["sha256"]) == 64 and isinstance(alice["seed"], int)
    assert set(alice["params"]) == {"motion", "l_mine"}
    bob = result(setup, "bob")  # a student folder with any notebook name inside
    assert bob["questions"][0]["points"] == 1 and bob["score"] == 1


@pytest.mark.skipif(not capabilities()["namespaces"], reason="kernels are forked from a zygote only in a box")
def test_a_batch_of_two_starts_its_kernels_by_exec(setup):
    """Two submissions on two runners: a zygote would cost each runner more CPU than it saves
    (starter.choose), so both kernels are new interpreters, each with a hash seed of its own."""
    for student in ("alice", "bob"):
        box = result(setup, student)["sandbox"]
        assert box["namespaces"] is True and box["warm"] is False, box


def sp_version():
    import sympy

    return sympy.__version__


def test_gradebook_has_a_row_per_student_and_a_column_per_question(setup):
    with open(setup["out"] / "gradebook.csv", encoding="utf-8") as handle:
        rows = list(csv.DictReader(handle))
    assert [r["student"] for r in rows] == ["alice", "bob"]
    assert list(rows[0]) == ["student", "L_pend", "eom_pend", "tau_traj", "T_small", "total", "max", "status"]
    assert float(rows[0]["total"]) == 6 and float(rows[1]["L_pend"]) == 1


def test_gradescope_results_have_a_test_per_question(setup):
    with open(setup["out"] / "gradescope" / "bob.json", encoding="utf-8") as handle:
        data = json.load(handle)
    assert data["score"] == 1
    assert [t["name"] for t in data["tests"]] == ["L_pend", "eom_pend", "tau_traj", "T_small"]
    assert data["tests"][0]["status"] == "passed" and data["tests"][1]["max_score"] == 2


def test_rerun_keeps_what_was_done_and_grades_only_the_rest(setup, capsys):
    before = os.stat(setup["out"] / "submissions" / "alice.json").st_mtime_ns
    nbformat.write(setup["blank"], str(setup["subs"] / "carol.ipynb"))
    (setup["out"] / "submissions" / "bob.json").write_text("{ half written")  # as if interrupted
    assert main(["grade", setup["key"], str(setup["subs"]), "--out", str(setup["out"])]) == 0
    assert "2 submissions to grade" in capsys.readouterr().out
    assert os.stat(setup["out"] / "submissions" / "alice.json").st_mtime_ns == before
    assert result(setup, "carol")["score"] == 0 and result(setup, "bob")["score"] == 1


def test_validate_reports_form_without_grading(setup, capsys, tmp_path):
    notebook = tmp_path / f"{EXERCISE}.ipynb"
    nbformat.write(
        answer_notebook(
            setup["blank"], {"eom_pend": "eom_pend = sp.Matrix([1, 2])", "T_small": "T_small = period_of(l_mine)"}
        ),
        str(notebook),
    )
    assert main(["validate", str(notebook)]) == 1
    out = capsys.readouterr().out
    assert "L_pend: ✗ not answered yet" in out
    assert "eom_pend: ✗ expected an equation" not in out  # a column of expressions is a valid form
    assert "correctness is decided when your notebook is graded" in out
    # the placeholder id, and a failing cell with its exception, message and first line of code
    assert "STUDENT_ID is still 'your-id'" in out
    assert ("the cell starting 'T_small = period_of(l_mine)' raised NameError: name 'period_of' is not defined") in out
    assert "T_small: ✗ not set, because the cell starting 'T_small = period_of(l_mine)' failed" in out
    assert "not answered yet" not in out.split("T_small:")[1].splitlines()[0]


def test_batch_names_both_notebooks_of_one_student_and_ignores_checkpoints(tmp_path):
    from dynlib.grading.batch import find_submissions

    for path in (
        "alice.ipynb",
        "alice/resubmit.ipynb",
        "bob/a.ipynb",
        "bob/.ipynb_checkpoints/a-checkpoint.ipynb",
        ".ipynb_checkpoints/carol-checkpoint.ipynb",
        "carol.ipynb",
        "dan/notes.txt",
    ):
        (tmp_path / path).parent.mkdir(parents=True, exist_ok=True)
        (tmp_path / path).write_text("{}")
    found = {student: [os.path.relpath(p, tmp_path) for p in paths] for student, paths in find_submissions(tmp_path)}
    assert found == {
        "alice": ["alice.ipynb", "alice/resubmit.ipynb"],
        "bob": ["bob/a.ipynb"],
        "carol": ["carol.ipynb"],
        "dan": [],
    }


def test_grader_refuses_to_start_beside_another_copy_of_dynlib(setup, tmp_path):
    import shutil
    import subprocess
    import sys

    shutil.copytree(os.path.join(ROOT, "dynlib"), tmp_path / "dynlib", ignore=shutil.ignore_patterns("__pycache__"))
    done = subprocess.run(
        [
            sys.executable,
            "-m",
            "dynlib.grading.cli",
            "grade",
            setup["key"],
            str(setup["subs"]),
            "--out",
            str(tmp_path / "out"),
        ],
        cwd=tmp_path,
        capture_output=True,
        text=True,
    )
    assert done.returncode == 1
    assert f"the grader runs dynlib from {tmp_path / 'dynlib'}" in done.stderr
    assert "would import " + os.path.join(ROOT, "dynlib") in done.stderr
    assert not (tmp_path / "out" / "submissions").exists()


def test_grade_refuses_a_missing_key(tmp_path, capsys):
    assert main(["grade", str(tmp_path / "none.json"), str(tmp_path), "--out", str(tmp_path / "o")]) == 1
    assert "no key file" in capsys.readouterr().err


def test_one_submission_is_judged_within_its_total_time(monkeypatch):
    """Answers that each take the judge its whole time (unevaluated integrals it cannot do: 20 s
    for each of five questions, 100 s in all) must not hold the batch longer than the total."""

    def stalls(question, reference, raw, context):
        while True:
            pass
        yield

    monkeypatch.setattr(limits, "judge_question", stalls)
    questions = [{"name": f"q{i}", "kind": "expr", "points": 1, "policy": {"proof_required": False}} for i in range(4)]
    key = {"spec": {"id": "ex", "questions": questions}, "references": {q["name"]: {} for q in questions}}
    budget = {"judge_seconds": 2, "confirm_seconds": 1, "judge_total_seconds": 3}
    started = time.monotonic()
    verdicts, _ = limits.judge_submission(key, {"answers": {}}, "alice", 0, {}, budget)
    elapsed = time.monotonic() - started
    assert [v["status"] for v in verdicts] == ["timeout"] * 4 and all(v["points"] == 0 for v in verdicts)
    assert elapsed < 4.5  # without a total: 4 questions x 2 s = 8 s


def test_a_result_that_cannot_be_made_is_that_students_status_and_the_batch_goes_on(setup, tmp_path, monkeypatch):
    subs, out = tmp_path / "subs", tmp_path / "out"
    subs.mkdir()
    notebook = answer_notebook(setup["blank"], {}, student_id="x")
    for name in (b"carol", b"dave\xff"):  # the second file name is not UTF-8
        nbformat.write(notebook, os.fsdecode(os.path.join(os.fsencode(subs), name + b".ipynb")))
    judge = batch.judge_submission

    def breaks_for_carol(key, payload, student, *rest):
        if student == "carol":
            raise RuntimeError("the judge broke " + chr(0xDCFF))
        return judge(key, payload, student, *rest)

    monkeypatch.setattr(batch, "judge_submission", breaks_for_carol)
    said = []
    batch.Batch(setup["key"], str(subs), str(out), jobs=1, log=said.append).run()
    carol, dave = result({"out": out}, "carol"), result({"out": out}, "dave\\udcff")
    assert carol["status"] == "not graded" and carol["score"] == 0
    assert "'carol'" in carol["message"] and "RuntimeError" in carol["message"]
    assert dave["status"] == "graded", dave["message"]
    assert dave["student"] == "dave\\udcff"  # the id of a name that is not UTF-8: its escape
    with open(out / "gradebook.csv", encoding="utf-8") as handle:
        assert [row["student"] for row in csv.DictReader(handle)] == ["carol", "dave\\udcff"]
    assert all(line.encode("utf-8") for line in said)  # every log line can be printed
    assert not [name for _, _, files in os.walk(out) for name in files if name.endswith(".tmp")]
