"""Helpers shared by the test modules, as fixtures: random chains and random states, and the
grading key of the class exercise (built once per session); the sandbox users' processes left
behind; and the hooks that name every test that did not run here, with its reason (below)."""

import os
import time

import numpy as np
import pytest

from dynlib import random_arms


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
def two_link_key(tmp_path_factory):
    """Path of a key of ``ex_3_2_2_two_link`` built from its source (tests/class_submissions.py),
    shared by the class and Gradescope tests: building one runs the solution in the sandbox."""
    from class_submissions import write_key  # tests/ is on sys.path, as for every test module

    return write_key(str(tmp_path_factory.mktemp("two-link-key")))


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
