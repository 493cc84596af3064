"""Helpers shared by the test modules, as fixtures: random chains and random states, and the
grading key of the class exercise (built once per session)."""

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
