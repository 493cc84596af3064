"""Tests of dynlib.draw: the figures show the geometry they claim to show."""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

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
        (lambda: draw.box_figure(0, 1, 1), "width must be a positive number, got 0"),
        (lambda: draw.box_figure(1, -1, 1), "length must be a positive number, got -1"),
        (lambda: draw.box_figure(1, 1, "tall"), "height must be a positive number, got 'tall'"),
        (lambda: draw.box_figure(1, 1, 1, origin=(0, 0)), "origin must be three numbers"),
        (lambda: draw.box_figure(1, 1, 1, principal=np.eye(2)), "principal must be a 3x3 array"),
        (lambda: draw.disc_figure(-1), "radius must be a positive number, got -1"),
        (lambda: draw.rod_figure(0), "length must be a positive number, got 0"),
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

    from dynlib import inertia

    w, l, h, mass = 0.3, 0.5, 0.2, 2.0
    ours = draw.box_tensor_about(w, l, h, origin, mass)
    assert ours == pytest.approx(gauss_box_tensor(w, l, h, np.array(origin), mass), abs=1e-12)
    exact = inertia.parallel_axis(
        inertia.box_inertia(mass, w, l, h), mass, [s / 2 - o for s, o in zip((w, l, h), origin)]
    )
    assert ours == pytest.approx(np.array(sp.Matrix(exact).evalf(), dtype=float), abs=1e-12)


def test_box_tensor_about_the_corner_is_example_3_2():
    w, l, h, m = 0.3, 0.5, 0.2, 2.0
    tensor = draw.box_tensor_about(w, l, h, mass=m)
    assert tensor[0, 0] == pytest.approx(m * (l**2 + h**2) / 3)
    assert tensor[0, 1] == pytest.approx(-m * w * l / 4)
    assert tensor[1, 2] == pytest.approx(-m * l * h / 4)


def test_box_explorer_default_figure_shows_the_corner_tensor_and_principal_axes():
    default = draw.box_frame_figure(0.3, 0.5, 0.2, (0.0, 0.0, 0.0), 1.0)
    assert len([line for line in default.axes[0].lines if line.get_gid().startswith("principal")]) == 3
    assert "[[ 0.0967 -0.0375" in default.texts[0].get_text()  # (0.5^2 + 0.2^2) / 3, -0.3 * 0.5 / 4 for M = 1
    plt.close(default)


def test_box_explorer_redraws_the_state_its_sliders_show():
    explorer = draw.box_explorer()
    sliders = list(explorer.controls.values())
    assert [s.value for s in sliders] == [0.3, 0.5, 0.2, 0.0, 0.0, 0.0]
    assert explorer.children[0].children == tuple(sliders) and explorer.children[1] is explorer.image
    assert explorer.image.value == draw.figure_png(draw.box_frame_figure(0.3, 0.5, 0.2, (0.0, 0.0, 0.0)))
    sliders[3].value = 0.15
    assert explorer.image.value == draw.figure_png(draw.box_frame_figure(0.3, 0.5, 0.2, (0.15, 0.0, 0.0)))


def test_box_frame_caption_is_the_parallel_axis_tensor():
    """The caption's tensor against dynlib.inertia: the centroidal box tensor moved to the origin of {A}."""
    w, l, h, origin = 0.3, 0.5, 0.2, (0.15, 0.0, 0.0)
    centroidal = np.array(inertia.box_inertia(1.0, w, l, h), dtype=float)
    expected = np.array(inertia.parallel_axis(centroidal, 1.0, np.subtract((w / 2, l / 2, h / 2), origin)), dtype=float)
    fig = draw.box_frame_figure(w, l, h, origin)
    assert str(np.round(expected, 4) + 0.0) in fig.texts[0].get_text()
    plt.close(fig)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: draw.box_tensor_about(0, 1, 1), "width must be a positive number, got 0"),
        (lambda: draw.box_tensor_about(1, 1, 1, origin=(1, 2)), "origin must be three numbers"),
        (lambda: draw.box_tensor_about(1, 1, 1, mass=-2), "mass must be a positive number, got -2"),
        (lambda: draw.box_explorer(mass="heavy"), "mass must be a positive number, got 'heavy'"),
    ],
)
def test_box_explorer_bad_arguments_raise_value_error(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert message in str(info.value)
