"""Drawings and animations of planar pendulums and n-link planar arms.

Angle convention (the chapter's, Figs 3-6 and 3-7): with ``reference="down"`` joint
angle ``q[0]`` is measured from the downward vertical, counter-clockwise positive, and
each later ``q[i]`` is measured from the previous link, so joint ``k`` sits at

    x_k = sum_{i<k} l_i sin(q_0 + ... + q_i),    y_k = -sum_{i<k} l_i cos(q_0 + ... + q_i).

With ``reference="x"`` the first angle is measured from the +x axis instead (the DH
habit of section 3.3): x_k = sum l_i cos(...), y_k = sum l_i sin(...). Lengths in m,
angles in rad, the base at the origin, y up.

Animations are returned as :class:`AnimationHTML`, self-contained HTML that plays with no
kernel and no network, and is byte-for-byte the same on every run so that nbval can compare
it. It plays in two ways, because JupyterLab sanitizes the HTML of an untrusted notebook
(every freshly cloned or downloaded one): scripts, inline event handlers and ``<script>``
contents are dropped, ``<img>`` with a ``data:`` source is kept. So the HTML is an animated
GIF, which plays anywhere, followed by a script that, where scripts run (the HTML book, a
trusted notebook), replaces it with Matplotlib's player (play, pause, step, speed, a frame
slider), whose markup waits in an inert ``<script type="text/html">``. Frames are 32-colour
images.
"""

import base64
import hashlib
import io
import re
import tempfile
from pathlib import Path

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.animation import FuncAnimation, HTMLWriter
from PIL import Image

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


class AnimationHTML:
    """Self-contained HTML of an animation; Jupyter and the HTML book display it.

    Attributes
    ----------
    html : str
        The markup: an animated GIF and the player that replaces it where scripts run.
    frames : int
        Number of frames.
    """

    def __init__(self, html, frames):
        self.html = html
        self.frames = frames

    def _repr_html_(self):
        return self.html

    def __repr__(self):
        return f"<AnimationHTML: {self.frames} frames>"


# The player's buttons use Font Awesome icons loaded from a CDN; a page with no network
# would show blank buttons, so each icon is replaced by a plain Unicode symbol.
_ICONS = {
    "fa fa-minus": "&minus;",
    "fa fa-fast-backward": "|&#x25C0;",
    "fa fa-step-backward": "&#x25C1;",
    "fa fa-play fa-flip-horizontal": "&#x25C0;",
    "fa fa-pause": "| |",
    "fa fa-play": "&#x25B6;",
    "fa fa-step-forward": "&#x25B7;",
    "fa fa-fast-forward": "&#x25B6;|",
    "fa fa-plus": "+",
}


def _palette_png(match):
    """Re-encode one embedded RGBA frame as a 32-colour palette PNG (about 4 times smaller)."""
    frame = Image.open(io.BytesIO(base64.b64decode(match.group(1).replace("\\\n", ""))))
    buffer = io.BytesIO()
    frame.convert("RGB").quantize(colors=32, method=Image.Quantize.MEDIANCUT).save(buffer, "png", optimize=True)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii") + '"'


def _finish_html(html):
    """Shrink the frames, drop the CDN stylesheet, inline the icons, fix the element id.

    Matplotlib names the player's elements with a fresh uuid4 on every call; a hash of
    the rest of the markup is as unique for different animations and stable across runs.
    """
    html = re.sub(r'data:image/png;base64,([A-Za-z0-9+/=\\\n]*)"', _palette_png, html)
    html = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]*">', "", html)
    for css, symbol in _ICONS.items():
        html = html.replace(f'<i class="{css}"></i>', symbol)
    uuids = set(re.findall(r"_anim_img([0-9a-f]{32})", html))
    if len(uuids) != 1:
        raise RuntimeError("unexpected HTMLWriter output: cannot find the player's element id")
    (uuid,) = uuids
    digest = hashlib.sha256(html.replace(uuid, "").encode()).hexdigest()[:16]
    return html.replace(uuid, "dynlib" + digest)


# Where scripts run, swap the GIF for the player: its markup is parsed, then its scripts are
# re-created, since scripts inserted as markup never run.
_UPGRADE = r"""<script>
(function (box) {
  var markup = box.querySelector('script[type="text/html"]').textContent.replace(/<\\\/script>/g, "<\/script>");
  var player = document.createElement("div");
  player.innerHTML = markup;
  box.replaceChildren(player);
  player.querySelectorAll("script").forEach(function (inert) {
    var script = document.createElement("script");
    script.textContent = inert.textContent;
    inert.replaceWith(script);
  });
})(document.currentScript.parentElement);
</script>"""


def _gif_or_player(player, interval_ms):
    """The player's markup behind an animated GIF of the same frames (see the module docstring)."""
    frames = [
        Image.open(io.BytesIO(base64.b64decode(data)))
        for data in re.findall(r'data:image/png;base64,([A-Za-z0-9+/=]*)"', player)
    ]
    buffer = io.BytesIO()
    frames[0].save(buffer, "gif", save_all=True, append_images=frames[1:], duration=round(interval_ms), loop=0)
    gif = base64.b64encode(buffer.getvalue()).decode("ascii")
    key = re.search(r'id="_anim_img(\w+)"', player).group(1)
    inert = player.replace("</script>", "<\\/script>")
    return (
        f'<div class="dynlib-animation" id="dynlib-animation-{key}">\n'
        f'<img src="data:image/gif;base64,{gif}" alt="animation">\n'
        f'<script type="text/html">{inert}</script>\n{_UPGRADE}\n</div>\n'
    )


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


def animate_arm(t, q, lengths, reference="down", frames=60, trace=True, dpi=60, size=3.2):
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
    times = np.linspace(t[0], t[-1], frames)
    poses = np.column_stack([np.interp(times, t, q[:, j]) for j in range(lengths.size)])
    points = arm_points(poses, lengths, reference)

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
        html = _render(animation, fps=1000.0 / interval)
    finally:
        plt.close(fig)
    return AnimationHTML(html, frames)


def _render(animation, fps):
    writer = HTMLWriter(fps=fps, embed_frames=True, default_mode="loop")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "animation.html"
        # No "Software" entry: the PNG frames then carry no version string or URL.
        animation.save(str(path), writer=writer, savefig_kwargs={"metadata": {"Software": None}})
        return _gif_or_player(_finish_html(path.read_text()), 1000.0 / fps)


def animate_pendulum(t, theta, length, frames=60, trace=False, dpi=60, size=3.2):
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
    return animate_arm(t, theta[:, None], [length], frames=frames, trace=trace, dpi=dpi, size=size)
