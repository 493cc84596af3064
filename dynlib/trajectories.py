"""Joint trajectories to drive a chain along: positions, velocities and accelerations at sample times.

>>> q, qd, qdd = joint_move([0.0], [1.0], [0.0, 1.0], 1.0)
>>> q.ravel().tolist()
[0.0, 1.0]
"""

import numpy as np

from dynlib import checks


def joint_move(q_start: object, q_end: object, t: object, duration: float) -> tuple[np.ndarray, ...]:
    """A rest-to-rest move ``q = q_start + (q_end - q_start) (1 - cos(pi t / duration)) / 2``.

    Returns ``(q, qd, qdd)``, arrays of shape ``(len(t), n)``; times beyond ``duration`` hold
    ``q_end``. Velocity is zero at both ends; the acceleration jumps there (a cosine profile).

    >>> q, qd, qdd = joint_move([0.0], [2.0], np.array([0.0, 0.5, 1.0]), 1.0)
    >>> q[:, 0].round(6).tolist(), qd[:, 0].round(6).tolist()
    ([0.0, 1.0, 2.0], [0.0, 3.141593, 0.0])
    """
    start, end, t = (checks.vector(name, value) for value, name in ((q_start, "q_start"), (q_end, "q_end"), (t, "t")))
    if start.shape != end.shape:
        raise ValueError(f"q_end: expected {start.size} joint values like q_start, got {end.size}")
    duration = checks.positive_number("duration", duration)
    delta = end - start
    phase = np.pi * np.clip(t, 0.0, duration)[:, None] / duration
    rate = np.pi / duration
    moving = t[:, None] <= duration
    q = start + delta * (1 - np.cos(phase)) / 2
    qd = delta * rate * np.sin(phase) / 2 * moving
    qdd = delta * rate**2 * np.cos(phase) / 2 * moving
    return q, qd, qdd
