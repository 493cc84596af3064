"""Figures: the bodies of section 3.1, the spring-mass-damper of 3.2.1, serial chains of 3.3.

Each ``*_figure`` function takes plain numbers (substitute values for symbols first) and
returns a new Matplotlib ``Figure``; it does not show it. Lines that a test or a caller may
want to find carry a ``gid``: ``"edge"`` for the box's edges, ``"frame-x"`` etc. for the
frame's axes, ``"principal-1"`` etc. for principal axes, ``"axis"`` for an axis of rotation.

:func:`box_explorer` is the one interactive figure: sliders for the box's edges and the
frame's origin, for :func:`dynlib.notebook.show_interactive`; its figure, :class:`BoxFramePlot`,
is made once and updated in place.

Texts are in English and Chinese (one figure serves both editions of the book), drawn with
dynlib's Chinese font (:func:`dynlib.notebook.use_cjk_font`, called when this module is
imported). Chinese never shares a line with ``$...$`` math, which Matplotlib typesets without
font fallback.
"""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.patches import Circle, Wedge

from dynlib import checks, inertia, kinematics
from dynlib.notebook import use_cjk_font

use_cjk_font()

_FRAME_COLOURS = ("tab:red", "tab:green", "tab:blue")
_PRINCIPAL_COLOURS = ("darkred", "darkgreen", "darkblue")


def _monospace():
    """A fixed-width font, followed by the fallbacks of ``font.family`` (dynlib's Chinese font)."""
    families = plt.rcParams["font.family"]
    return ["monospace", *([] if isinstance(families, str) else families[1:])]


def disc_figure(radius=1.0):
    """Figure 3-1 redrawn: a disc seen along its axis z, with the polar mass element.

    The element between ``r`` and ``r + dr`` and between ``theta`` and ``theta + d theta``
    has area ``r dr d theta``, the Jacobian used in (3.4).

    >>> fig = disc_figure(0.5)
    >>> [line.get_gid() for line in fig.axes[0].lines][:2]
    ['radius', 'element-r']
    >>> plt.close(fig)
    """
    radius = checks.positive_number("radius", radius)
    fig, ax = plt.subplots(figsize=(4.2, 4.2))
    ax.add_patch(Circle((0, 0), radius, facecolor="lightsteelblue", edgecolor="black", alpha=0.6))
    r, dr, theta, dtheta = 0.6 * radius, 0.12 * radius, 35.0, 14.0
    ax.add_patch(Wedge((0, 0), r + dr, theta, theta + dtheta, width=dr, facecolor="tab:orange", edgecolor="black"))
    ax.plot([0, radius * np.cos(np.radians(-30))], [0, radius * np.sin(np.radians(-30))], color="black", gid="radius")
    ax.text(0.55 * radius * np.cos(np.radians(-30)), 0.55 * radius * np.sin(np.radians(-30)) - 0.08 * radius, "$R$")
    mid = np.radians(theta)
    ax.plot([0, r * np.cos(mid)], [0, r * np.sin(mid)], color="tab:orange", linestyle="--", gid="element-r")
    ax.text(0.45 * r * np.cos(mid) - 0.12 * radius, 0.45 * r * np.sin(mid), "$r$")
    ax.annotate(
        r"$dm = \rho\, r\, dr\, d\theta$",
        xy=(
            (r + dr / 2) * np.cos(np.radians(theta + dtheta / 2)),
            (r + dr / 2) * np.sin(np.radians(theta + dtheta / 2)),
        ),
        xytext=(0.1 * radius, 1.12 * radius),
        arrowprops={"arrowstyle": "->"},
    )
    ax.plot([0], [0], marker="o", markersize=9, markerfacecolor="white", markeredgecolor="black", gid="axis")
    ax.plot([0], [0], marker=".", color="black", gid="axis")
    ax.text(-0.08 * radius, -0.08 * radius, "$z$ out of the page\n垂直纸面向外", fontsize=9, ha="right", va="top")
    ax.set_xlim(-1.25 * radius, 1.25 * radius)
    ax.set_ylim(-1.25 * radius, 1.35 * radius)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title("Uniform disc about its axis (figure 3-1)\n均质圆盘绕其轴转动（图 3-1）")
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
    length = checks.positive_number("length", length)
    try:
        axis_at = float(axis_at)
    except (TypeError, ValueError):
        raise ValueError(f"axis_at must be a number, got {axis_at!r}") from None
    half = length / 2
    fig, ax = plt.subplots(figsize=(6.0, 2.4))
    ax.plot([-half, half], [0, 0], color="dimgray", linewidth=8, solid_capstyle="butt", gid="rod")
    ax.plot([axis_at, axis_at], [-0.25 * length, 0.25 * length], color="black", linestyle="-.", gid="axis")
    ax.text(axis_at + 0.02 * length, 0.27 * length, "axis · 转轴", fontsize=9)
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
    ax.set_title("Uniform rod about a perpendicular axis (figure 3-2)\n均质细杆绕垂直轴转动（图 3-2）")
    return fig


def _box_edges(width, length, height):
    corners = np.array([[x, y, z] for x in (0, width) for y in (0, length) for z in (0, height)])
    return [
        (corners[i], corners[j])
        for i in range(8)
        for j in range(i + 1, 8)
        if np.count_nonzero(corners[i] != corners[j]) == 1
    ]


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
    sides = [checks.positive_number(n, v) for v, n in ((width, "width"), (length, "length"), (height, "height"))]
    origin = checks.vector("origin", origin, 3)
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
            ax.plot(
                *zip(tail, tip), color=_PRINCIPAL_COLOURS[k], linestyle="--", linewidth=1.5, gid=f"principal-{k + 1}"
            )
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
    default = "Uniform box, frame {A} and principal axes (figure 3-4)\n均质长方体、坐标系 {A} 与惯性主轴（图 3-4）"
    ax.set_title(title or default)
    if caption:
        fig.text(0.5, 0.0, caption, ha="center", va="top", family=_monospace(), fontsize=9)
    return fig


def _arrow(ax, tail, tip, gid, label=None, color="black", offset=(0.04, 0.0)):
    """An arrow from ``tail`` to ``tip`` (an annotation with that gid), labelled beside its middle."""
    arrow = ax.annotate("", xy=tip, xytext=tail, arrowprops={"arrowstyle": "-|>", "color": color, "lw": 1.5})
    arrow.set_gid(gid)
    if label:
        middle = (np.asarray(tail, dtype=float) + np.asarray(tip, dtype=float)) / 2
        ax.text(middle[0] + offset[0], middle[1] + offset[1], label, color=color, va="center", fontsize=10)
    return arrow


def _zigzag(top, bottom, x, turns=6, width=0.06):
    """Points of a spring drawn as a zigzag from height ``top`` down to ``bottom`` at ``x``."""
    heights = np.linspace(top, bottom, 2 * turns + 3)
    offsets = np.zeros_like(heights)
    offsets[1:-1] = width * (-1.0) ** np.arange(len(heights) - 2)
    offsets[1] = offsets[-2] = 0.0
    return x + offsets, heights


def spring_mass_damper_figure():
    """Figure 3-5 redrawn: the support ``M_0`` over the body ``M_1``, with the spring ``k`` and damper ``c``.

    The page is the plane of the motion with *down* the positive direction of both coordinates
    ``x_0`` (support) and ``x_1`` (body), as in section 3.2.1: they are measured from a fixed datum,
    along gravity. The arrows show the forces of the chapter's work ``W = F x_1 - F x_0``: ``F`` pushes
    the body down (``+x_1``) and the support up (``-x_0``); the weights ``M_0 g``, ``M_1 g`` point down.

    Every element carries a gid: the blocks ``"support"`` and ``"body"`` (rectangles), the
    ``"spring"`` and ``"damper"`` lines, and the arrows (annotations) ``"coordinate-x0"``,
    ``"coordinate-x1"``, ``"force-support"``, ``"force-body"``, ``"weight-support"``,
    ``"weight-body"``. Page coordinates: y up, so *down* is ``-y``.

    >>> fig = spring_mass_damper_figure()
    >>> arrow = next(a for a in fig.axes[0].texts if a.get_gid() == "force-body")
    >>> bool(arrow.xy[1] < arrow.xyann[1])  # the force on the body points down
    True
    >>> plt.close(fig)
    """
    fig, ax = plt.subplots(figsize=(4.6, 4.4))
    support = plt.Rectangle((-0.5, 0.8), 1.0, 0.25, facecolor="lightgray", edgecolor="black", gid="support")
    body = plt.Rectangle((-0.3, -0.25), 0.6, 0.3, facecolor="lightsteelblue", edgecolor="black", gid="body")
    for block, label in ((support, "$M_0$"), (body, "$M_1$")):
        ax.add_patch(block)
        x, y = block.get_xy()
        ax.text(x + block.get_width() / 2, y + block.get_height() / 2, label, ha="center", va="center")
    top, bottom = 0.8, 0.05  # the support's lower face and the body's upper face
    ax.plot(*_zigzag(top, bottom, -0.15), color="black", gid="spring")
    ax.text(-0.3, (top + bottom) / 2, "$k$", ha="right", va="center")
    piston = (top + bottom) / 2
    damper_x = np.array([0.15, 0.15, np.nan, 0.09, 0.21, np.nan, 0.09, 0.09, 0.21, 0.21, np.nan, 0.15, 0.15])
    damper_y = np.array(
        [
            top,
            piston + 0.05,
            np.nan,
            piston + 0.05,
            piston + 0.05,
            np.nan,
            piston + 0.15,
            piston - 0.1,
            piston - 0.1,
            piston + 0.15,
            np.nan,
            piston - 0.1,
            bottom,
        ]
    )
    ax.plot(damper_x, damper_y, color="black", gid="damper")
    ax.text(0.26, piston, "$c$", va="center")
    datum = 1.35
    ax.plot([-1.0, -0.7], [datum, datum], color="black", linestyle="-.", lw=1)
    ax.text(-1.0, datum + 0.05, "datum · 基准", fontsize=8)
    _arrow(ax, (-0.85, datum), (-0.85, 0.925), "coordinate-x0", "$x_0$", offset=(-0.13, 0.0))
    _arrow(ax, (-0.6, datum), (-0.6, -0.1), "coordinate-x1", "$x_1$", offset=(0.04, 0.0))
    for x, y in ((-0.85, 0.925), (-0.6, -0.1)):
        ax.plot([x - 0.03, x + 0.35], [y, y], color="gray", lw=0.8)
    _arrow(ax, (0.0, -0.25), (0.0, -0.6), "force-body", "$F$", color="tab:red")
    _arrow(ax, (0.0, 1.05), (0.0, 1.4), "force-support", "$F$", color="tab:red")
    _arrow(ax, (0.7, 0.925), (0.7, 0.5), "weight-support", "$M_0 g$", color="tab:blue")
    _arrow(ax, (0.45, -0.1), (0.45, -0.5), "weight-body", "$M_1 g$", color="tab:blue")
    ax.set_xlim(-1.1, 1.1)
    ax.set_ylim(-0.7, 1.55)
    ax.set_aspect("equal")
    ax.set_axis_off()
    ax.set_title(
        "Support and body on a spring and damper (figure 3-5)\n$x_0$, $x_1$ and gravity point down\n"
        "支座与物体由弹簧和阻尼器相连（图 3-5），x₀、x₁ 与重力均向下",
        fontsize=10,
    )
    return fig


def _frames(chain, q):
    """Numeric ``T_0 ... T_n`` of a chain at one state, with a clear message for a bad ``q``."""
    q = np.asarray(q, dtype=float)
    if q.shape != (chain.n,):
        raise ValueError(f"q must be {chain.n} joint values, one per joint of the chain, got shape {q.shape}")
    return kinematics.frame_transforms(chain, q)


def chain_figure(chain, q, point=None, title=None):
    """A serial chain drawn in 3D from its DH table: links, the frames {0} ... {n} and the joint axes.

    Parameters
    ----------
    chain : :class:`dynlib.description.SerialChain` with numeric DH entries (masses do not matter)
    q : the n joint values of the pose drawn (rad, or m for a prismatic joint)
    point : optional ``(i, r)``: a point ``r`` (3 values, frame i) of link i, marked ``P``
    title : optional title

    Frame i sits at the far end of link i (standard DH, :mod:`dynlib.description`), so the links are
    the segments between successive frame origins; a short dashed line along ``z_{i-1}`` marks the
    axis of joint i. Lines carry gids: ``"links"`` (through the origins of frames 0 ... n),
    ``"frame-i-x"`` (and ``-y``, ``-z``) for the axes of frame i, ``"joint-i"`` for joint i's axis,
    ``"point"`` for ``P``.

    >>> from dynlib.description import Link, SerialChain
    >>> arm = SerialChain([Link(dh=(0, 0.5, 0, np.pi / 2)), Link(dh=(0, 0, 0.4, 0))])
    >>> fig = chain_figure(arm, [0.0, 0.0])
    >>> line = next(l for l in fig.axes[0].lines if l.get_gid() == "links")
    >>> np.round(np.array(line.get_data_3d()).T, 6) + 0.0
    array([[0. , 0. , 0. ],
           [0. , 0. , 0.5],
           [0.4, 0. , 0.5]])
    >>> plt.close(fig)
    """
    T = _frames(chain, q)
    origins = T[:, :3, 3]
    reach = max(float(np.max(np.linalg.norm(origins - origins[0], axis=1))), 1e-3)
    scale = 0.18 * reach
    fig = plt.figure(figsize=(5.4, 5.0))
    ax = fig.add_subplot(projection="3d")
    ax.plot(*origins.T, color="dimgray", linewidth=4, marker="o", markersize=5, gid="links")
    for i, frame in enumerate(T):
        for k, name in enumerate("xyz"):
            tip = frame[:3, 3] + scale * frame[:3, k]
            ax.plot(*zip(frame[:3, 3], tip), color=_FRAME_COLOURS[k], linewidth=1.5, gid=f"frame-{i}-{name}")
        ax.text(*(frame[:3, 3] + 0.5 * scale * (frame[:3, 0] + frame[:3, 1])), f"{{{i}}}", fontsize=9)
        if i < chain.n:
            axis = frame[:3, 2]
            ax.plot(
                *zip(frame[:3, 3] - 0.6 * scale * axis, frame[:3, 3] + 0.6 * scale * axis),
                color="black",
                linestyle="--",
                linewidth=1,
                gid=f"joint-{i + 1}",
            )
    if point is not None:
        i, r = point
        if i not in range(1, chain.n + 1):
            raise ValueError(f"point: link index must be from 1 to {chain.n}, got {i!r}")
        where = T[i] @ np.append(checks.vector("point r", r, 3), 1.0)
        ax.plot(*[[v] for v in where[:3]], marker="o", color="tab:orange", markersize=7, gid="point")
        ax.text(*where[:3], "  $P$", color="tab:orange", va="top")
    low, high = origins.min(axis=0) - scale, origins.max(axis=0) + scale
    centre, half = (low + high) / 2, max(high - low) / 2
    ax.set_xlim(centre[0] - half, centre[0] + half)
    ax.set_ylim(centre[1] - half, centre[1] + half)
    ax.set_zlim(centre[2] - half, centre[2] + half)
    ax.set_box_aspect((1, 1, 1))
    ax.locator_params(nbins=4)
    ax.set_xlabel("$x_0$")
    ax.set_ylabel("$y_0$")
    ax.set_zlabel("$z_0$")
    ax.view_init(elev=20, azim=-60)
    ax.set_title(title or f"{chain.n}-link chain and its DH frames\n{chain.n} 连杆链及其 DH 坐标系", fontsize=10)
    return fig


def planar_chain_figure(chain, q, gravity=True, title=None):
    """A planar chain seen along its joint axes: links, every frame's x and y axes, and gravity.

    For chains whose joint axes are all parallel to the base ``z_0`` (DH twists 0), drawn in the
    base ``x_0 y_0`` plane. ``q`` as for :func:`chain_figure`. Frame i's x axis runs along link i
    (standard DH), so the figure shows where each joint angle is measured from: ``q_i`` turns
    ``x_{i-1}`` into ``x_i``. With ``gravity`` an arrow shows the direction of the chain's gravity
    vector. Gids: ``"links"``, ``"frame-i-x"``, ``"frame-i-y"`` and ``"gravity"`` (an annotation).

    >>> from dynlib.description import Link, SerialChain
    >>> arm = SerialChain([Link(dh=(0, 0, 1, 0))], gravity=(0, -9.81, 0))
    >>> fig = planar_chain_figure(arm, [np.pi / 2])
    >>> line = next(l for l in fig.axes[0].lines if l.get_gid() == "links")
    >>> np.round(line.get_xydata(), 6) + 0.0
    array([[0., 0.],
           [0., 1.]])
    >>> plt.close(fig)
    """
    T = _frames(chain, q)
    if not np.allclose(T[:, :3, 2], [0.0, 0.0, 1.0]):
        raise ValueError("chain: planar_chain_figure needs every joint axis along the base z_0 axis; use chain_figure")
    origins = T[:, :2, 3]
    reach = max(float(np.max(np.linalg.norm(origins - origins[0], axis=1))), 1e-3)
    scale = 0.25 * reach
    fig, ax = plt.subplots(figsize=(5.0, 5.0))
    ax.plot(*origins.T, color="dimgray", linewidth=5, marker="o", markersize=7, zorder=1, gid="links")
    for i, frame in enumerate(T):
        for k, name in enumerate("xy"):
            tip = frame[:2, 3] + scale * frame[:2, k]
            ax.annotate(
                "", xy=tip, xytext=frame[:2, 3], arrowprops={"arrowstyle": "-|>", "color": _FRAME_COLOURS[k], "lw": 1.5}
            )
            ax.plot(*zip(frame[:2, 3], tip), color=_FRAME_COLOURS[k], linewidth=0, gid=f"frame-{i}-{name}")
            ax.text(
                *(frame[:2, 3] + 1.12 * scale * frame[:2, k]),
                f"${name}_{i}$",
                color=_FRAME_COLOURS[k],
                ha="center",
                va="center",
            )
    if gravity:
        g = np.array(chain.gravity, dtype=float).reshape(-1)[:2]
        if np.linalg.norm(g) > 0:
            corner = origins.min(axis=0) - 0.2 * reach
            arrow = ax.annotate(
                "",
                xy=corner + scale * g / np.linalg.norm(g),
                xytext=corner,
                arrowprops={"arrowstyle": "-|>", "color": "black", "lw": 2},
            )
            arrow.set_gid("gravity")
            ax.text(*(corner + 0.5 * scale * g / np.linalg.norm(g) + [0.05 * reach, 0]), "$g$")
    points = np.vstack([origins, origins.min(axis=0) - 0.45 * reach, origins.max(axis=0) + 0.35 * reach])
    ax.set_xlim(points[:, 0].min(), points[:, 0].max())
    ax.set_ylim(points[:, 1].min(), points[:, 1].max())
    ax.set_aspect("equal")
    ax.set_xlabel("base $x_0$ (m)\n基坐标")
    ax.set_ylabel("base $y_0$ (m)\n基坐标")
    ax.set_title(title or "The chain in its plane, with its DH frames\n平面内的连杆链及其 DH 坐标系", fontsize=10)
    return fig


# (name, default, low, high) of each slider of box_explorer, in the order of BoxFramePlot.update.
_BOX_SLIDERS = (
    ("W", 0.3, 0.05, 0.6),
    ("L", 0.5, 0.05, 0.6),
    ("H", 0.2, 0.05, 0.6),
    ("x0", 0.0, -0.3, 0.6),
    ("y0", 0.0, -0.3, 0.6),
    ("z0", 0.0, -0.3, 0.6),
)


def _polyline(segments):
    """x, y, z rows of segments joined into one line broken by NaN: one artist, drawn at once."""
    gap = np.full(3, np.nan)
    return np.array([point for start, end in segments for point in (start, end, gap)]).T


class BoxFramePlot:
    """The box, frame {A} at an origin and the principal axes about it, with the numbers.

    The figure of :func:`box_explorer`, built once and updated in place by :meth:`update`;
    rendered through :class:`dynlib.notebook.BlittedFigure`, so a move redraws only the box,
    the two frames and the numbers. Its 3-D axes are fixed to the cube ``limits`` on every
    axis (with room above for the frame's axes): the cube holds every state the explorer's
    sliders reach, so the panes, grid and ticks never change, and the box is seen to grow
    when an edge does. Frame {A}'s axes are drawn parallel to the edges, 0.15 of the cube's
    side long; the principal axes through the same origin as dashed lines, both ways (their
    sign is arbitrary).

    Under the axes: the tensor about the origin of {A} (:func:`dynlib.inertia.box_tensor_about`), in the
    text :attr:`tensor`, and its principal moments (:func:`dynlib.inertia.principal_axes`),
    ascending, in :attr:`moments`; kg m^2, four decimals.

    Lines carry gids: ``"edge"`` (the twelve edges, one line broken by NaN), ``"frame-x"``,
    ``"frame-y"``, ``"frame-z"``, ``"principal-1"`` ... ``"principal-3"``.

    Parameters
    ----------
    limits : (low, high)
        The range (m) of the box's corners and of the origin of {A}, on each axis.
    mass : float
        The box's mass (kg).

    Examples
    --------
    About the centre the tensor is diagonal, ``M (L^2 + H^2) / 12`` first:

    >>> plot = BoxFramePlot()
    >>> plot.update(0.3, 0.5, 0.2, (0.15, 0.25, 0.1))
    >>> print(plot.tensor.get_text())
     0.0242  0.0000  0.0000
     0.0000  0.0108  0.0000
     0.0000  0.0000  0.0283
    >>> plot.moments.get_text().split()
    ['0.0108', '0.0242', '0.0283']
    >>> plot._repr_png_()[:4]
    b'\\x89PNG'
    """

    def __init__(self, limits=(-0.3, 0.6), mass=1.0):
        from matplotlib.figure import Figure

        from dynlib.notebook import BlittedFigure

        low, high = (float(v) for v in limits)
        if not high > low:
            raise ValueError(f"limits must be (low, high) with high > low, got {limits!r}")
        self.mass = checks.positive_number("mass", mass)
        self._scale = 0.15 * (high - low)
        figure = Figure(figsize=(5.0, 5.6))
        heading = "Box, frame {A} and principal axes (m)\n长方体、坐标系 {A} 与惯性主轴"
        figure.text(0.5, 0.98, heading, ha="center", va="top", fontsize=11)
        ax = figure.add_axes((0.0, 0.2, 0.95, 0.76), projection="3d")
        # Room above the highest origin for the frame's axes.
        cube = (low, high + self._scale)
        ax.set(xlim=cube, ylim=cube, zlim=cube, xlabel="x", ylabel="y", zlabel="z")
        ax.set_box_aspect((1, 1, 1))
        ax.locator_params(nbins=4)
        ax.view_init(elev=22, azim=-58)
        self.axes = ax
        (self.edges,) = ax.plot([], [], [], color="gray", linewidth=1.2, gid="edge")
        (self.centre,) = ax.plot([], [], [], "o", color="black", markersize=4)
        self.centre_label = ax.text(0, 0, 0, "  C", fontsize=9)
        self.frame, self.frame_labels, self.principal, self.principal_labels = [], [], [], []
        for k, name in enumerate("xyz"):
            self.frame += ax.plot([], [], [], color=_FRAME_COLOURS[k], linewidth=2, gid=f"frame-{name}")
            self.frame_labels.append(ax.text(0, 0, 0, f" ${name}_A$", color=_FRAME_COLOURS[k]))
        for k in range(3):
            style = {"color": _PRINCIPAL_COLOURS[k], "linestyle": "--", "linewidth": 1.5}
            self.principal += ax.plot([], [], [], gid=f"principal-{k + 1}", **style)
            self.principal_labels.append(ax.text(0, 0, 0, f" $e_{k + 1}$", color=_PRINCIPAL_COLOURS[k], fontsize=9))
        # Only the numbers are redrawn on a move, not their headings: each glyph costs.
        numbers = {"family": _monospace(), "fontsize": 9, "va": "top"}
        tensor_heading = "tensor about the origin of {A} (kg m²)\n对 {A} 原点的惯性张量"
        figure.text(0.06, 0.13, tensor_heading, fontsize=9, va="bottom")
        figure.text(0.94, 0.13, "principal moments (kg m²)\n主惯性矩", fontsize=9, va="bottom", ha="right")
        self.tensor = figure.text(0.06, 0.12, "", gid="tensor", **numbers)
        self.moments = figure.text(0.94, 0.12, "", gid="moments", ha="right", **numbers)
        lines = [self.edges, self.centre, *self.frame, *self.principal]
        labels = [self.centre_label, *self.frame_labels, *self.principal_labels, self.tensor, self.moments]
        self.picture = BlittedFigure(figure, lines + labels)
        self.figure = figure

    def update(self, width, length, height, origin=(0.0, 0.0, 0.0)):
        """Show the box ``0 <= x <= W, 0 <= y <= L, 0 <= z <= H`` and frame {A} at ``origin`` (m).

        ``origin`` is in the box's corner coordinates, as for :func:`dynlib.inertia.box_tensor_about`.
        """
        tensor = inertia.box_tensor_about(width, length, height, origin, self.mass)
        moments, axes = inertia.principal_axes(tensor)
        sides, origin = np.array([width, length, height], dtype=float), checks.vector("origin", origin, 3)
        self.edges.set_data_3d(*_polyline(_box_edges(*sides)))
        self.centre.set_data_3d(*[[v] for v in sides / 2])
        self.centre_label.set_position_3d(sides / 2)
        for k in range(3):
            tip = origin + self._scale * np.eye(3)[k]
            self.frame[k].set_data_3d(*np.column_stack([origin, tip]))
            self.frame_labels[k].set_position_3d(tip)
            tip, tail = origin + 0.8 * self._scale * axes[:, k], origin - 0.4 * self._scale * axes[:, k]
            self.principal[k].set_data_3d(*np.column_stack([tail, tip]))
            self.principal_labels[k].set_position_3d(tip)
        # Adding 0.0 turns -0.0 into 0.0, so a number does not flicker between the two.
        self.tensor.set_text("\n".join(" ".join(f"{v:7.4f}" for v in row) for row in np.round(tensor, 4) + 0.0))
        self.moments.set_text("\n".join(f"{v:7.4f}" for v in np.round(moments, 4) + 0.0))

    def __repr__(self):
        return "<BoxFramePlot>"

    def _repr_png_(self):
        return self.picture._repr_png_()


def box_explorer(mass=1.0):
    """An interactive :class:`BoxFramePlot`: sliders for the edges and the frame's origin.

    Returns a :func:`dynlib.notebook.live_figure` (show it with
    :func:`dynlib.notebook.show_interactive`): six sliders (``W``, ``L``, ``H`` in m; ``x0``,
    ``y0``, ``z0``, the origin of {A} in the box's corner coordinates) beside the picture,
    redrawn whenever a slider moves; by default a 0.3 x 0.5 x 0.2 m box, origin at its corner.
    The one figure is updated in place, which keeps a move quick.

    >>> explorer = box_explorer()
    >>> list(explorer.controls)
    ['W', 'L', 'H', 'x0', 'y0', 'z0']
    """
    import ipywidgets as widgets

    from dynlib.notebook import live_figure

    lows, highs = zip(*((low, high) for _, _, low, high in _BOX_SLIDERS))
    plot = BoxFramePlot(limits=(min(lows), max(highs)), mass=mass)
    sliders = {
        name: widgets.FloatSlider(value=value, min=low, max=high, step=0.01, description=name)
        for name, value, low, high in _BOX_SLIDERS
    }

    def state(W, L, H, x0, y0, z0):
        plot.update(W, L, H, (x0, y0, z0))
        return plot

    return live_figure(state, sliders)
