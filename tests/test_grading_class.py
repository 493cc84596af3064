"""A whole class (tests/class_submissions.py: 60 submissions of ex_3_2_2_two_link) graded as an
instructor would, through the command line with --jobs 2, stopped by SIGINT midway and resumed:
every verdict as the table says, no process and no temporary folder left behind, neither after
the interrupt nor at the end; then the same folder again, which retries only what was not graded.

The class is graded once for all these tests (each kernel is a student's notebook run for real:
the batch that is stopped and resumed is the one whose verdicts are checked). The resume runs
with --jobs 1, so that one runner runs the rest of the class (over 40 kernels) kernel after
kernel, whose open files are checked.

The batch runs in a subprocess whose TMPDIR is a folder of this test's own, so every kernel
folder it makes, and every process it starts (their environment names that folder), can be
told apart from those of other grading runs on the machine.
"""

import json
import os
import re
import signal
import subprocess
import sys
import time

import pytest
from class_submissions import MAX_SCORE, write_class

pytestmark = pytest.mark.skipif(os.geteuid() != 0, reason="the full sandbox (own user, namespaces) needs root")


@pytest.fixture(scope="module")
def klass(tmp_path_factory, two_link_key):
    """The class graded: ``grade --jobs 2`` stopped by SIGINT once 12 results are written (what
    it said and left behind then is kept under ``interrupted``), then resumed with ``--jobs 1``."""
    work = tmp_path_factory.mktemp("class")
    key = two_link_key
    subs = work / "submissions"
    expected = write_class(str(subs))
    tmp = work / "tmp"
    tmp.mkdir()
    env = {**os.environ, "TMPDIR": str(tmp)}
    out = work / "out"
    interrupted = interrupt(key, subs, out, env, tmp)
    resumed = grade(key, subs, out, env, jobs=1)
    return {
        "work": work,
        "key": key,
        "subs": subs,
        "expected": expected,
        "tmp": tmp,
        "env": env,
        "interrupted": interrupted,
        "resumed": resumed,
    }


def interrupt(key, subs, out, env, tmp):
    """Start the batch, send SIGINT to its process group (what Ctrl-C in the terminal does) once
    12 results are written; return what it said and what was left once it ended."""
    batch = subprocess.Popen(
        command(key, subs, out),
        env=env,
        cwd="/",
        stdout=subprocess.PIPE,
        stderr=subprocess.PIPE,
        text=True,
        start_new_session=True,
    )
    results = out / "submissions"
    deadline = time.monotonic() + 600
    while not (results.is_dir() and len(os.listdir(results)) >= 12) and time.monotonic() < deadline:
        assert batch.poll() is None, batch.communicate()
        time.sleep(0.2)
    os.killpg(batch.pid, signal.SIGINT)
    stdout, stderr = batch.communicate(timeout=120)
    return {
        "returncode": batch.returncode,
        "stdout": stdout,
        "stderr": stderr,
        "no_leftovers": no_leftovers(tmp),
        "leftovers": leftovers(tmp),
        "tmp": os.listdir(tmp),
        "states": [n for n in os.listdir(out / ".work") if n.endswith(".state.json")],
        "partial": verdicts(out),
    }


def command(key, subs, out, jobs=2):
    return [sys.executable, "-m", "dynlib.grading.cli", "grade", key, str(subs), "--out", str(out), "--jobs", str(jobs)]


def grade(key, subs, out, env, jobs=2):
    done = subprocess.run(command(key, subs, out, jobs), env=env, cwd="/", capture_output=True, text=True, timeout=900)
    assert done.returncode == 0, done.stderr[-2000:]
    return done.stdout


def verdicts(out):
    found = {}
    for name in os.listdir(os.path.join(out, "submissions")):
        with open(os.path.join(out, "submissions", name), encoding="utf-8") as handle:
            result = json.load(handle)
        found[result["student"]] = (result["score"], result["status"])
    return found


def leftovers(tmp):
    """Processes whose command line or environment names ``tmp``, or that carry the marker."""
    found = []
    for pid in filter(str.isdigit, os.listdir("/proc")):
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as handle:
                cmdline = handle.read()
            with open(f"/proc/{pid}/environ", "rb") as handle:
                environ = handle.read()
            with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as handle:
                state = handle.read().rsplit(")", 1)[1].split()[0]
        except OSError:
            continue
        if state != "Z" and (str(tmp).encode() in cmdline + environ or b"dynlib-class-leftover" in cmdline):
            found.append((pid, cmdline[:120]))
    return found


def no_leftovers(tmp):
    for _ in range(50):  # killed processes may take a moment to go
        if not leftovers(tmp):
            return True
        time.sleep(0.1)
    return False


def test_every_verdict_is_the_expected_one(klass):
    got = verdicts(klass["work"] / "out")
    assert len(klass["expected"]) >= 60
    wrong = {s: (got.get(s), e) for s, e in klass["expected"].items() if got.get(s) != e}
    assert not wrong, wrong
    assert set(got) == set(klass["expected"])  # the checkpoint copies were not graded as students
    assert f"{len(klass['expected'])} submissions to grade" in klass["interrupted"]["stdout"]


def test_feedback_names_the_duplicates_and_the_failed_cell(klass):
    with open(klass["work"] / "out" / "submissions" / "duplicate_000.json", encoding="utf-8") as handle:
        duplicate = json.load(handle)
    assert "duplicate_000.ipynb" in duplicate["message"] and "duplicate_000/resubmit.ipynb" in duplicate["message"]
    with open(klass["work"] / "out" / "submissions" / "broken_cell_000.json", encoding="utf-8") as handle:
        broken = json.load(handle)
    feedback = " ".join(broken["questions"][0]["feedback"])
    assert "NameError" in feedback and "M_arm = undefined_name * 2" in feedback


def test_a_runner_keeps_the_same_open_files_kernel_after_kernel(klass):
    by_runner = {}
    for name in os.listdir(klass["work"] / "out" / "submissions"):
        with open(klass["work"] / "out" / "submissions" / name, encoding="utf-8") as handle:
            runner = json.load(handle).get("runner")
        if runner:
            by_runner.setdefault(runner["pid"], []).append((runner["job"], runner["open_files"]))
    longest = max(by_runner.values(), key=len)
    assert len(longest) >= 25  # the resume's one runner ran the rest of the class, kernel after kernel
    counts = [n for _, n in sorted(longest)]
    assert max(counts[1:]) - min(counts[1:]) <= 2, counts  # no descriptor leaks from kernel to kernel


def test_nothing_is_left_after_the_batch(klass):
    assert no_leftovers(klass["tmp"]), leftovers(klass["tmp"])
    assert os.listdir(klass["tmp"]) == []


def test_a_rerun_retries_only_what_was_not_graded(klass):
    out = grade(klass["key"], klass["subs"], klass["work"] / "out", klass["env"])
    not_graded = sum(1 for score, status in klass["expected"].values() if status != "graded")
    assert f"{not_graded} submissions to grade" in out and f"{not_graded} retried" in out
    assert verdicts(klass["work"] / "out") == klass["expected"]


def test_sigint_midway_then_resume_gives_the_same_verdicts(klass):
    stopped = klass["interrupted"]
    assert stopped["returncode"] == 130, stopped["stderr"][-2000:]
    assert "run the same command again to resume" in stopped["stderr"]
    assert stopped["no_leftovers"], stopped["leftovers"]
    assert stopped["tmp"] == []
    assert not stopped["states"]
    assert 12 <= len(stopped["partial"]) < len(klass["expected"])
    kept = sum(1 for _, status in stopped["partial"].values() if status == "graded")
    said = f"{len(klass['expected']) - kept} submissions to grade (1 at a time)"
    assert said in klass["resumed"] and f"{kept} kept from earlier runs" in klass["resumed"], klass["resumed"][:500]
    assert verdicts(klass["work"] / "out") == klass["expected"]
    assert no_leftovers(klass["tmp"]) and os.listdir(klass["tmp"]) == []


def test_max_score_is_the_table_total(klass):
    with open(klass["work"] / "out" / "submissions" / "honest_000.json", encoding="utf-8") as handle:
        assert json.load(handle)["max_score"] == MAX_SCORE


# -- the report of this class, in a real browser (dynlib/grading/report.py) ----------------------

MATH_RENDERED = """() => Array.from(document.querySelectorAll('math')).map(m => {
    const box = m.getBoundingClientRect();
    return {display: getComputedStyle(m).display, width: box.width, height: box.height};
})"""
PLOTS = """() => Array.from(document.querySelectorAll('img')).map(i => ({alt: i.alt, width: i.naturalWidth}))"""
ROWS = """caption => Array.from(document.querySelectorAll('table')).filter(t => t.caption.innerText.trim() === caption)
    .flatMap(t => Array.from(t.tBodies[0].rows).map(r => Array.from(r.cells).map(c => c.innerText.trim())))"""


def test_the_report_of_the_class_passes_the_browser_check(klass):
    """``dynlib-grade report`` on this class's results, opened offline in headless Chromium: axe-core
    finds no violation, every plot has a text alternative giving the counts of the table above,
    the answers are MathML that Chromium lays out itself, and the counts are the table's."""
    from collections import Counter

    from class_submissions import VARIANTS

    sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
    import browser_check

    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium')")
    out = klass["work"] / "out"
    done = subprocess.run(
        [sys.executable, "-m", "dynlib.grading.cli", "report", str(out)], cwd="/", capture_output=True, text=True
    )
    assert done.returncode == 0, done.stderr[-2000:]
    (checked,) = browser_check.check_book(out / "report", pages=["index.html"])
    assert checked.problems == []

    with browser_check.offline_context() as context:
        page = context.new_page()
        page.goto((out / "report" / "index.html").as_uri(), wait_until="load")
        lang, plots, maths = (
            page.evaluate("document.documentElement.lang"),
            page.evaluate(PLOTS),
            page.evaluate(MATH_RENDERED),
        )
        rows = {
            caption: page.evaluate(ROWS, caption)
            for caption in (
                "Total scores",
                "Authored mistakes on G_arm",
                "Other wrong forms of G_arm",
                "Other wrong forms of M_arm",
                "Submissions that could not be graded",
            )
        }
    assert lang == "en"
    assert len(plots) == 1 + 3 and all(p["width"] > 0 and p["alt"].startswith("Bar chart of ") for p in plots)
    totals = Counter(score for score, _ in klass["expected"].values())
    said = dict(re.findall(r"(\d+(?:\.\d+)?) points: (\d+)", plots[0]["alt"]))
    assert {float(p): int(c) for p, c in said.items()} == totals
    assert {float(p): int(c) for p, c in rows["Total scores"]} == totals
    assert maths and all(m["display"].endswith("math") and m["width"] > 0 and m["height"] > 0 for m in maths)
    # G_arm: the sign flipped, sin and cos swapped (the key's authored mistake, each student's own
    # variant's), the rounded-points trick. Each student has their own arm, so one wrong way of
    # answering gives one form per variant: the forms of a group count its students together.
    authored = [(r[0], int(r[2])) for r in rows["Authored mistakes on G_arm"]]
    assert authored == [
        (
            "sin and cos swapped: mind where your angle q1 is measured from (the downward vertical or the "
            "horizontal); the height of a mass is d cos(q1) below the joint in the one case, d sin(q1) above it "
            "in the other",
            VARIANTS["G_cos"]["count"],
        )
    ]

    def by_group(table):
        counts = Counter()
        for row in table:
            counts[row[2].split(", ")[0].rsplit("_", 1)[0]] += int(row[1])
        return dict(counts)

    assert by_group(rows["Other wrong forms of G_arm"]) == {
        "G_sign": VARIANTS["G_sign"]["count"],
        "rounded_points": VARIANTS["rounded_points"]["count"],
    }
    assert by_group(rows["Other wrong forms of M_arm"]) == {
        "M_no_m2": VARIANTS["M_no_m2"]["count"],
        "partial_domain": VARIANTS["partial_domain"]["count"],
    }
    failed = sorted(r[0] for r in rows["Submissions that could not be graded"])
    assert failed == sorted(s for s, (_, status) in klass["expected"].items() if status != "graded")
