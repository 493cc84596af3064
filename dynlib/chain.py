"""Section 3.3: a serial chain from a DH table, and every way the book computes its dynamics.

:class:`SerialChain` is the face the chapters use: one object with the chain's description
(:class:`dynlib.description.ChainDescription`, frozen: its links and gravity cannot be
changed, so nothing it remembers can go stale) and one method per algorithm, each a
call of a free function that takes the description:

- :mod:`dynlib.kinematics`: the link transforms ``A_i`` and frames ``T_i``;
- :mod:`dynlib.trace_form`: the chapter's five steps, with **one-based link indices as in
  the chapter** (``U``, ``U2``, the pseudo-inertias, energies, Lagrangian, the coefficients
  ``D_ik``, ``h_ikm``, ``c_i``) and their numeric evaluation;
- :mod:`dynlib.newton_euler`: numerics on arrays of states of shape ``(n,)`` or ``(N, n)``
  (zero-based columns) by recursive Newton-Euler (:mod:`dynlib.rnea`);
- :mod:`dynlib.codegen`: the closed form, its compilation and operation counts;
- :mod:`dynlib.crosscheck`: the same chain as a Pinocchio model (:func:`pinocchio_model`,
  re-exported here).

Equations of motion ``tau = D(q) qdd + h(q, qd) + c(q)`` with the chapter's coefficients:
``D_ik`` (inertia), ``h_ikm`` (velocity: ``h_i = sum_k sum_m h_ikm qd_k qd_m``) and ``c_i``
(gravity terms). In the matrix notation of section 3.2, ``M = D``, ``C qd = h``, ``G = c``.
Conventions (DH, frames, units) are in :mod:`dynlib.description` and ``book/notation.md``.
"""

from collections.abc import Mapping, Sequence

import numpy as np
import sympy as sp

from dynlib import codegen, kinematics, newton_euler, trace_form
from dynlib.crosscheck import pinocchio_model
from dynlib.description import PRISMATIC, REVOLUTE, ChainDescription, Link
from dynlib.simulate import Trajectory, forward_dynamics_trajectory

# Link and pinocchio_model are part of this face: the chapters import them from here.
__all__ = ["PRISMATIC", "REVOLUTE", "Link", "SerialChain", "pinocchio_model"]

_METHODS = ("rnea", "trace", "closed_form")


class SerialChain:
    """A serial chain of links from a DH table, with gravity; ask it for its dynamics.

    Parameters
    ----------
    links : sequence of :class:`Link`, base to tip
    gravity : 3-vector, the gravitational acceleration g in base coordinates, m/s^2

    Attributes (read-only) ``description``, ``n`` (number of joints), ``links``,
    ``gravity`` (3x1 matrix) and the joint symbols ``q``, ``qd``, ``qdd`` (``q_1 ... q_n``
    and their derivatives) used by the symbolic methods. A chain is immutable: for other
    parameters build a new one (or use :meth:`subs`).

    A pendulum: a point mass ``m`` on a massless rod of length ``l``, base x axis pointing
    down (along gravity), so ``q_1`` is the angle from the downward vertical:

    >>> m, l, g = sp.symbols("m l g", positive=True)
    >>> pendulum = SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0))
    >>> sp.trigsimp(pendulum.D()), pendulum.c()
    (Matrix([[l**2*m]]), Matrix([[g*l*m*sin(q_1)]]))
    >>> pendulum.subs({m: 2, l: 0.5, g: 9.81}).inverse_dynamics([np.pi / 2], [0.0], [1.0])
    array([10.31])
    >>> pendulum.gravity = (0, 0, 0)
    Traceback (most recent call last):
    ...
    AttributeError: gravity: a SerialChain is immutable; build a new chain, e.g. SerialChain(chain.links, gravity=...)
    """

    __slots__ = ("_description",)

    def __init__(self, links: Sequence[Link], gravity: Sequence = (0, 0, -9.81)) -> None:
        object.__setattr__(self, "_description", ChainDescription.build(links, gravity))

    def __setattr__(self, name: str, value: object) -> None:
        raise AttributeError(
            f"{name}: a SerialChain is immutable; build a new chain, e.g. SerialChain(chain.links, gravity=...)"
        )

    def __repr__(self) -> str:
        joints = "".join("R" if link.revolute else "P" for link in self.links)
        return f"SerialChain({self.n} links, joints {joints})"

    @property
    def description(self) -> ChainDescription:
        """The frozen description that every algorithm takes.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).description.n
        1
        """
        return self._description

    @property
    def links(self) -> tuple:
        """The links, base to tip, each named (``"1"``, ``"2"``, ... unless named).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).links[0].name
        '1'
        """
        return self._description.links

    @property
    def gravity(self) -> sp.ImmutableMatrix:
        """The gravity vector g, base coordinates, m/s^2, as a 3x1 matrix.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).gravity.T
        Matrix([[0, 0, -9.81]])
        """
        return self._description.gravity

    @property
    def n(self) -> int:
        """The number of joints.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))] * 3).n
        3
        """
        return self._description.n

    @property
    def q(self) -> tuple:
        """Joint symbols ``q_1 ... q_n``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))] * 2).q
        (q_1, q_2)
        """
        return self._description.q

    @property
    def qd(self) -> tuple:
        """Joint velocity symbols ``qdot_1 ... qdot_n``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).qd
        (qdot_1,)
        """
        return self._description.qd

    @property
    def qdd(self) -> tuple:
        """Joint acceleration symbols ``qddot_1 ... qddot_n``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).qdd
        (qddot_1,)
        """
        return self._description.qdd

    def subs(self, values: Mapping) -> "SerialChain":
        """A new chain with parameters replaced, e.g. numbers for symbols: ``chain.subs({m1: 2.0})``.

        >>> m = sp.Symbol("m")
        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=m)]).subs({m: 2}).links[0].mass
        2
        """
        description = self._description.subs(values)
        return SerialChain(description.links, description.gravity)

    # --- kinematics and the chapter's steps, symbolically (one-based link indices) ---------

    def dh_table(self) -> sp.Matrix:
        """The DH table with the joint variables in place (:func:`dynlib.kinematics.dh_table`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).dh_table()
        Matrix([[q_1, 0, 1, 0]])
        """
        return kinematics.dh_table(self._description)

    def A(self, i: int) -> sp.Matrix:
        """Link transform ``A_i`` (frame i in frame i-1), symbolic in ``q_i``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).A(1)[0, 3]
        cos(q_1)
        """
        return kinematics.link_transform(self._description, i)

    def T(self, i: int) -> sp.Matrix:
        """``T_i = A_1 A_2 ... A_i`` (frame i in the base frame); ``T(0)`` is the identity.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).T(1)[1, 3]
        sin(q_1)
        """
        return kinematics.frame_transform(self._description, i)

    def Q(self, j: int) -> sp.Matrix:
        """The chapter's ``Q_j``: ``dA_j/dq_j = Q_j A_j`` (:func:`dynlib.trace_form.Q`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).Q(1)[1, 0]
        1
        """
        return trace_form.Q(self._description, j)

    def U(self, i: int, j: int) -> sp.Matrix:
        """``U_ij = dT_i/dq_j`` (:func:`dynlib.trace_form.U`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).U(1, 1)[0, 3]
        -sin(q_1)
        """
        return trace_form.U(self._description, i, j)

    def U2(self, i: int, j: int, k: int) -> sp.Matrix:
        """``U_ijk = d^2 T_i / dq_j dq_k`` (:func:`dynlib.trace_form.U2`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).U2(1, 1, 1)[0, 3]
        -cos(q_1)
        """
        return trace_form.U2(self._description, i, j, k)

    def pseudo_inertia(self, i: int) -> sp.Matrix:
        """Link i's pseudo-inertia ``J_i`` in frame i (:func:`dynlib.trace_form.pseudo_inertia`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2)]).pseudo_inertia(1)[3, 3]
        2
        """
        return trace_form.pseudo_inertia(self._description, i)

    def point_velocity(self, i: int, r: object) -> sp.Matrix:
        """Step 1: the base-frame velocity of the point ``r`` of link i (:func:`dynlib.trace_form.point_velocity`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).point_velocity(1, (0, 0, 0)).T
        Matrix([[-qdot_1*sin(q_1), qdot_1*cos(q_1), 0, 0]])
        """
        return trace_form.point_velocity(self._description, i, r)

    def K(self, i: int | None = None) -> sp.Expr:
        """Step 2: kinetic energy of link i, or of the chain and actuators (:func:`dynlib.trace_form.kinetic_energy`).

        >>> sp.trigsimp(SerialChain([Link(dh=(0, 0, 1, 0), mass=2)]).K())
        qdot_1**2
        """
        return trace_form.kinetic_energy(self._description, i)

    def P(self) -> sp.Expr:
        """Step 3: potential energy ``P = -sum_i m_i g^T T_i r_i`` (:func:`dynlib.trace_form.potential_energy`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2)], gravity=(0, -10, 0)).P()
        20*sin(q_1)
        """
        return trace_form.potential_energy(self._description)

    def L(self) -> sp.Expr:
        """Step 4: the Lagrangian ``L = K_t - P``.

        >>> sp.trigsimp(SerialChain([Link(dh=(0, 0, 1, 0), mass=2)], gravity=(0, -10, 0)).L())
        qdot_1**2 - 20*sin(q_1)
        """
        return trace_form.lagrangian(self._description)

    def time_derivative(self, expr: sp.Expr) -> sp.Expr:
        """``d/dt`` of an expression in ``q, qd`` by the chain rule.

        >>> chain = SerialChain([Link(dh=(0, 0, 1, 0))])
        >>> chain.time_derivative(chain.qd[0] * sp.cos(chain.q[0]))
        qddot_1*cos(q_1) - qdot_1**2*sin(q_1)
        """
        return trace_form.time_derivative(self._description, expr)

    def lagrange_equations(self) -> sp.Matrix:
        """Step 5 done literally: ``d/dt dL/dqd_i - dL/dq_i`` for each joint, an n x 1 matrix.

        >>> sp.simplify(SerialChain([Link(dh=(0, 0, 1, 0), mass=2)], gravity=(10, 0, 0)).lagrange_equations())
        Matrix([[2*qddot_1 + 20*sin(q_1)]])
        """
        return trace_form.lagrange_equations(self._description)

    def D(self) -> sp.Matrix:
        """Inertia coefficients ``D_ik``, an n x n matrix (:func:`dynlib.trace_form.inertia_coefficients`).

        >>> sp.trigsimp(SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))]).D())
        Matrix([
        [2*cos(q_2) + 3, cos(q_2) + 1],
        [  cos(q_2) + 1,            1]])
        """
        return trace_form.inertia_coefficients(self._description)

    def H(self) -> list[sp.Matrix]:
        """Velocity coefficients ``H[i-1][k-1, m-1] = h_ikm`` (:func:`dynlib.trace_form.velocity_coefficients`).

        A list of n symmetric n x n matrices; the velocity term of joint i is ``h_i = qd^T H[i-1] qd``.

        >>> sp.trigsimp(SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))]).H()[1])
        Matrix([
        [sin(q_2), 0],
        [       0, 0]])
        """
        return trace_form.velocity_coefficients(self._description)

    def c(self) -> sp.Matrix:
        """Gravity coefficients ``c_i``, an n x 1 matrix (:func:`dynlib.trace_form.gravity_coefficients`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2)], gravity=(10, 0, 0)).c()
        Matrix([[20*sin(q_1)]])
        """
        return trace_form.gravity_coefficients(self._description)

    def equations(self) -> sp.Matrix:
        """``tau = D qdd + h + c``, an n x 1 matrix in ``q, qd, qdd``.

        >>> sp.trigsimp(SerialChain([Link(dh=(0, 0, 1, 0), mass=2)], gravity=(10, 0, 0)).equations())
        Matrix([[2*qddot_1 + 20*sin(q_1)]])
        """
        return trace_form.equations(self._description)

    def trace_terms(self, q: object) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """``D, H, c`` numerically by the trace form, zero-based axes (:func:`dynlib.trace_form.trace_terms`).

        >>> D, H, c = SerialChain([Link(dh=(0, 0, 1, 0))]).trace_terms([[0.0]])
        >>> D
        array([[[1.]]])
        """
        return trace_form.trace_terms(self._description, q)

    # --- closed form and compiled functions ----------------------------------------------

    def closed_form(self) -> codegen.ClosedForm:
        """``D(q)``, ``h(q, qd)``, ``c(q)`` in closed form (:func:`dynlib.codegen.closed_form`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).closed_form().D.shape
        (1, 1)
        """
        return codegen.closed_form(self._description)

    def closed_form_torques(self) -> tuple[sp.Matrix, list]:
        """``tau(q, qd, qdd)`` in closed form and its steps (:func:`dynlib.codegen.closed_form_torques`).

        >>> tau, steps = SerialChain([Link(dh=(0, 0, 1, 0))]).closed_form_torques()
        >>> tau.shape
        (1, 1)
        """
        return codegen.closed_form_torques(self._description)

    def operation_count(self) -> tuple[int, int]:
        """``(multiplications, additions)`` of closed-form inverse dynamics (:func:`dynlib.codegen.operation_count`).

        >>> m, l, g = sp.symbols("m l g")
        >>> SerialChain([Link(dh=(0, 0, l, 0), mass=m)], gravity=(g, 0, 0)).operation_count()
        (4, 1)
        """
        return codegen.operation_count(self._description)

    def compile(self) -> codegen.CompiledChain:
        """Fast numeric ``D, h, c`` from the closed form, as a :class:`dynlib.codegen.CompiledChain`.

        >>> SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)]).compile().mass_matrix([0.0])
        array([[0.5]])
        """
        return codegen.compile_chain(self._description)

    # --- numeric, for arrays of states (zero-based columns) ------------------------------

    def inverse_dynamics(self, q: object, qd: object, qdd: object, method: str = "rnea") -> np.ndarray:
        """Joint torques (forces for prismatic joints) ``tau = D qdd + h + c``.

        Parameters
        ----------
        q, qd, qdd : array_like, shape (n,) or (N, n)
        method : "rnea" (recursive Newton-Euler, :mod:`dynlib.newton_euler`), "trace" (the
            chapter's trace form, :func:`dynlib.trace_form.trace_inverse_dynamics`) or
            "closed_form" (the compiled closed form, :class:`dynlib.codegen.CompiledChain`).

        Returns
        -------
        ndarray, shape (n,) or (N, n), N m or N.

        >>> slider = SerialChain([Link(dh=(0, 0, 0, 0), joint="prismatic", mass=2.0)], gravity=(0, 0, -9.81))
        >>> slider.inverse_dynamics([[0.1], [0.2]], [[0.0], [1.0]], [[1.0], [0.0]], method="trace")
        array([[21.62],
               [19.62]])
        """
        if method not in _METHODS:
            raise ValueError(f"method: expected 'rnea', 'trace' or 'closed_form', got {method!r}")
        if method == "rnea":
            return newton_euler.inverse_dynamics(self._description, q, qd, qdd)
        if method == "closed_form":
            return self.compile().inverse_dynamics(q, qd, qdd)
        return trace_form.trace_inverse_dynamics(self._description, q, qd, qdd)

    def mass_matrix(self, q: object, method: str = "rnea") -> np.ndarray:
        """``D(q)``, shape (n, n) or (N, n, n): by Newton-Euler with unit accelerations, or "trace".

        >>> two = SerialChain([Link(dh=(0, 0, 1, 0)), Link(dh=(0, 0, 1, 0))])
        >>> two.mass_matrix([0.0, np.pi / 2], method="trace").round(12)
        array([[3., 1.],
               [1., 1.]])
        """
        if method == "rnea":
            return newton_euler.mass_matrix(self._description, q)
        if method != "trace":
            raise ValueError(f"method: expected 'rnea' or 'trace', got {method!r}")
        return trace_form.trace_mass_matrix(self._description, q)

    def velocity_terms(self, q: object, qd: object) -> np.ndarray:
        """``h(q, qd) = C(q, qd) qd`` (:func:`dynlib.newton_euler.velocity_terms`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)]).velocity_terms([0.0], [1.0])
        array([0.])
        """
        return newton_euler.velocity_terms(self._description, q, qd)

    def gravity_terms(self, q: object) -> np.ndarray:
        """``c(q) = G(q)``, the torques that hold the chain still (:func:`dynlib.newton_euler.gravity_terms`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0)).gravity_terms([np.pi / 2])
        array([19.62])
        """
        return newton_euler.gravity_terms(self._description, q)

    def bias(self, q: object, qd: object) -> np.ndarray:
        """``h(q, qd) + c(q)``: everything in ``tau`` but ``D qdd``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0)).bias([np.pi / 2], [1.0])
        array([19.62])
        """
        return newton_euler.bias(self._description, q, qd)

    def torque_split(self, q: object, qd: object, qdd: object) -> tuple[np.ndarray, ...]:
        """``tau`` in its inertia, velocity and gravity terms (:func:`dynlib.newton_euler.torque_split`).

        For :func:`dynlib.plots.plot_torque_split`.

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0)).torque_split([np.pi / 2], [0.0], [1.0])
        (array([2.]), array([0.]), array([19.62]))
        """
        return newton_euler.torque_split(self._description, q, qd, qdd)

    def acceleration(self, q: object, qd: object, tau: object) -> np.ndarray:
        """``qdd`` solving ``D(q) qdd = tau - h - c`` (:func:`dynlib.newton_euler.acceleration`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0)).acceleration([np.pi / 2], [0.0], [0.0])
        array([-9.81])
        """
        return newton_euler.acceleration(self._description, q, qd, tau)

    def transforms(self, q: object) -> np.ndarray:
        """``T_0 ... T_n`` numerically (:func:`dynlib.kinematics.transforms`).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).transforms([0.0])[1][:3, 3]
        array([1., 0., 0.])
        """
        return kinematics.transforms(self._description, q)

    def kinetic_energy(self, q: object, qd: object) -> np.ndarray:
        """``K_t = qd^T D(q) qd / 2`` (:func:`dynlib.newton_euler.kinetic_energy`).

        >>> float(SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)]).kinetic_energy([0.0], [2.0]))
        4.0
        """
        return newton_euler.kinetic_energy(self._description, q, qd)

    def potential_energy(self, q: object) -> np.ndarray:
        """``P = -sum_i m_i g^T T_i r_i`` (:func:`dynlib.newton_euler.potential_energy`).

        >>> hanging = SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0))
        >>> round(float(hanging.potential_energy([0.0])), 6)
        -19.62
        """
        return newton_euler.potential_energy(self._description, q)

    def energy(self, q: object, qd: object) -> np.ndarray:
        """Total energy ``K_t + P``; conserved when no torques act.

        >>> round(float(SerialChain([Link(dh=(0, 0, 1, 0), mass=2.0)], gravity=(9.81, 0, 0)).energy([0.0], [2.0])), 6)
        -15.62
        """
        return newton_euler.energy(self._description, q, qd)

    def simulate(self, q0: object, qd0: object, t: object, **options: object) -> Trajectory:
        """Forward simulation with :func:`dynlib.simulate.forward_dynamics_trajectory` and the compiled equations.

        ``options`` (``tau``, ``damping``, ``rtol``, ``atol``) are passed on; returns a
        :class:`dynlib.simulate.Trajectory`.

        >>> pendulum = SerialChain([Link(dh=(0, 0, 1, 0), mass=1.0)], gravity=(9.81, 0, 0))
        >>> path = pendulum.simulate([0.5], [0.0], np.linspace(0.0, 1.0, 11))
        >>> bool(np.ptp(path.energy) < 1e-8)
        True
        """
        return forward_dynamics_trajectory(self.compile(), q0, qd0, t, **options)
