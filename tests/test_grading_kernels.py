"""How kernels start, as an instructor chooses it: ``dynlib-grade grade --kernels exec|zygote|auto``.

By exec every kernel is a new interpreter, with a ``str`` hash seed of its own; kernels forked
from one zygote share its seed (a running interpreter cannot change it: exercises/GRADING.md,
"How kernels start"). Both halves are measured here in real boxed kernels, so that the
documentation's promise about each way fails a test the day it stops being true.
"""

import os
import subprocess
import sys

import nbformat
import pytest
from class_submissions import MAX_SCORE, SOURCE

from dynlib.grading import runner, sandbox
from dynlib.grading.build import answer_notebook
from dynlib.grading.results import load_results

BOXED = sandbox.capabilities()["namespaces"]
SEED = "seed = sympy.Symbol(str(hash('the same string in every kernel')))"


def _seeds(tmp_path, start):
    path = tmp_path / f"{start}.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("import sympy\n" + SEED)]), str(path))
    runner.use_starter(start)
    try:
        results = [runner.run({"notebook": str(path), "names": ["seed"]}) for _ in range(2)]
    finally:
        runner.close_starter()
    for result in results:
        assert result["status"] == "ok", result
        assert result["sandbox"]["warm"] is (start == "zygote"), result["sandbox"]
    return [result["payload"]["answers"]["seed"][1] for result in results]


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_kernels_started_by_exec_each_have_their_own_hash_seed(tmp_path):
    first, second = _seeds(tmp_path, "exec")
    assert first != second


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_kernels_forked_from_one_zygote_share_its_hash_seed_as_grading_md_says(tmp_path):
    first, second = _seeds(tmp_path, "zygote")
    assert first == second


def _grade(key, subs, out, *options):
    command = [sys.executable, "-m", "dynlib.grading.cli", "grade", key, str(subs), "--out", str(out), *options]
    return subprocess.run(command, cwd="/", capture_output=True, text=True, timeout=600)


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_grade_kernels_exec_starts_every_kernel_by_exec(two_link_key, tmp_path):
    """Two submissions on one runner: left to itself the batch forks them from a zygote
    (starter.choose); ``--kernels exec`` starts each by exec, and grades them the same."""
    subs = tmp_path / "submissions"
    subs.mkdir()
    source = nbformat.read(SOURCE, as_version=4)
    for student in ("s1", "s2"):
        nbformat.write(answer_notebook(source, {}, student_id=student), str(subs / f"{student}.ipynb"))
    done = _grade(two_link_key, subs, tmp_path / "out", "--jobs", "1", "--kernels", "exec")
    assert done.returncode == 0, done.stderr
    results = load_results(os.path.join(tmp_path, "out", "submissions"))
    assert len(results) == 2
    for result in results:
        assert result["score"] == MAX_SCORE, result
        assert result["sandbox"]["warm"] is False, result["sandbox"]


def test_grade_refuses_an_unknown_way_to_start_kernels_naming_the_choices(tmp_path):
    done = _grade("key.json", tmp_path, tmp_path / "out", "--kernels", "fork")
    assert done.returncode == 2
    assert "--kernels" in done.stderr and "'exec'" in done.stderr and "'zygote'" in done.stderr, done.stderr
