"""Tests of dynlib.animate: the drawn arm is where forward kinematics puts it, and the
animations are offline, deterministic HTML with the frames asked for."""

import base64
import io
import re

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from PIL import Image  # noqa: E402

from dynlib import animate, animation_html  # noqa: E402


def joints_by_complex_numbers(q, lengths, reference):
    """Independent forward kinematics: each link is a rotated complex number.

    From the downward vertical a link of length l at absolute angle phi points along
    -1j * exp(1j * phi) (that is (sin phi, -cos phi)); from the x axis along exp(1j * phi).
    """
    phi = np.cumsum(q)
    direction = np.exp(1j * phi) * (-1j if reference == "down" else 1.0)
    z = np.concatenate([[0.0], np.cumsum(np.asarray(lengths) * direction)])
    return np.column_stack([z.real, z.imag])


@pytest.mark.parametrize("reference", ["down", "x"])
def test_arm_points_match_complex_number_kinematics(reference):
    rng = np.random.default_rng(3)
    for n in (1, 2, 4):
        lengths = rng.uniform(0.2, 2.0, n)
        q = rng.uniform(-np.pi, np.pi, n)
        expected = joints_by_complex_numbers(q, lengths, reference)
        assert animate.arm_points(q, lengths, reference) == pytest.approx(expected, abs=1e-12)


def test_arm_points_of_many_poses_stack_the_single_poses():
    q = np.array([[0.1, 0.2], [1.0, -2.0], [3.0, 0.5]])
    stacked = animate.arm_points(q, [1.0, 0.5])
    assert stacked.shape == (3, 3, 2)
    for row, pose in zip(stacked, q):
        assert row == pytest.approx(joints_by_complex_numbers(pose, [1.0, 0.5], "down"))


def test_hanging_and_horizontal_pendulum_by_hand():
    assert animate.arm_points([0.0], [2.0])[-1] == pytest.approx([0.0, -2.0])
    assert animate.arm_points([np.pi / 2], [2.0])[-1] == pytest.approx([2.0, 0.0])
    assert animate.arm_points([np.pi / 2], [2.0], reference="x")[-1] == pytest.approx([0.0, 2.0])


def test_drawn_arm_ends_at_the_forward_kinematics_tip():
    q, lengths = np.radians([30.0, 45.0]), [1.0, 0.8]
    fig, ax = plt.subplots()
    links, tip = animate.draw_arm(ax, q, lengths)
    expected = joints_by_complex_numbers(q, lengths, "down")
    assert links.get_xydata() == pytest.approx(expected)
    assert tip.get_xydata()[0] == pytest.approx(expected[-1])
    segment_lengths = np.linalg.norm(np.diff(links.get_xydata(), axis=0), axis=1)
    assert segment_lengths == pytest.approx(lengths)
    reach = 1.8
    assert ax.get_xlim()[1] >= reach and ax.get_ylim()[0] <= -reach  # every pose fits in the view
    plt.close(fig)


def test_drawn_pendulum_bob_is_at_l_sin_theta_minus_l_cos_theta():
    fig, ax = plt.subplots()
    rod, bob = animate.draw_pendulum(ax, 0.7, 1.3)
    assert bob.get_xydata()[0] == pytest.approx([1.3 * np.sin(0.7), -1.3 * np.cos(0.7)])
    plt.close(fig)


def frames_of(html):
    return [
        Image.open(io.BytesIO(base64.b64decode(data.replace("\\\n", ""))))
        for data in re.findall(r'data:image/png;base64,([A-Za-z0-9+/=\\\n]*)"', html)
    ]


@pytest.fixture(scope="module")
def swing():
    t = np.linspace(0.0, 2.0, 201)
    q = np.column_stack([0.8 * np.sin(np.pi * t), 0.5 * np.cos(np.pi * t)])
    return t, q


def test_animation_has_the_requested_frames_as_images(swing):
    t, q = swing
    anim = animate.animate_arm(t, q, [1.0, 0.8], frames=7, dpi=50, size=2.0)
    assert anim.frames == 7
    assert "new Array(7)" in anim.html
    images = frames_of(anim.html)
    assert len(images) == 7
    assert {image.size for image in images} == {(100, 100)}
    assert len({image.tobytes() for image in images}) == 7  # the arm moves between frames


def test_animation_is_offline_and_the_same_on_every_run(swing):
    t, q = swing
    first = animate.animate_arm(t, q, [1.0, 0.8], frames=5)
    second = animate.animate_arm(t, q, [1.0, 0.8], frames=5)
    assert re.search(r"https?://", first.html) is None
    assert "<link" not in first.html and "fa fa-" not in first.html
    assert first.html == second.html
    assert first._repr_html_() == first.html
    other = animate.animate_arm(t, q, [1.0, 0.9], frames=5)
    ids = [set(re.findall(r"_anim_img(\w+)", a.html)) for a in (first, other)]
    assert len(ids[0]) == 1 and ids[0] != ids[1]  # two players on one page do not clash


def test_animation_interval_plays_in_real_time(swing):
    t, q = swing
    anim = animate.animate_arm(t, q, [1.0, 0.8], frames=11)
    interval_ms = float(re.search(r"new Animation\(frames, img_id, slider_id, ([\d.]+),", anim.html).group(1))
    assert interval_ms == pytest.approx(1000 * 2.0 / 10, abs=1)


def test_each_frame_is_drawn_once_and_the_canvas_is_left_as_it_was():
    """Encoding draws each frame once (Matplotlib's save also drew it on the canvas, unread)."""
    from matplotlib.animation import FuncAnimation

    fig, ax = plt.subplots(figsize=(1, 1), dpi=20)
    (line,) = ax.plot([0, 1], [0, 0])
    drawn, draw = [], fig.draw
    fig.draw = lambda renderer: drawn.append(line.get_ydata()[1]) or draw(renderer)
    animation = FuncAnimation(fig, lambda k: line.set_ydata([0, k]), frames=4)
    html = animation_html.encode_animation(animation, 10.0, {"en": "A line.", "zh": "一条线。"})
    plt.close(fig)
    assert drawn == [0, 1, 2, 3]
    assert "draw_idle" not in vars(fig.canvas)  # the canvas's own method again
    assert len(frames_of(html)) == 4


def test_long_animation_stays_small():
    t = np.linspace(0.0, 10.0, 1001)
    q = np.column_stack([2.0 * np.sin(1.3 * t), 3.0 * np.sin(2.9 * t)])
    anim = animate.animate_arm(t, q, [1.0, 0.8], frames=100)
    assert len(anim.html) < 1_000_000


def test_pendulum_animation_frames(swing):
    t, q = swing
    anim = animate.animate_pendulum(t, q[:, 0], 1.0, frames=3)
    assert anim.frames == 3 and len(frames_of(anim.html)) == 3
    assert repr(anim) == "<AnimationHTML: 3 frames>"


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda t, q: animate.animate_arm(t, q, [1.0]), r"q: expected shape \(5, 1\)"),
        (lambda t, q: animate.animate_arm(t[:-1], q, [1.0, 1.0]), r"q: expected shape \(4, 2\)"),
        (
            lambda t, q: animate.animate_arm(t, np.where(q > 0.5, np.nan, q), [1.0, 1.0]),
            "q: joint angles must be finite",
        ),
        (lambda t, q: animate.animate_arm(t[::-1], q, [1.0, 1.0]), "t: times must be finite and strictly increasing"),
        (lambda t, q: animate.animate_arm(t, q, [1.0, -1.0]), "lengths: link 2 has length -1.0"),
        (lambda t, q: animate.animate_arm(t, q, [1.0, np.inf]), "lengths: link 2"),
        (lambda t, q: animate.animate_arm(t, q, [1.0, 1.0], frames=1), "frames: expected an integer of at least 2"),
        (lambda t, q: animate.animate_arm(t, q, [1.0, 1.0], reference="up"), "reference: expected one of"),
        (lambda t, q: animate.animate_pendulum(t, q, 1.0), "theta: expected a 1-D array"),
        (lambda t, q: animate.arm_points([0.1, 0.2, 0.3], [1.0, 1.0]), r"q: expected shape \(2,\)"),
    ],
)
def test_bad_input_names_the_argument(call, message):
    t = np.linspace(0.0, 1.0, 5)
    q = np.column_stack([t, -t])
    with pytest.raises(ValueError, match=message):
        call(t, q)


def test_animation_is_a_gif_where_scripts_are_stripped_and_the_player_where_they_run(swing):
    t, q = swing
    anim = animate.animate_arm(t, q, [1.0, 0.8], frames=6, dpi=50, size=2.0)
    # What a sanitizer that drops every <script> (JupyterLab, untrusted) leaves: one image, no dead buttons.
    sanitized = re.sub(r"<script.*?</script>", "", anim.html, flags=re.S)
    assert sanitized.count("<img") == 1 and "<button" not in sanitized
    (data,) = re.findall(r'<img src="data:image/gif;base64,([A-Za-z0-9+/=]+)"', sanitized)
    gif = Image.open(io.BytesIO(base64.b64decode(data)))
    assert gif.n_frames == 6 and gif.info["loop"] == 0
    assert gif.info["duration"] == pytest.approx(1000 * 2.0 / 5, abs=10)  # real time, as the player
    for k, frame in enumerate(frames_of(anim.html)):  # the player's frames, from its inert markup
        gif.seek(k)
        assert np.array_equal(np.asarray(gif.convert("RGB")), np.asarray(frame.convert("RGB")))
    # The player waits in an inert script (no nested </script> ends it early) for the upgrade.
    inert = re.search(r'<script type="text/html">(.*?)</script>', anim.html, flags=re.S).group(1)
    assert 'id="_anim_img' in inert and "<\\/script>" in inert


def test_description_of_a_pendulum_names_it_and_its_swing():
    """A pendulum released at 0.4 rad from the downward vertical swings between -0.4 and 0.4 rad:
    the text alternative says so, in both languages, with the duration and the frames."""
    t = np.linspace(0.0, 3.0, 301)
    anim = animate.animate_pendulum(t, 0.4 * np.cos(2 * np.pi * t), 1.25, frames=7)
    english = re.search(r'data-alt-en="([^"]*)"', anim.html).group(1)
    chinese = re.search(r'data-alt-zh="([^"]*)"', anim.html).group(1)
    assert english.startswith("Animation, 7 frames over 3.0 s: a simple pendulum of length 1.25 m")
    assert "between -0.40 and 0.40 rad from the downward vertical" in english
    assert chinese.startswith("动画，共 7 帧，历时 3.0 s：长 1.25 m 的单摆") and "-0.40 至 0.40 rad" in chinese
    # Where no script runs the GIF is all a reader gets: it carries the English text.
    assert re.search(r'<img src="data:image/gif;base64,[^"]*" alt="([^"]*)" lang="en">', anim.html).group(1) == english


def test_description_of_an_arm_gives_each_joints_range_and_the_callers_sentence(swing):
    t, q = swing  # joint 1: 0.8 sin(pi t), joint 2: 0.5 cos(pi t) over 2 s: both swing fully
    anim = animate.animate_arm(
        t, q, [1.0, 0.8], frames=41, description=("The arm swinging.", "机械手在摆动。"), reference="x"
    )
    english = re.search(r'data-alt-en="([^"]*)"', anim.html).group(1)
    chinese = re.search(r'data-alt-zh="([^"]*)"', anim.html).group(1)
    assert english.startswith("The arm swinging. Animation, 41 frames over 2.0 s: a planar arm of 2 links")
    assert "(1.00 m, 0.80 m) moving with" in english
    assert "joint 1 between -0.80 and 0.80 rad, joint 2 between -0.50 and 0.50 rad" in english
    assert "measured from the x axis" in english and english.endswith("The path of its tip is drawn.")
    assert chinese.startswith("机械手在摆动。动画，共 41 帧") and "二连杆平面机械手" in chinese
    assert "关节 1 在 -0.80 至 0.80 rad 之间，关节 2 在 -0.50 至 0.50 rad 之间" in chinese


@pytest.mark.parametrize("description", ["only English", ("English", ""), {"en": "English"}, ("a", "b", "c")])
def test_a_description_needs_both_languages(swing, description):
    t, q = swing
    with pytest.raises(ValueError, match="description: expected an \\(English, Chinese\\) pair"):
        animate.animate_arm(t, q, [1.0, 0.8], frames=3, description=description)


def test_the_players_controls_are_labelled_and_its_icons_hidden(swing):
    t, q = swing
    inert = re.search(
        r'<script type="text/html">(.*?)</script>', animate.animate_arm(t, q, [1.0, 0.8], frames=3).html, flags=re.S
    ).group(1)
    assert re.search(r'<input id="_anim_slider\w+" type="range" class="anim-slider" aria-label="Frame"', inert)
    buttons = re.findall(r"<button ([^>]*)>\s*(.*?)</button>", inert, flags=re.S)
    assert len(buttons) == 9
    for attributes, content in buttons:
        assert 'aria-label="' in attributes and content.startswith('<span aria-hidden="true">'), (attributes, content)
    assert 'role="radiogroup"' in inert and 'aria-label="Repetition mode"' in inert


def test_description_says_when_a_joint_turns_all_the_way_round():
    t = np.linspace(0.0, 1.0, 101)
    q = np.column_stack([0.1 * t, 5 * np.pi * t])  # joint 2 turns through 5 pi rad: 2.5 turns
    anim = animate.animate_arm(t, q, [1.0, 0.8], frames=11)
    assert "joint 1 between 0.00 and 0.10 rad, joint 2 between 0.00 and 15.71 rad (2.5 turns)" in anim.html
    assert "关节 2 在 0.00 至 15.71 rad 之间（转过 2.5 圈）" in anim.html
