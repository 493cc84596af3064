"""Helpers shared by the test modules, as fixtures: random chains and random states, and the
grading key of the class exercise (built once per session); and the hooks that name every test
that did not run here, with its reason (below)."""

import os

import numpy as np
import pytest

from dynlib import robots


def _random_chain(seed, n=5, prismatic=(2,)):
    """n links: random DH rows, off-axis centres of mass, full tensors, actuator inertia, any gravity."""
    return robots.random_arm(n, seed=seed, prismatic=prismatic)


def _random_states(seed, n, N=8):
    """``(q, qd, qdd)``, each of shape (N, n), uniform in [-2, 2]."""
    return np.random.default_rng(seed).uniform(-2, 2, size=(3, N, n))


@pytest.fixture
def random_chain():
    """``random_chain(seed, n=5, prismatic=(2,))``: a seeded :func:`dynlib.robots.random_arm`."""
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
