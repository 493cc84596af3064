"""Plots of joint torques, motions and energy along a trajectory.

Every function takes plain NumPy arrays sampled at the times ``t`` (s), one row per
time and one column per joint, and returns a new :class:`matplotlib.figure.Figure`.
Torques in N m (or N for a prismatic joint), angles in rad, energies in J.

Labels are in English and Chinese, ``"energy (J) · 能量"``, since one figure serves both
editions of the book; they are drawn with dynlib's Chinese font, which this module gives
Matplotlib when it is imported (:func:`dynlib.notebook.use_cjk_font`). Names passed in
(``joint_names``, ``labels``, ``title``) may be bilingual too; a name with ``$...$`` math must
not hold Chinese on the same line (mathtext has no font fallback): use Unicode symbols instead,
``"θ₁ shoulder · 肩关节"``.
"""

from collections.abc import Sequence

import matplotlib.pyplot as plt
import numpy as np
from matplotlib.figure import Figure

from dynlib.animate import arm_points, draw_arm
from dynlib.notebook import BlittedFigure, use_cjk_font

use_cjk_font()


def _check_times(t):
    t = np.asarray(t, dtype=float)
    if t.ndim != 1 or t.size < 2:
        raise ValueError(f"t: expected a 1-D array of at least 2 times, got shape {t.shape}")
    if not np.isfinite(t).all():
        raise ValueError("t: times must be finite")
    return t


def _check_samples(name, values, rows=None, joints=None):
    """Return ``values`` as an (N, n) float array, or raise naming ``name``.

    ``rows`` (the number of times) and ``joints`` are checked when given.
    """
    values = np.asarray(values, dtype=float)
    if values.ndim == 1:
        values = values[:, None]
    if values.ndim != 2 or values.shape[0] == 0 or (rows is not None and values.shape[0] != rows):
        expected = "N" if rows is None else rows
        raise ValueError(f"{name}: expected shape ({expected}, n), one row per sample time, got {values.shape}")
    if joints is not None and values.shape[1] != joints:
        raise ValueError(f"{name}: expected {joints} joint columns like the first array, got {values.shape[1]}")
    bad = ~np.isfinite(values)
    if bad.any():
        row, col = np.argwhere(bad)[0]
        raise ValueError(f"{name}: non-finite value at t[{row}], joint {col + 1}")
    return values


def _check_names(joint_names, n):
    if joint_names is None:
        return [f"joint {j + 1} · 关节 {j + 1}" for j in range(n)]
    names = list(joint_names)
    if len(names) != n:
        raise ValueError(f"joint_names: expected {n} names, one per joint, got {len(names)}")
    return [str(name) for name in names]


# The axis label of a joint's generalized force, by its unit.
_AXIS_OF_UNIT = {"N m": "torque (N m) · 力矩", "N": "force (N) · 力"}


def _joint_axes(n):
    fig, axes = plt.subplots(n, 1, sharex=True, squeeze=False, figsize=(6.4, 1.2 + 1.8 * n))
    return fig, axes[:, 0]


def plot_torque_split(
    t: object,
    inertia_terms: object,
    velocity_terms: object,
    gravity_terms: object,
    joint_names: Sequence[str] | None = None,
    units: Sequence[str] | None = None,
) -> Figure:
    """Plot the joint torques along a trajectory, split into their three physical terms.

    For ``M(q) qdd + C(q, qd) qd + G(q) = tau`` (the chapter's D_ij, D_ijk, D_i form)
    the three terms are the inertia torque ``M qdd``, the centripetal/Coriolis torque
    ``C qd`` and the gravity torque ``G``. One panel per joint shows each term and
    their sum, the total torque ``tau`` (thick black line).

    Parameters
    ----------
    t : array_like, shape (N,)
        Times in s.
    inertia_terms, velocity_terms, gravity_terms : array_like, shape (N, n) or (N,)
        The three torque terms at those times, one column per joint, in N m.
    joint_names : sequence of str, optional
        Panel titles; default "joint 1 · 关节 1", "joint 2 · 关节 2", ...
    units : sequence of str, optional
        Each joint's unit, "N m" (a revolute joint: a torque, the default) or "N" (a
        prismatic joint: a force); it labels the panel's axis.

    Returns
    -------
    matplotlib.figure.Figure
        Each panel has four lines, labelled "inertia  M qdd · 惯性项", "centripetal/Coriolis
        C qd · 向心/哥氏项", "gravity  G · 重力项" and "total  tau · 合力矩", in that order.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 5)
    >>> fig = plot_torque_split(t, t, 0 * t, np.ones(5), units=["N"])
    >>> for line in fig.axes[0].get_lines():
    ...     print(line.get_label())
    inertia  M qdd · 惯性项
    centripetal/Coriolis  C qd · 向心/哥氏项
    gravity  G · 重力项
    total  tau · 合力矩
    >>> fig.axes[0].get_ylabel()
    'force (N) · 力'
    >>> fig.axes[0].get_lines()[-1].get_ydata().tolist()
    [1.0, 1.25, 1.5, 1.75, 2.0]
    >>> plt.close(fig)
    """
    t = _check_times(t)
    inertia_terms = _check_samples("inertia_terms", inertia_terms, t.size)
    n = inertia_terms.shape[1]
    velocity_terms = _check_samples("velocity_terms", velocity_terms, t.size, n)
    gravity_terms = _check_samples("gravity_terms", gravity_terms, t.size, n)
    names = _check_names(joint_names, n)
    units = ["N m"] * n if units is None else list(units)
    if len(units) != n or not set(units) <= set(_AXIS_OF_UNIT):
        raise ValueError(f"units: expected {n} units, each 'N m' (revolute joint) or 'N' (prismatic), got {units!r}")
    total = inertia_terms + velocity_terms + gravity_terms
    fig, axes = _joint_axes(n)
    terms = [
        ("inertia  M qdd · 惯性项", inertia_terms, dict(color="C0")),
        ("centripetal/Coriolis  C qd · 向心/哥氏项", velocity_terms, dict(color="C1")),
        ("gravity  G · 重力项", gravity_terms, dict(color="C2")),
        ("total  tau · 合力矩", total, dict(color="black", lw=2.2)),
    ]
    for j, ax in enumerate(axes):
        for label, values, style in terms:
            ax.plot(t, values[:, j], label=label, **style)
        ax.set_title(names[j], fontsize="medium")
        ax.set_ylabel(_AXIS_OF_UNIT[units[j]])
    axes[0].legend(fontsize="small", ncols=2, loc="best")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def torque_shares(inertia_terms: object, velocity_terms: object, gravity_terms: object) -> np.ndarray:
    """Share of each term in the joint torques: its RMS over the sum of the three RMS.

    Parameters
    ----------
    inertia_terms, velocity_terms, gravity_terms : array_like, shape (N, n) or (N,)
        The terms ``M qdd``, ``C qd``, ``G`` sampled along a trajectory (uniform samples,
        so that the RMS is a time average).

    Returns
    -------
    numpy.ndarray, shape (n, 3)
        Row j: the shares of the inertia, velocity and gravity terms at joint j; each
        row sums to 1.

    Examples
    --------
    >>> torque_shares([1.0, -1.0], [0.0, 0.0], [3.0, 3.0])
    array([[0.25, 0.  , 0.75]])
    """
    inertia_terms = _check_samples("inertia_terms", inertia_terms)
    rows, joints = inertia_terms.shape
    velocity_terms = _check_samples("velocity_terms", velocity_terms, rows, joints)
    gravity_terms = _check_samples("gravity_terms", gravity_terms, rows, joints)
    rms = np.column_stack(
        [np.sqrt(np.mean(term**2, axis=0)) for term in (inertia_terms, velocity_terms, gravity_terms)]
    )
    sums = rms.sum(axis=1, keepdims=True)
    if np.any(sums == 0):
        raise ValueError(
            "inertia_terms, velocity_terms, gravity_terms: all three terms are zero at some joint; shares undefined"
        )
    return rms / sums


def plot_phase_portrait(
    q: object, qd: object, joint_names: Sequence[str] | None = None, title: str | None = None
) -> Figure:
    """Plot each joint's velocity against its angle (phase portrait), one panel per joint.

    Parameters
    ----------
    q, qd : array_like, shape (N, n) or (N,)
        Joint angles (rad) and velocities (rad/s) along a trajectory.
    joint_names : sequence of str, optional
    title : str, optional
        A title over the panels.

    Returns
    -------
    matplotlib.figure.Figure

    Examples
    --------
    >>> s = np.linspace(0.0, 2 * np.pi, 50)
    >>> fig = plot_phase_portrait(np.cos(s), -np.sin(s))
    >>> len(fig.axes)
    1
    >>> plt.close(fig)
    """
    q = _check_samples("q", q)
    qd = _check_samples("qd", qd, *q.shape)
    names = _check_names(joint_names, q.shape[1])
    fig, axes = plt.subplots(1, q.shape[1], squeeze=False, figsize=(3.4 * q.shape[1], 3.2))
    for j, ax in enumerate(axes[0]):
        ax.plot(q[:, j], qd[:, j], lw=1)
        ax.plot(q[0, j], qd[0, j], "o", color="C3", label="start · 起点")
        ax.set_xlabel(f"angle (rad), {names[j]}\n角度")
        ax.set_ylabel("velocity (rad/s) · 角速度")
    axes[0, 0].legend(fontsize="small")
    if title is not None:
        fig.suptitle(title, fontsize="medium")
    fig.tight_layout()
    return fig


def plot_energy(t: object, kinetic: object, potential: object) -> Figure:
    """Plot kinetic, potential and total energy, and the drift of the total from its start.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times in s.
    kinetic, potential : array_like, shape (N,)
        Energies in J.

    Returns
    -------
    matplotlib.figure.Figure
        Two panels: the energies, and ``E(t) - E(t[0])``.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 3)
    >>> fig = plot_energy(t, [1.0, 0.5, 0.0], [0.0, 0.5, 1.0])
    >>> fig.axes[1].get_lines()[0].get_ydata().tolist()
    [0.0, 0.0, 0.0]
    >>> plt.close(fig)
    """
    t = _check_times(t)
    kinetic = _check_samples("kinetic", kinetic, t.size, 1)[:, 0]
    potential = _check_samples("potential", potential, t.size, 1)[:, 0]
    total = kinetic + potential
    fig, (top, bottom) = plt.subplots(2, 1, sharex=True, figsize=(6.4, 4.4))
    top.plot(t, kinetic, label="kinetic K · 动能")
    top.plot(t, potential, label="potential P · 势能")
    top.plot(t, total, color="black", lw=2, label="total K + P · 总能量")
    top.set_ylabel("energy (J) · 能量")
    top.legend(fontsize="small", ncols=3)
    bottom.plot(t, total - total[0], color="black")
    bottom.set_ylabel("E(t) - E(0) (J)\n能量漂移")
    bottom.set_xlabel("t (s)")
    fig.tight_layout()
    return fig


def plot_divergence(
    t: object,
    q_a: object,
    q_b: object,
    labels: tuple[str, str] = ("run a · 运行 a", "run b · 运行 b"),
    joint_names: Sequence[str] | None = None,
) -> Figure:
    """Compare two runs of the same system: their angles, and how far apart they drift.

    Parameters
    ----------
    t : array_like, shape (N,)
        Common sample times in s.
    q_a, q_b : array_like, shape (N, n)
        Joint angles (rad) of the two runs.
    labels : pair of str
        Legend names of the two runs.
    joint_names : sequence of str, optional

    Returns
    -------
    matplotlib.figure.Figure
        One panel per joint with both runs, and a last panel with the distance
        ``|q_a - q_b|`` (Euclidean over joints) on a logarithmic axis.

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 4)
    >>> fig = plot_divergence(t, np.zeros((4, 2)), np.full((4, 2), 3e-3))
    >>> len(fig.axes), fig.axes[-1].get_yscale()
    (3, 'log')
    >>> plt.close(fig)
    """
    t = _check_times(t)
    q_a = _check_samples("q_a", q_a, t.size)
    q_b = _check_samples("q_b", q_b, t.size, q_a.shape[1])
    names = _check_names(joint_names, q_a.shape[1])
    n = q_a.shape[1]
    fig, axes = _joint_axes(n + 1)
    for j in range(n):
        axes[j].plot(t, q_a[:, j], label=labels[0])
        axes[j].plot(t, q_b[:, j], "--", label=labels[1])
        axes[j].set_ylabel(f"{names[j]} (rad)")
    axes[0].legend(fontsize="small", ncols=2)
    distance = np.linalg.norm(q_a - q_b, axis=1)
    axes[-1].semilogy(t, np.maximum(distance, 1e-16), color="C3")
    axes[-1].set_ylabel("|q_a - q_b| (rad)\n两次运行之差")
    axes[-1].set_xlabel("t (s)")
    fig.tight_layout()
    return fig


class ArmMotionPlot:
    """A figure of a planar arm's motion that is cheap to redraw with new data (for widgets).

    Left panel: faded poses at evenly spaced times, the tip's path, and the arm at the
    last time drawn solid; right panel: the joint angles against time, wrapped to
    [-pi, pi) (a line breaks where an angle wraps). Angles as in :mod:`dynlib.animate`
    (the first from the downward vertical, the next relative to the previous link).

    The figure is made once, without pyplot (a notebook shows it only when asked), with
    fixed axes limits, so its axes, ticks and labels never change: :meth:`update` only
    replaces the data of the lines, and :meth:`_repr_png_` (what a notebook or widget
    displays) draws only those lines over a cached picture of the rest
    (:class:`dynlib.notebook.BlittedFigure`).

    Parameters
    ----------
    n : int
        Number of links.
    reach : float
        Largest arm length (m) the plane panel must show.
    duration : float
        Largest time (s) the angle panel must show.
    snapshots : int
        Number of faded poses.
    joint_names : sequence of str, optional

    Examples
    --------
    >>> view = ArmMotionPlot(2, reach=2.0, duration=1.0)
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> view.update(t, np.column_stack([t, 0 * t]), [1.0, 1.0])
    >>> view.arm.get_xydata()[-1].round(6).tolist()  # the tip at t = 1 s
    [1.682942, -1.080605]
    >>> view._repr_png_()[:4]
    b'\\x89PNG'
    """

    def __init__(self, n, reach, duration, snapshots=6, joint_names=None):
        names = _check_names(joint_names, n)
        self.figure = Figure(figsize=(8.4, 3.6))
        plane, angles = self.figure.subplots(1, 2, width_ratios=(1, 1.4))
        self.figure.subplots_adjust(left=0.08, right=0.98, bottom=0.14, top=0.92, wspace=0.25)
        self.snapshots = [plane.plot([], [], "-o", color="0.75", lw=1.5, ms=3)[0] for _ in range(snapshots)]
        self.path = plane.plot([], [], color="C1", lw=1)[0]
        self.arm, self.tip = draw_arm(plane, np.zeros(n), np.ones(n), reach=reach)
        # A fixed y: Matplotlib places an automatic title when the axes are drawn, and the first
        # render draws them with the (moving) title hidden, which sent it off the figure.
        self.title = plane.set_title("", fontsize="medium", y=1.0)
        self.angles = [angles.plot([], [], label=name)[0] for name in names]
        angles.set_xlim(0.0, duration)
        angles.set_ylim(-3.3, 3.3)
        angles.set_yticks(np.pi * np.array([-1, -0.5, 0, 0.5, 1]), ["-π", "-π/2", "0", "π/2", "π"])
        angles.set_xlabel("t (s)")
        angles.set_ylabel("angle (rad), wrapped\n角度（折回 [-π, π)）")
        angles.legend(fontsize="small", loc="upper right")
        moving = [*self.snapshots, self.path, self.arm, self.tip, self.title, *self.angles]
        self._picture = BlittedFigure(self.figure, moving)

    def update(self, t, q, lengths):
        """Show the motion ``q`` (rad, shape (N, n)) at times ``t`` (s) of an arm with ``lengths`` (m)."""
        t = _check_times(t)
        q = _check_samples("q", q, t.size, len(self.angles))
        points = arm_points(q, lengths)
        picks = np.linspace(0, t.size - 1, len(self.snapshots) + 1).astype(int)[:-1]
        for line, k in zip(self.snapshots, picks):
            line.set_data(points[k, :, 0], points[k, :, 1])
        self.path.set_data(points[:, -1, 0], points[:, -1, 1])
        self.arm.set_data(points[-1, :, 0], points[-1, :, 1])
        self.tip.set_data(points[-1, -1:, 0], points[-1, -1:, 1])
        self.title.set_text(f"pose at t = {t[-1]:.1f} s · 位姿")
        wrapped = (q + np.pi) % (2 * np.pi) - np.pi
        wrapped[1:][np.abs(np.diff(wrapped, axis=0)) > np.pi] = np.nan
        for j, line in enumerate(self.angles):
            line.set_data(t, wrapped[:, j])

    def __repr__(self):
        return f"<ArmMotionPlot of {len(self.angles)} links>"

    def _repr_png_(self):
        return self._picture._repr_png_()


def plot_arm_motion(
    t: object, q: object, lengths: Sequence[float], snapshots: int = 6, joint_names: Sequence[str] | None = None
) -> "ArmMotionPlot":
    """Plot a planar arm's motion, as :class:`ArmMotionPlot` does, and return the figure.

    Parameters
    ----------
    t : array_like, shape (N,)
        Times in s.
    q : array_like, shape (N, n)
        Joint angles in rad.
    lengths : array_like, shape (n,)
        Link lengths in m.
    snapshots : int
        Number of evenly spaced faded poses (the pose at ``t[-1]`` is drawn solid).
    joint_names : sequence of str, optional

    Returns
    -------
    matplotlib.figure.Figure (not registered with pyplot)

    Examples
    --------
    >>> t = np.linspace(0.0, 1.0, 11)
    >>> fig = plot_arm_motion(t, np.column_stack([t, 0 * t]), [1.0, 1.0])
    >>> fig.axes[1].get_lines()[0].get_ydata()[-1]
    np.float64(1.0)
    """
    t = _check_times(t)
    lengths = np.atleast_1d(np.asarray(lengths, dtype=float))
    view = ArmMotionPlot(lengths.size, float(np.sum(lengths)), t[-1], snapshots, joint_names)
    view.update(t, q, lengths)
    return view.figure
