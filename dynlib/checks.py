"""Argument checks shared by the physics modules, with one message style.

Every message starts with the argument's name, then says what was expected and what was
got: ``"qd: expected shape (2,) or (N, 2) for 2 joints, got (3,)"``. Each check returns the
checked value in the form the caller computes with (a float, an array, a SymPy expression).
"""

import math

import numpy as np
import sympy as sp


def finite_number(name: str, value: object) -> float:
    """``value`` as a float, which must be finite.

    >>> finite_number("l", "0.5")
    0.5
    >>> finite_number("l", "long")
    Traceback (most recent call last):
    ...
    ValueError: l: expected a finite number, got 'long'
    """
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = float("nan")
    if not np.isfinite(number):
        raise ValueError(f"{name}: expected a finite number, got {value!r}")
    return number


def positive_number(name: str, value: object) -> float:
    """``value`` as a float, which must be finite and greater than zero.

    >>> positive_number("duration", 2)
    2.0
    >>> positive_number("rtol", 0)
    Traceback (most recent call last):
    ...
    ValueError: rtol: expected a finite number > 0, got 0
    """
    if isinstance(value, (bool, np.bool_)) or np.ndim(value) != 0:
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
    try:
        number = float(value)
    except (TypeError, ValueError):
        number = float("nan")
    if not (np.isfinite(number) and number > 0):
        raise ValueError(f"{name}: expected a finite number > 0, got {value!r}")
    return number


def vector(name: str, value: object, n: int | None = None) -> np.ndarray:
    """A one-dimensional array of finite floats (of ``n`` entries when ``n`` is given).

    One number is accepted for ``n = 1``.

    >>> vector("q0", [1, 2], 2)
    array([1., 2.])
    >>> vector("q0", [1, 2], 3)
    Traceback (most recent call last):
    ...
    ValueError: q0: expected 3 values (one per coordinate), got shape (2,)
    """
    try:
        array = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a list of numbers, got {value!r}") from None
    if array.ndim == 0 and n == 1:
        array = array.reshape(1)
    if n is not None and array.shape != (n,):
        raise ValueError(f"{name}: expected {n} values (one per coordinate), got shape {array.shape}")
    if array.ndim != 1:
        raise ValueError(f"{name}: expected a one-dimensional list of numbers, got shape {array.shape}")
    if not np.all(np.isfinite(array)):
        raise ValueError(f"{name}: expected finite values, got {array}")
    return array


def one_state(n: int, **arrays: object) -> list[list[float]]:
    """One state's arrays, each ``n`` finite numbers, as lists of floats, in plain Python: for
    calls made once per integration step, where NumPy's overhead would dominate.

    >>> one_state(2, q=[1, 2.5], qd=[0, 0])
    [[1.0, 2.5], [0.0, 0.0]]
    >>> one_state(2, q=[1, float("nan")])
    Traceback (most recent call last):
    ...
    ValueError: q: expected finite values, got [1, nan]
    """
    out = []
    for name, values in arrays.items():
        try:
            floats = [float(v) for v in values]
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected {n} numbers, got {values!r}") from None
        if len(floats) != n:
            raise ValueError(f"{name}: expected {n} values (one per coordinate), got {len(floats)}")
        if not all(map(math.isfinite, floats)):
            raise ValueError(f"{name}: expected finite values, got {list(values)}")
        out.append(floats)
    return out


def sample_times(name: str, value: object) -> np.ndarray:
    """Sample times: a 1-D array of at least two finite, strictly increasing values, s.

    >>> sample_times("t", [0, 0.5, 1])
    array([0. , 0.5, 1. ])
    >>> sample_times("t", [0, 1, 1])
    Traceback (most recent call last):
    ...
    ValueError: t: expected finite, strictly increasing sample times
    """
    try:
        times = np.asarray(value, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{name}: expected a 1-D array of sample times, got {value!r}") from None
    if times.ndim != 1 or times.size < 2:
        raise ValueError(f"{name}: expected a 1-D array of at least 2 sample times, got shape {times.shape}")
    if not np.all(np.isfinite(times)) or np.any(np.diff(times) <= 0):
        raise ValueError(f"{name}: expected finite, strictly increasing sample times")
    return times


def states(n: int, **arrays: object) -> tuple[list[np.ndarray], bool]:
    """Joint-space states: each array ``(n,)`` or ``(N, n)``, all of one shape, finite.

    Returns the arrays as ``(N, n)`` and whether one state ``(n,)`` was given, so that the
    caller can return results of the shape it was given.

    >>> (q, qd), one = states(2, q=[0.0, 1.0], qd=[0.0, 0.0])
    >>> q.shape, one
    ((1, 2), True)
    >>> states(2, q=[0.0, 1.0], qd=[0.0])
    Traceback (most recent call last):
    ...
    ValueError: qd: expected shape (2,) or (N, 2) for 2 joints, got (1,)
    """
    out, shape = [], None
    for name, value in arrays.items():
        try:
            a = np.asarray(value, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"{name}: expected numbers, got {value!r}") from None
        if a.ndim not in (1, 2) or a.shape[-1] != n:
            raise ValueError(f"{name}: expected shape ({n},) or (N, {n}) for {n} joints, got {a.shape}")
        if shape is not None and a.shape != shape:
            raise ValueError(f"{name}: expected the shape {shape} of {next(iter(arrays))}, got {a.shape}")
        if not np.all(np.isfinite(a)):
            raise ValueError(f"{name}: expected finite values")
        shape = a.shape
        out.append(np.atleast_2d(a))
    return out, len(shape) == 1


def real_scalar(name: str, value: object) -> sp.Expr:
    """``value`` as a real SymPy expression (a number or a symbol), refusing infinities, NaN,
    complex numbers and text.

    >>> real_scalar("mass", 2)
    2
    >>> real_scalar("mass", [2])
    Traceback (most recent call last):
    ...
    ValueError: mass: expected a real scalar, got [2]
    >>> real_scalar("mass", float("nan"))
    Traceback (most recent call last):
    ...
    ValueError: mass: expected a real scalar, got nan
    """
    if isinstance(value, str):
        # sympify would evaluate the text as Python; a symbol is made with sp.Symbol.
        raise ValueError(f"{name}: expected a number or a SymPy expression, got {value!r}")
    try:
        expr = sp.sympify(value)
    except (sp.SympifyError, TypeError):
        raise ValueError(f"{name}: expected a number or a SymPy expression, got {value!r}") from None
    if not isinstance(expr, sp.Expr) or not _may_be_real(expr):
        raise ValueError(f"{name}: expected a real scalar, got {value!r}")
    return expr


def _may_be_real(expr: sp.Expr) -> bool:
    """False for an expression known not to be a finite real number: infinite, complex or NaN.

    SymPy leaves ``nan.is_real`` undecided (None), so NaN is refused explicitly, like ``oo``.
    """
    return expr.is_real is not False and not expr.has(sp.nan)


def positive_scalar(name: str, value: object) -> sp.Expr:
    """``value`` as a real SymPy expression that is not known to be zero or negative.

    A symbol with no assumptions is accepted (it may stand for a positive length); one whose
    assumptions make it non-positive is refused.

    >>> M = sp.Symbol("M", positive=True)
    >>> positive_scalar("mass", M)
    M
    >>> positive_scalar("mass", -M)
    Traceback (most recent call last):
    ...
    ValueError: mass: expected a positive value, got -M
    """
    expr = real_scalar(name, value)
    if expr.is_positive is False:
        raise ValueError(f"{name}: expected a positive value, got {expr}")
    return expr


def nonnegative_scalar(name: str, value: object) -> sp.Expr:
    """``value`` as a real SymPy expression that is not known to be negative.

    >>> nonnegative_scalar("moment_com", 0)
    0
    >>> nonnegative_scalar("moment_com", -1)
    Traceback (most recent call last):
    ...
    ValueError: moment_com: expected a non-negative value, got -1
    """
    expr = real_scalar(name, value)
    if expr.is_nonnegative is False:
        raise ValueError(f"{name}: expected a non-negative value, got {expr}")
    return expr


def real_matrix(name: str, value: object, shape: tuple[int, int]) -> sp.Matrix:
    """``value`` as a SymPy Matrix of the given shape with entries not known to be complex,
    infinite or NaN.

    >>> real_matrix("inertia", [[1, 0], [0, 1]], (2, 2))
    Matrix([
    [1, 0],
    [0, 1]])
    >>> real_matrix("inertia", [[1, 0], [0, 1]], (3, 3))
    Traceback (most recent call last):
    ...
    ValueError: inertia: expected a 3x3 matrix, got shape (2, 2)
    """
    try:
        matrix = sp.Matrix(value)
    except (sp.SympifyError, TypeError, ValueError):
        raise ValueError(f"{name}: expected a {shape[0]}x{shape[1]} matrix, got {value!r}") from None
    if matrix.shape != shape:
        raise ValueError(f"{name}: expected a {shape[0]}x{shape[1]} matrix, got shape {matrix.shape}")
    for entry in matrix:
        if not _may_be_real(entry):
            raise ValueError(f"{name}: expected real entries, got {entry}")
    return matrix


def vector3(name: str, value: object) -> sp.Matrix:
    """``value`` as a 3x1 SymPy column of real scalars (a row or a column is accepted).

    >>> vector3("offset", (1, 0, 0)).T
    Matrix([[1, 0, 0]])
    >>> vector3("offset", (1, 0))
    Traceback (most recent call last):
    ...
    ValueError: offset: expected a 3-vector, got shape (2, 1)
    """
    try:
        column = sp.Matrix(value)
    except (sp.SympifyError, TypeError, ValueError):
        raise ValueError(f"{name}: expected a 3-vector, got {value!r}") from None
    if column.shape not in ((3, 1), (1, 3)):
        raise ValueError(f"{name}: expected a 3-vector, got shape {column.shape}")
    return column.reshape(3, 1).applyfunc(lambda entry: real_scalar(name, entry))
