"""Tests of dynlib.draw: the figures show the geometry they claim to show."""

import io

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from dynlib import draw, inertia  # noqa: E402


def lines(fig, gid):
    return [line for line in fig.axes[0].lines if line.get_gid() == gid]


def segment(line):
    xs, ys, zs = line.get_data_3d()
    return np.array([xs[0], ys[0], zs[0]]), np.array([xs[-1], ys[-1], zs[-1]])


def test_box_has_four_edges_of_each_side_length():
    fig = draw.box_figure(0.3, 0.5, 0.2)
    lengths = sorted(round(float(np.linalg.norm(b - a)), 9) for a, b in map(segment, lines(fig, "edge")))
    assert lengths == [0.2] * 4 + [0.3] * 4 + [0.5] * 4
    plt.close(fig)


def test_frame_axes_start_at_the_origin_and_follow_the_edges():
    origin = np.array([0.15, 0.25, 0.1])
    fig = draw.box_figure(0.3, 0.5, 0.2, origin=origin)
    for k, name in enumerate("xyz"):
        (line,) = lines(fig, f"frame-{name}")
        start, end = segment(line)
        assert start == pytest.approx(origin)
        direction = (end - start) / np.linalg.norm(end - start)
        assert direction == pytest.approx(np.eye(3)[k])
    plt.close(fig)


def test_principal_axes_are_drawn_through_the_origin_along_the_given_columns():
    angle = 0.3
    axes = np.array([[np.cos(angle), -np.sin(angle), 0], [np.sin(angle), np.cos(angle), 0], [0, 0, 1]])
    fig = draw.box_figure(1, 1, 1, principal=axes)
    for k in range(3):
        (line,) = lines(fig, f"principal-{k + 1}")
        tail, tip = segment(line)
        direction = (tip - tail) / np.linalg.norm(tip - tail)
        assert direction == pytest.approx(axes[:, k])
        # The origin (0, 0, 0) lies on the segment: tail and tip point opposite ways from it.
        assert np.dot(tail, tip) < 0
    plt.close(fig)


def test_rod_axis_is_drawn_where_asked():
    fig = draw.rod_figure(2.0, axis_at=-0.4)
    (axis,) = lines(fig, "axis")
    assert list(axis.get_xdata()) == [-0.4, -0.4]
    plt.close(fig)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: draw.box_figure(0, 1, 1), "width: expected a finite number > 0, got 0"),
        (lambda: draw.box_figure(1, -1, 1), "length: expected a finite number > 0, got -1"),
        (lambda: draw.box_figure(1, 1, "tall"), "height: expected a finite number > 0, got 'tall'"),
        (lambda: draw.box_figure(1, 1, 1, origin=(0, 0)), "origin: expected 3 values"),
        (lambda: draw.box_figure(1, 1, 1, principal=np.eye(2)), "principal must be a 3x3 array"),
        (lambda: draw.disc_figure(-1), "radius: expected a finite number > 0, got -1"),
        (lambda: draw.rod_figure(0), "length: expected a finite number > 0, got 0"),
        (lambda: draw.rod_figure(1, axis_at="end"), "axis_at must be a number, got 'end'"),
    ],
)
def test_bad_arguments_raise_value_error(call, message):
    with pytest.raises(ValueError) as info:
        call()
    plt.close("all")
    assert message in str(info.value)


# --- the box explorer of section 3.1.2 ---------------------------------------------------


def gauss_box_tensor(w, l, h, origin, mass):
    # The integrand of (3.7) is quadratic in x, y, z, so a 2-point Gauss rule per axis is exact.
    nodes, weights = np.polynomial.legendre.leggauss(2)
    tensor = np.zeros((3, 3))
    for i, wx in zip(nodes, weights):
        for j, wy in zip(nodes, weights):
            for k, wz in zip(nodes, weights):
                p = (np.array([(i + 1) * w, (j + 1) * l, (k + 1) * h]) / 2) - origin
                tensor += wx * wy * wz / 8 * mass * (p @ p * np.eye(3) - np.outer(p, p))
    return tensor


@pytest.mark.parametrize("origin", [(0.0, 0.0, 0.0), (0.15, 0.25, 0.1), (-0.4, 0.9, 0.3)])
def test_box_tensor_about_matches_quadrature_and_parallel_axis(origin):
    import sympy as sp

    w, l, h, mass = 0.3, 0.5, 0.2, 2.0
    ours = inertia.box_tensor_about(w, l, h, origin, mass)
    assert ours == pytest.approx(gauss_box_tensor(w, l, h, np.array(origin), mass), abs=1e-12)
    exact = inertia.parallel_axis(
        inertia.box_inertia(mass, w, l, h), mass, [s / 2 - o for s, o in zip((w, l, h), origin)]
    )
    assert ours == pytest.approx(np.array(sp.Matrix(exact).evalf(), dtype=float), abs=1e-12)


def test_box_tensor_about_the_corner_is_example_3_2():
    w, l, h, m = 0.3, 0.5, 0.2, 2.0
    tensor = inertia.box_tensor_about(w, l, h, mass=m)
    assert tensor[0, 0] == pytest.approx(m * (l**2 + h**2) / 3)
    assert tensor[0, 1] == pytest.approx(-m * w * l / 4)
    assert tensor[1, 2] == pytest.approx(-m * l * h / 4)


SHOWN = 5.1e-5  # the figure rounds to four decimals


def shown_numbers(plot):
    """The tensor (3x3) and principal moments (3) that a BoxFramePlot's texts state."""
    tensor = np.array([[float(v) for v in row.split()] for row in plot.tensor.get_text().splitlines()])
    return tensor, np.array([float(v) for v in plot.moments.get_text().split()])


def polyline_segments(line):
    """The segments of a 3-D line broken by NaN, as (start, end) pairs."""
    points = np.column_stack(line.get_data_3d())
    pieces = [piece[~np.isnan(piece[:, 0])] for piece in np.split(points, np.flatnonzero(np.isnan(points[:, 0])))]
    return [(piece[0], piece[-1]) for piece in pieces if len(piece) > 1]


def test_box_frame_plot_draws_the_box_frame_and_principal_axes_of_its_state():
    plot = draw.BoxFramePlot()
    origin = np.array([0.1, -0.2, 0.3])
    plot.update(0.3, 0.5, 0.2, origin)
    (edges,) = lines(plot.figure, "edge")
    lengths = sorted(round(float(np.linalg.norm(b - a)), 9) for a, b in polyline_segments(edges))
    assert lengths == [0.2] * 4 + [0.3] * 4 + [0.5] * 4
    _, axes = np.linalg.eigh(gauss_box_tensor(0.3, 0.5, 0.2, origin, 1.0))
    for k, name in enumerate("xyz"):
        start, end = segment(lines(plot.figure, f"frame-{name}")[0])
        assert start == pytest.approx(origin)
        assert np.cross(end - start, np.eye(3)[k]) == pytest.approx(np.zeros(3))
        tail, tip = segment(lines(plot.figure, f"principal-{k + 1}")[0])
        # along the k-th eigenvector (either sign), through the origin of {A}
        assert abs(np.dot(tip - tail, axes[:, k])) == pytest.approx(np.linalg.norm(tip - tail))
        assert np.cross(tip - origin, tail - origin) == pytest.approx(np.zeros(3), abs=1e-12)


def test_box_frame_plot_states_the_corner_tensor_of_example_3_2():
    plot = draw.BoxFramePlot(mass=2.0)
    plot.update(0.3, 0.5, 0.2)
    tensor, moments = shown_numbers(plot)
    w, l, h, m = 0.3, 0.5, 0.2, 2.0
    assert tensor[0, 0] == pytest.approx(m * (l**2 + h**2) / 3, abs=SHOWN)
    assert tensor[0, 1] == tensor[1, 0] == pytest.approx(-m * w * l / 4, abs=SHOWN)
    assert tensor[1, 2] == pytest.approx(-m * l * h / 4, abs=SHOWN)
    assert moments == pytest.approx(np.linalg.eigvalsh(gauss_box_tensor(w, l, h, np.zeros(3), m)), abs=SHOWN)


def test_box_explorer_redraws_the_numbers_its_sliders_give_on_every_move():
    explorer = draw.box_explorer()
    sliders = explorer.controls
    assert [s.value for s in sliders.values()] == [0.3, 0.5, 0.2, 0.0, 0.0, 0.0]
    assert explorer.children[0].children == tuple(sliders.values()) and explorer.children[1] is explorer.image
    for name, value in [("W", 0.45), ("L", 0.12), ("H", 0.6), ("x0", 0.15), ("y0", -0.3), ("z0", 0.42)]:
        before = bytes(explorer.image.value)
        sliders[name].value = value
        w, l, h, *origin = (s.value for s in sliders.values())
        expected = gauss_box_tensor(w, l, h, np.array(origin), 1.0)
        tensor, moments = shown_numbers(explorer.drawn)
        assert tensor == pytest.approx(expected, abs=SHOWN), name
        assert moments == pytest.approx(np.linalg.eigvalsh(expected), abs=SHOWN), name
        assert bytes(explorer.image.value) != before, name


def test_box_explorer_picture_after_many_moves_is_a_full_drawing_of_its_state():
    """Blitting leaves nothing of earlier states behind: the picture is what a full draw gives."""
    explorer = draw.box_explorer()
    for name, value in [("W", 0.6), ("x0", -0.3), ("z0", 0.6), ("W", 0.25), ("x0", 0.1)]:
        explorer.controls[name].value = value
    canvas = explorer.drawn.figure.canvas
    canvas.draw()
    full = np.asarray(canvas.buffer_rgba())[:, :, :3]
    shown = np.asarray(Image.open(io.BytesIO(explorer.image.value)).convert("RGB"))
    assert shown.shape == full.shape
    assert np.array_equal(shown, full)


def test_box_explorer_axes_hold_every_state_its_sliders_reach():
    explorer = draw.box_explorer()
    axes = explorer.drawn.axes
    low, high = axes.get_xlim()
    assert axes.get_ylim() == axes.get_zlim() == (low, high)
    for slider in explorer.controls.values():
        for end in (slider.min, slider.max):
            slider.value = end
            for line in axes.lines:
                if line.get_gid() in ("edge", "frame-x", "frame-y", "frame-z"):
                    points = np.column_stack(line.get_data_3d())
                    assert low - 1e-9 <= np.nanmin(points) and np.nanmax(points) <= high + 1e-9, line.get_gid()


def test_box_frame_plot_bad_limits_raise_value_error():
    with pytest.raises(ValueError, match=r"limits must be \(low, high\) with high > low, got \(1, 0\)"):
        draw.BoxFramePlot(limits=(1, 0))


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: inertia.box_tensor_about(0, 1, 1), "width: expected a finite number > 0, got 0"),
        (lambda: inertia.box_tensor_about(1, 1, 1, origin=(1, 2)), "origin: expected 3 values"),
        (lambda: inertia.box_tensor_about(1, 1, 1, mass=-2), "mass: expected a finite number > 0, got -2"),
        (lambda: draw.box_explorer(mass="heavy"), "mass: expected a finite number > 0, got 'heavy'"),
        (lambda: draw.BoxFramePlot().update(0.3, 0.5, 0), "height: expected a finite number > 0, got 0"),
    ],
)
def test_box_explorer_bad_arguments_raise_value_error(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert message in str(info.value)
