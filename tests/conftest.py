"""Helpers shared by the test modules, as fixtures: random chains and random states, and the
exercises' grading keys (each built once per test run, for all pytest-xdist workers); the sandbox users' processes left
behind; and the hooks that name every test that did not run here, with its reason (below)."""

import fcntl
import hashlib
import os
import time

import numpy as np
import pytest

from dynlib import random_arms

SOURCES = os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "exercises", "src")


def _live_sandbox_processes(uids=None):
    """The pids of every process of a sandbox user id (of ``uids`` when given), zombies (dead,
    awaiting their reaper) excepted."""
    from dynlib.grading.sandbox import UID_BASE, UID_COUNT

    found = []
    for pid in os.listdir("/proc"):
        try:
            uid = os.stat(f"/proc/{pid}").st_uid
            if pid.isdigit() and UID_BASE <= uid < UID_BASE + UID_COUNT and (uids is None or uid in uids):
                with open(f"/proc/{pid}/stat", encoding="ascii", errors="replace") as handle:
                    if handle.read().rsplit(")", 1)[1].split()[0] != "Z":
                        found.append(pid)
        except (OSError, IndexError):
            continue
    return found


def _batch_uids(results):
    uids = {(r.get("sandbox") or {}).get("uid") for r in results.values()} - {None}
    assert uids, "no result records the uid its kernel ran as"
    return uids


@pytest.fixture
def batch_uids():
    """A function: the sandbox user ids a batch's kernels ran as (each result's ``sandbox.uid``,
    from {student: result}). A check for what a batch left behind looks at these only, since
    other tests' batches may be running beside it (pytest -n 2)."""
    return _batch_uids


@pytest.fixture
def sandbox_processes_left():
    """A function: the live processes of the sandbox user ids ``uids`` once killed ones have had
    3 s to be reaped."""

    def left(uids):
        for _ in range(30):
            if not _live_sandbox_processes(uids):
                break
            time.sleep(0.1)
        return _live_sandbox_processes(uids)

    return left


def _random_chain(seed, n=5, prismatic=(2,)):
    """n links: random DH rows, off-axis centres of mass, full tensors, actuator inertia, any gravity."""
    return random_arms.random_arm(n, seed=seed, prismatic=prismatic)


def _random_states(seed, n, N=8):
    """``(q, qd, qdd)``, each of shape (N, n), uniform in [-2, 2]."""
    return np.random.default_rng(seed).uniform(-2, 2, size=(3, N, n))


@pytest.fixture
def random_chain():
    """``random_chain(seed, n=5, prismatic=(2,))``: a seeded :func:`dynlib.random_arms.random_arm`."""
    return _random_chain


@pytest.fixture
def random_states():
    """``random_states(seed, n, N=8)``: seeded ``(q, qd, qdd)`` arrays of shape (N, n)."""
    return _random_states


@pytest.fixture(scope="session")
def run_folder(tmp_path_factory):
    """This test run's temporary folder, the same for all its pytest-xdist workers (a worker's own
    is ``pytest-N/popen-gwK`` in it): what one worker makes there, the others find."""
    base = tmp_path_factory.getbasetemp()
    return base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base


@pytest.fixture(scope="module")
def fast_cache(run_folder):
    """Numba's on-disk cache of ``dynlib.fast`` for this run, in :func:`run_folder`: each chain is
    compiled once per run, by whichever worker asks first (the others wait on its lock and load
    its machine code), never taken from an earlier run or the user's ``~/.cache/dynlib/fast``."""
    with pytest.MonkeyPatch.context() as patch:
        patch.setenv("DYNLIB_FAST_CACHE", str(run_folder / "dynlib-fast"))
        yield


@pytest.fixture(scope="session")
def exercise_key(run_folder):
    """A function: an exercise id of ``exercises/src/`` -> the path of its key, built once per
    test run for every fixture and pytest-xdist worker that asks (building one runs the solution
    in the sandbox once per combination of the spec's choices, as ``dynlib-grade build`` does:
    2-20 CPU s). The first to ask builds it under a file lock; the others wait and read it. Its
    folder is named for the SHA-256 of the source notebook and the spec, in the run's own
    temporary folder (a fresh one each run, so each run builds and so tests every key again)."""
    from dynlib.grading.build import build_key, write_private
    from dynlib.grading.spec import load_spec_file

    keys = run_folder / "keys"
    keys.mkdir(mode=0o700, exist_ok=True)

    def key(exercise):
        source, spec = (os.path.join(SOURCES, f"{exercise}.{ext}") for ext in ("ipynb", "yaml"))
        digest = hashlib.sha256()
        for name in (source, spec):
            with open(name, "rb") as handle:
                digest.update(handle.read())
        folder = f"{exercise}-{digest.hexdigest()[:16]}"
        path = keys / folder / f"{exercise}.key.json"
        with open(keys / f"{folder}.lock", "w", encoding="ascii") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)  # released when the file closes, by the builder's exit too
            if not path.exists():  # write_private renames into place: an existing key is whole
                write_private(str(path), build_key(load_spec_file(spec).to_dict(), source))
        return str(path)

    return key


@pytest.fixture(scope="session")
def two_link_key(exercise_key):
    """Path of the run's key of ``ex_3_2_2_two_link`` (tests/class_submissions.py), shared by
    the class, report, i18n and Gradescope tests."""
    return exercise_key("ex_3_2_2_two_link")


# --- what did not run ---------------------------------------------------------------------------
# A test that cannot run here (no root for the sandbox, no Chromium) skips with its reason; these
# hooks name each one in the run's summary, and append them to the file $DYNLIB_NOT_RUN when it is
# set, so that `make test` and `make check` can say in their last lines what they did not run.


def _skip_reason(report):
    longrepr = report.longrepr
    reason = longrepr[2] if isinstance(longrepr, tuple) else str(longrepr)
    return reason.removeprefix("Skipped: ")


def pytest_terminal_summary(terminalreporter):
    if hasattr(terminalreporter.config, "workerinput"):
        return  # a pytest-xdist worker: its controller reports the whole run
    skipped = [(report.nodeid, _skip_reason(report)) for report in terminalreporter.stats.get("skipped", [])]
    if not skipped:
        return
    terminalreporter.section(f"not run here: {len(skipped)} test(s)")
    for nodeid, reason in skipped:
        terminalreporter.line(f"{nodeid}: {reason}")
    record = os.environ.get("DYNLIB_NOT_RUN")
    if record:
        with open(record, "a", encoding="utf-8") as handle:
            handle.writelines(f"{nodeid}: {reason}\n" for nodeid, reason in skipped)
