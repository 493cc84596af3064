"""Figures of the bodies of section 3.1: the disc, the rod, the box with its frames.

Each ``*_figure`` function takes plain numbers (substitute values for symbols first) and
returns a new Matplotlib ``Figure``; it does not show it. Lines that a test or a caller may
want to find carry a ``gid``: ``"edge"`` for the box's edges, ``"frame-x"`` etc. for the
frame's axes, ``"principal-1"`` etc. for principal axes, ``"axis"`` for an axis of rotation.

:func:`box_explorer` is the one interactive figure: sliders for the box's edges and the
frame's origin, for :func:`dynlib.notebook.show_interactive`.
"""

import functools
import io

import matplotlib.pyplot as plt
import numpy as np
import sympy as sp
from matplotlib.patches import Circle, Wedge

from dynlib import inertia

_FRAME_COLOURS = ("tab:red", "tab:green", "tab:blue")
_PRINCIPAL_COLOURS = ("darkred", "darkgreen", "darkblue")


def _positive(value, name):
    try:
        number = float(value)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be a positive number, got {value!r}") from None
    if not number > 0:
        raise ValueError(f"{name} must be a positive number, got {value!r}")
    return number


def _point(value, name):
    try:
        point = np.asarray(value, dtype=float).reshape(-1)
    except (TypeError, ValueError):
        raise ValueError(f"{name} must be three numbers, got {value!r}") from None
    if point.shape != (3,):
        raise ValueError(f"{name} must be three numbers, got {value!r}")
    return point


def disc_figure(radius=1.0):
    """Figure 3-1 redrawn: a disc seen along its axis z, with the polar mass element.

    The element between ``r`` and ``r + dr`` and between ``theta`` and ``theta + d theta``
    has area ``r dr d theta``, the Jacobian used in (3.4).

    >>> fig = disc_figure(0.5)
    >>> [line.get_gid() for line in fig.axes[0].lines][:2]
    ['radius', 'element-r']
    >>> plt.close(fig)
    """
    radius = _positive(radius, "radius")
    fig, ax = plt.subplots(figsize=(4.2, 4.2))
    ax.add_patch(Circle((0, 0), radius, facecolor="lightsteelblue", edgecolor="black", alpha=0.6))
    r, dr, theta, dtheta = 0.6 * radius, 0.12 * radius, 35.0, 14.0
    ax.add_patch(Wedge((0, 0), r + dr, theta, theta + dtheta, width=dr, facecolor="tab:orange", edgecolor="black"))
    ax.plot([0, radius * np.cos(np.radians(-30))], [0, radius * np.sin(np.radians(-30))], color="black", gid="radius")
    ax.text(0.55 * radius * np.cos(np.radians(-30)), 0.55 * radius * np.sin(np.radians(-30)) - 0.08 * radius, "$R$")
    mid = np.radians(theta)
    ax.plot([0, r * np.cos(mid)], [0, r * np.sin(mid)], color="tab:orange", linestyle="--", gid="element-r")
    ax.text(0.45 * r * np.cos(mid) - 0.12 * radius, 0.45 * r * np.sin(mid), "$r$")
    ax.annotate(r"$dm = \rho\, r\, dr\, d\theta$", xy=((r + dr / 2) * np.cos(np.radians(theta + dtheta / 2)),
                                                       (r + dr / 2) * np.sin(np.radians(theta + dtheta / 2))),
                xytext=(0.1 * radius, 1.12 * radius), arrowprops={"arrowstyle": "->"})
    ax.plot([0], [0], marker="o", markersize=9, markerfacecolor="white", markeredgecolor="black", gid="axis")
    ax.plot([0], [0], marker=".", color="black", gid="axis")
    ax.text(0.05 * radius, -0.15 * radius, "$z$ (out of the page)", fontsize=9)
    ax.set_xlim(-1.25 * radius, 1.25 * radius)
    ax.set_ylim(-1.25 * radius, 1.35 * radius)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("Uniform disc about its axis (figure 3-1)")
    return fig


def rod_figure(length=1.0, axis_at=0.0):
    """Figure 3-2 redrawn: a uniform rod on ``-L/2 <= x <= L/2`` and an axis across it.

    The axis is perpendicular to the page at ``x = axis_at`` (``0``: the centre, example 3-1;
    ``length / 2``: an end, (3.6)). The element ``dx`` at ``x`` is shaded.

    >>> fig = rod_figure(2.0, axis_at=1.0)
    >>> fig.axes[0].get_lines()[1].get_xdata()[0]
    np.float64(1.0)
    >>> plt.close(fig)
    """
    length = _positive(length, "length")
    try:
        axis_at = float(axis_at)
    except (TypeError, ValueError):
        raise ValueError(f"axis_at must be a number, got {axis_at!r}") from None
    half = length / 2
    fig, ax = plt.subplots(figsize=(6.0, 2.4))
    ax.plot([-half, half], [0, 0], color="dimgray", linewidth=8, solid_capstyle="butt", gid="rod")
    ax.plot([axis_at, axis_at], [-0.25 * length, 0.25 * length], color="black", linestyle="-.", gid="axis")
    ax.text(axis_at + 0.02 * length, 0.27 * length, "axis", fontsize=9)
    x, dx = axis_at + 0.3 * length if axis_at + 0.35 * length < half else axis_at - 0.3 * length, 0.05 * length
    ax.add_patch(plt.Rectangle((x - dx / 2, -0.035 * length), dx, 0.07 * length, color="tab:orange", zorder=3))
    ax.annotate("", xy=(x, -0.12 * length), xytext=(axis_at, -0.12 * length), arrowprops={"arrowstyle": "<->"})
    ax.text((x + axis_at) / 2, -0.2 * length, "$x$", ha="center")
    ax.text(x, 0.07 * length, r"$dm = \rho\, dx$", ha="center", fontsize=9)
    for end, label in ((-half, "$-L/2$"), (half, "$L/2$")):
        ax.text(end, -0.32 * length, label, ha="center", fontsize=9)
    span = max(half, abs(axis_at)) + 0.1 * length
    ax.set_xlim(-span, span)
    ax.set_ylim(-0.4 * length, 0.35 * length)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("Uniform rod about a perpendicular axis (figure 3-2)")
    return fig


def _box_edges(width, length, height):
    corners = np.array([[x, y, z] for x in (0, width) for y in (0, length) for z in (0, height)])
    return [(corners[i], corners[j]) for i in range(8) for j in range(i + 1, 8)
            if np.count_nonzero(corners[i] != corners[j]) == 1]


def draw_box(ax, width, length, height, origin=(0.0, 0.0, 0.0), principal=None):
    """Draw the box ``0 <= x <= W, 0 <= y <= L, 0 <= z <= H`` on a 3D axes.

    Parameters
    ----------
    ax : a Matplotlib 3D axes
    width, length, height : the box's edges along x, y, z (positive numbers)
    origin : the origin of frame {A} in the box's corner coordinates, where its axes
        (parallel to the edges) are drawn; ``(0, 0, 0)`` is the frame of figure 3-4
    principal : optional 3x3 array whose columns are principal axes of the tensor about
        ``origin`` (e.g. from :func:`dynlib.inertia.principal_axes`), drawn as dashed lines
        through it

    The centre of mass is marked with a dot.

    >>> fig = plt.figure()
    >>> ax = fig.add_subplot(projection="3d")
    >>> draw_box(ax, 1, 2, 3)
    >>> sum(line.get_gid() == "edge" for line in ax.lines)
    12
    >>> plt.close(fig)
    """
    sides = [_positive(v, n) for v, n in ((width, "width"), (length, "length"), (height, "height"))]
    origin = _point(origin, "origin")
    for start, end in _box_edges(*sides):
        ax.plot(*zip(start, end), color="gray", linewidth=1.2, gid="edge")
    ax.scatter(*[[s / 2] for s in sides], color="black", s=20)
    ax.text(*[s / 2 for s in sides], "  C", fontsize=9)
    scale = 0.45 * max(sides)
    for k, name in enumerate("xyz"):
        tip = origin + scale * np.eye(3)[k]
        ax.plot(*zip(origin, tip), color=_FRAME_COLOURS[k], linewidth=2, gid=f"frame-{name}")
        ax.text(*tip, f" ${name}_A$", color=_FRAME_COLOURS[k])
    points = [np.zeros(3), sides, origin, origin + scale]
    if principal is not None:
        axes = np.asarray(principal, dtype=float)
        if axes.shape != (3, 3):
            raise ValueError(f"principal must be a 3x3 array of axes (columns), got shape {axes.shape}")
        # A principal axis is a line, not an arrow: its sign is arbitrary, so draw both halves.
        for k in range(3):
            tip, tail = origin + 0.8 * scale * axes[:, k], origin - 0.4 * scale * axes[:, k]
            ax.plot(*zip(tail, tip), color=_PRINCIPAL_COLOURS[k], linestyle="--", linewidth=1.5,
                    gid=f"principal-{k + 1}")
            ax.text(*tip, f" $e_{k + 1}$", color=_PRINCIPAL_COLOURS[k], fontsize=9)
            points += [tip, tail]
    points = np.vstack(points)
    low, high = points.min(axis=0), points.max(axis=0)
    ax.set_xlim(low[0], high[0])
    ax.set_ylim(low[1], high[1])
    ax.set_zlim(low[2], high[2])
    ax.set_box_aspect(high - low)
    ax.locator_params(nbins=4)
    ax.set_xlabel("x")
    ax.set_ylabel("y")
    ax.set_zlabel("z")


def box_figure(width, length, height, origin=(0.0, 0.0, 0.0), principal=None, title=None, caption=None):
    """Figure 3-4 redrawn: the box, frame {A} at ``origin``, optionally principal axes.

    Arguments as for :func:`draw_box`; ``title`` defaults to a description of the frame;
    ``caption`` is optional text (e.g. the tensor's numbers) set under the axes in a fixed-width
    font.

    >>> fig = box_figure(0.3, 0.5, 0.2, principal=np.eye(3))
    >>> sorted(l.get_gid() for l in fig.axes[0].lines if l.get_gid().startswith("principal"))
    ['principal-1', 'principal-2', 'principal-3']
    >>> plt.close(fig)
    """
    fig = plt.figure(figsize=(5.2, 4.4))
    ax = fig.add_subplot(projection="3d")
    draw_box(ax, width, length, height, origin, principal)
    ax.view_init(elev=22, azim=-58)
    ax.set_title(title or "Uniform box, frame {A} and principal axes (figure 3-4)")
    if caption:
        fig.text(0.5, 0.0, caption, ha="center", va="top", family="monospace", fontsize=9)
    return fig


def figure_png(fig):
    """Render a figure to PNG bytes and close it, e.g. for an ``ipywidgets.Image``.

    The PNG carries no software tag, so the same figure always gives the same bytes.

    >>> png = figure_png(disc_figure())
    >>> png[:4]
    b'\\x89PNG'
    """
    buffer = io.BytesIO()
    fig.savefig(buffer, format="png", bbox_inches="tight", metadata={"Software": None})
    plt.close(fig)
    return buffer.getvalue()


@functools.lru_cache(maxsize=1)
def _box_tensor_function():
    """The box's tensor about a point, derived once by SymPy and compiled for numbers."""
    mass, width, length, height = sp.symbols("M W L H", positive=True)
    origin = sp.symbols("x_0 y_0 z_0", real=True)
    centre = sp.Matrix([width, length, height]) / 2
    # parallel_axis wants the centre of mass as seen from the new origin.
    about = inertia.parallel_axis(inertia.box_inertia(mass, width, length, height), mass,
                                  centre - sp.Matrix(origin))
    return sp.lambdify((mass, width, length, height, *origin), about, "numpy")


def box_tensor_about(width, length, height, origin=(0.0, 0.0, 0.0), mass=1.0):
    """Numeric inertia tensor of the uniform box about ``origin``, axes parallel to its edges.

    The box fills ``0 <= x <= W, 0 <= y <= L, 0 <= z <= H`` (figure 3-4); ``origin`` is in
    those corner coordinates. The tensor is :func:`dynlib.inertia.box_inertia` moved by
    :func:`dynlib.inertia.parallel_axis`, derived symbolically once and then only evaluated,
    which keeps a slider responsive. Products of inertia enter with a minus sign (3.7).
    Units: m, kg, kg m^2.

    About the corner, ``I_xx = M (L**2 + H**2) / 3`` and the ``xy`` entry is ``-M W L / 4``
    (example 3-2):

    >>> tensor = box_tensor_about(0.3, 0.5, 0.2, mass=2.0)
    >>> print(round(tensor[0, 0], 6), round(tensor[0, 1], 6))
    0.193333 -0.075
    """
    sides = [_positive(v, n) for v, n in ((width, "width"), (length, "length"), (height, "height"))]
    origin = _point(origin, "origin")
    return np.array(_box_tensor_function()(_positive(mass, "mass"), *sides, *origin), dtype=float)


def box_frame_figure(width, length, height, origin=(0.0, 0.0, 0.0), mass=1.0):
    """The box, frame {A} at ``origin`` and the principal axes about it, with the numbers.

    Under the axes: the tensor about ``origin`` (:func:`box_tensor_about`) and its principal
    moments (:func:`dynlib.inertia.principal_axes`), in kg m^2. This is one state of
    :func:`box_explorer`.

    >>> fig = box_frame_figure(0.3, 0.5, 0.2, origin=(0.15, 0.25, 0.1))
    >>> "principal moments" in fig.texts[0].get_text()
    True
    >>> plt.close(fig)
    """
    tensor = box_tensor_about(width, length, height, origin, mass)
    moments, axes = inertia.principal_axes(tensor)
    # Adding 0.0 turns -0.0 into 0.0, so the caption does not flicker between the two.
    caption = (f"tensor about the origin of {{A}} (kg m^2):\n{np.round(tensor, 4) + 0.0}\n"
               f"principal moments: {np.round(moments, 4) + 0.0}")
    return box_figure(width, length, height, origin=origin, principal=axes,
                      title="Box, frame {A} and principal axes", caption=caption)


# (name, default, low, high) of each slider of box_explorer, in the order of box_frame_figure.
_BOX_SLIDERS = (("W", 0.3, 0.05, 1.0), ("L", 0.5, 0.05, 1.0), ("H", 0.2, 0.05, 1.0),
                ("x0", 0.0, -0.5, 1.0), ("y0", 0.0, -0.5, 1.0), ("z0", 0.0, -0.5, 1.0))


def box_explorer(mass=1.0):
    """An interactive :func:`box_frame_figure`: sliders for the edges and the frame's origin.

    Returns a :func:`dynlib.notebook.live_figure` (show it with
    :func:`dynlib.notebook.show_interactive`): six sliders (``W``, ``L``, ``H`` in m; ``x0``,
    ``y0``, ``z0``, the origin of {A} in the box's corner coordinates) beside the picture,
    redrawn whenever a slider moves; by default a 0.3 x 0.5 x 0.2 m box, origin at its corner.

    >>> explorer = box_explorer()
    >>> list(explorer.controls)
    ['W', 'L', 'H', 'x0', 'y0', 'z0']
    """
    import ipywidgets as widgets

    from dynlib.notebook import live_figure

    mass = _positive(mass, "mass")
    sliders = {name: widgets.FloatSlider(value=value, min=low, max=high, step=0.01, description=name)
               for name, value, low, high in _BOX_SLIDERS}

    def state(W, L, H, x0, y0, z0):
        return box_frame_figure(W, L, H, (x0, y0, z0), mass)

    return live_figure(state, sliders)
