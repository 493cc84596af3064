"""Writing a new exercise: spec errors that name the line, ``dynlib-grade new``, and GRADING.md's
"Writing an exercise" followed exactly as written (its shell commands, read from the page).
"""

import csv
import json
import re
import subprocess
import sys
from pathlib import Path

import pytest
import yaml

from dynlib.grading.cli import main
from dynlib.grading.spec import KINDS, load_spec_file, public_path
from dynlib.grading.template import write_template

GRADING = Path(__file__).resolve().parent.parent / "exercises" / "GRADING.md"

SPEC = """id: ex_x
title: a test
params:
  m1: {min: 1, max: 5, step: "1/10"}
questions:
  - name: I
    kind: expr
    symbols: {M: positive, R: positive}
    mistakes:
      - expr: "M"
        feedback: "not that"
  - name: J
    kind: matrix
    shape: [2, 2]
    tolerance: {rtol: 1.0e-3}
    policy: {partial: entries}
"""


def line_of(text: str, needle: str) -> int:
    """The 1-based line of ``text`` that holds ``needle``, the last one (a duplicate is the second)."""
    return [n for n, line in enumerate(text.splitlines(), 1) if needle in line][-1]


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("tolerance: {rtol", "tolerence: {rtol", "question 'J': unknown field 'tolerence' (did you mean 'tolerance'?)"),
        ("kind: matrix", "kind: matrx", "question 'J': 'kind' must be one of"),
        ("partial: entries", "partial: all", "question 'J': policy.partial must be one of"),
        ("partial: entries", "parial: entries", "question 'J': unknown field 'parial' in policy"),
        (
            "rtol: 1.0e-3",
            "rtol: 1e-3",
            "question 'J': tolerance.rtol must be a number >= 0, got '1e-3' (YAML reads 1e-3 as text: write 1.0e-3)",
        ),
        ("R: positive", "R: posit", "question 'I': symbol 'R': domain must be one of"),
        ('feedback: "not that"', 'fedback: "not that"', "question 'I': mistakes[0]: unknown field 'fedback'"),
        ('- expr: "M"', "- expr: 3", "question 'I': mistakes[0]: 'expr' must be text, got 3"),
        ('step: "1/10"', 'step: "x"', "params.m1: 'step' must be a number"),
        ("title: a test", "titel: a test", "unknown field 'titel' (did you mean 'title'?)"),
        ("name: J", "name: I", "question 'I': duplicate name"),
    ],
)
def test_a_spec_error_names_the_field_and_its_line(tmp_path, old, new, message):
    text = SPEC.replace(old, new)
    path = tmp_path / "ex_x.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as error:
        load_spec_file(str(path))
    assert str(error.value).startswith(f"{path}:{line_of(text, new)}: {message}"), str(error.value)


@pytest.mark.parametrize(
    ("old", "new", "line", "message"),
    [
        ("shape: [2, 2]", "shape: [2, 2", 15, "YAML syntax: expected ',' or ']', but got ':' (while parsing a flow"),
        ("    kind: matrix", "\tkind: matrix", 13, "YAML syntax: found character '\\t' that cannot start any token"),
        (
            "    shape: [2, 2]\n",
            "    shape: [2, 2]\n    shape: [3, 3]\n",
            15,
            "field 'shape' is written twice (also line 14)",
        ),
    ],
)
def test_yaml_syntax_and_a_field_written_twice_name_the_line(tmp_path, old, new, line, message):
    path = tmp_path / "ex_x.yaml"
    path.write_text(SPEC.replace(old, new), encoding="utf-8")
    with pytest.raises(ValueError) as error:
        load_spec_file(str(path))
    assert str(error.value).startswith(f"{path}:{line}: {message}"), str(error.value)


def section(name: str) -> str:
    """The text of GRADING.md's section ``## name``, up to the next section."""
    text = GRADING.read_text(encoding="utf-8")
    start = text.index(f"\n## {name}\n")
    end = text.find("\n## ", start + 1)
    return text[start : end if end > 0 else None]


def shell_blocks(text: str) -> str:
    """Every fenced ``shell`` block of ``text``, in order, as one script."""
    return "\n".join(re.findall(r"^```shell\n(.*?)^```$", text, flags=re.MULTILINE | re.DOTALL))


def test_new_refuses_a_bad_id_and_an_existing_exercise(tmp_path, capsys):
    src = tmp_path / "src"
    assert main(["new", "Ex 1", "--src", str(src)]) == 1
    assert "EXERCISE_ID: expected lower-case letters, digits and _" in capsys.readouterr().err
    assert main(["new", "ex_3_1_inertia", "--src", str(src)]) == 1  # the package ships it
    assert "the package already has an exercise 'ex_3_1_inertia'" in capsys.readouterr().err
    assert main(["new", "ex_fresh", "--src", str(src)]) == 0
    before = (src / "ex_fresh.yaml").read_bytes()
    (src / "ex_fresh.ipynb").unlink()
    assert main(["new", "ex_fresh", "--src", str(src)]) == 1
    assert f"{src / 'ex_fresh.yaml'} exists already" in capsys.readouterr().err
    assert (src / "ex_fresh.yaml").read_bytes() == before and not (src / "ex_fresh.ipynb").exists()


def test_the_template_has_one_question_of_each_kind_and_every_field_commented(tmp_path):
    write_template("ex_fresh", str(tmp_path))
    text = (tmp_path / "ex_fresh.yaml").read_text(encoding="utf-8")
    spec = load_spec_file(str(tmp_path / "ex_fresh.yaml"))
    assert sorted(q.kind for q in spec.questions) == sorted(KINDS)
    assert set(spec.params) == {"m_rod", "pivot"} and "m_rod" in spec.question("I_rod").symbols
    assert yaml.safe_load(text)["params"]["pivot"] == {"choose": ["end", "quarter"]}
    keys = [line for line in text.splitlines() if re.match(r"^\s*(- )?\w+:", line)]
    assert len(keys) > 40 and [line for line in keys if "#" not in line] == []
    nb = json.loads((tmp_path / "ex_fresh.ipynb").read_text(encoding="utf-8"))
    tags = [t for c in nb["cells"] for t in c["metadata"].get("tags", [])]
    assert tags.count("solution") == 5 and tags.count("student-id") == 1


def test_grading_md_writing_an_exercise_as_written(tmp_path):
    """Run the shell commands of GRADING.md's "Writing an exercise" in an empty folder (with the
    venv as `.venv`): the source's solutions get every point, the student notebook none, and
    the Canvas file and its check list are what the section says."""
    text = section("Writing an exercise")
    script = shell_blocks(text)
    for step in (
        "dynlib-grade new",
        "dynlib-grade build",
        "dynlib-grade grade",
        "dynlib-grade report",
        "dynlib-grade export",
    ):
        assert step in script, step
    exercise = re.search(r"dynlib-grade new (\w+)", script).group(1)
    (tmp_path / ".venv").symlink_to(Path(sys.executable).parent.parent)
    public = Path(public_path(exercise))
    assert not public.exists(), f"{public} exists: the walk-through's id is taken"
    try:
        done = subprocess.run(
            ["bash", "-euo", "pipefail", "-c", script], cwd=tmp_path, capture_output=True, text=True, timeout=300
        )
        assert done.returncode == 0, done.stdout + done.stderr
        results = tmp_path / "results" / exercise
        with open(results / "gradebook.csv", encoding="utf-8") as handle:
            rows = {row["student"]: row for row in csv.DictReader(handle)}
        assert float(rows["alice"]["total"]) == float(rows["alice"]["max"]) == 8  # 1 + 2 + 2 + 1 + 2 points
        assert float(rows["blank"]["total"]) == 0
        assert rows["alice"]["status"] == rows["blank"]["status"] == "graded"
        page = (results / "report" / "index.html").read_text(encoding="utf-8")
        assert "over 2 submissions: 0 points: 1; 8 points: 1." in page  # the totals' chart: blank, alice
        canvas = (results / "canvas.csv").read_bytes().decode("utf-8")
        assert canvas == (
            f"Student,ID,SIS User ID,SIS Login ID,Section,{exercise}\r\n"
            "    Points Possible,,,,,8\r\n"
            '"Li, Ada",101,alice,ada,A,8\r\n'
        )
        check = (results / "canvas-check.csv").read_text(encoding="utf-8")
        assert "no submission,bob," in check and "not in roster,blank," in check
        assert "`bob` is listed as `no submission` and `blank` as `not in" in text
        # the error the section quotes is the one the fresh spec gives
        quoted = re.search(r"`(exercises/src/\S+\.yaml:\d+: [^`]+)`", text).group(1)
        spec = tmp_path / "exercises" / "src" / f"{exercise}.yaml"
        bad = tmp_path / "exercises" / "src" / "bad" / spec.name
        bad.parent.mkdir()
        bad.write_text(spec.read_text(encoding="utf-8").replace("tolerance:", "tolerence:", 1), encoding="utf-8")
        with pytest.raises(ValueError) as error:
            load_spec_file(str(bad))
        assert str(error.value) == quoted.replace("exercises/src/", f"{bad.parent}/")
    finally:
        public.unlink(missing_ok=True)
