"""Tests of dynlib.inertia (section 3.1).

Expected values are derived by hand in the comments, or computed by a second route:
SciPy quadrature, the parallel-axis theorem, NumPy's eigen-solver.
"""

import numpy as np
import pytest
import sympy as sp
from scipy import integrate
from scipy.spatial.transform import Rotation

from dynlib import inertia

M, W, L, H, R, a = sp.symbols("M W L H R a", positive=True)


def numeric(matrix):
    return np.array(sp.Matrix(matrix).evalf(), dtype=float)


def hand_box_centre(m, w, l, h):
    # Slab argument: a rod of length s has s**2 m / 12 about its centre; sum two perpendicular ones.
    return sp.diag(m * (l**2 + h**2) / 12, m * (w**2 + h**2) / 12, m * (w**2 + l**2) / 12)


def hand_box_corner(m, w, l, h):
    # Example 3-2 by hand: int_0^s u**2 du = s**3/3 and int_0^W int_0^L x y = W**2 L**2 / 4.
    return sp.Matrix(
        [
            [m * (l**2 + h**2) / 3, -m * w * l / 4, -m * w * h / 4],
            [-m * w * l / 4, m * (w**2 + h**2) / 3, -m * l * h / 4],
            [-m * w * h / 4, -m * l * h / 4, m * (w**2 + l**2) / 3],
        ]
    )


# --- moments about an axis ------------------------------------------------------------------


def test_disc_moment_is_half_m_r_squared_as_in_3_4():
    assert sp.simplify(inertia.disc_moment(M, R) - M * R**2 / 2) == 0


def test_disc_moment_matches_scipy_quadrature():
    mass, radius = 2.0, 0.3
    rho = mass / (np.pi * radius**2)
    value, _ = integrate.dblquad(lambda r, t: r**2 * rho * r, 0, 2 * np.pi, 0, radius)
    assert float(inertia.disc_moment(mass, radius)) == pytest.approx(value, rel=1e-10)


def test_rod_moment_about_centre_and_end_as_in_example_3_1_and_3_6():
    assert sp.simplify(inertia.rod_moment(M, L) - M * L**2 / 12) == 0
    assert sp.simplify(inertia.rod_moment(M, L, axis_at=L / 2) - M * L**2 / 3) == 0
    assert sp.simplify(inertia.rod_moment(M, L, axis_at=-L / 2) - M * L**2 / 3) == 0


def test_rod_moment_about_any_axis_agrees_with_parallel_axis_and_quadrature():
    x = sp.symbols("x", real=True)
    by_theorem = inertia.parallel_axis_moment(inertia.rod_moment(M, L), M, x)
    assert sp.simplify(inertia.rod_moment(M, L, axis_at=x) - by_theorem) == 0
    mass, length, where = 1.5, 0.8, 0.7  # an axis beyond the rod's end
    value, _ = integrate.quad(lambda s: (s - where) ** 2 * mass / length, -length / 2, length / 2)
    assert float(inertia.rod_moment(mass, length, where)) == pytest.approx(value, rel=1e-12)


def test_parallel_axis_moment_adds_m_d_squared():
    assert inertia.parallel_axis_moment(3, 2, 5) == 3 + 2 * 25
    assert sp.simplify(inertia.parallel_axis_moment(M * L**2 / 12, M, L / 2) - M * L**2 / 3) == 0


def test_moment_of_inertia_of_a_sphere_in_spherical_coordinates():
    r, phi, theta = sp.symbols("r phi theta", positive=True)
    rho = M / (sp.Rational(4, 3) * sp.pi * R**3)
    # About z the distance squared is (r sin phi)**2; the Jacobian is r**2 sin phi; expect 2/5 M R**2.
    value = inertia.moment_of_inertia(
        (r * sp.sin(phi)) ** 2, rho, [(r, 0, R), (phi, 0, sp.pi), (theta, 0, 2 * sp.pi)], jacobian=r**2 * sp.sin(phi)
    )
    assert sp.simplify(value - sp.Rational(2, 5) * M * R**2) == 0


def test_body_integral_gives_the_mass():
    x, y = sp.symbols("x y", real=True)
    assert inertia.body_integral(1, M / (W * L), [(x, 0, W), (y, 0, L)]) == M


# --- the inertia tensor -------------------------------------------------------------------


def test_box_components_of_example_3_2():
    x, y, z = sp.symbols("x y z", real=True)
    c = inertia.inertia_components(M / (W * L * H), [(x, 0, W), (y, 0, L), (z, 0, H)])
    expected = {
        "xx": M * (L**2 + H**2) / 3,
        "yy": M * (W**2 + H**2) / 3,
        "zz": M * (W**2 + L**2) / 3,
        "xy": M * W * L / 4,
        "xz": M * W * H / 4,
        "yz": M * L * H / 4,
    }
    for key, value in expected.items():
        assert sp.simplify(c[key] - value) == 0, key


def test_box_inertia_about_centre_and_corner_match_hand_results():
    assert (inertia.box_inertia(M, W, L, H) - hand_box_centre(M, W, L, H)).applyfunc(sp.simplify) == sp.zeros(3)
    corner = inertia.box_inertia(M, W, L, H, about="corner")
    assert (corner - hand_box_corner(M, W, L, H)).applyfunc(sp.simplify) == sp.zeros(3)


def test_box_inertia_accepts_symbols_without_assumptions_and_numbers():
    m, w, l, h = sp.symbols("m w l h")
    assert (inertia.box_inertia(m, w, l, h) - hand_box_centre(m, w, l, h)).applyfunc(sp.simplify) == sp.zeros(3)
    assert numeric(inertia.box_inertia(2, 0.3, 0.5, 0.2, "corner")) == pytest.approx(
        numeric(hand_box_corner(2, 0.3, 0.5, 0.2)), rel=1e-12
    )


def test_box_corner_tensor_by_integration_equals_parallel_axis_from_centre():
    by_theorem = inertia.parallel_axis(inertia.box_inertia(M, W, L, H), M, (W / 2, L / 2, H / 2))
    by_integration = inertia.box_inertia(M, W, L, H, about="corner")
    assert (by_theorem - by_integration).applyfunc(sp.simplify) == sp.zeros(3)


def test_parallel_axis_entries_follow_the_chapter_sign_convention():
    xc, yc, zc = sp.symbols("x_c y_c z_c", real=True)
    shifted = inertia.parallel_axis(sp.zeros(3), M, (xc, yc, zc))
    assert sp.simplify(shifted[2, 2] - M * (xc**2 + yc**2)) == 0
    # The product I_xy = int x y dm grows by M x_c y_c, so the tensor entry -I_xy falls by it.
    assert sp.simplify(shifted[0, 1] + M * xc * yc) == 0


def test_parallel_axis_is_even_in_the_offset():
    centre = hand_box_centre(M, W, L, H)
    plus = inertia.parallel_axis(centre, M, (W, 2 * L, -H))
    minus = inertia.parallel_axis(centre, M, (-W, -2 * L, H))
    assert (plus - minus).applyfunc(sp.simplify) == sp.zeros(3)


def test_cylinder_tensor_in_cylindrical_coordinates():
    r, t, z, h = sp.symbols("r t z h", positive=True)
    rho = M / (sp.pi * R**2 * h)
    tensor = inertia.inertia_tensor(
        rho, [(r, 0, R), (t, 0, 2 * sp.pi), (z, -h / 2, h / 2)], position=(r * sp.cos(t), r * sp.sin(t), z), jacobian=r
    )
    side = M * (3 * R**2 + h**2) / 12  # the textbook solid cylinder
    assert (tensor - sp.diag(side, side, M * R**2 / 2)).applyfunc(sp.simplify) == sp.zeros(3)


def test_disc_and_rod_tensors():
    disc = inertia.disc_inertia(M, R)
    # Perpendicular-axis theorem of a lamina, and the axial moment of (3.4).
    assert sp.simplify(disc[2, 2] - disc[0, 0] - disc[1, 1]) == 0
    assert sp.simplify(disc[2, 2] - inertia.disc_moment(M, R)) == 0
    assert disc[0, 1] == disc[0, 2] == disc[1, 2] == 0
    rod = inertia.rod_inertia(M, L)
    assert rod == sp.diag(0, M * L**2 / 12, M * L**2 / 12)


def test_tensor_from_components_puts_minus_the_products_off_the_diagonal():
    tensor = inertia.tensor_from_components({"xx": 5, "yy": 6, "zz": 7, "xy": 1, "xz": 2, "yz": 3})
    assert tensor == sp.Matrix([[5, -1, -2], [-1, 6, -3], [-2, -3, 7]])


# --- principal axes and rotations ------------------------------------------------------------


def corner_box_numeric():
    return numeric(hand_box_corner(2.0, 0.3, 0.5, 0.2))


def test_principal_axes_diagonalise_the_corner_tensor():
    tensor = corner_box_numeric()
    moments, axes = inertia.principal_axes(tensor)
    assert np.all(np.diff(moments) >= 0)
    assert np.all(moments > 0)
    assert axes.T @ axes == pytest.approx(np.eye(3), abs=1e-12)
    assert np.linalg.det(axes) == pytest.approx(1.0)
    for k in range(3):
        assert tensor @ axes[:, k] == pytest.approx(moments[k] * axes[:, k], abs=1e-12)
    assert moments[2] <= moments[0] + moments[1]


def test_principal_axes_of_the_corner_box_are_not_its_edges():
    _, axes = inertia.principal_axes(corner_box_numeric())
    # An axis along an edge would be a unit vector of the frame: one component of magnitude 1.
    assert np.all(np.max(np.abs(axes), axis=0) < 0.99)


def test_principal_axes_of_a_diagonal_tensor_are_the_frame_axes():
    moments, axes = inertia.principal_axes(np.diag([3.0, 1.0, 2.0]))
    assert moments == pytest.approx([1.0, 2.0, 3.0])
    assert axes == pytest.approx(np.array([[0, 0, 1], [1, 0, 0], [0, 1, 0]]), abs=1e-12)


def test_principal_moments_exact_match_numeric():
    tensor = sp.Matrix([[5, -2, 0], [-2, 5, 0], [0, 0, 4]])
    # By hand: the xy block has eigenvalues 5 -/+ 2, z stays 4.
    assert inertia.principal_moments(tensor) == [3, 4, 7]
    corner = hand_box_corner(2, sp.Rational(3, 10), sp.Rational(1, 2), sp.Rational(1, 5))
    exact = [complex(m.evalf()).real for m in inertia.principal_moments(corner)]
    assert exact == pytest.approx(np.linalg.eigvalsh(numeric(corner)), rel=1e-10)


def test_principal_moments_of_the_centre_box_are_its_diagonal():
    moments = inertia.principal_moments(hand_box_centre(M, W, L, H))
    assert set(moments) == set(hand_box_centre(M, W, L, H).diagonal())


def test_exact_principal_axes_of_the_cube_about_its_corner():
    cube = inertia.box_inertia(M, a, a, a, about="corner")
    moments, axes = inertia.exact_principal_axes(cube)
    # By hand: cube * (1, 1, 1) = M a**2 (2/3 - 1/4 - 1/4) (1, 1, 1); perpendicular to it 2/3 + 1/4.
    assert moments == [M * a**2 / 6, 11 * M * a**2 / 12, 11 * M * a**2 / 12]
    assert axes[:, 0] == sp.Matrix([1, 1, 1]) / sp.sqrt(3)
    assert (axes.T * axes).applyfunc(sp.simplify) == sp.eye(3)
    assert sp.simplify(axes.det()) == 1
    assert (axes * sp.diag(*moments) * axes.T - cube).applyfunc(sp.simplify) == sp.zeros(3)
    numeric_moments, _ = inertia.principal_axes(cube.subs({M: 1, a: 1}))
    assert numeric_moments == pytest.approx([1 / 6, 11 / 12, 11 / 12])


def test_exact_principal_axes_of_simple_tensors():
    moments, axes = inertia.exact_principal_axes(hand_box_centre(M, W, L, H))
    assert set(moments) == set(hand_box_centre(M, W, L, H).diagonal()) and axes == sp.eye(3)
    moments, axes = inertia.exact_principal_axes([[5, -2, 0], [-2, 5, 0], [0, 0, 4]])
    assert moments == [3, 4, 7]
    half = sp.sqrt(2) / 2  # the xy block's eigenvectors by hand: (1, 1)/sqrt 2 for 3, (1, -1)/sqrt 2 for 7
    assert axes[:, 0] == sp.Matrix([half, half, 0]) and axes[:, 1] == sp.Matrix([0, 0, 1])
    assert axes[:, 2] in (sp.Matrix([half, -half, 0]), sp.Matrix([-half, half, 0]))
    assert axes.det() == 1


def test_rotation_keeps_trace_and_eigenvalues():
    tensor = corner_box_numeric()
    rotation = Rotation.from_euler("zyx", [0.4, -1.1, 2.3]).as_matrix()
    rotated = numeric(inertia.rotate_inertia(tensor, rotation))
    assert np.trace(rotated) == pytest.approx(np.trace(tensor))
    assert np.linalg.eigvalsh(rotated) == pytest.approx(np.linalg.eigvalsh(tensor))
    assert rotated == pytest.approx(rotation @ tensor @ rotation.T)


def test_symbolic_rotation_about_z_matches_hand_formula():
    t = sp.symbols("theta", real=True)
    A, B, C = sp.symbols("A B C", positive=True)
    Rz = sp.Matrix([[sp.cos(t), -sp.sin(t), 0], [sp.sin(t), sp.cos(t), 0], [0, 0, 1]])
    rotated = inertia.rotate_inertia(sp.diag(A, B, C), Rz)
    c, s = sp.cos(t), sp.sin(t)
    expected = sp.Matrix(
        [[A * c**2 + B * s**2, (A - B) * c * s, 0], [(A - B) * c * s, A * s**2 + B * c**2, 0], [0, 0, C]]
    )
    assert (rotated - expected).applyfunc(sp.simplify) == sp.zeros(3)


def test_rotating_into_principal_axes_diagonalises():
    tensor = corner_box_numeric()
    moments, axes = inertia.principal_axes(tensor)
    assert numeric(inertia.rotate_inertia(tensor, axes.T)) == pytest.approx(np.diag(moments), abs=1e-12)


# --- the pseudo-inertia matrix ------------------------------------------------------------------


def test_pseudo_inertia_of_a_point_mass_is_m_r_r_transpose():
    x, y, z = sp.symbols("x y z", real=True)
    r = sp.Matrix([x, y, z, 1])
    assert (inertia.pseudo_inertia(M, (x, y, z), sp.zeros(3)) - M * r * r.T).applyfunc(sp.simplify) == sp.zeros(4)


def test_pseudo_inertia_of_a_general_link_matches_the_classical_form():
    Ixx, Iyy, Izz, Ixy, Ixz, Iyz, cx, cy, cz = sp.symbols("I_xx I_yy I_zz I_xy I_xz I_yz c_x c_y c_z", real=True)
    tensor = sp.Matrix([[Ixx, -Ixy, -Ixz], [-Ixy, Iyy, -Iyz], [-Ixz, -Iyz, Izz]])
    # The textbook form (Paul; Fu, Gonzalez and Lee), written with moments about the centre of
    # mass and the products I_xy = int x y dm, shifted to the frame origin by m c c^T.
    classical = sp.Matrix(
        [
            [(-Ixx + Iyy + Izz) / 2 + M * cx**2, Ixy + M * cx * cy, Ixz + M * cx * cz, M * cx],
            [Ixy + M * cx * cy, (Ixx - Iyy + Izz) / 2 + M * cy**2, Iyz + M * cy * cz, M * cy],
            [Ixz + M * cx * cz, Iyz + M * cy * cz, (Ixx + Iyy - Izz) / 2 + M * cz**2, M * cz],
            [M * cx, M * cy, M * cz, M],
        ]
    )
    J = inertia.pseudo_inertia(M, (cx, cy, cz), tensor)
    assert (J - classical).applyfunc(sp.expand) == sp.zeros(4)


def test_pseudo_inertia_round_trip_symbolic():
    x, y, z = sp.symbols("x y z", real=True)
    tensor = hand_box_centre(M, W, L, H)
    mass, com, back = inertia.inertia_from_pseudo(inertia.pseudo_inertia(M, (x, y, z), tensor))
    assert mass == M
    assert com == sp.Matrix([x, y, z])
    assert (back - tensor).applyfunc(sp.simplify) == sp.zeros(3)


def test_pseudo_inertia_round_trip_numeric():
    tensor = numeric(
        inertia.rotate_inertia(
            numeric(hand_box_centre(2, 0.3, 0.5, 0.2)), Rotation.from_euler("xyz", [0.3, 0.2, 0.1]).as_matrix()
        )
    )
    mass, com, back = inertia.inertia_from_pseudo(inertia.pseudo_inertia(2.0, [0.1, -0.2, 0.3], tensor))
    assert float(mass) == 2.0
    assert numeric(com).ravel() == pytest.approx([0.1, -0.2, 0.3])
    assert numeric(back) == pytest.approx(tensor)


def test_pseudo_inertia_matches_scipy_integration_over_an_offset_box():
    mass, sides, corner = 2.0, (0.3, 0.5, 0.2), (0.4, -0.1, 0.25)
    rho = mass / np.prod(sides)
    lo = np.array(corner)
    hi = lo + sides

    def entry(i, j):
        def f(z, y, x):
            r = (x, y, z, 1.0)
            return r[i] * r[j] * rho

        value, _ = integrate.tplquad(f, lo[0], hi[0], lo[1], hi[1], lo[2], hi[2])
        return value

    expected = np.array([[entry(i, j) for j in range(4)] for i in range(4)])
    centre = lo + np.array(sides) / 2
    J = inertia.pseudo_inertia(mass, centre, inertia.box_inertia(mass, *sides))
    assert numeric(J) == pytest.approx(expected, rel=1e-9)


# --- bad input --------------------------------------------------------------------------------


@pytest.mark.parametrize(
    "tensor, message",
    [
        ([[1, 0], [0, 1]], "inertia: expected a 3x3 matrix, got shape (2, 2)"),
        ("heavy", "inertia: expected a 3x3 matrix"),
        ([[1, 0, 0], [0, sp.I, 0], [0, 0, 1]], "inertia: expected real entries"),
        ([[1, 0.5, 0], [0, 1, 0], [0, 0, 1]], "inertia must be symmetric, but entry (0, 1) is 0.5"),
        (sp.Matrix([[M, W, 0], [L, M, 0], [0, 0, M]]), "inertia must be symmetric"),
        (np.diag([-1.0, 5.0, 5.0]), "not positive semi-definite: it has the negative principal moment -1"),
        (np.diag([1.0, 1.0, 3.0]), "violates the triangle inequality of principal moments: 3 > 1 + 1"),
        (np.diag([0.0, 1.0, 2.0]), "violates the triangle inequality"),
        (sp.diag(-M, W, W), "not positive semi-definite: I_xx = -M is negative"),
        (sp.diag(M, W, M + W + 1), "violates the triangle inequality: I_xx + I_yy < I_zz"),
        (
            sp.Matrix([[M, 2 * M, 0], [2 * M, M, 0], [0, 0, M]]),
            "not positive semi-definite: a principal minor is negative",
        ),
    ],
)
def test_check_inertia_rejects(tensor, message):
    with pytest.raises(ValueError) as info:
        inertia.check_inertia(tensor)
    assert message in str(info.value)


def test_check_inertia_names_the_argument_and_accepts_idealised_bodies():
    with pytest.raises(ValueError, match="^link 2 inertia must be symmetric"):
        inertia.check_inertia([[1, 1, 0], [0, 1, 0], [0, 0, 1]], name="link 2 inertia")
    assert inertia.check_inertia(np.zeros((3, 3))).is_zero_matrix
    assert inertia.check_inertia(inertia.rod_inertia(M, L)) == inertia.rod_inertia(M, L)


@pytest.mark.parametrize(
    "call, message",
    [
        (lambda: inertia.disc_moment(0, 1), "mass: expected a positive value, got 0"),
        (lambda: inertia.disc_moment(1, -2), "radius: expected a positive value, got -2"),
        (lambda: inertia.rod_moment(-M, L), "mass: expected a positive value, got -M"),
        (lambda: inertia.rod_moment(1, [1, 2]), "length: expected a real scalar"),
        (lambda: inertia.rod_moment(1, 1, axis_at=sp.I), "axis_at: expected a real scalar"),
        (lambda: inertia.box_inertia(1, 1, 0, 1), "length: expected a positive value, got 0"),
        (lambda: inertia.box_inertia(1, 1, 1, -H), "height: expected a positive value, got -H"),
        (lambda: inertia.box_inertia(1, 1, 1, 1, about="edge"), "about must be 'centre' or 'corner', got 'edge'"),
        (lambda: inertia.parallel_axis_moment(-1, 1, 1), "moment_com: expected a non-negative value, got -1"),
        (lambda: inertia.parallel_axis(np.eye(3), 0, (1, 0, 0)), "mass: expected a positive value, got 0"),
        (lambda: inertia.parallel_axis(np.eye(3), 1, (1, 0)), "offset: expected a 3-vector, got shape (2, 1)"),
        (
            lambda: inertia.parallel_axis(np.diag([1, 1, 5]), 1, (1, 0, 0)),
            "inertia_com violates the triangle inequality",
        ),
        (lambda: inertia.body_integral(1, 1, []), "region must name at least one variable"),
        (lambda: inertia.body_integral(1, 1, [(1, 0, 1)]), "region entries must be (variable, lower, upper)"),
        (lambda: inertia.body_integral(1, 1, 5), "region must be a list of (variable, lower, upper)"),
        (
            lambda: inertia.inertia_components(1, [(sp.Symbol("x"), 0, 1)]),
            "position is needed unless region has exactly three",
        ),
        (lambda: inertia.tensor_from_components({"xx": 1, "yy": 1, "zz": 1}), "missing xy, xz, yz"),
        (
            lambda: inertia.principal_axes(hand_box_centre(M, W, L, H)),
            "needs a numeric tensor; substitute values for H, L, M, W",
        ),
        (lambda: inertia.principal_moments(hand_box_corner(M, W, L, H)), "roots of an irreducible cubic"),
        (lambda: inertia.exact_principal_axes(corner_box_numeric()), "roots of an irreducible cubic"),
        (lambda: inertia.pseudo_inertia(1, (0, 0, 0, 1), np.eye(3)), "com: expected a 3-vector, got shape (4, 1)"),
        (lambda: inertia.pseudo_inertia(-1, (0, 0, 0), np.eye(3)), "mass: expected a positive value, got -1"),
        (lambda: inertia.inertia_from_pseudo(np.eye(3)), "J: expected a 4x4 matrix, got shape (3, 3)"),
        (lambda: inertia.inertia_from_pseudo(np.diag([1, 1, 1, 0])), "J[3, 3] is the mass and must be positive, got 0"),
        (lambda: inertia.inertia_from_pseudo(np.triu(np.ones((4, 4)))), "J must be symmetric, but entry (0, 1) is 1"),
        (lambda: inertia.inertia_from_pseudo(np.diag([-1, 1, 1, 1])), "inertia recovered from J violates the triangle"),
    ],
)
def test_bad_arguments_raise_value_error_naming_them(call, message):
    with pytest.raises(ValueError) as info:
        call()
    assert message in str(info.value)


@pytest.mark.parametrize(
    "rotation, message",
    [
        ([[1, 0, 0], [0, 1, 0]], "rotation: expected a 3x3 matrix, got shape (2, 3)"),
        (2 * np.eye(3), "rotation must be orthonormal"),
        (np.diag([1, 1, -1]), "rotation must have determinant +1"),
    ],
)
def test_rotate_inertia_rejects_non_rotations(rotation, message):
    with pytest.raises(ValueError) as info:
        inertia.rotate_inertia(np.eye(3), rotation)
    assert message in str(info.value)


def test_check_rotation_accepts_a_symbolic_rotation():
    t = sp.symbols("theta", real=True)
    Rx = sp.Matrix([[1, 0, 0], [0, sp.cos(t), -sp.sin(t)], [0, sp.sin(t), sp.cos(t)]])
    assert inertia.check_rotation(Rx) == Rx
