"""Speed of the two-link arm (Fig 3-7): derivation, simulation, inverse dynamics, widget update.

    .venv/bin/python benchmarks/bench_twolink.py

Prints median wall times. Target: a 10 s forward simulation at the default tolerance
under 30 ms. The notebook's widget update is timed by bench_widget.py.
"""

import statistics
import time

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from scipy.integrate import solve_ivp  # noqa: E402

from dynlib import lagrange, models, numeric_models, simulate  # noqa: E402

PARAMS = {"m1": 1.0, "m2": 1.0, "d1": 1.0, "d2": 1.0, "g": 9.81}
Q0, QD0 = [1.0, 0.5], [0.0, 0.0]
TIMES = np.linspace(0.0, 10.0, 1001)


def median_ms(action, repeats=21):
    samples = []
    for _ in range(repeats):
        start = time.perf_counter()
        action()
        samples.append(time.perf_counter() - start)
    return 1e3 * statistics.median(samples)


class Counted(simulate.MatrixModel):
    """The model, counting how often the integrator asks for an acceleration."""

    def __init__(self, model):
        self.model, self.calls, self.n = model, 0, model.n
        self.mass_matrix, self.bias, self.energy = model.mass_matrix, model.bias, model.energy

    def forward_dynamics(self, q, qd, tau):
        self.calls += 1
        return self.model.forward_dynamics(q, qd, tau)


class MatrixOnly(simulate.MatrixModel):
    def __init__(self, model):
        self.n, self.mass_matrix, self.bias, self.energy = model.n, model.mass_matrix, model.bias, model.energy


def solve_ivp_run(model):
    def rate(time, state):
        return np.concatenate((state[2:], model.forward_dynamics(state[:2], state[2:], np.zeros(2))))

    solve_ivp(
        rate,
        (0.0, 10.0),
        np.array(Q0 + QD0),
        method="DOP853",
        t_eval=TIMES,
        rtol=simulate.DEFAULT_RTOL,
        atol=simulate.DEFAULT_ATOL,
    )


def main():
    start = time.perf_counter()
    form = lagrange.manipulator_form(models.two_link_arm())
    print(f"symbolic derivation (two_link_arm + manipulator_form): {time.perf_counter() - start:8.1f} s")
    start = time.perf_counter()
    arm = numeric_models.numeric_model(form, PARAMS)
    print(f"numeric_model (lambdify, once):                        {1e3 * (time.perf_counter() - start):8.1f} ms")

    def run():
        return simulate.forward_dynamics_trajectory(arm, Q0, QD0, TIMES)

    path = run()
    drift = np.max(np.abs(path.energy - path.energy[0])) / abs(path.energy[0])
    counted = Counted(arm)
    simulate.forward_dynamics_trajectory(counted, Q0, QD0, TIMES)
    print(
        f"forward_dynamics 10 s, rtol=atol={simulate.DEFAULT_RTOL:g} (median):     {median_ms(run):8.1f} ms"
        f"   ({counted.calls} accelerations, energy drift {drift:.1e})"
    )
    generic = MatrixOnly(arm)
    print(
        f"  same, model with mass_matrix + bias only:            "
        f"{median_ms(lambda: simulate.forward_dynamics_trajectory(generic, Q0, QD0, TIMES), 5):8.1f} ms"
    )
    print(f"  for comparison, solve_ivp DOP853, same tolerance:    {median_ms(lambda: solve_ivp_run(arm), 3):8.1f} ms")

    q, qd = path.q, path.qd
    qdd = np.gradient(qd, TIMES, axis=0)
    print(
        f"inverse_dynamics, {len(TIMES)} samples (vectorized):         "
        f"{median_ms(lambda: simulate.inverse_dynamics(arm, q, qd, qdd)):8.2f} ms"
    )


if __name__ == "__main__":
    main()
