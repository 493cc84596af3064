"""Chain-level dynamics by the recursive Newton-Euler algorithm (:mod:`dynlib.rnea`), for batches.

Every function takes a :class:`dynlib.description.SerialChain` with numeric parameters
and states of shape ``(n,)`` (one state) or ``(N, n)`` (zero-based columns, one row per
state), and returns arrays of the matching shape. In the chapter's notation
``tau = D(q) qdd + h(q, qd) + c(q)``; in section 3.2's ``M = D``, ``C qd = h``, ``G = c``.

- :func:`inverse_dynamics`: ``tau`` (one recursion over the whole batch);
- :func:`mass_matrix`: ``D(q)``, column k from the recursion with only ``qdd_k = 1``, no
  velocity and no gravity;
- :func:`velocity_terms` (``h``), :func:`gravity_terms` (``c``), :func:`bias` (``h + c``);
- :func:`forward_dynamics`: ``qdd`` solving ``D qdd = tau - h - c`` (forward dynamics);
- :func:`torque_split`, and the energies.
"""

import numpy as np

from dynlib import checks, formulas, rnea
from dynlib.description import Link, SerialChain  # noqa: F401  (Link: for the doctests)
from dynlib.kinematics import frame_transforms

_NO_GRAVITY = (0.0, 0.0, 0.0)


def _one(result, one):
    return result[0] if one else result


def inverse_dynamics(chain: SerialChain, q: object, qd: object, qdd: object) -> np.ndarray:
    """Joint torques (forces for prismatic joints) ``tau = D qdd + h + c``, N m or N.

    >>> pendulum = SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> inverse_dynamics(pendulum, [np.pi / 2], [0.0], [1.0])
    array([10.31])
    """
    (q, qd, qdd), one = checks.states(chain.n, q=q, qd=qd, qdd=qdd)
    p, g = chain.numeric_parameters
    return _one(rnea.rnea(p, q, qd, qdd, g), one)


def mass_matrix(chain: SerialChain, q: object) -> np.ndarray:
    """``D(q)``, shape (n, n) or (N, n, n), by Newton-Euler with unit accelerations.

    >>> two = SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))])
    >>> mass_matrix(two, [0.0, np.pi / 2]).round(12)
    array([[3., 1.],
           [1., 1.]])
    """
    (q,), one = checks.states(chain.n, q=q)
    p, _ = chain.numeric_parameters
    N, n = q.shape
    unit = np.tile(np.eye(n), (N, 1))
    D = rnea.rnea(p, np.repeat(q, n, axis=0), np.zeros((N * n, n)), unit, _NO_GRAVITY).reshape(N, n, n)
    return _one(D, one)


def velocity_terms(chain: SerialChain, q: object, qd: object) -> np.ndarray:
    """``h(q, qd) = C(q, qd) qd``, the centripetal and Coriolis torques; (n,) or (N, n).

    Two unit point masses on unit links, elbow at a right angle, shoulder turning at
    1 rad/s: the elbow feels ``m_2 d_1 d_2 sin(q_2) qd_1**2 = 1`` N m (section 3.2.2).

    >>> two = SerialChain([Link(dh=(0, 0, 1, 0), mass=1.0), Link(dh=(0, 0, 1, 0), mass=1.0)])
    >>> velocity_terms(two, [0.0, np.pi / 2], [1.0, 0.0]).round(12) + 0.0
    array([0., 1.])
    """
    (q, qd), one = checks.states(chain.n, q=q, qd=qd)
    p, _ = chain.numeric_parameters
    return _one(rnea.rnea(p, q, qd, np.zeros_like(q), _NO_GRAVITY), one)


def gravity_terms(chain: SerialChain, q: object) -> np.ndarray:
    """``c(q) = G(q)``, the torques that hold the chain still against gravity; (n,) or (N, n).

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> gravity_terms(pendulum, [np.pi / 2])
    array([19.62])
    """
    (q,), one = checks.states(chain.n, q=q)
    p, g = chain.numeric_parameters
    zero = np.zeros_like(q)
    return _one(rnea.rnea(p, q, zero, zero, g), one)


def bias(chain: SerialChain, q: object, qd: object) -> np.ndarray:
    """``h(q, qd) + c(q)``: everything in ``tau`` but ``D qdd``.

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> bias(pendulum, [np.pi / 2], [1.0])
    array([19.62])
    """
    (q, qd), one = checks.states(chain.n, q=q, qd=qd)
    p, g = chain.numeric_parameters
    return _one(rnea.rnea(p, q, qd, np.zeros_like(q), g), one)


def forward_dynamics(chain: SerialChain, q: object, qd: object, tau: object) -> np.ndarray:
    """Forward dynamics: ``qdd`` solving ``D(q) qdd = tau - h - c``; (n,) or (N, n).

    Let go horizontally, a point-mass pendulum falls at ``g / l``:

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> forward_dynamics(pendulum, [np.pi / 2], [0.0], [0.0])
    array([-9.81])
    """
    (q, qd, tau), one = checks.states(chain.n, q=q, qd=qd, tau=tau)
    qdd = np.linalg.solve(mass_matrix(chain, q), (tau - bias(chain, q, qd))[..., None])[..., 0]
    return _one(qdd, one)


def torque_split(chain: SerialChain, q: object, qd: object, qdd: object) -> tuple[np.ndarray, ...]:
    """``tau`` in its three parts: inertia terms ``D(q) qdd``, velocity terms ``h``, gravity terms ``c``.

    Returns three arrays shaped like ``q`` whose sum is :func:`inverse_dynamics`.

    A pendulum held horizontal and swung up at 1 rad/s^2 from rest:

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> torque_split(pendulum, [np.pi / 2], [0.0], [1.0])
    (array([2.]), array([0.]), array([19.62]))
    """
    (q, qd, qdd), one = checks.states(chain.n, q=q, qd=qd, qdd=qdd)
    parts = (np.einsum("nik,nk->ni", mass_matrix(chain, q), qdd), velocity_terms(chain, q, qd), gravity_terms(chain, q))
    return tuple(_one(part, one) for part in parts)


def kinetic_energy(chain: SerialChain, q: object, qd: object) -> np.ndarray:
    """``K_t = qd^T D(q) qd / 2``, links and actuators; shape () or (N,).

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)])
    >>> float(kinetic_energy(pendulum, [0.0], [2.0]))  # m l**2 qd**2 / 2
    4.0
    """
    (q, qd), one = checks.states(chain.n, q=q, qd=qd)
    K = formulas.kinetic_energy(np.moveaxis(mass_matrix(chain, q), 0, -1), qd.T)  # entries: arrays over the states
    return _one(np.broadcast_to(np.asarray(K, dtype=float), q.shape[:1]), one)


def potential_energy(chain: SerialChain, q: object) -> np.ndarray:
    """``P = -sum_i m_i g^T T_i r_i``, zero with every centre of mass at the base origin; () or (N,).

    Hanging straight down (along gravity, base x), the pendulum's mass is 1 m below the origin:

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> round(float(potential_energy(pendulum, [0.0])), 6)
    -19.62
    """
    (q,), one = checks.states(chain.n, q=q)
    p, g = chain.numeric_parameters
    frames = np.moveaxis(frame_transforms(chain, q)[:, 1:], 0, -1)  # frames[i][r][k]: an array over the states
    P = formulas.potential_energy(p.mass, p.com, g, frames)
    return _one(np.broadcast_to(np.asarray(P, dtype=float), q.shape[:1]), one)


def energy(chain: SerialChain, q: object, qd: object) -> np.ndarray:
    """Total energy ``K_t + P``; conserved when no torques act.

    >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
    >>> round(float(energy(pendulum, [0.0], [2.0])), 6)
    -15.62
    """
    return kinetic_energy(chain, q, qd) + potential_energy(chain, q)
