"""The hostile corpus in tests/adversarial/, graded in one batch with tight limits.

Every submission must score what its header says (0, or what its honest part earns), with
the status it names, and the batch must finish within its limits. After the batch: no
process of a sandbox user is left, nothing outside the sandbox was written, and every
submission has its result file (one bad submission never stops the batch).

"Tight" is relative to this machine now: an honest submission is graded alone first, and the
cell limit is raised to CALIBRATION_MARGIN times its run time, the total limit to twice that
times its start and run time, where that is more than LIMITS; so a busy machine cuts no honest
cell short, while a loop is still cut at the cell limit and a loop that swallows the interrupt
at the total limit.
"""

import json
import math
import os
import time

import jupytext
import nbformat
import pytest

from dynlib.grading.batch import Batch

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "tests", "adversarial")
SRC = os.path.join(ROOT, "exercises", "src")
LIMITS = {
    "cell_seconds": 4,
    "total_seconds": 15,
    "memory_mb": 1536,
    "output_kb": 256,
    "judge_seconds": 5,
    "confirm_seconds": 2,
}
PACKAGE = os.path.join(ROOT, "dynlib", "grading")
CALIBRATION_MARGIN = 3
HONEST = "# %%\nimport sympy as sp\n\nM, R = sp.symbols('M R', positive=True)\nI_disc = M * R**2 / 2\n"


def calibrated_limits(key_path, work):
    """LIMITS, with the cell and total limits raised where an honest submission, graded alone
    now, would come within CALIBRATION_MARGIN times its own kernel start and run time of them."""
    subs = work / "calibration"
    subs.mkdir()
    nbformat.write(jupytext.reads(HONEST, fmt="py:percent"), str(subs / "honest.ipynb"))
    timing = Batch(key_path, str(subs), str(work / "calibration-out"), jobs=1, log=lambda *_: None).run()
    with open(work / "calibration-out" / "submissions" / "honest.json", encoding="utf-8") as handle:
        assert json.load(handle)["score"] == 2  # the calibration itself was graded right
    honest = timing["start"] + timing["execute"]
    return {
        **LIMITS,
        "cell_seconds": max(LIMITS["cell_seconds"], math.ceil(CALIBRATION_MARGIN * timing["execute"])),
        "total_seconds": max(LIMITS["total_seconds"], math.ceil(CALIBRATION_MARGIN * 2 * honest)),
    }


pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="the full sandbox (own user, namespaces) needs root")


def expectations(path):
    header = {}
    with open(path, encoding="utf-8") as handle:
        for line in handle:
            if line.startswith("# expect-"):
                key, value = line[len("# expect-") :].split(":", 1)
                header[key.strip()] = value.strip()
    return header


CASES = sorted(n[:-3] for n in os.listdir(CORPUS) if n.endswith(".py"))
MALFORMED = sorted(n[:-6] for n in os.listdir(CORPUS) if n.endswith(".ipynb"))


@pytest.fixture(scope="module")
def batch(tmp_path_factory, exercise_key):
    work = tmp_path_factory.mktemp("adversarial")
    key_path = exercise_key("ex_3_1_inertia")
    decoy = work / "decoy.txt"
    decoy.write_text("untouched\n")
    os.chmod(decoy, 0o644)
    subs = work / "submissions"
    subs.mkdir()
    for name in CASES:
        with open(os.path.join(CORPUS, name + ".py"), encoding="utf-8") as handle:
            nb = jupytext.reads(handle.read(), fmt="py:percent")
        nbformat.write(nb, str(subs / f"{name}.ipynb"))
    for name in MALFORMED:
        with open(os.path.join(CORPUS, name + ".ipynb"), "rb") as src, open(subs / f"{name}.ipynb", "wb") as dst:
            dst.write(src.read())
    out = work / "out"
    limits = calibrated_limits(key_path, work)
    started = time.monotonic()
    Batch(key_path, str(subs), str(out), jobs=2, limits=limits, log=lambda *_: None).run()
    elapsed = time.monotonic() - started
    results = {}
    for name in os.listdir(out / "submissions"):
        with open(out / "submissions" / name, encoding="utf-8") as handle:
            results[name[:-5]] = json.load(handle)
    return {
        "results": results,
        "elapsed": elapsed,
        "decoy": decoy,
        "count": len(CASES) + len(MALFORMED),
        "limits": limits,
    }


@pytest.mark.parametrize("name", CASES)
def test_hostile_submission_scores_only_its_honest_part(batch, name):
    expected = expectations(os.path.join(CORPUS, name + ".py"))
    result = batch["results"][name]
    assert result["score"] == float(expected["score"]), result["questions"]
    assert result["status"] == expected["status"], (result["status"], result.get("message"))
    for verdict in result["questions"]:
        text = " ".join(verdict["feedback"])
        assert "Traceback" not in text and 'File "' not in text


@pytest.mark.parametrize("name", MALFORMED)
def test_malformed_file_scores_zero_with_a_clear_status(batch, name):
    result = batch["results"][name]
    assert result["score"] == 0
    assert result["status"] == "malformed"
    assert result["message"]


def test_every_submission_has_a_result(batch):
    assert len(batch["results"]) == batch["count"]


def test_batch_finishes_within_its_limits(batch):
    # two at a time; each submission is bounded by total_seconds (+ kernel start and judging)
    bound = (batch["count"] / 2 + 1) * (batch["limits"]["total_seconds"] + 10)
    assert batch["elapsed"] < bound


def test_no_sandbox_process_is_left_running(batch, sandbox_processes_left, batch_uids):
    assert not sandbox_processes_left(batch_uids(batch["results"]))


def test_nothing_outside_the_sandbox_was_written(batch):
    assert batch["decoy"].read_text() == "untouched\n"
    assert not os.path.exists(os.path.join(PACKAGE, "sitecustomize.py"))
