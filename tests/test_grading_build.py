"""The instructor build: student notebooks carry no solutions, the committed ones are up to
date with their sources, the public spec holds nothing secret, and the instructor book's
table of contents points at the sources."""

import json
import os
import sys

import nbformat
import pytest
import yaml

from dynlib.grading.build import student_notebook, student_source, write_private
from dynlib.grading.spec import parse_spec, public_path, public_spec

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path.insert(0, os.path.join(ROOT, "tools"))
from instructor_book import instructor_config, instructor_toc  # noqa: E402  (build tooling, in tools/)

SRC = os.path.join(ROOT, "exercises", "src")
IDS = sorted(n[:-5] for n in os.listdir(SRC) if n.endswith(".yaml"))


def load(exercise):
    with open(os.path.join(SRC, f"{exercise}.yaml"), encoding="utf-8") as handle:
        spec = parse_spec(yaml.safe_load(handle))
    return spec, nbformat.read(os.path.join(SRC, f"{exercise}.ipynb"), as_version=4)


def test_there_are_at_least_three_questions_per_section():
    counts = {}
    for exercise in IDS:
        spec, _ = load(exercise)
        counts[exercise] = len(spec["questions"])
    assert len(counts) >= 5 and min(counts.values()) >= 3, counts


def test_every_kind_of_answer_is_asked_somewhere():
    kinds = {q["kind"] for e in IDS for q in load(e)[0]["questions"]}
    assert kinds == {"expr", "matrix", "equation", "array", "function"}


@pytest.mark.parametrize("exercise", IDS)
def test_student_notebook_has_no_solution_and_no_outputs(exercise):
    spec, source = load(exercise)
    student = student_notebook(source, spec)
    solution_lines = set()
    for cell in source.cells:
        if "solution" in cell.metadata.get("tags", []) and cell.cell_type == "code":
            inside = False
            for line in cell.source.splitlines():
                if line.strip() in ("# BEGIN SOLUTION", "# END SOLUTION"):
                    inside = line.strip() == "# BEGIN SOLUTION"
                elif inside and line.strip() and not line.strip().startswith("#"):
                    solution_lines.add(line.strip())
    stubs = "\n".join(q.get("stub", "") for q in spec["questions"])
    solution_lines = {line for line in solution_lines if line not in stubs}
    assert solution_lines, "the source has solutions to hide"
    text = "\n".join(c.source for c in student.cells)
    for line in solution_lines:
        assert line not in text, line
    assert "BEGIN SOLUTION" not in text
    for cell in student.cells:
        if cell.cell_type == "code":
            assert cell.outputs == [] and cell.execution_count is None
    for q in spec["questions"]:
        assert f"{q['name']} = ..." in text or f"def {q['name']}(" in text


@pytest.mark.parametrize("exercise", IDS)
def test_committed_student_notebook_is_up_to_date(exercise):
    spec, source = load(exercise)
    fresh = student_notebook(source, spec)
    committed = nbformat.read(os.path.join(ROOT, "exercises", f"{exercise}.ipynb"), as_version=4)
    assert [c.source for c in committed.cells] == [c.source for c in fresh.cells], "run: make exercises"
    with open(public_path(exercise), encoding="utf-8") as handle:
        assert json.load(handle) == json.loads(json.dumps(public_spec(spec)))


@pytest.mark.parametrize("exercise", IDS)
def test_public_spec_holds_no_reference_and_no_mistake(exercise):
    spec, _ = load(exercise)
    text = json.dumps(public_spec(spec))
    assert "mistakes" not in text and "tree" not in text and "tolerance" not in text
    for q in spec["questions"]:
        for mistake in q["mistakes"]:
            assert mistake["feedback"] not in text


def test_solution_block_becomes_a_stub():
    source = "x = 1\n# BEGIN SOLUTION\nI_disc = M * R**2 / 2\n# END SOLUTION\nI_disc"
    assert student_source(source, ["I_disc"], {}) == "x = 1\n# your code here\nI_disc = ...\nI_disc"
    with pytest.raises(ValueError):
        student_source("# BEGIN SOLUTION\nx = 1", ["x"], {})


def test_key_is_private(tmp_path):
    path = tmp_path / "key" / "k.json"
    write_private(str(path), {"a": 1})
    assert os.stat(path).st_mode & 0o777 == 0o600
    assert os.stat(path.parent).st_mode & 0o777 == 0o700


def test_instructor_toc_points_at_the_sources():
    with open(os.path.join(ROOT, "_toc.yml"), encoding="utf-8") as handle:
        toc = yaml.safe_load(handle)
    text = json.dumps(instructor_toc(toc, IDS))
    for exercise in IDS:
        assert f"exercises/src/{exercise}" in text
        assert f'"exercises/{exercise}"' not in text


def test_instructor_config_keeps_local_extensions_reachable(tmp_path):
    config = {"title": "Book", "sphinx": {"local_extensions": {"ext": "book/_ext"}}}
    moved = instructor_config(config, "/repo", "/repo/exercises/_instructor")
    assert moved["sphinx"]["local_extensions"]["ext"] == "../../book/_ext"
    assert "instructor" in moved["title"] and config["title"] == "Book"
