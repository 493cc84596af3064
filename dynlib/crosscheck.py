"""The same chain as a Pinocchio model, to cross-check dynlib and to compare speeds.

Pinocchio (``pip install pin``, the ``crosscheck`` extra) is optional: this module imports it
only when called.

The DH convention is written here a second time on purpose, from Pinocchio's own rotations and
translations (:func:`split_at_joint`) and not from :func:`dynlib.formulas.dh_matrix`: built from
``formulas``, the model would carry any mistake of ``formulas`` into Pinocchio's results, and the
comparison in ``tests/test_pinocchio_crosscheck.py`` could not see it.
"""

import numpy as np

from dynlib.description import SerialChain
from dynlib.rnea import Parameters


def pinocchio_model(chain: SerialChain) -> "pinocchio.Model":  # noqa: F821
    """The chain (a :class:`dynlib.description.SerialChain`) as a ``pinocchio.Model``.

    Each ``A_i`` is split at its joint motion, ``A_i = pre_i M_i(q_i) post_i`` with ``M_i`` =
    Rot(z, q_i) (revolute) or Trans(0, 0, q_i) (prismatic): joint i is placed at
    ``post_{i-1} pre_i`` in its parent joint's frame, and link i's inertia (about its centre of
    mass, in frame i) is attached to joint i at ``post_i``, the pose of frame i. Actuator
    inertia becomes Pinocchio's ``armature``; gravity is copied. Needs numeric parameters.

    >>> import pytest
    >>> pinocchio = pytest.importorskip("pinocchio")
    >>> from dynlib.description import Link, SerialChain
    >>> model = pinocchio_model(SerialChain([Link(dh=(0, 0, 0.5, 0), mass=2.0)], gravity=(0, -9.81, 0)))
    >>> pinocchio.rnea(model, model.createData(), np.zeros(1), np.zeros(1), np.zeros(1)).round(6)
    array([9.81])
    """
    import pinocchio as pin

    p, gravity = chain.numeric_parameters
    model = pin.Model()
    parent, previous = 0, pin.SE3.Identity()
    for i in range(len(p.mass)):
        pre, post = split_at_joint(p, i)
        joint = pin.JointModelRZ() if p.revolute[i] else pin.JointModelPZ()
        parent = model.addJoint(parent, joint, previous * pre, f"joint {i + 1}")
        model.appendBodyToJoint(parent, pin.Inertia(p.mass[i], np.array(p.com[i]), np.array(p.inertia[i])), post)
        previous = post
    model.armature = np.array(p.actuator)
    model.gravity = pin.Motion(np.array(gravity), np.zeros(3))
    return model


def split_at_joint(p: Parameters, i: int) -> tuple:
    """``(pre_i, post_i)`` of link i (zero-based) as Pinocchio SE3 placements (see :func:`pinocchio_model`).

    >>> import pytest
    >>> pinocchio = pytest.importorskip("pinocchio")
    >>> from dynlib.description import Link, SerialChain
    >>> p, _ = SerialChain([Link(dh=(0, 0.2, 0.5, 0))]).numeric_parameters
    >>> pre, post = split_at_joint(p, 0)
    >>> post.translation
    array([0.5, 0. , 0.2])
    """
    n = len(p.revolute)
    if isinstance(i, bool) or not isinstance(i, (int, np.integer)) or not 0 <= i < n:
        raise ValueError(f"i: expected a joint index from 0 to {n - 1} (zero-based), got {i!r}")
    import pinocchio as pin

    rot_z = pin.SE3(pin.utils.rotate("z", p.theta[i]), np.zeros(3))
    trans_d = pin.SE3(np.eye(3), np.array([0.0, 0.0, p.d[i]]))
    rot_x = np.array([[1.0, 0, 0], [0, p.cos_alpha[i], -p.sin_alpha[i]], [0, p.sin_alpha[i], p.cos_alpha[i]]])
    tail = pin.SE3(rot_x, np.array([p.a[i], 0.0, 0.0]))
    return (rot_z, trans_d * tail) if p.revolute[i] else (rot_z * trans_d, tail)
