"""dynlib.fast (the optional `fast` extra): the compiled path held to the pure-Python reference.

The reference is :func:`dynlib.codegen.compile_chain` (the default) and, independently, the
vectorized Newton-Euler recursion and ``M qdd = tau - bias`` solved by NumPy. Skipped, saying
so, only when Numba is not installed.
"""

import dataclasses
import multiprocessing
import sys

import numpy as np
import pytest

from dynlib import codegen, newton_euler, random_arms, robots, simulate
from dynlib.codegen import CompiledChain
from dynlib.description import Link, SerialChain

pytest.importorskip(
    "numba", reason="the optional `fast` extra (Numba) is not installed: pip install 'robot-dynamics-executable[fast]'"
)

from dynlib.fast import FastChain, fast_chain  # noqa: E402  (after the skip: needs Numba)

# Every chain of this module compiled once per run, whichever worker asks first (conftest).
pytestmark = pytest.mark.usefixtures("fast_cache")
RELATIVE = 1e-12


def _arms():
    return {"PUMA 560": robots.puma560(), "7 links": random_arms.random_arm(7, seed=4, prismatic=(6,))}


@pytest.fixture(scope="module")
def arms():
    """``{name: (SerialChain, FastChain)}``, compiled once for the run (seconds each): the sizes
    where the comparison means most, a real arm and seven links with a sliding joint."""
    return {name: (arm, fast_chain(arm)) for name, arm in _arms().items()}


def _relative_error(value, reference):
    """Largest difference per state, relative to that state's largest reference entry."""
    scale = np.max(np.abs(reference), axis=-1, keepdims=True)
    return float(np.max(np.abs(value - reference) / scale))


def _states(seed, n, N=200):
    return np.random.default_rng(seed).uniform(-np.pi, np.pi, size=(3, N, n))


@pytest.mark.parametrize("name", list(_arms()))
def test_torques_agree_with_the_reference(name, arms):
    arm, fast = arms[name]
    q, qd, qdd = _states(1, arm.n)
    reference = codegen.compile_chain(arm).inverse_dynamics(q, qd, qdd)
    assert _relative_error(fast.inverse_dynamics(q, qd, qdd), reference) < RELATIVE
    assert _relative_error(fast.inverse_dynamics(q, qd, qdd), newton_euler.inverse_dynamics(arm, q, qd, qdd)) < 1e-10
    assert np.array_equal(fast.inverse_dynamics(q[3], qd[3], qdd[3]), fast.inverse_dynamics(q, qd, qdd)[3])
    assert np.min(np.max(np.abs(reference), axis=-1)) > 1.0  # the comparison is not between zeros


@pytest.mark.parametrize("name", list(_arms()))
def test_accelerations_agree_with_the_reference(name, arms):
    arm, fast = arms[name]
    q, qd, tau = _states(2, arm.n, N=50)
    tau *= 20.0
    compiled = codegen.compile_chain(arm)
    ours = np.array([fast.forward_dynamics(*state) for state in zip(q, qd, tau)])
    assert _relative_error(ours, np.array([compiled.forward_dynamics(*state) for state in zip(q, qd, tau)])) < RELATIVE
    solved = np.linalg.solve(newton_euler.mass_matrix(arm, q), (tau - newton_euler.bias(arm, q, qd))[..., None])[..., 0]
    assert _relative_error(ours, solved) < 1e-10
    assert _relative_error(fast.forward_dynamics(q, qd, tau), solved) < 1e-10  # a batch: the reference way


def test_simulation_agrees_with_the_reference(arms):
    arm, fast = arms["PUMA 560"]
    start = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])
    times = np.linspace(0.0, 0.5, 11)
    reference = simulate.forward_dynamics_trajectory(codegen.compile_chain(arm), start, np.zeros(6), times, damping=0.5)
    path = simulate.forward_dynamics_trajectory(fast, start, np.zeros(6), times, damping=0.5)
    assert np.max(np.abs(path.q - reference.q)) < 1e-8
    assert np.max(np.abs(path.q[-1] - start)) > 0.1  # it moved


def test_a_perturbed_fast_path_fails_the_comparison():
    """One mass changed by one part in 1e9 is caught: the tolerance is tighter than any real error.

    What is shown is the tolerance, not the size of an arm (the fixture's arms are compared at
    it), so one link, compiled in under a second, shows it."""
    arm = random_arms.random_arm(1, seed=5)
    links = list(arm.links)
    links[0] = dataclasses.replace(links[0], mass=float(links[0].mass) * (1 + 1e-9))
    perturbed = fast_chain(SerialChain(links, gravity=tuple(arm.gravity)))
    q, qd, qdd = _states(3, arm.n)
    reference = codegen.compile_chain(arm).inverse_dynamics(q, qd, qdd)
    assert _relative_error(fast_chain(arm).inverse_dynamics(q, qd, qdd), reference) < RELATIVE
    assert _relative_error(perturbed.inverse_dynamics(q, qd, qdd), reference) > 10 * RELATIVE


def test_the_default_path_stays_pure_python(arms):
    arm, fast = arms["PUMA 560"]
    assert type(codegen.compile_chain(arm)) is CompiledChain
    assert isinstance(fast, FastChain) and fast is fast_chain(arm)
    assert fast.compile_seconds > 0


def test_the_cache_gives_the_same_machine_code(tmp_path, monkeypatch):
    """A chain compiled with ``cache=False`` and one loaded from Numba's cache give the same torques."""
    monkeypatch.setenv("DYNLIB_FAST_CACHE", str(tmp_path))
    arm = random_arms.random_arm(
        1, seed=6
    )  # the cache's round trip, not the arm, is the point: one link compiles fastest
    compiled = FastChain(arm, cache=False)
    written, loaded = FastChain(arm, cache=True), FastChain(arm, cache=True)
    assert (compiled.from_cache, written.from_cache, loaded.from_cache) == (False, False, True)
    assert len(list(tmp_path.glob("chain_*.py"))) == 1
    q, qd, qdd = _states(4, arm.n)
    expected = compiled.inverse_dynamics(q, qd, qdd)
    assert np.array_equal(loaded.inverse_dynamics(q, qd, qdd), expected)
    assert np.array_equal(loaded.forward_dynamics(q[0], qd[0], qdd[0]), compiled.forward_dynamics(q[0], qd[0], qdd[0]))
    (tmp_path / "a file").write_text("")
    monkeypatch.setenv("DYNLIB_FAST_CACHE", str(tmp_path / "a file" / "cache"))  # cannot be made
    unwritable = FastChain(arm, cache=True)
    assert not unwritable.from_cache and np.array_equal(unwritable.inverse_dynamics(q, qd, qdd), expected)


def _compile_after(barrier, results):
    """In a forked process: wait for the other, then ask for the same one-link chain at once."""
    barrier.wait()
    results.put(FastChain(random_arms.random_arm(1, seed=7), cache=True).from_cache)


def test_two_processes_asking_at_once_compile_the_chain_once(tmp_path, monkeypatch):
    """Two processes (as two test workers) asking for one chain at the same moment: one compiles,
    the other waits for its lock and loads the machine code from the cache."""
    monkeypatch.setenv("DYNLIB_FAST_CACHE", str(tmp_path))
    fork = multiprocessing.get_context("fork")  # the children inherit the imports: no second start-up
    barrier, results = fork.Barrier(2), fork.Queue()
    children = [fork.Process(target=_compile_after, args=(barrier, results)) for _ in range(2)]
    for child in children:
        child.start()
    found = sorted(results.get(timeout=300) for _ in children)
    for child in children:
        child.join(timeout=60)
    assert [child.exitcode for child in children] == [0, 0]
    assert found == [False, True]


def test_without_numba_the_error_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "numba", None)  # import numba now raises ImportError
    pendulum = SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)])
    with pytest.raises(ImportError, match=r"robot-dynamics-executable\[fast\]"):
        fast_chain(pendulum)


def test_bad_input_is_refused(arms):
    _, fast = arms["PUMA 560"]
    with pytest.raises(ValueError, match="chain: expected a SerialChain"):
        fast_chain("puma")
    with pytest.raises(ValueError, match="qd"):
        fast.inverse_dynamics(np.zeros(6), np.zeros(5), np.zeros(6))
    with pytest.raises(ValueError, match="tau"):
        fast.forward_dynamics(np.zeros(6), np.zeros(6), [np.nan] * 6)
