"""Published arms as :class:`dynlib.description.SerialChain` descriptions, with the source of every number.

- :func:`puma560`: the Unimation PUMA 560, kinematic and dynamic parameters as in the
  Robotics Toolbox (``roboticstoolbox/models/DH/Puma560.py`` of P. Corke's Robotics Toolbox
  for Python), which takes them from P. Corke and B. Armstrong-Helouvry, "A search for
  consensus among model parameters reported for the PUMA 560 robot", Proc. IEEE ICRA 1994,
  pp. 1608-1613 (itself drawing on Armstrong, Khatib and Burdick 1986).
- :func:`puma560_arm`: its first three links and joints, the positioning arm (a 3-DOF arm).
- :func:`two_link_chain`: the two-link arm of section 3.2.2 (the chapter's own example) as a
  chain (:func:`dynlib.models.two_link_arm` is the same arm derived by Lagrange's equations).
- :func:`stanford_arm`: the Stanford arm (revolute, revolute, prismatic, then a wrist), as in
  the same Toolbox's ``models/DH/Stanford.py``, which cites R. P. Paul, *Robot
  Manipulators*, MIT Press 1981, Tables 6.5 and 6.6 for the dynamic data.

All in SI units and the standard DH convention of :mod:`dynlib.description`; the published
arms have gravity ``(0, 0, -9.81)``, the base z axis pointing up (the two-link chain keeps
the chapter's frame, gravity along its base x axis). The Toolbox lists a tensor about the centre of
mass as ``[I_xx, I_yy, I_zz, I_xy, I_yz, I_xz]``; all published products are zero. The
actuator inertia ``I_ai`` is the motor's ``J_m`` reflected through the gear ratio ``G``,
``I_ai = G**2 J_m``.

Where the published data cannot be used as printed, the function says so in its docstring
and the choice made is listed there; nothing else is changed.
"""

import sympy as sp

from dynlib.description import Link, SerialChain

GRAVITY = (0, 0, -9.81)

# Robotics Toolbox Puma560.py, link by link: (d, a, alpha, mass, r, [Ixx, Iyy, Izz], Jm, G).
_PUMA = (
    (0.672, 0.0, sp.pi / 2, 0.0, (0, 0, 0), (0, 0.35, 0), 200e-6, -62.6111),
    (0.0, 0.4318, 0, 17.4, (-0.3638, 0.006, 0.2275), (0.13, 0.524, 0.539), 200e-6, 107.815),
    (0.15005, 0.0203, -sp.pi / 2, 4.8, (-0.0203, -0.0141, 0.070), (0.066, 0.086, 0.0125), 200e-6, -53.7063),
    (0.4318, 0.0, sp.pi / 2, 0.82, (0, 0.019, 0), (1.8e-3, 1.3e-3, 1.8e-3), 33e-6, 76.0364),
    (0.0, 0.0, -sp.pi / 2, 0.34, (0, 0, 0), (0.3e-3, 0.4e-3, 0.3e-3), 33e-6, 71.923),
    (0.0, 0.0, 0, 0.09, (0, 0, 0.032), (0.15e-3, 0.15e-3, 0.04e-3), 33e-6, 76.686),
)
#: The mass put on PUMA link 1, whose mass is not published (see :func:`puma560`).
PUMA_LINK1_MASS = 1.0
#: Joint angles named in the Toolbox: zero ("L" shape), ready (arm up), stretched, nominal.
PUMA_POSES = {
    "qz": (0, 0, 0, 0, 0, 0),
    "qr": (0, sp.pi / 2, -sp.pi / 2, 0, 0, 0),
    "qs": (0, 0, -sp.pi / 2, 0, 0, 0),
    "qn": (0, sp.pi / 4, sp.pi, 0, sp.pi / 4, 0),
}

# Robotics Toolbox Stanford.py: (joint, theta, d, a, alpha, mass, r, [Ixx, Iyy, Izz], Jm); G = 1.
_STANFORD = (
    ("R", 0, 0.412, 0, -sp.pi / 2, 9.29, (0, 0.0175, -0.1105), (0.276, 0.255, 0.071), 0.953),
    ("R", 0, 0.154, 0, sp.pi / 2, 5.01, (0, -1.054, 0), (0.108, 0.018, 0.100), 2.193),
    ("P", -sp.pi / 2, 0, 0.0203, 0, 4.25, (0, 0, -6.447), (2.51, 2.51, 0.006), 0.782),
    ("R", 0, 0, 0, -sp.pi / 2, 1.08, (0, 0.092, -0.054), (0.002, 0.001, 0.001), 0.106),
    ("R", 0, 0, 0, sp.pi / 2, 0.630, (0, 0.566, 0.003), (0.003, 0.0004, 0), 0.097),
    ("R", 0, 0, 0, 0, 0.51, (0, 0, 1.554), (0.013, 0.013, 0.0003), 0.020),
)


def _puma_links(count):
    links = []
    for k, (d, a, alpha, mass, r, moments, Jm, G) in enumerate(_PUMA[:count], start=1):
        links.append(
            Link(
                dh=(0, d, a, alpha),
                mass=mass if k > 1 else PUMA_LINK1_MASS,
                com=r,
                inertia=sp.diag(*moments),
                actuator_inertia=G**2 * Jm,
                name=f"PUMA 560 link {k}",
                physical=k not in (1, 3),
            )
        )
    return links


def puma560() -> SerialChain:
    """The PUMA 560 (six revolute joints), parameters of the Robotics Toolbox (module docstring).

    Two published values cannot be used as printed:

    - link 1 has no published mass (the Toolbox gives 0) and the tensor ``diag(0, 0.35, 0)``:
      only its moment about joint axis 1 (frame 1's y axis) was measured. Its centre of mass
      lies on that axis at the origin of frame 1, which does not move, so neither the mass
      nor ``I_xx``, ``I_zz`` enter the equations of motion; we put
      :data:`PUMA_LINK1_MASS` = 1 kg so that the mass is positive, and keep the tensor,
      checked only as positive semi-definite (``physical=False``);
    - link 3's tensor ``diag(0.066, 0.086, 0.0125)`` breaks the triangle inequality
      (0.086 > 0.066 + 0.0125): no rigid body has these principal moments. It is kept as
      published and checked only as positive semi-definite.

    >>> puma = puma560()
    >>> puma.n, [round(float(link.actuator_inertia), 4) for link in puma.links]
    (6, [0.784, 2.3248, 0.5769, 0.1908, 0.1707, 0.1941])
    """
    return SerialChain(_puma_links(6), gravity=GRAVITY)


def puma560_arm() -> SerialChain:
    """The PUMA 560's first three links and joints (waist, shoulder, elbow): a 3-DOF arm.

    The same parameters as :func:`puma560` (with its two caveats); the wrist links are left
    out, not lumped into link 3.

    >>> puma560_arm().n
    3
    """
    return SerialChain(_puma_links(3), gravity=GRAVITY)


def stanford_arm() -> SerialChain:
    """The Stanford arm: joints R, R, P (a sliding boom), R, R, R; Robotics Toolbox parameters.

    As published in the Toolbox (module docstring), with two remarks:

    - the centres of mass of links 2, 3, 5 and 6 lie 1.054 m, 6.447 m, 0.566 m and 1.554 m
      from their frame origins, large for an arm whose boom is at most 50 inches (1.27 m)
      long; they may be in another unit in Paul's tables, which we could not consult, so
      they are kept as the Toolbox gives them;
    - link 5's tensor ``diag(0.003, 0.0004, 0)`` breaks the triangle inequality; it is kept
      and checked only as positive semi-definite.

    The joint 3 variable is the boom extension ``d_3`` (m); the Toolbox limits it to
    12 to 50 inches (0.3048 to 1.27 m).

    >>> arm = stanford_arm()
    >>> [link.joint for link in arm.links][:3]
    ['revolute', 'revolute', 'prismatic']
    """
    links = [
        Link(
            dh=(theta, d, a, alpha),
            joint=joint,
            mass=mass,
            com=r,
            inertia=sp.diag(*moments),
            actuator_inertia=Jm,
            name=f"Stanford arm link {k}",
            physical=k != 5,
        )
        for k, (joint, theta, d, a, alpha, mass, r, moments, Jm) in enumerate(_STANFORD, start=1)
    ]
    return SerialChain(links, gravity=GRAVITY)


def two_link_chain() -> SerialChain:
    """The two-link arm of section 3.2.2 (Fig 3-7) as a chain: point masses at the link ends.

    Symbols ``m1, m2, d1, d2, g`` (no assumptions, as in :mod:`dynlib.models`). The base
    frame's x axis points down, along gravity, and its y axis to the right, so that
    ``q_1 = theta_1`` is measured from the downward vertical and the tip is at
    ``(d1 sin theta1 + d2 sin(theta1 + theta2), -d1 cos theta1 - d2 cos(theta1 + theta2))``
    in the chapter's (right, up) coordinates; gravity is ``(g, 0, 0)`` in base coordinates.

    >>> from dynlib import trace_form
    >>> sp.trigsimp(trace_form.mass_matrix(two_link_chain())[1, 1])
    d2**2*m2
    """
    m1, m2, d1, d2, g = sp.symbols("m1 m2 d1 d2 g")
    links = [Link(dh=(0, 0, d1, 0), mass=m1, name="1 (upper arm)"), Link(dh=(0, 0, d2, 0), mass=m2, name="2 (forearm)")]
    return SerialChain(links, gravity=(g, 0, 0))
