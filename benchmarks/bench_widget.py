"""Time of one update of the two-link arm widget (chapters/3_2_3_two_link_simulation.ipynb).

    .venv/bin/python benchmarks/bench_widget.py

One update is what a slider move costs: integrate 10 s of motion with the model compiled
once (masses and lengths left free, as in the notebook), move the lines of the reused
ArmMotionPlot, and render it to the PNG the widget shows. Prints the median over repeated
runs, with its two parts. Goal: under 100 ms.
"""

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from bench_twolink import median_ms  # noqa: E402  (a script's own folder is on sys.path)

from dynlib import lagrange, models, plots, simulate  # noqa: E402

REPEATS = 21
TIMES = np.linspace(0.0, 10.0, 501)  # the notebook's widget_time
DEFAULTS = dict(
    m1=2.0, m2=1.0, d1=1.0, d2=0.8, theta1=np.radians(120.0), theta2=np.radians(-30.0), damping=0.0, tau1=0.0
)


def compile_arm():
    """The notebook's model: masses and lengths left free, the code generated once."""
    form = lagrange.manipulator_form(models.two_link_arm())
    return lagrange.numeric_model(form, {"g": 9.81}, free=("m1", "m2", "d1", "d2"))


def main():
    any_arm = compile_arm()
    p = DEFAULTS
    view = plots.ArmMotionPlot(2, reach=3.0, duration=TIMES[-1])

    def simulate_only():
        model = any_arm.with_parameters(m1=p["m1"], m2=p["m2"], d1=p["d1"], d2=p["d2"])
        return simulate.forward_dynamics_trajectory(
            model,
            [p["theta1"], p["theta2"]],
            [0.0, 0.0],
            TIMES,
            tau=[p["tau1"], 0.0],
            damping=p["damping"],
            rtol=1e-8,
            atol=1e-8,
        )

    motion = simulate_only()

    def redraw_only():
        view.update(motion.t, motion.q, [p["d1"], p["d2"]])
        view._repr_png_()

    def update():
        moved = simulate_only()
        view.update(moved.t, moved.q, [p["d1"], p["d2"]])
        view._repr_png_()

    print(f"simulate 10 s (rtol=atol=1e-8), median of {REPEATS}: {median_ms(simulate_only, REPEATS):7.1f} ms")
    print(f"redraw to PNG, median of {REPEATS}:                {median_ms(redraw_only, REPEATS):7.1f} ms")
    print(f"one widget update, median of {REPEATS}:            {median_ms(update, REPEATS):7.1f} ms   (goal < 100 ms)")


if __name__ == "__main__":
    main()
