"""An optional compiled fast path for a chain's closed form: the same equations, JIT-compiled by Numba.

:func:`fast_chain` gives a :class:`FastChain`, a :class:`dynlib.codegen.CompiledChain` whose
batched :meth:`FastChain.inverse_dynamics`, one-state :meth:`FastChain.forward_dynamics` and
integrator right-hand side (:meth:`FastChain.state_rate`, used by
:func:`dynlib.simulate.forward_dynamics_trajectory`) run as machine code. They are generated
from the very named subexpressions the pure-Python path evaluates (:func:`dynlib.codegen.closed_form`,
:func:`dynlib.codegen.closed_form_torques`, :func:`dynlib.codegen.solve_on_tape`), so the two
agree to rounding; the pure-Python :func:`dynlib.codegen.compile_chain` stays the default and
the reference, and this path is only taken when asked for by name.

Numba (the ``fast`` extra, ``pip install robot-dynamics-executable[fast]``) brings LLVM in its
wheels, so nothing is compiled at install time; each chain's functions are compiled when
:func:`fast_chain` is first called for it (15-30 s for the PUMA 560 on a busy 2-core machine) and
kept in Numba's cache (:func:`cache_directory`), which later processes load in a second. The other
methods (``mass_matrix``, ``bias``, the energies, ...) are the pure-Python ones of
:class:`dynlib.codegen.CompiledChain`. Units are SI.
"""

import contextlib
import hashlib
import importlib.util
import os
import sys
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path

import numpy as np
import sympy as sp
from sympy.printing.pycode import PythonCodePrinter

from dynlib import checks
from dynlib.codegen import CompiledChain, Tape, closed_form, closed_form_torques, solve_on_tape
from dynlib.description import Link, SerialChain  # noqa: F401  (Link: for the doctests)
from dynlib.generated import needed_steps

__all__ = ["FastChain", "cache_directory", "fast_chain", "numba_available"]


def numba_available() -> bool:
    """Whether Numba (the ``fast`` extra) is installed.

    >>> isinstance(numba_available(), bool)
    True
    """
    try:
        import numba  # noqa: F401
    except ImportError:
        return False
    return True


def _numba():
    try:
        import numba
    except ImportError as error:
        raise ImportError(
            "dynlib.fast needs Numba, the optional `fast` extra: pip install 'robot-dynamics-executable[fast]' "
            "(or use dynlib.codegen.compile_chain, the pure-Python path)"
        ) from error
    return numba


def _source(name: str, inputs: Sequence, outputs: Sequence, steps: Sequence) -> str:
    """Python source of ``name(*arrays, out)``: ``out[i] = outputs[i]`` for the input arrays' symbols.

    ``inputs`` is a list of ``(array name, symbols)``; each symbol is read from its array once,
    each step assigned to a local once, in order, as straight-line code Numba compiles whole.
    """
    names, lines = {}, []
    for array, symbols in inputs:
        for i, symbol in enumerate(symbols):
            local = sp.Symbol(f"{array}_{i}")
            names[symbol] = local
            lines.append(f"    {local} = {array}[{i}]")
    printer = PythonCodePrinter({"fully_qualified_modules": True})
    for k, (step, expr) in enumerate(steps):
        local = sp.Symbol(f"x_{k}")
        lines.append(f"    {local} = {printer.doprint(expr.xreplace(names))}")
        names[step] = local
    for i, expr in enumerate(outputs):
        lines.append(f"    out[{i}] = {printer.doprint(sp.sympify(expr).xreplace(names))}")
    arguments = ", ".join([array for array, _ in inputs] + ["out"])
    return f"def {name}({arguments}):\n" + "\n".join(lines) + "\n"


_BATCH = """
@njit("float64[:, ::1](float64[:, ::1], float64[:, ::1], float64[:, ::1])", cache={cache})
def batch(Q, QD, QDD):
    out = np.empty(Q.shape)
    for k in range(Q.shape[0]):
        torques(Q[k], QD[k], QDD[k], out[k])
    return out
"""


def _module_source(torques: str, rate: str, cache: bool) -> str:
    """One module: ``torques`` (one state), ``batch`` (rows of states) and ``rate`` (the integrator's)."""
    signatures = (
        "void(float64[::1], float64[::1], float64[::1], float64[::1])",
        "void(float64[::1], float64[::1], float64[::1])",
    )
    compiled = [f'@njit("{signature}", cache={cache})\n{body}' for signature, body in zip(signatures, (torques, rate))]
    return "\n".join(["import math", "import numpy as np", "from numba import njit", "", compiled[0]]) + "\n".join(
        [_BATCH.format(cache=cache), compiled[1]]
    )


def cache_directory() -> Path:
    """Where compiled chains are kept between processes: ``$DYNLIB_FAST_CACHE`` or ``~/.cache/dynlib/fast``.

    >>> isinstance(cache_directory(), Path)
    True
    """
    return Path(os.environ.get("DYNLIB_FAST_CACHE") or Path.home() / ".cache" / "dynlib" / "fast")


def _load(source: str, cache: bool) -> dict:
    """The module's functions, compiled now by Numba (or, with ``cache``, loaded from Numba's cache).

    Numba caches a function by its source file, so the cached module is a file named by the hash
    of its text, written once (atomically: parallel test workers may race) and never changed.
    Compiling holds a lock on the module's name, so that of several processes asking for the same
    chain at once one compiles and the others load its machine code.
    """
    _numba()
    if not cache:
        namespace: dict = {}
        exec(compile(source, "<dynlib.fast>", "exec"), namespace)  # our own generated code only
        return namespace
    directory = cache_directory()
    name = "chain_" + hashlib.sha256(source.encode()).hexdigest()[:24]
    path = directory / f"{name}.py"
    try:
        directory.mkdir(parents=True, exist_ok=True)
        if not path.exists():
            partial = directory / f".{name}.{os.getpid()}.tmp"
            partial.write_text(source)
            os.replace(partial, path)
    except OSError:  # no writable cache (a read-only home, a sandbox): compile in memory instead
        return _load(source.replace("cache=True", "cache=False"), False)
    spec = importlib.util.spec_from_file_location(f"dynlib_fast_{name}", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # Numba's cache finds the functions' globals through it
    with _locked(directory / f".{name}.lock"):
        spec.loader.exec_module(module)  # the functions' signatures are given: Numba compiles or loads here
    return vars(module)


@contextlib.contextmanager
def _locked(path: Path) -> Iterator[None]:
    """Hold an exclusive lock on ``path`` (POSIX ``flock``; where there is none, or the file
    cannot be opened, nothing is locked and at worst two processes both compile)."""
    try:
        import fcntl
    except ImportError:
        yield
        return
    try:
        handle = open(path, "a")  # noqa: SIM115  (closed below, after the lock is released)
    except OSError:
        yield
        return
    with handle:
        fcntl.flock(handle, fcntl.LOCK_EX)
        try:
            yield
        finally:
            fcntl.flock(handle, fcntl.LOCK_UN)


class FastChain(CompiledChain):
    """A :class:`dynlib.codegen.CompiledChain` whose inverse dynamics and accelerations are machine code.

    Made by :func:`fast_chain`. :meth:`inverse_dynamics` takes ``(n,)`` or ``(N, n)`` states;
    :meth:`forward_dynamics` takes one state ``(n,)`` (a batch goes the pure-Python way);
    ``compile_seconds`` is the time Numba took to compile them (or to load them from its cache:
    ``from_cache`` says which). Needs numeric parameters.

    >>> import pytest
    >>> _ = pytest.importorskip("numba")
    >>> pendulum = fast_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0)))
    >>> pendulum.inverse_dynamics([np.pi / 2], [0.0], [1.0])
    array([10.31])
    >>> pendulum.forward_dynamics([np.pi / 2], [0.0], [9.81])
    array([0.])
    """

    def __init__(self, chain: SerialChain, cache: bool = True) -> None:
        super().__init__(chain)
        start = time.perf_counter()
        n, form = chain.n, closed_form(chain)
        tau, tau_steps = closed_form_torques(chain)
        torques = _source("torques", [("q", chain.q), ("qd", chain.qd), ("qdd", chain.qdd)], list(tau), tau_steps)
        tape, applied = Tape(), sp.symbols(f"tau_1:{n + 1}")
        bias = form.velocity_terms + form.gravity_terms
        qdd = solve_on_tape(form.mass_matrix, [t - b for t, b in zip(applied, bias)], tape)
        # the state's rate (qd, qdd) in one call, as the integrator wants it
        rate = _source(
            "rate",
            [("state", (*form.q, *form.qd)), ("tau", applied)],
            [*form.qd, *qdd],
            needed_steps(form.steps + tape.steps, qdd),
        )
        functions = _load(_module_source(torques, rate, cache), cache)
        torques, rate = functions["batch"], functions["rate"]
        self.from_cache = cache and all(f.stats.cache_hits for f in (torques, rate, functions["torques"]))
        self._fast_torques, self._fast_rate = torques, rate
        self.compile_seconds = time.perf_counter() - start

    def inverse_dynamics(self, q: object, qd: object, qdd: object) -> np.ndarray:
        """``tau`` from the closed-form Newton-Euler pass, compiled, for ``(n,)`` or ``(N, n)`` states.

        >>> import pytest
        >>> _ = pytest.importorskip("numba")
        >>> arm = fast_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0)))
        >>> arm.inverse_dynamics([[np.pi / 2], [0.0]], [[0.0], [0.0]], [[1.0], [1.0]])
        array([[10.31],
               [ 0.5 ]])
        """
        (q, qd, qdd), one = checks.states(self.n, q=q, qd=qd, qdd=qdd)
        tau = self._fast_torques(*(np.ascontiguousarray(a, dtype=float) for a in (q, qd, qdd)))
        return tau[0] if one else tau

    def forward_dynamics(self, q: object, qd: object, tau: object) -> np.ndarray:
        """``qdd`` solving ``D qdd = tau - h - c``, compiled, for one state ``(n,)``; batches as the reference.

        >>> import pytest
        >>> _ = pytest.importorskip("numba")
        >>> arm = fast_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0)))
        >>> arm.forward_dynamics([0.0], [0.0], [1.0])
        array([2.])
        """
        if not (np.ndim(q) == np.ndim(qd) == np.ndim(tau) == 1):
            return super().forward_dynamics(q, qd, tau)
        (q, qd, tau), _ = checks.states(self.n, q=q, qd=qd, tau=tau)
        out = np.empty(2 * self.n)
        self._fast_rate(np.concatenate((q[0], qd[0])), np.ascontiguousarray(tau[0]), out)
        return out[self.n :]

    def state_rate(self, applied: Callable) -> Callable:
        """The integrator's right-hand side ``f(state, time) = (qd, qdd)``, one compiled call per step.

        As :meth:`dynlib.generated.GeneratedModel.state_rate`: ``applied(time, q, qd)`` gives the
        ``n`` generalized forces; arguments are not checked per call.

        >>> import pytest
        >>> _ = pytest.importorskip("numba")
        >>> arm = fast_chain(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0)))
        >>> arm.state_rate(lambda time, q, qd: [1.0])(np.array([0.0, 3.0]), 0.0)
        array([3., 2.])
        """
        n, compiled = self.n, self._fast_rate

        def rate(state, time):
            out = np.empty(2 * n)
            compiled(state, np.asarray(applied(time, state[:n], state[n:]), dtype=float), out)
            return out

        return rate


def fast_chain(chain: SerialChain, *, cache: bool = True) -> FastChain:
    """The chain's closed form compiled to machine code by Numba (the ``fast`` extra), once per chain.

    ``chain`` is a :class:`dynlib.description.SerialChain` with numeric parameters. With ``cache``
    (the default) the machine code is kept in :func:`cache_directory` and later processes load it
    instead of compiling again; ``cache=False`` always compiles (as the benchmark does, to time it).
    Raises ImportError, saying how to install Numba, without it.

    >>> import pytest
    >>> _ = pytest.importorskip("numba")
    >>> pendulum = SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> arm = fast_chain(pendulum)
    >>> arm.inverse_dynamics([0.0], [0.0], [2.0]), arm is fast_chain(pendulum)
    (array([1.]), True)
    """
    if not isinstance(chain, SerialChain):
        raise ValueError(f"chain: expected a SerialChain, got {type(chain).__name__}")
    _numba()
    return chain.remember(f"compiled, fast, cache={bool(cache)}", lambda: FastChain(chain, bool(cache)))
