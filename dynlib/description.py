"""The description of a serial chain: its links (DH rows, masses, inertias) and gravity, frozen.

Conventions (``book/notation.md``):

- Standard DH as in the chapter: ``A_i = Rot(z, theta_i) Trans(0, 0, d_i) Trans(a_i, 0, 0)
  Rot(x, alpha_i)``; frame i sits at the far end of link i. A revolute joint adds its variable
  ``q_i`` to ``theta_i``, a prismatic one to ``d_i``; the DH entries given for a link are the
  offsets (the values at ``q_i = 0``).
- Link i's mass ``m_i``, centre of mass ``r_i`` (in frame i) and inertia tensor about the
  centre of mass in frame i's axes (the tensor holds ``-I_xy``, (3.7)); ``I_ai`` is the
  actuator inertia of joint i, kinetic energy ``I_ai qd_i**2 / 2``.
- ``gravity`` is the gravitational acceleration vector g in base coordinates, e.g.
  ``(0, 0, -9.81)``; the chapter's row vector is ``g^T = [g_x, g_y, g_z, 0]``.

A :class:`SerialChain` is immutable, like Pinocchio's ``Model``: the algorithms of
:mod:`dynlib.kinematics`, :mod:`dynlib.trace_form`, :mod:`dynlib.newton_euler` and
:mod:`dynlib.codegen` take it as their first argument and may remember results on it
(:meth:`SerialChain.remember`), which can never go stale. To change a parameter, build a
new description (:meth:`SerialChain.subs`).
"""

import dataclasses
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from functools import cached_property

import sympy as sp

from dynlib import checks
from dynlib.inertia import check_inertia
from dynlib.rnea import Parameters

REVOLUTE, PRISMATIC = "revolute", "prismatic"
_JOINTS = {"revolute": REVOLUTE, "r": REVOLUTE, "prismatic": PRISMATIC, "p": PRISMATIC}


@dataclass(frozen=True, eq=False)
class Link:
    """One link of a serial chain and the joint that moves it (joint i moves link i).

    Parameters
    ----------
    dh : (theta, d, a, alpha)
        The link's DH row in the chapter's convention (module docstring); for the joint's
        own variable give its offset (usually 0).
    joint : "revolute" or "prismatic" (also "R", "P")
    mass : positive number or symbol, kg
    com : 3-vector, centre of mass in frame i (the far end of the link), m
    inertia : 3x3 tensor about the centre of mass, frame i's axes, kg m^2
    actuator_inertia : the actuator's inertia I_ai reflected to the joint, kg m^2 (or kg)
    name : used in messages; a chain names unnamed links "1", "2", ...
    physical : if True (default) the tensor must pass :func:`dynlib.inertia.check_inertia`
        (symmetric, positive semi-definite, triangle inequality); False leaves out the
        triangle inequality, for published data that break it.

    Raises ValueError naming the link and the problem: a DH row that is not 4 values, an
    unknown joint type, a mass that is not positive, an invalid tensor.

    >>> link = Link(dh=(0, 0, 1, 0), mass=2, com=(-0.5, 0, 0), inertia=sp.diag(0, 1, 1) / 6)
    >>> link.joint, link.mass, link.com.T
    ('revolute', 2, Matrix([[-0.5, 0, 0]]))
    >>> Link(dh=(0, 0, 1), mass=1)
    Traceback (most recent call last):
    ...
    ValueError: link (unnamed): dh must be 4 values (theta, d, a, alpha), got 3
    """

    dh: tuple
    joint: str = REVOLUTE
    mass: object = 1
    com: object = (0, 0, 0)
    inertia: object = ((0, 0, 0), (0, 0, 0), (0, 0, 0))
    actuator_inertia: object = 0
    name: str | None = None
    physical: bool = True

    def __post_init__(self) -> None:
        label = f"link {self.name}" if self.name else "link (unnamed)"
        try:
            row = tuple(self.dh)
        except TypeError:
            raise ValueError(f"{label}: dh must be 4 values (theta, d, a, alpha), got {self.dh!r}") from None
        if len(row) != 4:
            raise ValueError(f"{label}: dh must be 4 values (theta, d, a, alpha), got {len(row)}")
        row = tuple(checks.real_scalar(f"{label}: dh {part}", v) for v, part in zip(row, ("theta", "d", "a", "alpha")))
        joint = _JOINTS.get(str(self.joint).lower())
        if joint is None:
            raise ValueError(f"{label}: joint must be 'revolute' or 'prismatic', got {self.joint!r}")
        mass = checks.positive_scalar(f"{label}: mass", self.mass)
        com = sp.ImmutableMatrix(checks.vector3(f"{label}: com", self.com))
        inertia = check_inertia(self.inertia, name=f"{label}: inertia", triangle=self.physical)
        actuator = checks.nonnegative_scalar(f"{label}: actuator_inertia", self.actuator_inertia)
        for name, value in (
            ("dh", row),
            ("joint", joint),
            ("mass", mass),
            ("com", com),
            ("inertia", sp.ImmutableMatrix(inertia)),
            ("actuator_inertia", actuator),
        ):
            object.__setattr__(self, name, value)

    @property
    def revolute(self) -> bool:
        """True for a revolute joint.

        >>> Link(dh=(0, 0, 1, 0), joint="P").revolute
        False
        """
        return self.joint == REVOLUTE


@dataclass(frozen=True, eq=False, init=False, repr=False)
class SerialChain:
    """A serial chain's links, base to tip, and gravity: checked once, then frozen.

    Parameters
    ----------
    links : sequence of :class:`Link`, base to tip
    gravity : 3-vector, the gravitational acceleration g in base coordinates, m/s^2

    Attributes ``links`` (a tuple of :class:`Link`, each named: ``"1"``, ``"2"``, ... unless
    named), ``gravity`` (the vector g, a 3x1 ImmutableMatrix), ``n`` and the joint symbols
    ``q``, ``qd``, ``qdd`` (``q_1 ... q_n`` and their derivatives). Assigning to any of them
    raises ``dataclasses.FrozenInstanceError``. Like Pinocchio's ``Model``, a chain only
    describes: the algorithms are free functions that take it first
    (``newton_euler.mass_matrix(chain, q)``, ``trace_form.U(chain, 3, 1)``).

    Raises ValueError for no links, an entry that is not a :class:`Link`, or a gravity that
    is not a 3-vector.

    >>> chain = SerialChain([Link(dh=(0, 0, 1, 0))], gravity=(9.81, 0, 0))
    >>> chain, chain.n, chain.links[0].name, chain.q
    (SerialChain(1 links, joints R), 1, '1', (q_1,))
    >>> chain.gravity = (0, 0, 0)
    Traceback (most recent call last):
    ...
    dataclasses.FrozenInstanceError: cannot assign to field 'gravity'
    >>> SerialChain([])
    Traceback (most recent call last):
    ...
    ValueError: links: a chain needs at least one Link
    """

    links: tuple
    gravity: sp.ImmutableMatrix
    _memo: dict = field(repr=False)

    def __init__(self, links: Sequence[Link], gravity: Sequence = (0, 0, -9.81)) -> None:
        links = list(links)
        if not links:
            raise ValueError("links: a chain needs at least one Link")
        for i, link in enumerate(links, start=1):
            if not isinstance(link, Link):
                raise ValueError(f"links: entry {i} must be a Link, got {type(link).__name__}")
        named = tuple(
            link if link.name else dataclasses.replace(link, name=str(i)) for i, link in enumerate(links, start=1)
        )
        try:
            g = sp.ImmutableMatrix(gravity).reshape(3, 1)
        except (ValueError, TypeError, sp.SympifyError):
            raise ValueError(f"gravity: expected a 3-vector (m/s^2, base coordinates), got {gravity!r}") from None
        object.__setattr__(self, "links", named)
        object.__setattr__(self, "gravity", sp.ImmutableMatrix(checks.vector3("gravity", g)))
        object.__setattr__(self, "_memo", {})

    def __repr__(self) -> str:
        joints = "".join("R" if link.revolute else "P" for link in self.links)
        return f"SerialChain({self.n} links, joints {joints})"

    @property
    def n(self) -> int:
        """The number of joints.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))] * 2).n
        2
        """
        return len(self.links)

    @cached_property
    def q(self) -> tuple:
        """The joint symbols ``q_1 ... q_n``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))] * 2).q
        (q_1, q_2)
        """
        return sp.symbols(f"q_1:{self.n + 1}")

    @cached_property
    def qd(self) -> tuple:
        """The joint velocity symbols ``qdot_1 ... qdot_n``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).qd
        (qdot_1,)
        """
        return sp.symbols(f"qdot_1:{self.n + 1}")

    @cached_property
    def qdd(self) -> tuple:
        """The joint acceleration symbols ``qddot_1 ... qddot_n``.

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).qdd
        (qddot_1,)
        """
        return sp.symbols(f"qddot_1:{self.n + 1}")

    def remember(self, key: object, build: Callable[[], object]) -> object:
        """``build()``, computed once per key for this (immutable) description.

        >>> chain = SerialChain([Link(dh=(0, 0, 1, 0))])
        >>> chain.remember("answer", lambda: 42), chain.remember("answer", lambda: 0)
        (42, 42)
        """
        if key not in self._memo:
            self._memo[key] = build()
        return self._memo[key]

    def subs(self, values: Mapping) -> "SerialChain":
        """A new description with parameters replaced, e.g. numbers for symbols.

        >>> m = sp.Symbol("m")
        >>> SerialChain([Link(dh=(0, 0, 1, 0), mass=m)]).subs({m: 2.0}).links[0].mass
        2.00000000000000
        """

        def put(x):
            return sp.sympify(x).subs(values)

        links = [
            dataclasses.replace(
                link,
                dh=tuple(put(v) for v in link.dh),
                mass=put(link.mass),
                com=put(link.com),
                inertia=put(link.inertia),
                actuator_inertia=put(link.actuator_inertia),
            )
            for link in self.links
        ]
        return SerialChain(links, put(self.gravity))

    @cached_property
    def symbolic_parameters(self) -> Parameters:
        """The constants as :class:`dynlib.rnea.Parameters`, SymPy expressions (for code generation).

        >>> SerialChain([Link(dh=(0, 0, 1, 0))]).symbolic_parameters.a
        (1,)
        """
        return _parameters(self.links, lambda x, what, link: x)

    @cached_property
    def numeric_parameters(self) -> tuple[Parameters, tuple[float, float, float]]:
        """``(Parameters of floats, gravity as 3 floats)``, for the numeric algorithms.

        Raises ValueError naming the link and the parameter if one is still symbolic.

        >>> p, g = SerialChain([Link(dh=(0, 0, 0.5, 0))], gravity=(0, 0, -9.81)).numeric_parameters
        >>> p.a, g
        ((0.5,), (0.0, 0.0, -9.81))
        >>> SerialChain([Link(dh=(0, 0, sp.Symbol("l"), 0))]).numeric_parameters
        Traceback (most recent call last):
        ...
        ValueError: link 1: a depends on the symbol(s) l; substitute numbers first with chain.subs({...})
        """

        def number(x, what, link):
            if x.free_symbols:
                names = ", ".join(sorted(map(str, x.free_symbols)))
                raise ValueError(
                    f"link {link.name}: {what} depends on the symbol(s) {names}; "
                    "substitute numbers first with chain.subs({...})"
                )
            return float(x)

        parameters = _parameters(self.links, number)
        for k, x in enumerate(self.gravity):
            if x.free_symbols:
                raise ValueError(f"gravity: component {k} is symbolic ({x}); substitute numbers first")
        return parameters, tuple(float(x) for x in self.gravity)


def _parameters(links, value):
    return Parameters(
        revolute=tuple(link.revolute for link in links),
        theta=tuple(value(link.dh[0], "theta", link) for link in links),
        d=tuple(value(link.dh[1], "d", link) for link in links),
        a=tuple(value(link.dh[2], "a", link) for link in links),
        cos_alpha=tuple(value(sp.cos(link.dh[3]), "alpha", link) for link in links),
        sin_alpha=tuple(value(sp.sin(link.dh[3]), "alpha", link) for link in links),
        mass=tuple(value(link.mass, "mass", link) for link in links),
        com=tuple(tuple(value(x, "com", link) for x in link.com) for link in links),
        inertia=tuple(
            tuple(tuple(value(link.inertia[r, k], "inertia", link) for k in range(3)) for r in range(3))
            for link in links
        ),
        actuator=tuple(value(link.actuator_inertia, "actuator_inertia", link) for link in links),
    )
