"""dynlib.simulate: forward dynamics against closed forms, energy, inverse -> forward round trip."""

import numpy as np
import pytest
from scipy.special import ellipk

from dynlib import codegen, models, numeric_models, robots, simulate

PENDULUM = {"m": 1.5, "l": 0.8, "g": 9.81}
ARM = {"m1": 1.0, "m2": 0.6, "d1": 0.7, "d2": 0.5, "g": 9.81}


@pytest.fixture(scope="module")
def pendulum():
    return numeric_models.numeric_model(models.simple_pendulum(), PENDULUM)


@pytest.fixture(scope="module")
def arm():
    return numeric_models.numeric_model(models.two_link_arm(), ARM)


class MatrixOnly(simulate.MatrixModel):
    """A model with only M, the bias and the energy of another: no generated acceleration, no torque split."""

    def __init__(self, model):
        self.n, self.mass_matrix, self.bias, self.energy = model.n, model.mass_matrix, model.bias, model.energy


def test_damped_spring_mass_step_response_matches_closed_form():
    values = {"M1": 2.0, "k": 8.0, "c": 0.6, "g": 9.81}
    model = numeric_models.numeric_model(models.spring_mass_damper(), values)
    force = 3.0
    times = np.linspace(0.0, 10.0, 201)
    path = simulate.forward_dynamics_trajectory(model, [0.0], [0.0], times, tau=[force])
    wn = np.sqrt(8.0 / 2.0)
    zeta = 0.6 / (2 * np.sqrt(8.0 * 2.0))
    wd = wn * np.sqrt(1 - zeta**2)
    rest = (force + 2.0 * 9.81) / 8.0
    a = -rest
    b = zeta * wn * a / wd
    exact = rest + np.exp(-zeta * wn * times) * (a * np.cos(wd * times) + b * np.sin(wd * times))
    assert np.max(np.abs(path.q[:, 0] - exact)) < 1e-8


@pytest.mark.parametrize("amplitude", [0.1, 1.0, 2.5, -3.0])
def test_simulated_pendulum_period_matches_elliptic_integral(pendulum, amplitude):
    l, g = PENDULUM["l"], PENDULUM["g"]
    period = 4 * np.sqrt(l / g) * ellipk(np.sin(amplitude / 2) ** 2)
    assert simulate.simulated_period(pendulum, amplitude, 0.6 * period) == pytest.approx(period, rel=1e-7)


def test_simulated_period_of_a_hanging_spring_is_independent_of_gravity():
    # released with the spring relaxed, the mass swings about M1 g / k, not about x1 = 0
    model = numeric_models.numeric_model(models.spring_mass_damper(), {"M1": 2.0, "k": 8.0, "c": 0.0, "g": 9.81})
    period = 2 * np.pi * np.sqrt(2.0 / 8.0)
    assert simulate.simulated_period(model, 0.0, 2.0, samples=2001) == pytest.approx(period, rel=1e-7)
    pushed = simulate.simulated_period(model, 0.0, 2.0, samples=2001, tau=[5.0])
    assert pushed == pytest.approx(period, rel=1e-7)


def test_simulated_period_bad_input(pendulum, arm):
    with pytest.raises(ValueError, match="model: expected one coordinate, the model has 2"):
        simulate.simulated_period(arm, 1.0, 3.0)
    with pytest.raises(ValueError, match="damping: a damped swing has no period"):
        simulate.simulated_period(pendulum, 1.0, 3.0, damping=0.1)
    with pytest.raises(ValueError, match="duration: the velocity does not return to zero within 0.3 s"):
        simulate.simulated_period(pendulum, 1.0, 0.3)
    with pytest.raises(ValueError, match="amplitude: released at rest from 0.0, the system does not move"):
        simulate.simulated_period(pendulum, 0.0, 3.0)
    with pytest.raises(ValueError, match="duration: expected a finite number > 0"):
        simulate.simulated_period(pendulum, 1.0, -1.0)


def test_torque_split_adds_up_to_the_inverse_dynamics_and_gravity_by_hand(arm):
    q, qd, qdd = _planned(np.linspace(0, 3, 7))
    inertia, velocity, gravity = simulate.torque_split(arm, q, qd, qdd)
    assert np.allclose(inertia + velocity + gravity, simulate.inverse_dynamics(arm, q, qd, qdd), rtol=1e-12, atol=1e-12)
    m1, m2, d1, d2, g = (ARM[k] for k in ("m1", "m2", "d1", "d2", "g"))
    # the chapter's D_1, D_2 for point masses, written out by hand
    D2 = m2 * g * d2 * np.sin(q[:, 0] + q[:, 1])
    D1 = (m1 + m2) * g * d1 * np.sin(q[:, 0]) + D2
    assert np.allclose(gravity, np.column_stack([D1, D2]), rtol=1e-12, atol=1e-12)
    at_rest = simulate.torque_split(arm, q, np.zeros_like(qd), qdd)[1]
    assert np.all(at_rest == 0)
    with pytest.raises(ValueError, match=r"qd: expected the shape \(7, 2\) of q, got \(3, 2\)"):
        simulate.torque_split(arm, q, qd[:3], qdd)
    with pytest.raises(ValueError, match=r"model: expected a numeric model with n, .*gravity_terms.*got MatrixOnly"):
        simulate.torque_split(MatrixOnly(arm), q, qd, qdd)


def _relative_drift(path):
    return np.max(np.abs(path.energy - path.energy[0])) / abs(path.energy[0])


def test_pendulum_energy_conserved(pendulum):
    path = simulate.forward_dynamics_trajectory(pendulum, [2.0], [0.5], np.linspace(0, 10, 1001))
    assert abs(path.energy[0]) > 1.0
    assert _relative_drift(path) < 1e-6


def test_two_link_energy_conserved(arm):
    path = simulate.forward_dynamics_trajectory(arm, [1.2, -0.7], [0.5, 1.0], np.linspace(0, 10, 1001))
    assert abs(path.energy[0]) > 1.0
    assert _relative_drift(path) < 1e-6


def test_damping_only_removes_energy(pendulum):
    path = simulate.forward_dynamics_trajectory(pendulum, [2.0], [0.0], np.linspace(0, 10, 501), damping=0.3)
    assert np.all(np.diff(path.energy) < 1e-9)
    assert path.energy[-1] < path.energy[0] - 1.0


def test_constant_torque_holds_pendulum_at_its_equilibrium(pendulum):
    angle = 0.3
    hold = PENDULUM["m"] * PENDULUM["g"] * PENDULUM["l"] * np.sin(angle)
    path = simulate.forward_dynamics_trajectory(pendulum, [angle], [0.0], np.linspace(0, 5, 51), tau=[hold])
    assert np.max(np.abs(path.q[:, 0] - angle)) < 1e-8


def _planned(times):
    """A smooth joint trajectory and its derivatives, written by hand."""
    q = np.stack((0.5 * np.sin(1.3 * times), 0.8 * np.cos(0.7 * times)), axis=-1)
    qd = np.stack((0.65 * np.cos(1.3 * times), -0.56 * np.sin(0.7 * times)), axis=-1)
    qdd = np.stack((-0.845 * np.sin(1.3 * times), -0.392 * np.cos(0.7 * times)), axis=-1)
    return q, qd, qdd


@pytest.mark.parametrize("wrap", [False, True], ids=["closed-form", "mass-matrix-solve"])
def test_inverse_then_forward_dynamics_round_trip(arm, wrap):
    model = MatrixOnly(arm) if wrap else arm
    times = np.linspace(0.0, 5.0, 101)

    def torque(time, q, qd):
        return simulate.inverse_dynamics(model, *(x[0] for x in _planned(np.array([time]))))

    q, qd, _ = _planned(times)
    path = simulate.forward_dynamics_trajectory(model, q[0], qd[0], times, tau=torque)
    assert np.max(np.abs(path.q - q)) < 1e-7
    assert np.max(np.abs(path.qd - qd)) < 1e-7
    assert np.allclose(path.energy, arm.energy(path.q, path.qd), rtol=1e-12)


def test_inverse_dynamics_vectorized_matches_sample_by_sample(arm):
    q, qd, qdd = _planned(np.linspace(0, 3, 7))
    together = simulate.inverse_dynamics(arm, q, qd, qdd)
    one_by_one = simulate.inverse_dynamics(MatrixOnly(arm), q, qd, qdd)
    assert together.shape == (7, 2)
    assert np.allclose(together, one_by_one, rtol=1e-12)


def test_bad_inputs_name_the_argument(arm):
    times = np.linspace(0, 1, 5)
    cases = [
        (dict(q0=[np.nan, 0.0]), r"q0: expected finite values"),
        (dict(qd0=[0.0]), r"qd0: expected 2 values \(one per coordinate\), got shape \(1,\)"),
        (
            dict(q0=[0.0, 0.0, 0.0], qd0=[0.0, 0.0, 0.0]),
            r"q0: expected 2 values \(one per coordinate\), got shape \(3,\)",
        ),
        (dict(rtol=0.0), r"rtol: expected a finite number > 0, got 0.0"),
        (dict(atol=-1e-9), r"atol: expected a finite number > 0"),
        (dict(t=times[::-1]), r"t: expected finite, strictly increasing"),
        (dict(t=[0.0]), r"t: expected a 1-D array of at least 2 sample times"),
        (dict(tau=lambda t, q, qd: np.zeros(3)), r"tau: the callback must return 2 values"),
        (dict(tau=[1.0, 2.0, 3.0]), r"tau: expected 2 values"),
        (dict(damping=[np.inf, 0]), r"damping: expected finite coefficients"),
    ]
    for change, message in cases:
        args = dict(q0=[0.1, 0.2], qd0=[0.0, 0.0], t=times)
        args.update(change)
        q0, qd0, t = args.pop("q0"), args.pop("qd0"), args.pop("t")
        with pytest.raises(ValueError, match=message):
            simulate.forward_dynamics_trajectory(arm, q0, qd0, t, **args)


def test_model_without_dynamics_is_rejected():
    with pytest.raises(
        ValueError,
        match=r"model: expected a numeric model with n, bias, energy, forward_dynamics, "
        r"inverse_dynamics, mass_matrix, got object",
    ):
        simulate.forward_dynamics_trajectory(object(), [0.0], [0.0], [0.0, 1.0])


def test_inverse_dynamics_shape_mismatch(arm):
    with pytest.raises(ValueError, match=r"qd: expected the shape \(3, 2\) of q, got \(2, 2\)"):
        simulate.inverse_dynamics(arm, np.zeros((3, 2)), np.zeros((2, 2)), np.zeros((3, 2)))
    with pytest.raises(ValueError, match="qdd: expected finite values"):
        simulate.inverse_dynamics(arm, np.zeros(2), np.zeros(2), [np.nan, 0])


@pytest.mark.parametrize(
    "make",
    [
        pytest.param(lambda: numeric_models.numeric_model(models.two_link_arm(), ARM), id="two-link, symbolic qdd"),
        pytest.param(lambda: codegen.compile_chain(robots.puma560_arm()), id="PUMA arm, M and bias solved by NumPy"),
    ],
)
def test_generated_state_rate_integrates_as_the_checked_acceleration_does(make):
    """The lean right-hand side a generated model gives the integrator follows the same path."""
    model = make()
    n = model.n
    q0, qd0 = np.linspace(0.3, -0.4, n), np.linspace(-0.5, 0.8, n)
    t = np.linspace(0.0, 1.5, 31)

    def push(time, q, qd):
        return np.sin(time + np.arange(n)) - 0.2 * q

    lean = simulate.forward_dynamics_trajectory(model, q0, qd0, t, tau=push, damping=0.3, rtol=1e-10, atol=1e-10)
    checked = simulate.forward_dynamics_trajectory(
        MatrixOnly(model), q0, qd0, t, tau=push, damping=0.3, rtol=1e-10, atol=1e-10
    )
    assert np.max(np.abs(lean.q - q0)) > 0.1  # it moved
    np.testing.assert_allclose(lean.q, checked.q, atol=1e-7)
    np.testing.assert_allclose(lean.qd, checked.qd, atol=1e-7)
