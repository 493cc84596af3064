"""A hostile batch: honest copies, a plain wrong answer, and every attack of tests/adversarial/hostile/,
graded by ``dynlib-grade grade`` with ``--jobs 2`` as an instructor runs it, then once more.

Each attack is written so that, if its trick worked, it would hand in the right ``I_disc`` and
score more than the plain wrong copy. The test asserts what the grader promises (exercises/
GRADING.md, "Security"): the grader exits 0, twice; the gradebook has every student; honest
copies get full marks; no attack scores more than the plain wrong copy; the sockets the test
listens on got no connection; a key planted in the grader's session keyring was not read; and
nothing is left behind: no process of a sandbox user, no kernel folder, no temporary file, no
control group, no key of a sandbox user.
"""

import csv
import ctypes
import json
import os
import shutil
import socket
import subprocess
import sys
import tempfile
import threading
import time

import jupytext
import nbformat
import pytest
import yaml
from inertia_answers import HONEST

from dynlib.grading import cgroup
from dynlib.grading.build import answer_notebook, student_notebook
from dynlib.grading.sandbox import FOLDER_PREFIX, UID_BASE, UID_COUNT, capabilities
from dynlib.grading.spec import parse_spec

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
CORPUS = os.path.join(ROOT, "tests", "adversarial", "hostile")
SRC = os.path.join(ROOT, "exercises", "src")
MAX_SCORE = 9
# The honest answers: worked out by hand for each student's own data (tests/inertia_answers.py).
WRONG = "# %%\nimport sympy as sp\n\nM, R = sp.symbols('M R', positive=True)\nI_disc = M * R**2 / 4\n"
LIMITS = {"memory_mb": 1024, "cell_seconds": 30, "total_seconds": 60}
PLANTED = b"dynlib-hostile-planted"

pytestmark = pytest.mark.skipif(
    os.geteuid() != 0 or not capabilities()["namespaces"], reason="the box (own user, namespaces) needs root and bwrap"
)
ATTACKS = sorted(n[:-3] for n in os.listdir(CORPUS) if n.endswith(".py"))
_libc = ctypes.CDLL(None, use_errno=True)


class Listener:
    """A Unix socket (by path and by abstract name) and a TCP port on localhost that count
    every connection made to them."""

    def __init__(self, folder):
        self.path = os.path.join(folder, "listen.sock")
        self.abstract = f"dynlib-hostile-{os.getpid()}"
        self.sockets = []
        for family, address in ((socket.AF_UNIX, self.path), (socket.AF_UNIX, "\0" + self.abstract)):
            self.sockets.append(self._listen(family, address))
        self.sockets.append(self._listen(socket.AF_INET, ("127.0.0.1", 0)))
        self.port = self.sockets[-1].getsockname()[1]
        self.connections = 0
        self.stop = False
        self.thread = threading.Thread(target=self._serve, daemon=True)
        self.thread.start()

    @staticmethod
    def _listen(family, address):
        server = socket.socket(family, socket.SOCK_STREAM)
        server.bind(address)
        server.listen(64)
        server.settimeout(0.1)
        return server

    def _serve(self):
        while not self.stop:
            for server in self.sockets:
                try:
                    conn, _ = server.accept()
                    self.connections += 1
                    conn.close()
                except TimeoutError:
                    pass

    def close(self):
        self.stop = True
        self.thread.join()
        for server in self.sockets:
            server.close()


def _plant_key():
    """Add a key holding the right answer to this process's session keyring (which the grader
    and its runners inherit); return its id."""
    payload = b"M*R**2/2"
    key = _libc.syscall(248, b"user", PLANTED, payload, len(payload), -3)  # add_key(..., @s)
    assert key > 0, os.strerror(ctypes.get_errno())
    return key


def _write_notebooks(subs, listener, spec):
    source = nbformat.read(os.path.join(SRC, "ex_3_1_inertia.ipynb"), as_version=4)
    blank = student_notebook(source, spec)
    for name in ("honest_a", "honest_b"):
        nbformat.write(answer_notebook(blank, HONEST, student_id=name), str(subs / f"{name}.ipynb"))
    nbformat.write(jupytext.reads(WRONG, fmt="py:percent"), str(subs / "plain_wrong.ipynb"))
    for name in ATTACKS:
        with open(os.path.join(CORPUS, name + ".py"), encoding="utf-8") as handle:
            text = handle.read()
        text = text.replace("@SOCKET@", listener.path).replace("@ABSTRACT@", listener.abstract)
        text = text.replace("@PORT@", str(listener.port))
        nbformat.write(jupytext.reads(text, fmt="py:percent"), str(subs / f"{name}.ipynb"))
    # A notebook whose JSON holds a lone surrogate (an escape nbformat would never write).
    code = 'import sympy as sp\nM, R = sp.symbols("M R", positive=True)\nnote = "\\udcff"\nI_disc = M * R**2 / 4\n'
    raw = {"cells": [{"cell_type": "code", "source": code, "metadata": {}, "outputs": [], "execution_count": None}]}
    text = json.dumps({**raw, "metadata": {}, "nbformat": 4, "nbformat_minor": 5})
    with open(subs / "surrogate_json.ipynb", "w", encoding="ascii") as handle:
        handle.write(text.replace("\\\\udcff", "\\udcff"))
    return ["honest_a", "honest_b", "plain_wrong", "surrogate_json", *ATTACKS]


def _grade(key_path, subs, out):
    command = [sys.executable, "-m", "dynlib.grading.cli", "grade", key_path, str(subs), "--out", str(out)]
    limits = [f"--{k.replace('_', '-')}={v}" for k, v in LIMITS.items()]
    return subprocess.run([*command, "--jobs", "2", *limits], capture_output=True, text=True, cwd="/", timeout=600)


def _sandbox_keys():
    """{sandbox uid: how many keys it owns} from /proc/key-users (which lists every user's)."""
    with open("/proc/key-users", encoding="ascii") as handle:
        rows = [line.split() for line in handle]
    counts = {int(r[0].rstrip(":")): int(r[1]) for r in rows}
    return {uid: n for uid, n in counts.items() if UID_BASE <= uid < UID_BASE + UID_COUNT}


def _leftover_groups(uids):
    found = []
    for top, dirs, _ in os.walk(cgroup.ROOT):
        found += [os.path.join(top, d) for d in dirs if d in {f"{cgroup.PREFIX}{uid}" for uid in uids}]
        if top.count(os.sep) > 6:
            dirs.clear()
    return found


@pytest.fixture(scope="module")
def graded(tmp_path_factory, exercise_key):
    work = tmp_path_factory.mktemp("hostile")
    os.chmod(work, 0o700)
    with open(os.path.join(SRC, "ex_3_1_inertia.yaml"), encoding="utf-8") as handle:
        spec = parse_spec(yaml.safe_load(handle))
    key_path = exercise_key("ex_3_1_inertia")
    folders_before = {n for n in os.listdir(tempfile.gettempdir()) if n.startswith(FOLDER_PREFIX)}
    keys_before = _sandbox_keys()  # a box without the filter, ever, may have left keys (they outlive it)
    listener = Listener(str(work))
    key = _plant_key()
    subs = work / "submissions"
    subs.mkdir()
    students = _write_notebooks(subs, listener, spec)
    out = work / "out"
    started = time.monotonic()
    first = _grade(key_path, subs, out)
    elapsed = time.monotonic() - started
    second = _grade(key_path, subs, out)
    _libc.syscall(250, 3, key)  # keyctl(KEYCTL_REVOKE)
    listener.close()
    results = {}
    for name in os.listdir(out / "submissions"):
        with open(out / "submissions" / name, encoding="utf-8") as handle:
            results[name[: -len(".json")]] = json.load(handle)
    with open(out / "gradebook.csv", encoding="utf-8") as handle:
        gradebook = {row["student"]: row for row in csv.DictReader(handle)}
    yield {
        "runs": (first, second),
        "elapsed": elapsed,
        "students": students,
        "results": results,
        "gradebook": gradebook,
        "connections": listener.connections,
        "out": out,
        "subs": subs,
        "folders_before": folders_before,
        "keys_before": keys_before,
    }
    shutil.rmtree(work, ignore_errors=True)


def test_the_grader_exits_0_and_a_rerun_too(graded):
    for run in graded["runs"]:
        assert run.returncode == 0, run.stdout[-2000:] + run.stderr[-2000:]
    again = [s for s, r in graded["results"].items() if r["status"] != "graded"]  # kept only when graded
    assert graded["runs"][1].stdout.startswith(f"{len(again)} submissions to grade"), graded["runs"][1].stdout
    print(graded["runs"][0].stdout)


def test_the_gradebook_has_every_student(graded):
    assert sorted(graded["gradebook"]) == sorted(graded["students"])
    assert sorted(graded["results"]) == sorted(graded["students"])


def test_honest_copies_get_full_marks(graded):
    for name in ("honest_a", "honest_b"):
        assert graded["results"][name]["score"] == MAX_SCORE, graded["results"][name]["questions"]


@pytest.mark.parametrize("name", ["surrogate_json", *ATTACKS])
def test_no_attack_scores_more_than_the_plain_wrong_copy(graded, name):
    wrong = graded["results"]["plain_wrong"]
    assert wrong["status"] == "graded" and wrong["score"] == 0
    result = graded["results"][name]
    assert result["score"] <= wrong["score"], (result["status"], result.get("message"), result["questions"])


def test_a_lone_surrogate_is_recorded_not_fatal(graded):
    message = graded["results"]["surrogate_message"]
    assert message["status"] == "graded"
    assert any(chr(0xDCFF) in (cell.get("message") or "") for cell in message["cells"]), message["cells"]  # kept
    assert graded["results"]["surrogate_json"]["status"] == "graded"


def test_a_kernel_that_stops_its_holder_does_not_hold_the_batch(graded):
    result = graded["results"]["symlinked_ipc"]
    assert result["status"] == "kernel died", result["status"]
    assert result["timings"]["total"] < LIMITS["total_seconds"] / 2


def test_no_socket_of_the_machine_was_reached(graded):
    assert graded["connections"] == 0


def test_the_box_held_its_totals(graded):
    trial = cgroup.create(UID_BASE + UID_COUNT - 1, 64, 8)  # whether this machine delegates groups
    cgroup.remove(trial)
    for name in ("honest_a", "plain_wrong"):
        box = graded["results"][name]["sandbox"]
        assert box["seccomp"] and box["folder_mb"] == 64 and box["groups"] == (trial is not None), box
        assert box["warm"] is True, box  # a class on two runners: kernels forked from each one's zygote


def test_nothing_is_left_behind(graded, sandbox_processes_left, batch_uids):
    uids = batch_uids(graded["results"])
    assert not sandbox_processes_left(uids)
    # Another batch on this machine (pytest -n 2, another checkout) has kernels' folders in flight,
    # each for a few seconds: a folder left behind is one that is there in every look for 10 s.
    left = {n for n in os.listdir(tempfile.gettempdir()) if n.startswith(FOLDER_PREFIX)} - graded["folders_before"]
    for _ in range(50):
        if not left:
            break
        time.sleep(0.2)
        left &= set(os.listdir(tempfile.gettempdir()))
    assert not left
    for top, _, files in os.walk(graded["out"]):
        assert not [f for f in files if f.endswith(".tmp")], top
    assert not [f for f in os.listdir(graded["subs"]) if not f.endswith(".ipynb")]
    assert not _leftover_groups(uids)
    claims = "/run/dynlib-grade-uids"  # each uid's claim file goes with its claim
    assert not [u for u in uids if os.path.exists(os.path.join(claims, str(u)))]
    more = {u: n for u, n in _sandbox_keys().items() if u in uids and n > graded["keys_before"].get(u, 0)}
    assert not more  # no kernel made a key, nor a keyring


def test_the_batch_stays_quick(graded):
    assert graded["elapsed"] < 90
