"""Section 3.2 by a second route: ``sympy.physics.mechanics.LagrangesMethod`` against ``dynlib.lagrange``.

dynlib derives each system's equations as the chapter does, from the energies ``K`` and ``P``
and the dissipation function (:mod:`dynlib.models`). Here the same systems are built the way
``sympy.physics.mechanics`` builds them: frames, points and particles, with the Lagrangian
holding only the kinetic energy and every load given as what it is physically (gravity, the
spring, the damper and the push as forces on points, a joint torque as a torque on a frame);
``LagrangesMethod`` then turns the loads into generalized forces through the points' and
frames' velocities. So the potential energy, the dissipation function and the virtual work
of dynlib's route are all checked by a route that uses none of them.

The equations must agree exactly: ``d/dt dL/dqd - dL/dq + dD/dqd - Q`` of dynlib equals
LagrangesMethod's ``eom`` entry by entry, and the manipulator form's ``M`` and
``Q - C qd - G - R`` equal its ``mass_matrix`` and ``forcing``. The last test perturbs dynlib's
results and checks that the comparison sees it.
"""

import dataclasses
import functools

import pytest
import sympy as sp
from sympy.physics.mechanics import LagrangesMethod, Lagrangian, Particle, Point, ReferenceFrame

from dynlib import lagrange, models


def _spring_mass_damper(free_support):
    """Fig 3-5 with x pointing down (along gravity): the spring k and damper c between the support
    and M1, the push F on M1 and its reaction on the support; case 1 holds the support at 0."""
    M0, M1, k, c, g, F = sp.symbols("M0 M1 k c g F")
    N = ReferenceFrame("N")
    fixed = Point("O")
    fixed.set_vel(N, 0)
    result = models.spring_mass_damper(free_support=free_support)
    x1 = result.q[0]
    x0 = result.q[1] if free_support else sp.Integer(0)
    support = fixed.locatenew("support", x0 * N.x)
    mass = fixed.locatenew("mass", x1 * N.x)
    stretch, stretching = x1 - x0, (x1 - x0).diff(lagrange.t)
    pull_on_mass = (-k * stretch - c * stretching + F) * N.x
    particles = [Particle("M1", mass, M1)]
    loads = [(mass, pull_on_mass + M1 * g * N.x)]
    if free_support:
        support.set_vel(N, x0.diff(lagrange.t) * N.x)
        particles.append(Particle("M0", support, M0))
        loads.append((support, -pull_on_mass + M0 * g * N.x))
    return result, LagrangesMethod(Lagrangian(N, *particles), list(result.q), forcelist=loads, frame=N)


def _pendulum():
    """Fig 3-6: the rod's frame turned by theta about z (y up, theta from the downward vertical),
    the mass at -l along the rod, gravity -m g along y, the torque tau on the rod."""
    m, l, g, tau = sp.symbols("m l g tau")
    result = models.simple_pendulum()
    (theta,) = result.q
    N = ReferenceFrame("N")
    rod = N.orientnew("rod", "Axis", (theta, N.z))
    pivot = Point("pivot")
    pivot.set_vel(N, 0)
    bob = pivot.locatenew("bob", -l * rod.y)
    bob.v2pt_theory(pivot, N, rod)
    method = LagrangesMethod(
        Lagrangian(N, Particle("m", bob, m)), [theta], forcelist=[(bob, -m * g * N.y), (rod, tau * N.z)], frame=N
    )
    return result, method


def _two_link():
    """Fig 3-7: link 1 turned by theta1, link 2 by theta2 relative to link 1; point masses at the
    link ends, gravity -g along y; tau1 between the base and link 1, tau2 between the two links
    (so link 1 feels -tau2)."""
    m1, m2, d1, d2, g, tau1, tau2 = sp.symbols("m1 m2 d1 d2 g tau1 tau2")
    result = models.two_link_arm()
    theta1, theta2 = result.q
    N = ReferenceFrame("N")
    link1 = N.orientnew("link1", "Axis", (theta1, N.z))
    link2 = link1.orientnew("link2", "Axis", (theta2, link1.z))
    shoulder = Point("shoulder")
    shoulder.set_vel(N, 0)
    elbow = shoulder.locatenew("elbow", -d1 * link1.y)
    elbow.v2pt_theory(shoulder, N, link1)
    tip = elbow.locatenew("tip", -d2 * link2.y)
    tip.v2pt_theory(elbow, N, link2)
    loads = [
        (elbow, -m1 * g * N.y),
        (tip, -m2 * g * N.y),
        (link1, (tau1 - tau2) * N.z),
        (link2, tau2 * N.z),
    ]
    particles = (Particle("m1", elbow, m1), Particle("m2", tip, m2))
    return result, LagrangesMethod(Lagrangian(N, *particles), [theta1, theta2], forcelist=loads, frame=N)


SYSTEMS = {
    "spring-mass-damper, support fixed (x1)": lambda: _spring_mass_damper(False),
    "spring-mass-damper, support free (x1, x0)": lambda: _spring_mass_damper(True),
    "pendulum": _pendulum,
    "two-link arm": _two_link,
}


def _differences(ours, theirs):
    """The entries (index, difference) where two matrices of equal shape differ."""
    assert ours.shape == theirs.shape, (ours.shape, theirs.shape)
    found = []
    for index in range(len(ours)):
        # Sines and cosines of sums expanded, then polynomial cancellation; simplify only what is left.
        difference = sp.expand(sp.expand_trig(ours[index] - theirs[index]))
        if difference != 0 and sp.simplify(difference) != 0:
            found.append((index, difference))
    return found


def disagreement(result, method, form=None):
    """Where dynlib's equations (``result``, and its manipulator form) and LagrangesMethod's differ:
    ``{"eom" | "mass_matrix" | "forcing": [(index, difference), ...]}``, empty when they agree."""
    form = form or lagrange.manipulator_form(result)
    eom = method.form_lagranges_equations()
    forcing = form.tau - form.coriolis_matrix * sp.Matrix(form.qd) - form.gravity_terms - form.dissipation_terms
    found = {
        "eom": _differences(result.lhs - result.Q, eom),
        "mass_matrix": _differences(form.mass_matrix, method.mass_matrix),
        "forcing": _differences(forcing, method.forcing),
    }
    return {key: value for key, value in found.items() if value}


@functools.cache
def _built(system):
    """``(dynlib's LagrangeResult, LagrangesMethod)`` of a system, built once for both tests."""
    return SYSTEMS[system]()


@pytest.mark.parametrize("system", SYSTEMS)
def test_dynlib_lagrange_agrees_with_sympy_mechanics(system):
    result, method = _built(system)
    assert disagreement(result, method) == {}


@pytest.mark.parametrize("system", SYSTEMS)
def test_the_comparison_sees_a_perturbed_result(system):
    result, method = _built(system)
    form = lagrange.manipulator_form(result)
    last = len(result.q) - 1
    # One coordinate's equation gains a tiny viscous term; the mass matrix loses its last symmetry.
    bump = sp.zeros(len(result.q), 1)
    bump[last] = sp.Rational(1, 1000) * result.qd[0]
    shaken = dataclasses.replace(result, lhs=result.lhs + bump)
    assert set(disagreement(shaken, method, form)) == {"eom"}
    heavier = form.mass_matrix.copy()
    heavier[last, 0] += sp.Rational(1, 1000)
    assert set(disagreement(result, method, dataclasses.replace(form, mass_matrix=heavier))) == {"mass_matrix"}
    weaker = dataclasses.replace(form, gravity_terms=form.gravity_terms * sp.Rational(999, 1000))
    assert "forcing" in disagreement(result, method, weaker)
