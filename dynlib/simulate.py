"""Forward and inverse dynamics, numerically, for any model of ``M(q) qdd + bias(q, qd) = tau``.

The two problems the chapter opens with, named as in the Modern Robotics library:

- :func:`inverse_dynamics`: given samples of ``q, qd, qdd`` along a trajectory, the
  generalized forces ``tau`` that produce it (:func:`torque_split` gives its inertia,
  velocity and gravity terms);
- :func:`forward_dynamics`: given the state and the forces, the accelerations ``qdd``;
  :func:`forward_dynamics_trajectory`: given the forces (and an initial state), the motion,
  by integrating ``M(q) qdd = tau(t, q, qd) - b qd - bias(q, qd)``
  (:func:`simulated_period` measures the period of a swing from it).

A *model* is anything with the attributes of
:class:`dynlib.generated.NumericModelProtocol` (``n``, ``mass_matrix``, ``bias``,
``forward_dynamics``, ``inverse_dynamics``, ``energy``): the models of
:func:`dynlib.numeric_models.numeric_model`, a chain's :func:`dynlib.codegen.compile_chain`,
or a subclass of :class:`dynlib.generated.MatrixModel`. Units are SI, angles in radians.
"""

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from scipy.integrate import odeint

from dynlib import checks
from dynlib.generated import GeneratedModel, MatrixModel, NumericModelProtocol

__all__ = [
    "DEFAULT_ATOL",
    "DEFAULT_RTOL",
    "MatrixModel",
    "NumericModelProtocol",
    "TorqueSplitModel",
    "Trajectory",
    "forward_dynamics",
    "forward_dynamics_trajectory",
    "inverse_dynamics",
    "simulated_period",
    "torque_split",
]

#: Default relative and absolute tolerances of :func:`forward_dynamics_trajectory`. Tight enough
#: that the energy of an undamped pendulum or two-link arm drifts by less than 1e-6
#: (relative) over 10 s; LSODA keeps the cost low at such tolerances.
DEFAULT_RTOL = 1e-10
DEFAULT_ATOL = 1e-10


@runtime_checkable
class TorqueSplitModel(NumericModelProtocol, Protocol):
    """A numeric model that also gives ``velocity_terms(q, qd)`` (``C qd``) and ``gravity_terms(q)`` (``G``).

    >>> isinstance(object(), TorqueSplitModel)
    False
    """

    def velocity_terms(self, q: np.ndarray, qd: np.ndarray) -> np.ndarray: ...

    def gravity_terms(self, q: np.ndarray) -> np.ndarray: ...


def _model(model, protocol=NumericModelProtocol):
    if not isinstance(model, protocol):
        methods = [name for name in dir(protocol) if not name.startswith("_") and callable(getattr(protocol, name))]
        wanted = ", ".join(["n", *methods])
        raise ValueError(f"model: expected a numeric model with {wanted}, got {type(model).__name__}")
    return model


@dataclass(frozen=True)
class Trajectory:
    """Samples of a simulated motion.

    Attributes
    ----------
    t : ndarray, shape (N,)
        Sample times, s.
    q, qd : ndarray, shape (N, n)
        Coordinates and velocities at those times.
    energy : ndarray, shape (N,)
        Total energy ``K + P`` at those times; it is conserved when no forces act and
        there is no damping.

    >>> Trajectory(t=np.zeros(2), q=np.zeros((2, 1)), qd=np.zeros((2, 1)), energy=np.zeros(2)).q.shape
    (2, 1)
    """

    t: np.ndarray
    q: np.ndarray
    qd: np.ndarray
    energy: np.ndarray


def _applied_forces(tau, damping, n):
    """``tau(t, q, qd) - b qd`` as one function, with the constant cases made cheap."""
    b = None if damping is None else np.broadcast_to(np.asarray(damping, dtype=float), (n,)).copy()
    if b is not None and not np.all(np.isfinite(b)):
        raise ValueError(f"damping: expected finite coefficients, got {damping}")
    if callable(tau):
        if b is None:
            return tau
        return lambda time, q, qd: np.asarray(tau(time, q, qd), dtype=float) - b * qd
    constant = np.zeros(n) if tau is None else checks.vector("tau", tau, n)
    if b is None:
        return lambda time, q, qd: constant
    return lambda time, q, qd: constant - b * qd


def forward_dynamics_trajectory(
    model: NumericModelProtocol,
    q0: object,
    qd0: object,
    t: object,
    *,
    tau: object = None,
    damping: object = None,
    rtol: float = DEFAULT_RTOL,
    atol: float = DEFAULT_ATOL,
) -> Trajectory:
    """Simulate ``M(q) qdd + bias(q, qd) = tau(t, q, qd) - b qd`` from an initial state.

    Integrated with LSODA (``scipy.integrate.odeint``), which switches between
    non-stiff (Adams) and stiff (BDF) methods and whose per-step work is done in
    compiled code, so the cost is the model's own evaluations.

    Parameters
    ----------
    model : NumericModelProtocol
        See the module docstring; its ``forward_dynamics`` is called once per step.
    q0, qd0 : array_like, shape (n,)
        Initial coordinates and velocities at ``t[0]``.
    t : array_like, shape (N,)
        Strictly increasing sample times, s; the first is the initial time.
    tau : None, array_like (n,), or callable ``tau(t, q, qd) -> (n,)``, optional
        Applied generalized forces (joint torques); ``None`` means zero.
    damping : None, float or array_like (n,), optional
        Viscous damping coefficients ``b`` (N m s/rad or N s/m): a force ``-b qd`` is added.
    rtol, atol : float, optional
        Relative and absolute error tolerances per step, both > 0.

    Returns
    -------
    Trajectory
        ``t``, ``q``, ``qd`` and ``energy``.

    Raises
    ------
    ValueError
        Not a numeric model, initial state of the wrong size or not finite, bad sample times,
        a tolerance that is not > 0, a ``tau`` callback returning the wrong size.
    RuntimeError
        If the integrator fails (e.g. the motion blows up).

    Example: a unit mass on a unit spring (``qdd = -q``) swings as ``cos t``.

    >>> from dynlib.numeric_models import numeric_model
    >>> from dynlib.models import spring_mass_damper
    >>> spring = numeric_model(spring_mass_damper(), {"M1": 1.0, "k": 1.0, "c": 0.0, "g": 0.0})
    >>> path = forward_dynamics_trajectory(spring, [1.0], [0.0], np.linspace(0, np.pi, 3))
    >>> np.round(path.q[:, 0], 8)
    array([ 1.,  0., -1.])
    """
    model = _model(model)
    n = model.n
    q0, qd0 = checks.vector("q0", q0, n), checks.vector("qd0", qd0, n)
    times = checks.sample_times("t", t)
    rtol, atol = checks.positive_number("rtol", rtol), checks.positive_number("atol", atol)
    applied = _applied_forces(tau, damping, n)
    first = np.asarray(applied(times[0], q0, qd0), dtype=float)
    if first.shape != (n,):
        raise ValueError(f"tau: the callback must return {n} values, got shape {first.shape}")

    if isinstance(model, GeneratedModel):
        rate = model.state_rate(applied)
    else:

        def rate(state, time):
            q, qd = state[:n], state[n:]
            return np.concatenate((qd, model.forward_dynamics(q, qd, applied(time, q, qd))))

    states, info = odeint(
        rate, np.concatenate((q0, qd0)), times, rtol=rtol, atol=atol, full_output=True, mxstep=1_000_000
    )
    if info["message"] != "Integration successful.":
        raise RuntimeError(f"forward_dynamics_trajectory: the integrator failed: {info['message']}")
    q, qd = states[:, :n], states[:, n:]
    return Trajectory(t=times, q=q, qd=qd, energy=model.energy(q, qd))


def forward_dynamics(model: NumericModelProtocol, q: object, qd: object, tau: object) -> np.ndarray:
    """The accelerations ``qdd`` solving ``M(q) qdd + bias(q, qd) = tau``, for one state.

    Example: the spring of 3.2.1 with ``M1 = 1``, ``k = 4``: ``qdd = tau - k q = 1 - 2``.

    >>> from dynlib.numeric_models import numeric_model
    >>> from dynlib.models import spring_mass_damper
    >>> spring = numeric_model(spring_mass_damper(), {"M1": 1.0, "k": 4.0, "c": 0.0, "g": 0.0})
    >>> forward_dynamics(spring, [0.5], [0.0], [1.0])
    array([-1.])
    """
    model = _model(model)
    n = model.n
    return model.forward_dynamics(checks.vector("q", q, n), checks.vector("qd", qd, n), checks.vector("tau", tau, n))


def inverse_dynamics(model: NumericModelProtocol, q: object, qd: object, qdd: object) -> np.ndarray:
    """The generalized forces ``tau = M(q) qdd + bias(q, qd)`` along sampled motion.

    Parameters
    ----------
    model : NumericModelProtocol
        See the module docstring; its own ``inverse_dynamics`` is called.
    q, qd, qdd : array_like, shape (N, n) (or (n,) for one sample)
        Coordinates, velocities, accelerations.

    Returns
    -------
    ndarray, shape (N, n) (or (n,)): the generalized forces, N or N m.

    Raises
    ------
    ValueError
        If the model is not a numeric model, or the three arrays differ in shape or hold
        non-finite values.

    Example: the spring of 3.2.1 with ``M1 = 1``, ``k = 3``: ``tau = qdd + k q``.

    >>> from dynlib.numeric_models import numeric_model
    >>> from dynlib.models import spring_mass_damper
    >>> spring = numeric_model(spring_mass_damper(), {"M1": 1.0, "k": 3.0, "c": 0.0, "g": 0.0})
    >>> inverse_dynamics(spring, [[1.0], [0.0]], [[0.0], [0.0]], [[0.0], [1.0]])
    array([[3.],
           [1.]])
    """
    model = _model(model)
    (q, qd, qdd), one = checks.states(model.n, q=q, qd=qd, qdd=qdd)
    tau = model.inverse_dynamics(q, qd, qdd)
    return tau[0] if one else tau


def torque_split(model: TorqueSplitModel, q: object, qd: object, qdd: object) -> tuple[np.ndarray, ...]:
    """The inertia, velocity and gravity terms of ``tau = M(q) qdd + C(q, qd) qd + G(q)`` along sampled motion.

    They are the chapter's three kinds of coefficient at work: inertia (``D_ij``),
    centripetal and Coriolis (``D_ijk``), gravity (``D_i``); :func:`dynlib.plots.plot_torque_split`
    draws them. A model's own dissipation ``R(q, qd)``, if any, is in none of them.

    Parameters
    ----------
    model : TorqueSplitModel
        A numeric model with ``velocity_terms(q, qd)`` (``C qd``) and ``gravity_terms(q)``
        (``G``), vectorized over ``(N, n)`` arrays, as the models of
        :func:`dynlib.numeric_models.numeric_model` and :func:`dynlib.codegen.compile_chain` are.
    q, qd, qdd : array_like, shape (N, n) (or (n,) for one sample)
        Coordinates, velocities, accelerations.

    Returns
    -------
    (inertia_terms, velocity_terms, gravity_terms) : three ndarrays shaped like ``q``, N m (or N).

    Raises
    ------
    ValueError
        If the arrays differ in shape or the model lacks one of the methods.

    >>> class Damped(MatrixModel):  # M = 2, C qd = 0.5 qd, G = 3 q
    ...     n = 1
    ...     def mass_matrix(self, q): return 2.0 * np.ones(np.shape(q) + (1,))
    ...     def velocity_terms(self, q, qd): return 0.5 * np.asarray(qd)
    ...     def gravity_terms(self, q): return 3.0 * np.asarray(q)
    ...     def bias(self, q, qd): return self.velocity_terms(q, qd) + self.gravity_terms(q)
    ...     def energy(self, q, qd): return 0.0
    >>> torque_split(Damped(), [[1.0], [0.0]], [[0.0], [2.0]], [[1.0], [0.0]])
    (array([[2.],
           [0.]]), array([[0.],
           [1.]]), array([[3.],
           [0.]]))
    """
    model = _model(model, TorqueSplitModel)
    (q, qd, qdd), one = checks.states(model.n, q=q, qd=qd, qdd=qdd)
    parts = (
        np.einsum("...ij,...j->...i", model.mass_matrix(q), qdd),
        model.velocity_terms(q, qd),
        model.gravity_terms(q),
    )
    return tuple(part[0] for part in parts) if one else parts


def simulated_period(
    model: NumericModelProtocol, amplitude: float, duration: float, *, samples: int = 3001, **options: object
) -> float:
    """Period of a one-coordinate oscillator, measured from a simulated swing.

    The system is released at rest from ``q = amplitude`` and simulated for
    ``duration`` seconds with :func:`forward_dynamics_trajectory`. Released at rest, it reaches the
    other turning point, where the velocity is zero again, after half a period, for
    any conservative one-coordinate system (the motion retraces itself), so the
    period is twice the first zero of the velocity after the start. The zero is
    found by linear interpolation between samples; the velocity is nearly straight
    there (its slope, the acceleration, is largest at a turning point), so the error
    falls as the square of the sample spacing.

    Parameters
    ----------
    model : NumericModelProtocol
        A model of one coordinate (see the module docstring), e.g. the simple pendulum.
    amplitude : float
        Release coordinate (rad for an angle), away from any rest position.
    duration : float
        Time simulated, s; more than half a period.
    samples : int
        Number of evenly spaced samples over ``duration``.
    **options
        Passed on to :func:`forward_dynamics_trajectory` (``tau``, ``rtol``, ``atol``); damping
        makes the motion no longer periodic and is refused.

    Returns
    -------
    float: the period, s.

    Raises
    ------
    ValueError
        If the model has more than one coordinate, ``damping`` is given, or the
        velocity does not return to zero within ``duration`` (too short, a release at
        rest that does not move, or a motion over the top).

    Example: a unit mass on a spring of stiffness 4 (``qdd = -4 q``) has period ``pi``.

    >>> from dynlib.numeric_models import numeric_model
    >>> from dynlib.models import spring_mass_damper
    >>> spring = numeric_model(spring_mass_damper(), {"M1": 1.0, "k": 4.0, "c": 0.0, "g": 0.0})
    >>> round(simulated_period(spring, 0.1, duration=2.0) / np.pi, 8)
    1.0
    """
    if "damping" in options:
        raise ValueError("damping: a damped swing has no period; simulated_period takes no damping")
    model = _model(model)
    if model.n != 1:
        raise ValueError(f"model: expected one coordinate, the model has {model.n}")
    try:
        whole = not isinstance(samples, (bool, str)) and int(samples) == samples and samples >= 3
    except (TypeError, ValueError, OverflowError):
        whole = False
    if not whole:
        raise ValueError(f"samples: expected an integer of at least 3, got {samples!r}")
    amplitude = checks.finite_number("amplitude", amplitude)
    times = np.linspace(0.0, checks.positive_number("duration", duration), int(samples))
    speed = forward_dynamics_trajectory(model, [amplitude], [0.0], times, **options).qd[:, 0]
    sign = np.sign(speed[1])
    if sign == 0:
        raise ValueError(f"amplitude: released at rest from {amplitude}, the system does not move")
    turned = np.flatnonzero(sign * speed[1:] <= 0)
    if turned.size == 0:
        raise ValueError(
            f"duration: the velocity does not return to zero within {duration} s; simulate "
            "longer (or the motion goes over the top and has no turning point)"
        )
    i = turned[0] + 1
    half = times[i - 1] + (times[i] - times[i - 1]) * speed[i - 1] / (speed[i - 1] - speed[i])
    return float(2 * half)
