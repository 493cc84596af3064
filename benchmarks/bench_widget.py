"""Kernel time of one update of the book's heaviest widgets: the box explorer (3.1.2) and
the two-link arm (chapters/3_2_3_two_link_simulation.ipynb).

    .venv/bin/python benchmarks/bench_widget.py

Box explorer: one slider move of ``draw.box_explorer()``, that is the tensor and principal
axes for the new values, the figure's lines and numbers updated in place and blitted to
PNG; checked first against the parallel-axis theorem written out here. Two-link arm: one
update is what a slider move costs: integrate 10 s of motion with the model compiled once
(masses and lengths left free, as in the notebook), move the lines of the reused
ArmMotionPlot, and render it to the PNG the widget shows; checked first for energy
conservation. Prints medians over repeated runs, with their parts, and the load average.
Goal: under 100 ms each (bench_lab_widget.py times the whole way, in the browser).
"""

import os

import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
from bench_twolink import median_ms  # noqa: E402  (a script's own folder is on sys.path)

from dynlib import draw, lagrange, models, numeric_models, plots, simulate  # noqa: E402

REPEATS = 21
TIMES = np.linspace(0.0, 10.0, 501)  # the notebook's widget_time
DEFAULTS = dict(
    m1=2.0, m2=1.0, d1=1.0, d2=0.8, theta1=np.radians(120.0), theta2=np.radians(-30.0), damping=0.0, tau1=0.0
)


def compile_arm():
    """The notebook's model: masses and lengths left free, the code generated once."""
    form = lagrange.manipulator_form(models.two_link_arm())
    return numeric_models.numeric_model(form, {"g": 9.81}, free=("m1", "m2", "d1", "d2"))


def parallel_axis_box(w, l, h, origin, mass=1.0):
    """The box's tensor about ``origin`` (corner coordinates): centroidal plus M (|c|^2 E - c c^T)."""
    c = np.array([w, l, h]) / 2 - np.asarray(origin)
    centroidal = mass / 12 * np.diag([l**2 + h**2, w**2 + h**2, w**2 + l**2])
    return centroidal + mass * (c @ c * np.eye(3) - np.outer(c, c))


def bench_box_explorer():
    explorer = draw.box_explorer()
    slider = explorer.controls["x0"]
    for x0 in (0.15, 0.37):
        slider.value = x0
        shown = np.array([row.split() for row in explorer.drawn.tensor.get_text().splitlines()], dtype=float)
        if not np.allclose(shown, parallel_axis_box(0.3, 0.5, 0.2, (x0, 0.0, 0.0)), atol=5.1e-5):
            raise SystemExit(f"box explorer: the figure shows a wrong tensor for x0 = {x0}; no time printed")
    steps = iter(range(10_000))

    def move():
        slider.value = 0.01 * (next(steps) % 2)

    def update_only():
        explorer.drawn.update(0.3, 0.5, 0.2, (0.01 * (next(steps) % 2), 0.0, 0.0))

    print(f"box explorer: update figure, median of {REPEATS}:    {median_ms(update_only, REPEATS):7.1f} ms")
    render = explorer.drawn._repr_png_
    print(f"box explorer: render PNG, median of {REPEATS}:       {median_ms(render, REPEATS):7.1f} ms")
    print(f"box explorer: one slider move, median of {REPEATS}:  {median_ms(move, REPEATS):7.1f} ms   (goal < 100 ms)")


def main():
    print(f"load average: {' '.join(f'{v:.2f}' for v in os.getloadavg())} ({os.cpu_count()} CPUs)")
    bench_box_explorer()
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
    drift = np.max(np.abs(motion.energy - motion.energy[0]))
    if drift > 1e-5 * max(1.0, abs(motion.energy[0])):
        raise SystemExit(f"two-link arm: energy drifts by {drift:.2e} J with no damping or torque; no time printed")

    def redraw_only():
        view.update(motion.t, motion.q, [p["d1"], p["d2"]])
        view._repr_png_()

    def update():
        moved = simulate_only()
        view.update(moved.t, moved.q, [p["d1"], p["d2"]])
        view._repr_png_()

    print(f"two-link: simulate 10 s (rtol=atol=1e-8), median of {REPEATS}: {median_ms(simulate_only, REPEATS):7.1f} ms")
    print(f"two-link: redraw to PNG, median of {REPEATS}:                {median_ms(redraw_only, REPEATS):7.1f} ms")
    print(
        f"two-link: one widget update, median of {REPEATS}:            {median_ms(update, REPEATS):7.1f} ms"
        "   (goal < 100 ms)"
    )


if __name__ == "__main__":
    main()
