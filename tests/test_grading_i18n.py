"""The grader speaks the student's language: check() in a Chinese notebook run by a real
kernel, dynlib-grade validate, a graded batch's feedback and Gradescope's results.json.

The catalogue ``dynlib/locale/zh_CN/LC_MESSAGES/dynlib.po`` is held complete as the book's
are (tests/test_translations.py): no untranslated, fuzzy or obsolete message, the same
``{fields}`` in a translation as in its message; and no sentence the grader shows a Chinese
student is left in English. Expected Chinese texts are the catalogue's own sentences for the
mistake each submission makes (a factor of 2, a symbol m for M), written here by hand.
"""

import json
import os
import re
import string
from pathlib import Path

import nbformat
import polib
import pytest
from class_submissions import RIGHT, student_blank

from dynlib.grading.build import answer_notebook
from dynlib.grading.cli import main
from dynlib.grading.i18n import catalogue_path, notebook_language, resolve, translate

ROOT = Path(__file__).resolve().parents[1]
EXERCISE_NOTEBOOK = ROOT / "exercises" / "ex_3_1_inertia.ipynb"
MARKER = {"dynlib": {"language": "zh_CN"}}
# Two English words in a row, outside what a student typed (names, code) and Unicode's names
ENGLISH_WORDS = re.compile(r"\b[a-z]{3,} [a-z]{3,}\b")
needs_root = pytest.mark.skipif(os.geteuid() != 0, reason="the full sandbox (own user, namespaces) needs root")


def _fields(text):
    return sorted(name for _, name, _, _ in string.Formatter().parse(text) if name is not None)


def _english_left(text):
    return ENGLISH_WORDS.findall(re.sub(r"'[^']*'|\b(?:\w+ )?(?:capital|small) letter \w+", "", text))


# -- the catalogue ------------------------------------------------------------------------------


def test_catalogue_is_complete_and_keeps_its_fields():
    po = polib.pofile(str(catalogue_path("zh_CN")))
    entries = [e for e in po if e.msgid]
    assert len(entries) > 100
    assert not po.untranslated_entries(), po.untranslated_entries()[0].msgid
    assert not po.fuzzy_entries(), po.fuzzy_entries()[0].msgid
    assert not po.obsolete_entries(), po.obsolete_entries()[0].msgid
    changed = [(e.msgid, e.msgstr) for e in entries if _fields(e.msgid) != _fields(e.msgstr)]
    assert not changed, f"translations that change their {{fields}}, first: {changed[0]}"
    copied = [e.msgid for e in entries if e.msgstr == e.msgid]
    assert not copied, f"messages 'translated' by copying the English, first: {copied[0]!r}"


def test_the_field_check_and_the_english_check_can_fail():
    assert _fields("expected {guess}") != _fields("应为 {猜测}")
    assert _english_left("你的答案 is not right")
    assert not _english_left("你的答案用了 m，应为 M")


def test_composed_sentences_are_translated_piece_by_piece():
    text = (
        "entry (1, 2): not equivalent to the expected answer; at M = 1.2, R = 0.5 your answer is 5, "
        "which differs from the expected value"
    )
    chinese = "第 (1, 2) 个元素：与正确答案不等价；在 M = 1.2, R = 0.5 处你的答案为 5，与正确值不同"
    assert translate(text, "zh_CN") == chinese
    assert translate(text, "en") == text
    assert translate("something no message says", "zh_CN") == "something no message says"


def test_language_rule():
    assert resolve(None, {"metadata": MARKER}) == "zh_CN"
    assert resolve(None, {"metadata": {}}) == "en"
    assert resolve("en", {"metadata": MARKER}) == "en"
    assert notebook_language({"metadata": {"dynlib": {"language": "klingon"}}}) is None
    with pytest.raises(ValueError, match="language: expected one of en, zh_CN"):
        resolve("klingon")


def test_a_hostile_file_has_no_marker(tmp_path):
    deep = tmp_path / "deep.ipynb"
    deep.write_text("[" * 200_000 + "]" * 200_000)
    marked = tmp_path / "marked.ipynb"
    marked.write_text(json.dumps({"metadata": MARKER, "cells": []}))
    assert notebook_language(str(deep)) is None
    assert notebook_language(str(tmp_path / "missing.ipynb")) is None
    assert notebook_language(str(marked)) == "zh_CN"


def test_every_form_check_is_translated(capsys):
    """Each kind of form problem check() reports, in Chinese, with no English sentence left."""
    import numpy as np
    import sympy as sp

    from dynlib.grading.checker import Checker

    M, R, m = sp.Symbol("M"), sp.Symbol("R"), sp.Symbol("m")
    policy = {"floats": "deny", "unevaluated": "deny"}
    public = {
        "id": "ex",
        "params": {},
        "questions": [
            {"name": "e", "kind": "expr", "symbols": {"M": "positive", "R": "positive"}, "policy": policy},
            {
                "name": "A",
                "kind": "matrix",
                "shape": [2, 2],
                "symbols": {"M": "positive"},
                "policy": {},
                "properties": ["symmetric"],
            },
            {"name": "eqs", "kind": "equation", "shape": [2], "symbols": {"M": "positive"}, "policy": {}},
            {"name": "x", "kind": "array", "shape": [3]},
            {"name": "f", "kind": "function", "args": [{"name": "q", "shape": [2]}], "shape": [2]},
        ],
    }
    check = Checker(public, language="zh_CN")
    answers = [
        ("e", m * R**2),
        ("e", sp.Symbol("\u039c") * R**2),
        ("e", sp.Symbol("Q") * sp.Symbol("Z") * sp.Symbol("Y") * sp.Symbol("X")),
        ("e", 0.5 * M * R**2),
        ("e", sp.Integral(M * sp.Symbol("r"), (sp.Symbol("r"), 0, R))),
        ("e", sp.Matrix([M])),
        ("e", ...),
        ("e", M * R**2 / 2),
        ("A", sp.Matrix([[M, 1], [0, M]])),
        ("A", sp.Matrix([[M, 0, 0]])),
        ("A", M),
        ("A", sp.eye(2) * M),
        ("eqs", [sp.Eq(M, 1)]),
        ("eqs", [sp.Eq(M, 1), sp.Eq(M, 2)]),
        ("x", np.zeros(2)),
        ("x", np.array([1.0, float("nan"), 2.0])),
        ("x", M),
        ("x", np.zeros(3)),
        ("f", 3),
        ("f", lambda q: 1 / 0),
        ("f", lambda q: q),
        ("nope", 1),
    ]
    for name, value in answers:
        check(name, value)
    printed = capsys.readouterr().out.splitlines()
    assert len(printed) >= len(answers), printed
    left = [line for line in printed if _english_left(line)]
    assert not left, f"{len(left)} lines of check() left in English, first: {left[0]!r}"
    assert "e: ✗ 含有浮点数；请写成精确数（sp.Rational(1, 2)，而不是 0.5）" in printed
    assert "A: ✗ 不对称，但它应当是对称的" in printed


# -- check() in a real kernel ---------------------------------------------------------------------


def _exercise_with(answers, marked):
    """The student notebook of ex_3_1_inertia with ``answers`` written in, as the Chinese edition
    makes it (same code cells, the marker in its metadata) when ``marked``."""
    notebook = answer_notebook(nbformat.read(str(EXERCISE_NOTEBOOK), as_version=4), answers, student_id="s1")
    if marked:
        notebook.metadata.update(MARKER)
    return notebook


def _run_in_kernel(notebook, folder):
    """Outputs of the check cells, running the notebook as Jupyter Server does (JPY_SESSION_NAME)."""
    from nbclient import NotebookClient

    path = folder / "ex_3_1_inertia.ipynb"
    nbformat.write(notebook, str(path))
    env = {k: v for k, v in os.environ.items() if k != "DYNLIB_LANGUAGE"}
    client = NotebookClient(
        notebook, timeout=120, kernel_name="python3", allow_errors=True, resources={"metadata": {"path": str(folder)}}
    )
    client.execute(env={**env, "JPY_SESSION_NAME": str(path)})
    return "".join(
        out.get("text", "")
        for cell in notebook.cells
        if cell.cell_type == "code" and cell.source.startswith("check(")
        for out in cell.get("outputs", [])
    )


WRONG_DISC = {"I_disc": "I_disc = sp.Symbol('m') * R**2 / 2"}


def test_check_speaks_chinese_in_a_chinese_notebook(tmp_path):
    printed = _run_in_kernel(_exercise_with(WRONG_DISC, marked=True), tmp_path)
    assert "I_disc: ✗ 你的答案用了 m，应为 M" in printed, printed
    assert "I_rod: ✗ 尚未作答" in printed, printed
    assert not _english_left(printed), printed


def test_check_speaks_english_in_the_english_notebook(tmp_path):
    printed = _run_in_kernel(_exercise_with(WRONG_DISC, marked=False), tmp_path)
    assert "I_disc: ✗ your answer uses m, expected M" in printed, printed
    assert "I_rod: ✗ not answered yet" in printed, printed


# -- dynlib-grade validate -----------------------------------------------------------------------


@needs_root
def test_validate_speaks_the_notebooks_language(tmp_path, capsys):
    path = tmp_path / "ex_3_1_inertia.ipynb"
    nbformat.write(_exercise_with(WRONG_DISC, marked=True), str(path))
    assert main(["validate", str(path)]) == 1
    chinese = capsys.readouterr().out
    assert "I_disc: ✗ 你的答案用了 m，应为 M" in chinese
    assert "只检查了形式：答案是否正确在笔记本评分时判定" in chinese
    assert [line for line in chinese.splitlines()[1:] if _english_left(line)] == []
    assert main(["validate", str(path), "--language", "en"]) == 1
    assert "I_disc: ✗ your answer uses m, expected M" in capsys.readouterr().out


# -- a graded batch, and Gradescope ------------------------------------------------------------


@pytest.fixture(scope="module")
def graded(tmp_path_factory, two_link_key):
    """Results of one batch: a wrong answer in a Chinese notebook, the same in an English one; and
    the English one graded, then graded again in the same results folder with --language zh_CN."""
    from dynlib.grading.batch import Batch

    work = tmp_path_factory.mktemp("i18n-batch")
    wrong = {**RIGHT, "G_arm": RIGHT["G_arm"].replace("= sp.Matrix([", "= -sp.Matrix([")}
    subs = work / "subs"
    subs.mkdir()
    chinese = answer_notebook(student_blank(), wrong, student_id="zhang")
    chinese.metadata.update(MARKER)
    nbformat.write(chinese, str(subs / "zhang.ipynb"))
    nbformat.write(answer_notebook(student_blank(), wrong, student_id="smith"), str(subs / "smith.ipynb"))
    english_only = work / "english"
    english_only.mkdir()
    nbformat.write(answer_notebook(student_blank(), wrong, student_id="smith"), str(english_only / "smith.ipynb"))
    Batch(two_link_key, str(subs), str(work / "out"), log=lambda *_: None).run()
    Batch(two_link_key, str(english_only), str(work / "out-zh"), log=lambda *_: None).run()
    # graded again with the option: the English result is not kept, since its feedback's language changed
    Batch(two_link_key, str(english_only), str(work / "out-zh"), log=lambda *_: None, language="zh_CN").run()

    def read(*parts):
        with open(work.joinpath(*parts), encoding="utf-8") as handle:
            return json.load(handle)

    return {
        "zhang": read("out", "submissions", "zhang.json"),
        "zhang-gradescope": read("out", "gradescope", "zhang.json"),
        "smith": read("out", "submissions", "smith.json"),
        "smith-zh": read("out-zh", "submissions", "smith.json"),
        "smith-zh-gradescope": read("out-zh", "gradescope", "smith.json"),
    }


def _verdict(result, name):
    return next(v for v in result["questions"] if v["question"] == name)


@needs_root
def test_a_chinese_notebooks_feedback_is_chinese_and_its_statuses_stay_machine_readable(graded):
    result = graded["zhang"]
    assert result["status"] == "graded" and result["language"] == "zh_CN"
    g_arm = _verdict(result, "G_arm")
    assert g_arm["status"] == "incorrect"
    assert g_arm["feedback"] == ["符号错误：你的答案是正确答案的相反数"]
    tests = graded["zhang-gradescope"]["tests"]
    assert [t["score"] for t in tests] == [3, 0, 4]
    assert tests[1]["output"] == "符号错误：你的答案是正确答案的相反数"
    assert tests[0]["output"] == "正确"
    assert graded["zhang-gradescope"]["output"] == "状态：已评分"
    for verdict in result["questions"]:
        assert not any(_english_left(text) for text in verdict["feedback"]), verdict


@needs_root
def test_an_english_notebook_stays_english_unless_the_option_says_chinese(graded):
    assert _verdict(graded["smith"], "G_arm")["feedback"] == [
        "a sign error: your answer is the negative of the expected one"
    ]
    assert graded["smith"]["language"] == "en"
    assert _verdict(graded["smith-zh"], "G_arm")["feedback"] == ["符号错误：你的答案是正确答案的相反数"]
    assert graded["smith-zh-gradescope"]["tests"][1]["output"] == "符号错误：你的答案是正确答案的相反数"


@needs_root
def test_gradescope_results_follow_the_keys_language(tmp_path, two_link_key):
    """run_autograder's grading (gradescope.run) with the key the zip holds after --language zh_CN."""
    import zipfile

    from dynlib.grading import gradescope

    archive = tmp_path / "autograder.zip"
    assert main(["gradescope", two_link_key, "--out", str(archive), "--language", "zh_CN"]) == 0
    with zipfile.ZipFile(archive) as handle:
        key = json.loads(handle.read("key.json"))
        wheel = next(name for name in handle.namelist() if name.endswith(".whl"))
        handle.extract(wheel, tmp_path)
    assert key["language"] == "zh_CN"
    with zipfile.ZipFile(tmp_path / wheel) as built:  # the catalogue ships in the wheel
        assert "dynlib/locale/zh_CN/LC_MESSAGES/dynlib.po" in built.namelist()
    root = tmp_path / "autograder"
    (root / "submission").mkdir(parents=True)
    (root / "source").mkdir()
    (root / "source" / "key.json").write_text(json.dumps(key), encoding="utf-8")
    wrong = {**RIGHT, "G_arm": RIGHT["G_arm"].replace("= sp.Matrix([", "= -sp.Matrix([")}
    nbformat.write(answer_notebook(student_blank(), wrong, student_id="s7"), str(root / "submission" / "mine.ipynb"))
    (root / "submission_metadata.json").write_text(json.dumps({"users": [{"sid": "s7"}]}))
    data = gradescope.run(str(root), str(root / "source" / "key.json"))
    with open(root / "results" / "results.json", encoding="utf-8") as handle:
        assert json.load(handle) == data
    assert [t["score"] for t in data["tests"]] == [3, 0, 4]
    assert data["tests"][1]["output"] == "符号错误：你的答案是正确答案的相反数"
