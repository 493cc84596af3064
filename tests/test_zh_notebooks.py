"""The Chinese edition's notebooks: the English ones with their markdown translated from the
page catalogues (``book/_ext/edition_notebooks.py``), nothing else changed.

The translation must find exactly the messages Sphinx extracts from a notebook page (else a
paragraph would stay English in the notebook while the page shows it in Chinese), leave no
translated English behind, and leave code cells, outputs and cells' metadata byte for byte alone
(the notebook's metadata gains only the language marker that check() and the grader read). A
student's Chinese exercise notebook is then graded by ``dynlib-grade`` with the key built
from the English source, to the same marks as the English notebook with the same answers.
"""

import doctest
import json
import re
import subprocess
import sys
from pathlib import Path

import nbformat
import polib
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))

import chinese_search  # noqa: E402
import edition_notebooks  # noqa: E402

from dynlib.grading.build import BEGIN, END, answer_notebook  # noqa: E402
from dynlib.grading.spec import parse_spec  # noqa: E402

NOTEBOOKS = sorted(p.relative_to(ROOT).with_suffix("").as_posix() for p in ROOT.glob("[ce][hx]*/*.ipynb"))
CATALOGUE = ROOT / "locale" / "zh_CN" / "LC_MESSAGES"


def _english(page):
    return json.loads((ROOT / f"{page}.ipynb").read_text(encoding="utf-8"))


def _chinese(page):
    return json.loads(edition_notebooks.chinese_notebook(ROOT, page))


def _markdown(cell):
    return "".join(cell["source"])


def test_the_book_offers_these_notebooks():
    assert len(NOTEBOOKS) == len(list(ROOT.glob("chapters/*.ipynb"))) + len(list(ROOT.glob("exercises/*.ipynb")))


def test_the_extensions_examples_hold():
    for module in (edition_notebooks, chinese_search):
        failed, tried = doctest.testmod(module)
        assert tried > 0 and failed == 0, module.__name__


@pytest.mark.parametrize("page", NOTEBOOKS)
def test_the_notebooks_blocks_are_the_pages_messages(page):
    found = {
        message
        for cell in _english(page)["cells"]
        if cell["cell_type"] == "markdown"
        for _, _, message in edition_notebooks.messages(_markdown(cell))
    }
    catalogued = {entry.msgid for entry in polib.pofile(str(CATALOGUE / f"{page}.po")) if not entry.obsolete}
    assert found == catalogued, (sorted(found - catalogued)[:3], sorted(catalogued - found)[:3])


@pytest.mark.parametrize("page", NOTEBOOKS)
def test_the_chinese_notebook_is_the_english_one_with_its_prose_translated(page):
    english, chinese = _english(page), _chinese(page)
    nbformat.validate(nbformat.from_dict(chinese))
    marked = {**english["metadata"], "dynlib": {**english["metadata"].get("dynlib", {}), "language": "zh_CN"}}
    assert chinese["metadata"] == marked
    assert {k: v for k, v in chinese.items() if k not in ("cells", "metadata")} == {
        k: v for k, v in english.items() if k not in ("cells", "metadata")
    }
    assert len(chinese["cells"]) == len(english["cells"])
    translated = {
        entry.msgid
        for entry in polib.pofile(str(CATALOGUE / f"{page}.po")).translated_entries()
        if entry.msgstr != entry.msgid
    }
    for ours, theirs in zip(chinese["cells"], english["cells"], strict=True):
        if theirs["cell_type"] == "code":
            assert ours == theirs
            continue
        assert {k: v for k, v in ours.items() if k != "source"} == {k: v for k, v in theirs.items() if k != "source"}
        left = [m for _, _, m in edition_notebooks.messages(_markdown(ours)) if m in translated]
        assert not left, f"{page}: English left in a markdown cell: {left[0]!r}"
        # What is not prose stays: targets, displayed math, table rules.
        kept = re.compile(r"^(\(.+\)=|\$\$.*|\|[-|: ]+\|)$")
        assert [line for line in _markdown(ours).splitlines() if kept.match(line)] == [
            line for line in _markdown(theirs).splitlines() if kept.match(line)
        ]
    prose = "".join(_markdown(c) for c in chinese["cells"] if c["cell_type"] == "markdown")
    assert len(re.findall(r"[\u4e00-\u9fff]", prose)) > 100


def test_translation_can_fail():
    """The checks above see a paragraph left in English."""
    markdown = "## Summary\n\nFirst line\nsecond line.\n"
    catalogue = {"Summary": "小结", "First line second line.": "第一行第二行。"}
    assert edition_notebooks.translate_markdown(markdown, catalogue) == "## 小结\n\n第一行第二行。\n"
    assert [m for _, _, m in edition_notebooks.messages(edition_notebooks.translate_markdown(markdown, {}))] == [
        "Summary",
        "First line second line.",
    ]


EXERCISE = "ex_3_2_2_pendulum"


def _answers(source):
    """{question: the solution's code for it}, from the source's BEGIN/END SOLUTION blocks."""
    answers = {}
    for cell in source.cells:
        if cell.cell_type == "code" and BEGIN in cell.source:
            block = cell.source.split(BEGIN, 1)[1].split(END, 1)[0].strip("\n")
            (name,) = re.findall(r"^(\w+) = ", block.splitlines()[-1])
            answers[name] = block
    return answers


def test_a_chinese_exercise_notebook_is_graded_by_the_english_key(tmp_path, exercise_key):
    import yaml

    spec = parse_spec(yaml.safe_load((ROOT / "exercises" / "src" / f"{EXERCISE}.yaml").read_text(encoding="utf-8")))
    source = nbformat.read(ROOT / "exercises" / "src" / f"{EXERCISE}.ipynb", as_version=4)
    key = exercise_key(EXERCISE)
    answers = _answers(source)
    assert sorted(answers) == sorted(q["name"] for q in spec["questions"])
    english = nbformat.read(ROOT / "exercises" / f"{EXERCISE}.ipynb", as_version=4)
    chinese = nbformat.reads(edition_notebooks.chinese_notebook(ROOT, f"exercises/{EXERCISE}"), as_version=4)
    assert "单摆" in "".join(c.source for c in chinese.cells if c.cell_type == "markdown")
    submissions = tmp_path / "submissions"
    submissions.mkdir()
    for name, notebook in (("english", english), ("chinese", chinese), ("chinese_blank", chinese)):
        filled = answer_notebook(notebook, {} if name.endswith("blank") else answers, student_id=name)
        nbformat.write(filled, str(submissions / f"{name}.ipynb"))
    graded = subprocess.run(
        [
            sys.executable,
            "-m",
            "dynlib.grading.cli",
            "grade",
            str(key),
            str(submissions),
            "--out",
            str(tmp_path / "out"),
        ],
        capture_output=True,
        text=True,
    )
    assert graded.returncode == 0, graded.stdout + graded.stderr
    results = {
        p.stem: json.loads(p.read_text(encoding="utf-8")) for p in (tmp_path / "out" / "submissions").glob("*.json")
    }
    full = sum(q["points"] for q in spec["questions"])

    def marks(name):
        return {v["question"]: v["points"] for v in results[name]["questions"]}

    assert results["chinese"]["status"] == results["english"]["status"] == "graded"
    assert results["chinese"]["score"] == results["english"]["score"] == full
    assert marks("chinese") == marks("english")
    assert results["chinese_blank"]["score"] == 0
    # The edition's marker makes the feedback Chinese, the English notebook's stays English.
    assert results["chinese"]["language"] == results["chinese_blank"]["language"] == "zh_CN"
    assert results["english"]["language"] == "en"
    blank_feedback = " ".join(line for v in results["chinese_blank"]["questions"] for line in v["feedback"])
    assert re.search(r"[\u4e00-\u9fff]", blank_feedback), blank_feedback
