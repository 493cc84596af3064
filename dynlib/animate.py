"""Drawings and animations of planar pendulums and n-link planar arms: the pictures and their frames.

Angle convention (the chapter's, Figs 3-6 and 3-7): with ``reference="down"`` joint
angle ``q[0]`` is measured from the downward vertical, counter-clockwise positive, and
each later ``q[i]`` is measured from the previous link, so joint ``k`` sits at

    x_k = sum_{i<k} l_i sin(q_0 + ... + q_i),    y_k = -sum_{i<k} l_i cos(q_0 + ... + q_i).

With ``reference="x"`` the first angle is measured from the +x axis instead (the DH
habit of section 3.3): x_k = sum l_i cos(...), y_k = sum l_i sin(...). Lengths in m,
angles in rad, the base at the origin, y up.

Animations are returned as :class:`dynlib.animation_html.AnimationHTML`: :mod:`dynlib.animation_html`
encodes the frames as self-contained HTML that plays with no kernel and no network.

For a reader who cannot see it, an animation says what it shows: its images carry a text
alternative made from the motion itself (:func:`describe_motion`: which arm, over how long,
each joint's range), after an optional sentence of the caller's, in English and in Chinese.
Both are stored in the output (the notebook's outputs are the same in both editions of the
book); where the player's script runs it takes the language of the page (the nearest ``lang``
attribute: ``zh-CN`` in the Chinese edition) for the image's ``alt`` and for its controls'
labels. Where no script runs, the GIF's ``alt`` is the English one and the Chinese one waits in
its ``data-alt-zh`` attribute. Every control is a native ``<button>`` or slider with a label, so
Tab reaches each one: Enter or Space presses a button (play, pause, step), the arrow keys move
the frame slider one frame.
"""

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation

from .animation_html import AnimationHTML, encode_animation
from .notebook import check_alt_texts

_REFERENCES = ("down", "x")


def _check_lengths(lengths):
    lengths = np.atleast_1d(np.asarray(lengths, dtype=float))
    if lengths.ndim != 1 or lengths.size == 0:
        raise ValueError(f"lengths: expected a non-empty 1-D sequence of link lengths, got shape {lengths.shape}")
    bad = ~np.isfinite(lengths) | (lengths <= 0)
    if bad.any():
        link = int(np.flatnonzero(bad)[0]) + 1
        raise ValueError(f"lengths: link {link} has length {lengths[link - 1]}, expected a finite positive number")
    return lengths


def _check_reference(reference):
    if reference not in _REFERENCES:
        raise ValueError(f"reference: expected one of {_REFERENCES}, got {reference!r}")


def arm_points(q, lengths, reference="down"):
    """Positions of the base, every joint and the tip of a planar arm.

    Parameters
    ----------
    q : array_like, shape (n,) or (N, n)
        Joint angles in rad, relative angles as in the module docstring; a 2-D array
        holds N poses, one per row.
    lengths : array_like, shape (n,)
        Link lengths in m.
    reference : {"down", "x"}
        Where the first angle is measured from: the downward vertical (the chapter's
        pendulum and two-link arm) or the +x axis.

    Returns
    -------
    numpy.ndarray, shape (n + 1, 2) or (N, n + 1, 2)
        Row 0 is the base (origin), row k the far end of link k; columns x, y in m.

    Examples
    --------
    >>> arm_points([np.pi / 2, -np.pi / 2], [1.0, 0.5]).round(6)
    array([[ 0. ,  0. ],
           [ 1. , -0. ],
           [ 1. , -0.5]])
    """
    lengths = _check_lengths(lengths)
    _check_reference(reference)
    q = np.asarray(q, dtype=float)
    if q.ndim not in (1, 2) or q.shape[-1] != lengths.size:
        raise ValueError(
            f"q: expected shape ({lengths.size},) or (N, {lengths.size}) to match {lengths.size} lengths, got {q.shape}"
        )
    if not np.isfinite(q).all():
        raise ValueError("q: joint angles must be finite")
    absolute = np.cumsum(q, axis=-1)
    if reference == "down":
        steps = np.stack([np.sin(absolute), -np.cos(absolute)], axis=-1)
    else:
        steps = np.stack([np.cos(absolute), np.sin(absolute)], axis=-1)
    joints = np.cumsum(steps * lengths[:, None], axis=-2)
    base = np.zeros(joints.shape[:-2] + (1, 2))
    return np.concatenate([base, joints], axis=-2)


def draw_arm(ax, q, lengths, reference="down", color="C0", reach=None):
    """Draw a planar arm at one pose on the Matplotlib axes ``ax``.

    Links are drawn as a line through the joints, joints as open circles, the tip as a
    filled circle (the point mass of the chapter's model). Conventions as in
    :func:`arm_points`.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    q : array_like, shape (n,)
        Joint angles in rad.
    lengths : array_like, shape (n,)
        Link lengths in m.
    reference : {"down", "x"}
    color : str
        Matplotlib colour of the arm.
    reach : float, optional
        Half-width (m) of the square view around the base; default ``sum(lengths)``,
        so that every pose fits.

    Returns
    -------
    (links, tip) : pair of matplotlib.lines.Line2D
        ``links`` has the points of :func:`arm_points` as data, so
        ``links.get_xydata()[-1]`` is the tip; ``tip`` is the tip's marker alone.

    Examples
    --------
    >>> fig, ax = plt.subplots()
    >>> links, tip = draw_arm(ax, [0.0], [2.0])
    >>> links.get_xydata()[-1].tolist(), tip.get_xydata().tolist()
    ([0.0, -2.0], [[0.0, -2.0]])
    >>> plt.close(fig)
    """
    q = np.asarray(q, dtype=float)
    if q.ndim != 1:
        raise ValueError(f"q: expected one pose, shape (n,), got {q.shape}")
    points = arm_points(q, lengths, reference)
    reach = float(np.sum(lengths)) if reach is None else reach
    if not (np.isfinite(reach) and reach > 0):
        raise ValueError(f"reach: expected a finite positive half-width in m, got {reach}")
    margin = 1.1 * reach
    ax.set_xlim(-margin, margin)
    ax.set_ylim(-margin, margin)
    ax.set_aspect("equal")
    ax.set_xlabel("x (m)")
    ax.set_ylabel("y (m)")
    ax.plot([-0.08 * reach, 0.08 * reach], [0, 0], color="0.3", lw=3, solid_capstyle="butt")
    (links,) = ax.plot(points[:, 0], points[:, 1], "-o", color=color, lw=3, ms=6, mfc="white")
    (tip,) = ax.plot(points[-1:, 0], points[-1:, 1], "o", color=color, ms=10)
    return links, tip


def draw_pendulum(ax, theta, length):
    """Draw the simple pendulum of Fig 3-6 at angle ``theta`` (rad, from the downward vertical).

    Returns ``(rod, bob)`` as :func:`draw_arm` does.

    Examples
    --------
    >>> fig, ax = plt.subplots()
    >>> rod, bob = draw_pendulum(ax, np.pi / 2, 1.5)
    >>> rod.get_xydata()[-1].round(6).tolist()
    [1.5, -0.0]
    >>> plt.close(fig)
    """
    return draw_arm(ax, [float(theta)], [length])


def _check_trajectory(t, q, n):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t: expected a 1-D array of at least 2 times, got shape {t.shape}")
    if not np.isfinite(t).all() or np.any(np.diff(t) <= 0):
        raise ValueError("t: times must be finite and strictly increasing")
    q = np.asarray(q, dtype=float)
    if q.ndim == 1 and n == 1:
        q = q[:, None]
    if q.shape != (t.size, n):
        raise ValueError(
            f"q: expected shape ({t.size}, {n}) (one row per time in t, one column per link), got {q.shape}"
        )
    if not np.isfinite(q).all():
        raise ValueError("q: joint angles must be finite")
    return t, q


_ARMS_ZH = {1: "单连杆", 2: "二连杆", 3: "三连杆"}


def _metres(lengths):
    return ", ".join(f"{length:.2f} m" for length in lengths)


def describe_motion(times, poses, lengths, reference="down", trace=True):
    """What an animation of a planar arm shows, in words: its text alternative for a reader who
    cannot see it, in English and in Chinese.

    It names the arm (a pendulum when it has one link and hangs from the downward vertical),
    the duration and the number of frames, the range each joint angle sweeps, where the angles
    are measured from, and whether the tip's path is drawn. Conventions as in :func:`arm_points`.

    Parameters
    ----------
    times : array_like, shape (N,)
        The frames' times in s, increasing.
    poses : array_like, shape (N, n)
        The joint angles in rad at those times.
    lengths : array_like, shape (n,)
        Link lengths in m.
    reference : {"down", "x"}
    trace : bool
        Whether the animation draws the tip's path.

    Returns
    -------
    dict
        ``{"en": English sentence, "zh": Chinese sentence}``.

    Examples
    --------
    >>> text = describe_motion([0.0, 1.0, 2.0], [[0.3], [-0.3], [0.3]], [1.0], trace=False)
    >>> print(text["en"])  # doctest: +NORMALIZE_WHITESPACE
    Animation, 3 frames over 2.0 s: a simple pendulum of length 1.00 m swinging
    between -0.30 and 0.30 rad from the downward vertical.
    >>> text["zh"]
    '动画，共 3 帧，历时 2.0 s：长 1.00 m 的单摆在偏离竖直向下方向 -0.30 至 0.30 rad 之间摆动。'
    """
    lengths = _check_lengths(lengths)
    _check_reference(reference)
    times = np.asarray(times, dtype=float)
    poses = np.asarray(poses, dtype=float).reshape(times.size, lengths.size)
    low, high = poses.min(axis=0), poses.max(axis=0)
    head_en = f"Animation, {times.size} frames over {times[-1] - times[0]:.1f} s: "
    head_zh = f"动画，共 {times.size} 帧，历时 {times[-1] - times[0]:.1f} s："
    tip_en = " The path of its tip is drawn." if trace else ""
    tip_zh = "图中画出末端走过的路径。" if trace else ""
    if lengths.size == 1 and reference == "down":
        return {
            "en": f"{head_en}a simple pendulum of length {lengths[0]:.2f} m swinging between "
            f"{low[0]:.2f} and {high[0]:.2f} rad from the downward vertical.{tip_en}",
            "zh": f"{head_zh}长 {lengths[0]:.2f} m 的单摆在偏离竖直向下方向 {low[0]:.2f} 至 {high[0]:.2f} rad "
            f"之间摆动。{tip_zh}",
        }
    # A joint that spins all the way round is said to: its range alone reads like a wide swing.
    turns = (high - low) / (2 * np.pi)
    ranges_en = ", ".join(
        f"joint {k + 1} between {a:.2f} and {b:.2f} rad" + (f" ({n:.1f} turns)" if n > 1 else "")
        for k, (a, b, n) in enumerate(zip(low, high, turns))
    )
    ranges_zh = "，".join(
        f"关节 {k + 1} 在 {a:.2f} 至 {b:.2f} rad 之间" + (f"（转过 {n:.1f} 圈）" if n > 1 else "")
        for k, (a, b, n) in enumerate(zip(low, high, turns))
    )
    origin_en = "the downward vertical" if reference == "down" else "the x axis"
    origin_zh = "竖直向下方向" if reference == "down" else "x 轴"
    later_en = ", each later angle from the previous link" if lengths.size > 1 else ""
    later_zh = "，其后各角从前一连杆量起" if lengths.size > 1 else ""
    name_zh = _ARMS_ZH.get(lengths.size, f"{lengths.size} 连杆")
    return {
        "en": f"{head_en}a planar arm of {lengths.size} link{'s' if lengths.size > 1 else ''} "
        f"({_metres(lengths)}) moving with {ranges_en} (joint 1's angle measured from {origin_en}{later_en})."
        f"{tip_en}",
        "zh": f"{head_zh}{name_zh}平面机械手（连杆长 {_metres(lengths).replace(', ', '、')}）运动，{ranges_zh}"
        f"（关节 1 的角从{origin_zh}量起{later_zh}）。{tip_zh}",
    }


def _check_description(description):
    """The caller's sentence as ``{"en": ..., "zh": ...}``, from a pair or such a mapping; or None."""
    if description is None:
        return None
    pair = (description.get("en"), description.get("zh")) if isinstance(description, dict) else description
    if not (isinstance(pair, (tuple, list)) and len(pair) == 2 and all(isinstance(x, str) and x.strip() for x in pair)):
        raise ValueError(
            "description: expected an (English, Chinese) pair of non-empty sentences or a mapping with keys "
            f"'en' and 'zh', got {description!r}"
        )
    english, chinese = check_alt_texts(*pair, names=("description (English)", "description (Chinese)"))
    return {"en": english, "zh": chinese}


def animate_arm(t, q, lengths, reference="down", frames=60, trace=True, dpi=60, size=3.2, description=None):
    """Animate a planar arm along a sampled trajectory, as offline HTML.

    The trajectory is resampled (linear interpolation) at ``frames`` evenly spaced
    times and played in real time: the frame interval is ``(t[-1] - t[0]) / (frames - 1)``.

    Parameters
    ----------
    t : array_like, shape (N,)
        Strictly increasing sample times in s.
    q : array_like, shape (N, n)
        Joint angles in rad at those times, conventions as in :func:`arm_points`.
    lengths : array_like, shape (n,)
        Link lengths in m.
    reference : {"down", "x"}
        Where the first angle is measured from.
    frames : int
        Number of frames (at least 2); with the defaults a frame is a few kB.
    trace : bool
        Draw the path of the tip up to the current frame.
    dpi, size : float
        Resolution and side in inches of the square figure; ``size * dpi`` pixels.
    description : (str, str) or dict, optional
        What the animation shows in its chapter, in English and in Chinese (a pair, or a mapping
        with keys ``"en"`` and ``"zh"``); the text alternative of its images is this sentence
        followed by :func:`describe_motion`'s.

    Returns
    -------
    AnimationHTML

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> anim = animate_arm(t, np.column_stack([t, -t]), [1.0, 0.5], frames=5)
    >>> anim
    <AnimationHTML: 5 frames>
    >>> "http" in anim.html
    False
    """
    lengths = _check_lengths(lengths)
    _check_reference(reference)
    t, q = _check_trajectory(t, q, lengths.size)
    if int(frames) != frames or frames < 2:
        raise ValueError(f"frames: expected an integer of at least 2, got {frames}")
    frames = int(frames)
    told = _check_description(description)
    times = np.linspace(t[0], t[-1], frames)
    poses = np.column_stack([np.interp(times, t, q[:, j]) for j in range(lengths.size)])
    points = arm_points(poses, lengths, reference)
    alt = describe_motion(times, poses, lengths, reference, trace)
    if told is not None:
        alt = {"en": f"{told['en']} {alt['en']}", "zh": f"{told['zh']}{alt['zh']}"}

    fig, ax = plt.subplots(figsize=(size, size), dpi=dpi)
    fig.subplots_adjust(left=0.2, right=0.97, bottom=0.16, top=0.97)
    line, tip = draw_arm(ax, poses[0], lengths, reference)
    path = ax.plot([], [], color="C1", lw=1)[0]
    label = ax.text(0.03, 0.95, "", transform=ax.transAxes, va="top")

    def update(k):
        line.set_data(points[k, :, 0], points[k, :, 1])
        tip.set_data(points[k, -1:, 0], points[k, -1:, 1])
        if trace:
            path.set_data(points[: k + 1, -1, 0], points[: k + 1, -1, 1])
        label.set_text(f"t = {times[k]:.2f} s")
        return line, tip, path, label

    interval = 1000.0 * (t[-1] - t[0]) / (frames - 1)
    animation = FuncAnimation(fig, update, frames=frames, interval=interval, blit=False)
    try:
        html = encode_animation(animation, fps=1000.0 / interval, alt=alt)
    finally:
        plt.close(fig)
    return AnimationHTML(html, frames)


def animate_pendulum(t, theta, length, frames=60, trace=False, dpi=60, size=3.2, description=None):
    """Animate the simple pendulum of Fig 3-6 (``theta`` in rad from the downward vertical).

    Same as :func:`animate_arm` with one link; ``theta`` has shape (N,).

    Examples
    --------
    >>> t = np.linspace(0.0, 2.0, 21)
    >>> animate_pendulum(t, 0.3 * np.cos(np.pi * t), 1.0, frames=4)
    <AnimationHTML: 4 frames>
    """
    theta = np.asarray(theta, dtype=float)
    if theta.ndim != 1:
        raise ValueError(f"theta: expected a 1-D array of angles, one per time in t, got shape {theta.shape}")
    return animate_arm(
        t, theta[:, None], [length], frames=frames, trace=trace, dpi=dpi, size=size, description=description
    )
