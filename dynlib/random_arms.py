"""Seeded random arms for tests and timings: full inertia tensors, off-axis centres of mass (not real machines).

>>> arm = random_arm(3, seed=0)
>>> arm.n, len({link.mass for link in arm.links})
(3, 3)
"""

import numpy as np

from dynlib.description import Link, SerialChain


def random_arm(n: int, seed: int = 0, prismatic: tuple = ()) -> SerialChain:
    """An n-link arm with seeded random parameters, for tests and timings (not a real machine).

    Random DH rows, off-axis centres of mass, full (non-diagonal) physical inertia tensors,
    actuator inertias and a gravity vector of magnitude 9.81 in a random direction. The
    joints listed in ``prismatic`` (zero-based) slide; the others turn.

    >>> arm = random_arm(4, seed=1, prismatic=(2,))
    >>> [link.joint[0] for link in arm.links], round(float(arm.gravity.norm()), 6)
    (['r', 'r', 'p', 'r'], 9.81)
    """
    rng = np.random.default_rng(seed)
    links = []
    for i in range(n):
        axes, _ = np.linalg.qr(rng.normal(size=(3, 3)))
        a, b = rng.uniform(0.05, 1.0, size=2)
        c = rng.uniform(abs(a - b) + 0.01, a + b - 0.01)  # the triangle inequality holds
        links.append(
            Link(
                dh=tuple(rng.normal(size=4)),
                joint="prismatic" if i in prismatic else "revolute",
                mass=rng.uniform(0.5, 3.0),
                com=rng.normal(scale=0.3, size=3),
                inertia=axes @ np.diag([a, b, c]) @ axes.T,
                actuator_inertia=rng.uniform(0.0, 0.5),
            )
        )
    direction = rng.normal(size=3)
    return SerialChain(links, gravity=9.81 * direction / np.linalg.norm(direction))
