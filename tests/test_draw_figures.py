"""Tests of the figures of sections 3.2.1 and 3.3 in dynlib.draw: they show the geometry they claim.

Joint positions are checked against forward kinematics written out here with NumPy, independently
of dynlib.description; the spring-mass-damper's arrows against the signs of section 3.2.1.
"""

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402

from dynlib import draw  # noqa: E402
from dynlib.description import Link, SerialChain  # noqa: E402


def dh(theta, d, a, alpha):
    """Rot(z, theta) Trans(0, 0, d) Trans(a, 0, 0) Rot(x, alpha), composed from its four factors."""

    def rot_z(t):
        return np.array([[np.cos(t), -np.sin(t), 0, 0], [np.sin(t), np.cos(t), 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]])

    def rot_x(t):
        return np.array([[1, 0, 0, 0], [0, np.cos(t), -np.sin(t), 0], [0, np.sin(t), np.cos(t), 0], [0, 0, 0, 1]])

    def trans(x, z):
        out = np.eye(4)
        out[0, 3], out[2, 3] = x, z
        return out

    return rot_z(theta) @ trans(0, d) @ trans(a, 0) @ rot_x(alpha)


def frames(rows, joints, q):
    """T_0 ... T_n for DH offsets ``rows`` (theta, d, a, alpha) and joint values ``q``."""
    T = [np.eye(4)]
    for (theta, d, a, alpha), joint, value in zip(rows, joints, q):
        theta, d = (theta + value, d) if joint == "R" else (theta, d + value)
        T.append(T[-1] @ dh(theta, d, a, alpha))
    return np.array(T)


ROWS = [(0.0, 0.5, 0.0, np.pi / 2), (0.3, 0.0, 0.45, 0.0), (0.0, 0.1, 0.35, -np.pi / 2), (0.0, 0.0, 0.12, 0.0)]
JOINTS = ["R", "R", "P", "R"]
POSE = [0.4, -0.7, 0.2, 1.1]


def chain(rows=ROWS, joints=JOINTS, gravity=(0, 0, -9.81)):
    return SerialChain([Link(dh=row, joint=j) for row, j in zip(rows, joints)], gravity=gravity)


def by_gid(fig, gid):
    found = [a for a in fig.axes[0].lines + fig.axes[0].texts if a.get_gid() == gid]
    assert len(found) == 1, f"{gid}: {len(found)} artists"
    return found[0]


def test_chain_figure_puts_the_joints_where_forward_kinematics_does():
    fig = draw.chain_figure(chain(), POSE)
    drawn = np.array(by_gid(fig, "links").get_data_3d()).T
    assert drawn == pytest.approx(frames(ROWS, JOINTS, POSE)[:, :3, 3], abs=1e-12)
    plt.close(fig)


def test_chain_figure_draws_each_frame_along_its_rotation_and_each_joint_along_z():
    expected = frames(ROWS, JOINTS, POSE)
    fig = draw.chain_figure(chain(), POSE)
    for i, T in enumerate(expected):
        for k, name in enumerate("xyz"):
            start, end = np.array(by_gid(fig, f"frame-{i}-{name}").get_data_3d()).T
            assert start == pytest.approx(T[:3, 3], abs=1e-12)
            assert (end - start) / np.linalg.norm(end - start) == pytest.approx(T[:3, k], abs=1e-12)
    for i in range(1, 5):  # joint i turns or slides about z_{i-1}
        start, end = np.array(by_gid(fig, f"joint-{i}").get_data_3d()).T
        axis = (end - start) / np.linalg.norm(end - start)
        assert axis == pytest.approx(expected[i - 1][:3, 2], abs=1e-12)
        assert (start + end) / 2 == pytest.approx(expected[i - 1][:3, 3], abs=1e-12)
    plt.close(fig)


def test_chain_figure_marks_a_point_of_a_link_in_the_base_frame():
    r = np.array([-0.1, 0.02, 0.03])
    fig = draw.chain_figure(chain(), POSE, point=(3, r))
    drawn = np.array(by_gid(fig, "point").get_data_3d()).ravel()
    assert drawn == pytest.approx((frames(ROWS, JOINTS, POSE)[3] @ np.append(r, 1))[:3], abs=1e-12)
    plt.close(fig)


def test_chain_figure_rejects_a_pose_of_the_wrong_length_and_a_bad_link():
    with pytest.raises(ValueError, match="4 joint values"):
        draw.chain_figure(chain(), [0.0, 0.0])
    with pytest.raises(ValueError, match="link index"):
        draw.chain_figure(chain(), POSE, point=(5, (0, 0, 0)))


PLANAR = [(-np.pi / 2, 0.0, 1.0, 0.0), (0.0, 0.0, 0.8, 0.0), (0.0, 0.0, 0.5, 0.0)]


def test_planar_figure_joints_and_frame_axes_follow_forward_kinematics():
    q = [0.5, 0.9, -0.4]
    fig = draw.planar_chain_figure(chain(PLANAR, "RRR", gravity=(0, -9.81, 0)), q)
    expected = frames(PLANAR, "RRR", q)
    assert by_gid(fig, "links").get_xydata() == pytest.approx(expected[:, :2, 3], abs=1e-12)
    for i, T in enumerate(expected):
        start, end = by_gid(fig, f"frame-{i}-x").get_xydata()
        assert (end - start) / np.linalg.norm(end - start) == pytest.approx(T[:2, 0], abs=1e-12)
    # with the offset -pi/2 and q_1 = 0, link 1 hangs straight down, along gravity
    hanging = draw.planar_chain_figure(chain(PLANAR, "RRR", gravity=(0, -9.81, 0)), [0.0, 0.0, 0.0])
    assert by_gid(hanging, "links").get_xydata()[1] == pytest.approx([0.0, -1.0], abs=1e-12)
    arrow = by_gid(hanging, "gravity")
    direction = np.subtract(arrow.xy, arrow.xyann)
    assert direction / np.linalg.norm(direction) == pytest.approx([0.0, -1.0], abs=1e-12)
    plt.close(fig)
    plt.close(hanging)


def test_planar_figure_refuses_a_spatial_chain():
    with pytest.raises(ValueError, match="z_0"):
        draw.planar_chain_figure(chain(), POSE)


def direction(fig, gid):
    arrow = by_gid(fig, gid)
    step = np.subtract(arrow.xy, arrow.xyann)
    return step / np.linalg.norm(step)


def test_spring_mass_damper_signs_are_those_of_section_3_2_1():
    fig = draw.spring_mass_damper_figure()
    down = np.array([0.0, -1.0])
    # x0, x1 and both weights point down (P = k (x1 - x0)^2 / 2 - M1 g x1 - M0 g x0) ...
    for gid in ("coordinate-x0", "coordinate-x1", "weight-support", "weight-body"):
        assert direction(fig, gid) == pytest.approx(down), gid
    # ... and W = F x1 - F x0: F along +x1 on the body, along -x0 on the support
    assert direction(fig, "force-body") == pytest.approx(down)
    assert direction(fig, "force-support") == pytest.approx(-down)
    plt.close(fig)


def test_spring_and_damper_join_the_support_to_the_body_and_the_coordinates_reach_them():
    fig = draw.spring_mass_damper_figure()
    ax = fig.axes[0]
    support, body = (next(p for p in ax.patches if p.get_gid() == gid) for gid in ("support", "body"))
    support_bottom, body_top = support.get_y(), body.get_y() + body.get_height()
    for gid in ("spring", "damper"):
        heights = by_gid(fig, gid).get_ydata()
        heights = heights[np.isfinite(heights)]
        assert (heights.max(), heights.min()) == pytest.approx((support_bottom, body_top)), gid
    for gid, block in (("coordinate-x0", support), ("coordinate-x1", body)):
        tip = by_gid(fig, gid).xy[1]
        assert block.get_y() <= tip <= block.get_y() + block.get_height(), gid
    plt.close(fig)


# ---------------------------------------------------------------------------------------------
# Every figure-making function of dynlib draws Chinese without missing glyphs ("tofu").

from pathlib import Path  # noqa: E402

from matplotlib import font_manager  # noqa: E402

from dynlib import animate, notebook, plots  # noqa: E402

LOOK = Path(__file__).resolve().parents[1] / "_build" / "figures"  # the PNGs, for a person to look at
T = np.linspace(0.0, 2.0, 41)
Q = np.column_stack([np.sin(T), 0.5 * np.cos(T)])
JOINT_NAMES = ["θ₁ 肩关节 shoulder", "θ₂ 肘关节 elbow"]


def _arm_axes():
    fig, ax = plt.subplots(figsize=(3.4, 3.4))
    animate.draw_arm(ax, np.radians([30, 45]), [1.0, 0.8])
    ax.set_title("二连杆机械手 · two-link arm", fontsize="medium")
    return fig


# One call of each figure-making function, with Chinese in every text it takes.
FIGURES = {
    "disc_figure": lambda: draw.disc_figure(),
    "rod_figure": lambda: draw.rod_figure(axis_at=0.5),
    "box_figure": lambda: draw.box_figure(0.3, 0.5, 0.2, principal=np.eye(3), caption="绕质心 about C"),
    "draw_box": lambda: draw.box_figure(0.3, 0.5, 0.2, title="绕角点的惯性主轴\n$e_1$, $e_2$, $e_3$"),
    "spring_mass_damper_figure": draw.spring_mass_damper_figure,
    "chain_figure": lambda: draw.chain_figure(chain(), POSE, point=(3, (0.1, 0, 0))),
    "planar_chain_figure": lambda: draw.planar_chain_figure(
        chain(rows=[(0, 0, 1, 0), (0, 0, 0.8, 0)], joints="RR", gravity=(0, -9.81, 0)), [0.3, 0.5], title="平面二连杆"
    ),
    "BoxFramePlot": lambda: draw.BoxFramePlot(),
    "box_explorer": lambda: draw.box_explorer().drawn,
    "plot_torque_split": lambda: plots.plot_torque_split(T, Q, 0.1 * Q, 1 + Q, JOINT_NAMES, units=["N m", "N"]),
    "plot_phase_portrait": lambda: plots.plot_phase_portrait(Q, np.cos(Q), JOINT_NAMES, title="相轨迹 · phase"),
    "plot_energy": lambda: plots.plot_energy(T, T**2, 4 - T**2),
    "plot_divergence": lambda: plots.plot_divergence(T, Q, Q + 1e-3, ("起点 a", "起点 b"), JOINT_NAMES),
    "ArmMotionPlot": lambda: _updated(plots.ArmMotionPlot(2, 1.8, 2.0, joint_names=JOINT_NAMES)),
    "plot_arm_motion": lambda: plots.plot_arm_motion(T, Q, [1.0, 0.8], joint_names=JOINT_NAMES),
    "draw_arm": _arm_axes,
}


def _updated(view):
    view.update(T, Q, [1.0, 0.8])
    return view


def _figure_makers():
    """Names of dynlib's public functions and classes that make a figure."""
    names = {name for name in dir(draw) + dir(plots) if name.endswith(("_figure", "Plot")) or name.startswith("plot_")}
    return names | {"draw_box", "box_explorer", "draw_arm"}


def png_of(picture):
    """Render a Figure or an object with ``_repr_png_``; return the PNG bytes."""
    if hasattr(picture, "_repr_png_"):
        return picture._repr_png_()
    import io

    buffer = io.BytesIO()
    picture.savefig(buffer, format="png", bbox_inches="tight")
    plt.close(picture)
    return buffer.getvalue()


def missing_glyphs(make, caplog):
    """The warnings of Matplotlib about characters it could not draw, while ``make()`` is rendered."""
    import warnings

    caplog.clear()
    with warnings.catch_warnings(record=True) as caught, caplog.at_level("WARNING", logger="matplotlib"):
        warnings.simplefilter("always")
        png = png_of(make())
    found = [str(w.message) for w in caught if "missing from font" in str(w.message)]
    found += [r.getMessage() for r in caplog.records if "does not have a glyph" in r.getMessage()]
    return png, found


@pytest.fixture
def chinese_font():
    with matplotlib.rc_context():
        notebook.use_cjk_font()
        yield


def test_every_figure_maker_has_a_case():
    assert _figure_makers() <= set(FIGURES), f"no Chinese rendering case for {_figure_makers() - set(FIGURES)}"


def test_the_font_is_dynlibs_own_file_not_the_machines():
    with matplotlib.rc_context():
        notebook.use_cjk_font()
        wanted = font_manager.FontProperties(family=notebook.CJK_FAMILY)
        found = font_manager.findfont(wanted, fallback_to_default=False)
    assert Path(found) == notebook.CJK_FONT and notebook.CJK_FONT.stat().st_size < 4_000_000
    assert (notebook.CJK_FONT.parent / "OFL.txt").read_text().count("SIL OPEN FONT LICENSE Version 1.1") == 1


@pytest.mark.parametrize("name", sorted(FIGURES))
def test_figure_draws_its_chinese_without_missing_glyphs(name, chinese_font, caplog):
    png, missing = missing_glyphs(FIGURES[name], caplog)
    assert not missing, f"{name}: {missing[:3]}"
    LOOK.mkdir(parents=True, exist_ok=True)
    (LOOK / f"{name}.png").write_bytes(png)


def test_the_check_sees_tofu_without_the_font_and_in_math(caplog):
    """Without dynlib's font Matplotlib's DejaVu Sans has no Chinese; and mathtext has no fallback."""
    with matplotlib.rc_context({"font.family": ["sans-serif"]}):
        _, missing = missing_glyphs(draw.disc_figure, caplog)
    assert any("missing from font" in m for m in missing)
    with matplotlib.rc_context():
        notebook.use_cjk_font()

        def math_and_chinese():
            fig, ax = plt.subplots()
            ax.set_xlabel(r"$\theta$ 角度")
            return fig

        _, missing = missing_glyphs(math_and_chinese, caplog)
    assert any("does not have a glyph" in m for m in missing)
