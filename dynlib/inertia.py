"""Section 3.1: moments of inertia, inertia tensors and the pseudo-inertia matrix.

Conventions (as in ``book/notation.md``):

- A moment of inertia about an axis is ``I = integral of r**2 dm`` with ``r`` the distance
  of the mass element from the axis (3.3).
- Products of inertia are ``I_xy = integral of x*y dm`` (3.8), and the inertia tensor holds
  ``-I_xy`` off its diagonal (3.7).
- A tensor "about a point, in a frame" is taken about that point with the frame's axes.
- The pseudo-inertia matrix is ``J = integral of r r^T dm`` with ``r = [x, y, z, 1]^T`` the
  homogeneous position of the mass element in the body frame (the chapter calls it ``I_i``).
- SI units: kg, m, kg m^2.

Results are exact SymPy expressions; they are obtained by integrating over the body where
the chapter integrates. Every public function accepts SymPy symbols as well as numbers.
Lengths and masses must be positive; a symbol whose assumptions make it non-positive is
rejected, a symbol with no assumptions is accepted.
"""

import functools

import numpy as np
import sympy as sp

from dynlib import checks

_COMPONENTS = ("xx", "yy", "zz", "xy", "xz", "yz")
# Relative tolerance for numeric (floating-point) tensors and rotations.
_TOL = 1e-9


# --- argument checks (the scalar and shape checks are dynlib.checks) -------------------


def _symmetric(matrix, name):
    scale = _scale(matrix)
    for i in range(matrix.rows):
        for j in range(i + 1, matrix.cols):
            if not _vanishes(matrix[i, j] - matrix[j, i], scale):
                raise ValueError(
                    f"{name} must be symmetric, but entry ({i}, {j}) is {matrix[i, j]} "
                    f"and entry ({j}, {i}) is {matrix[j, i]}"
                )
    return matrix


def _is_numeric(matrix):
    return all(entry.is_number for entry in matrix)


def _vanishes(expr, scale):
    """True when ``expr`` is zero: within tolerance of ``scale`` for numbers, exactly otherwise."""
    if expr.is_number:
        return abs(complex(expr)) <= _TOL * max(float(scale), 1e-300)
    return sp.simplify(expr) == 0


def _scale(matrix):
    return max((abs(complex(e)) for e in matrix), default=0.0) if _is_numeric(matrix) else 1


def _check_region(region):
    try:
        limits = [tuple(item) for item in region]
    except TypeError:
        raise ValueError(f"region must be a list of (variable, lower, upper), got {region!r}") from None
    if not limits:
        raise ValueError("region must name at least one variable, got an empty list")
    for item in limits:
        if len(item) != 3 or not isinstance(item[0], sp.Symbol):
            raise ValueError(f"region entries must be (variable, lower, upper) with a SymPy symbol, got {item!r}")
    return limits


def check_inertia(tensor: object, name: str = "inertia", triangle: bool = True) -> sp.Matrix:
    """Check that ``tensor`` can be the inertia tensor of a rigid body; return it as a Matrix.

    A physical tensor is a real symmetric 3x3 matrix whose principal moments are non-negative
    and obey the triangle inequality (each is at most the sum of the other two); with
    ``triangle=False`` the inequality is not checked (published data that break it are still
    usable in the equations of motion, which need only symmetry and semi-definiteness). Zero
    principal moments are allowed, because the usual idealisations have them: a point mass
    has the zero tensor about itself, a slender rod has no moment about its own axis.

    Numeric tensors are checked through their eigenvalues, with a relative tolerance of 1e-9.
    For symbolic tensors only what SymPy can decide is checked: symmetry, and signs of the
    diagonal entries, of ``I_xx + I_yy - I_zz`` and the like (which equal ``2 * integral of
    z**2 dm`` in every frame), of the 2x2 principal minors and of the determinant.

    Parameters
    ----------
    tensor : 3x3 matrix-like (SymPy Matrix, NumPy array, nested lists)
    name : str
        What to call the argument in the error message.
    triangle : bool
        Whether to check the triangle inequality.

    Raises
    ------
    ValueError
        naming ``name`` and the problem: shape, non-real entries, asymmetry, a negative
        principal moment (not positive semi-definite) or the triangle inequality.

    >>> check_inertia([[2, 0, 0], [0, 3, 0], [0, 0, 4]])
    Matrix([
    [2, 0, 0],
    [0, 3, 0],
    [0, 0, 4]])
    >>> check_inertia([[1, 0, 0], [0, 1, 0], [0, 0, 3]])
    Traceback (most recent call last):
    ...
    ValueError: inertia violates the triangle inequality of principal moments: 3 > 1 + 1
    >>> check_inertia([[1, 0, 0], [0, 1, 0], [0, 0, 3]], triangle=False)[2, 2]
    3
    """
    matrix = _symmetric(checks.real_matrix(name, tensor, (3, 3)), name)
    if _is_numeric(matrix):
        _check_numeric_moments(np.linalg.eigvalsh(np.array(matrix.evalf(), dtype=float)), name, triangle)
    else:
        _check_symbolic_moments(matrix, name, triangle)
    return matrix


def _check_numeric_moments(moments, name, triangle):
    low, mid, high = np.sort(moments)
    tol = _TOL * max(abs(high), abs(low))
    if low < -tol:
        raise ValueError(f"{name} is not positive semi-definite: it has the negative principal moment {low:.6g}")
    if triangle and high > low + mid + tol:
        raise ValueError(
            f"{name} violates the triangle inequality of principal moments: {high:.6g} > {low:.6g} + {mid:.6g}"
        )


def _check_symbolic_moments(matrix, name, triangle):
    labels = ("I_xx", "I_yy", "I_zz")
    for k in range(3):
        if sp.simplify(matrix[k, k]).is_negative:
            raise ValueError(f"{name} is not positive semi-definite: {labels[k]} = {matrix[k, k]} is negative")
    for k in range(3 if triangle else 0):
        i, j = (k + 1) % 3, (k + 2) % 3
        if sp.simplify(matrix[i, i] + matrix[j, j] - matrix[k, k]).is_negative:
            raise ValueError(f"{name} violates the triangle inequality: {labels[i]} + {labels[j]} < {labels[k]}")
    minors = [matrix.extract([i, j], [i, j]).det() for i, j in ((0, 1), (0, 2), (1, 2))]
    if any(sp.simplify(m).is_negative for m in minors + [matrix.det()]):
        raise ValueError(f"{name} is not positive semi-definite: a principal minor is negative")


def check_rotation(rotation: object, name: str = "rotation") -> sp.Matrix:
    """Check that ``rotation`` is a proper rotation matrix (``R^T R = E``, ``det R = +1``).

    Numeric matrices are checked with a tolerance of 1e-9; symbolic ones are simplified.
    Returns the matrix as a SymPy Matrix.

    >>> check_rotation([[0, -1, 0], [1, 0, 0], [0, 0, 1]])
    Matrix([
    [0, -1, 0],
    [1,  0, 0],
    [0,  0, 1]])
    >>> check_rotation([[1, 0, 0], [0, 1, 0], [0, 0, -1]])
    Traceback (most recent call last):
    ...
    ValueError: rotation must have determinant +1 (a reflection is not a rotation), got -1
    """
    matrix = checks.real_matrix(name, rotation, (3, 3))
    defect = matrix.T * matrix - sp.eye(3)
    if not all(_vanishes(e, 1) for e in defect):
        raise ValueError(f"{name} must be orthonormal (R^T R = E), got {matrix.tolist()}")
    det = sp.simplify(matrix.det())
    if not _vanishes(det - 1, 1):
        raise ValueError(f"{name} must have determinant +1 (a reflection is not a rotation), got {det}")
    return matrix


# --- integration over a body --------------------------------------------------------------


def body_integral(integrand: object, density: object, region: object, jacobian: object = 1) -> sp.Expr:
    """Integrate ``integrand * density * jacobian`` over a region, exactly.

    This is the "integral of f dm" of section 3.1 with ``dm = density * jacobian * du dv ...``.

    Parameters
    ----------
    integrand : SymPy expression in the region's variables
    density : mass per unit length, area or volume (may depend on the variables)
    region : list of ``(variable, lower, upper)``, innermost integral first (SymPy's order)
    jacobian : the Jacobian of the coordinates, e.g. ``r`` for polar coordinates

    >>> x, L, M = sp.symbols("x L M", positive=True)
    >>> body_integral(x**2, M / L, [(x, 0, L)])
    L**2*M/3
    """
    limits = _check_region(region)
    integrand = checks.real_scalar("integrand", integrand)
    density = checks.real_scalar("density", density)
    jacobian = checks.real_scalar("jacobian", jacobian)
    return sp.simplify(sp.integrate(integrand * density * jacobian, *limits))


def moment_of_inertia(distance_squared: object, density: object, region: object, jacobian: object = 1) -> sp.Expr:
    """Moment of inertia about an axis, ``I = integral of r**2 dm`` (3.3).

    Parameters
    ----------
    distance_squared : the squared distance ``r**2`` of a mass element from the axis,
        in the region's variables
    density, region, jacobian : as for :func:`body_integral`

    The uniform disc of figure 3-1 about its axis, in polar coordinates (3.4):

    >>> r, theta, R, M = sp.symbols("r theta R M", positive=True)
    >>> moment_of_inertia(r**2, M / (sp.pi * R**2), [(r, 0, R), (theta, 0, 2 * sp.pi)], jacobian=r)
    M*R**2/2
    """
    return body_integral(distance_squared, density, region, jacobian)


def disc_moment(mass: object, radius: object) -> sp.Expr:
    """Moment of inertia of a uniform disc about its axis of symmetry, by integration (3.4).

    The disc has surface density ``mass / (pi radius**2)``; the integral is taken in polar
    coordinates (Jacobian ``r``).

    >>> M, R = sp.symbols("M R", positive=True)
    >>> disc_moment(M, R)
    M*R**2/2
    """
    mass, radius = checks.positive_scalar("mass", mass), checks.positive_scalar("radius", radius)
    r, theta = sp.Dummy("r", positive=True), sp.Dummy("theta", real=True)
    return moment_of_inertia(r**2, mass / (sp.pi * radius**2), [(r, 0, radius), (theta, 0, 2 * sp.pi)], r)


def rod_moment(mass: object, length: object, axis_at: object = 0) -> sp.Expr:
    """Moment of inertia of a uniform slender rod about a perpendicular axis, by integration.

    The rod lies on ``-length/2 <= x <= length/2`` with line density ``mass / length``; the
    axis crosses it at ``x = axis_at`` (``0``: the centre, example 3-1; ``length/2``: an end,
    (3.6)). The axis may also lie beyond the rod.

    >>> M, L = sp.symbols("M L", positive=True)
    >>> rod_moment(M, L)
    L**2*M/12
    >>> rod_moment(M, L, axis_at=L / 2)
    L**2*M/3
    """
    mass, length = checks.positive_scalar("mass", mass), checks.positive_scalar("length", length)
    axis_at = checks.real_scalar("axis_at", axis_at)
    x = sp.Dummy("x", real=True)
    return moment_of_inertia((x - axis_at) ** 2, mass / length, [(x, -length / 2, length / 2)])


def parallel_axis_moment(moment_com: object, mass: object, distance: object) -> sp.Expr:
    """Parallel-axis theorem for a moment, ``I = cI + M d**2`` (3.5).

    Parameters
    ----------
    moment_com : the moment ``cI`` about an axis through the centre of mass
    mass : the body's mass ``M``
    distance : the distance ``d`` between that axis and the parallel one

    >>> M, L = sp.symbols("M L", positive=True)
    >>> parallel_axis_moment(M * L**2 / 12, M, L / 2)
    L**2*M/3
    """
    moment_com = checks.nonnegative_scalar("moment_com", moment_com)
    mass = checks.positive_scalar("mass", mass)
    distance = checks.real_scalar("distance", distance)
    return sp.simplify(moment_com + mass * distance**2)


# --- the inertia tensor ------------------------------------------------------------------


def inertia_components(density: object, region: object, position: object = None, jacobian: object = 1) -> dict:
    """The six integrals of (3.8): moments ``xx, yy, zz`` and products ``xy, xz, yz``.

    ``I_xx = integral of (y**2 + z**2) dm`` and so on; ``I_xy = integral of x*y dm`` with
    the chapter's sign (the tensor (3.7) then holds ``-I_xy``).

    Parameters
    ----------
    density, region, jacobian : as for :func:`body_integral`
    position : ``(x, y, z)`` of a mass element as expressions in the region's variables;
        by default the region's three variables themselves (Cartesian coordinates)

    Returns
    -------
    dict with keys ``"xx", "yy", "zz", "xy", "xz", "yz"``

    The box of example 3-2 about its corner:

    >>> x, y, z, W, L, H, M = sp.symbols("x y z W L H M", positive=True)
    >>> c = inertia_components(M / (W * L * H), [(x, 0, W), (y, 0, L), (z, 0, H)])
    >>> c["xx"], c["xy"]
    (M*(H**2 + L**2)/3, L*M*W/4)
    """
    limits = _check_region(region)
    if position is None:
        if len(limits) != 3:
            raise ValueError(f"position is needed unless region has exactly three variables, got {len(limits)}")
        position = [item[0] for item in limits]
    x, y, z = checks.vector3("position", position)
    integrands = {"xx": y**2 + z**2, "yy": x**2 + z**2, "zz": x**2 + y**2, "xy": x * y, "xz": x * z, "yz": y * z}
    return {key: body_integral(integrands[key], density, limits, jacobian) for key in _COMPONENTS}


def tensor_from_components(components: object) -> sp.Matrix:
    """Assemble the inertia tensor (3.7) from the six integrals of (3.8).

    ``components`` maps ``"xx", "yy", "zz", "xy", "xz", "yz"`` to values; the products
    enter the tensor with a minus sign.

    >>> tensor_from_components({"xx": 2, "yy": 3, "zz": 4, "xy": 1, "xz": 0, "yz": 0})
    Matrix([
    [ 2, -1, 0],
    [-1,  3, 0],
    [ 0,  0, 4]])
    """
    missing = [key for key in _COMPONENTS if key not in components]
    if missing:
        raise ValueError(f"components must give {', '.join(_COMPONENTS)}; missing {', '.join(missing)}")
    c = {key: checks.real_scalar(f"components[{key!r}]", components[key]) for key in _COMPONENTS}
    return sp.Matrix([[c["xx"], -c["xy"], -c["xz"]], [-c["xy"], c["yy"], -c["yz"]], [-c["xz"], -c["yz"], c["zz"]]])


def inertia_tensor(density: object, region: object, position: object = None, jacobian: object = 1) -> sp.Matrix:
    """Inertia tensor (3.7) of a body about the origin of its coordinates, by integration (3.8).

    Arguments as for :func:`inertia_components`. The result is checked with
    :func:`check_inertia`.

    A uniform cube of side 1 and unit density, about its corner:

    >>> x, y, z = sp.symbols("x y z")
    >>> inertia_tensor(1, [(x, 0, 1), (y, 0, 1), (z, 0, 1)])
    Matrix([
    [ 2/3, -1/4, -1/4],
    [-1/4,  2/3, -1/4],
    [-1/4, -1/4,  2/3]])
    """
    return check_inertia(tensor_from_components(inertia_components(density, region, position, jacobian)))


def box_inertia(mass: object, width: object, length: object, height: object, about: str = "centre") -> sp.Matrix:
    """Inertia tensor of a uniform box (example 3-2), by triple integration.

    The box has edges ``width`` along x, ``length`` along y, ``height`` along z, and the
    frame's axes are parallel to its edges. ``about="corner"`` puts the frame's origin at
    a corner with the box in ``0 <= x <= W, 0 <= y <= L, 0 <= z <= H`` (figure 3-4);
    ``about="centre"`` puts it at the centre of mass.

    >>> M, W, L, H = sp.symbols("M W L H", positive=True)
    >>> box_inertia(M, W, L, H)
    Matrix([
    [M*(H**2 + L**2)/12,                  0,                  0],
    [                 0, M*(H**2 + W**2)/12,                  0],
    [                 0,                  0, M*(L**2 + W**2)/12]])
    >>> box_inertia(M, W, L, H, about="corner")[0, 1]
    -L*M*W/4
    """
    mass = checks.positive_scalar("mass", mass)
    sides = [checks.positive_scalar(*side) for side in (("width", width), ("length", length), ("height", height))]
    if about not in ("centre", "corner"):
        raise ValueError(f"about must be 'centre' or 'corner', got {about!r}")
    coords = [sp.Dummy(axis, real=True) for axis in "xyz"]
    start = {"centre": [-s / 2 for s in sides], "corner": [0, 0, 0]}[about]
    region = [(u, lo, lo + s) for u, lo, s in zip(coords, start, sides)]
    return inertia_tensor(mass / (sides[0] * sides[1] * sides[2]), region)


def rod_inertia(mass: object, length: object) -> sp.Matrix:
    """Inertia tensor of a uniform slender rod along x, about its centre, by integration.

    The rod has no thickness, so its moment about its own axis is zero.

    >>> M, L = sp.symbols("M L", positive=True)
    >>> rod_inertia(M, L)
    Matrix([
    [0,         0,         0],
    [0, L**2*M/12,         0],
    [0,         0, L**2*M/12]])
    """
    mass, length = checks.positive_scalar("mass", mass), checks.positive_scalar("length", length)
    x = sp.Dummy("x", real=True)
    return inertia_tensor(mass / length, [(x, -length / 2, length / 2)], position=(x, 0, 0))


def disc_inertia(mass: object, radius: object) -> sp.Matrix:
    """Inertia tensor of a uniform thin disc in the xy plane, about its centre, by integration.

    Polar coordinates, ``position = (r cos(theta), r sin(theta), 0)``, Jacobian ``r``.

    >>> M, R = sp.symbols("M R", positive=True)
    >>> disc_inertia(M, R)
    Matrix([
    [M*R**2/4,        0,        0],
    [       0, M*R**2/4,        0],
    [       0,        0, M*R**2/2]])
    """
    mass, radius = checks.positive_scalar("mass", mass), checks.positive_scalar("radius", radius)
    r, theta = sp.Dummy("r", positive=True), sp.Dummy("theta", real=True)
    position = (r * sp.cos(theta), r * sp.sin(theta), 0)
    return inertia_tensor(mass / (sp.pi * radius**2), [(r, 0, radius), (theta, 0, 2 * sp.pi)], position, jacobian=r)


def parallel_axis(inertia_com: object, mass: object, offset: object) -> sp.Matrix:
    """Parallel-axis theorem for the tensor: ``A_I = C_I + M (p^T p E - p p^T)``.

    ``C_I`` is the tensor about the centre of mass and ``A_I`` the tensor about the origin of a
    frame {A} with parallel axes; ``p = (x_c, y_c, z_c)`` is the centre of mass in {A}. Entry
    by entry this is ``A_I_zz = C_I_zz + M (x_c**2 + y_c**2)`` and, for the products of (3.8),
    ``A_I_xy = C_I_xy + M x_c y_c``; the tensor's entry ``-I_xy`` therefore changes by
    ``-M x_c y_c``. The result is even in ``p``, so the direction of the offset does not matter.

    Parameters
    ----------
    inertia_com : 3x3 tensor about the centre of mass (checked with :func:`check_inertia`)
    mass : the body's mass
    offset : 3-vector, the centre of mass's position in {A}

    The box's corner tensor from its centre tensor (example 3-2):

    >>> M, W, L, H = sp.symbols("M W L H", positive=True)
    >>> corner = parallel_axis(box_inertia(M, W, L, H), M, (W / 2, L / 2, H / 2))
    >>> corner[0, 0], corner[0, 1]
    (M*(H**2 + L**2)/3, -L*M*W/4)
    """
    inertia_com = check_inertia(inertia_com, "inertia_com")
    mass = checks.positive_scalar("mass", mass)
    p = checks.vector3("offset", offset)
    shift = mass * ((p.T * p)[0, 0] * sp.eye(3) - p * p.T)
    return (inertia_com + shift).applyfunc(sp.simplify)


# --- principal axes and change of frame ----------------------------------------------------


def principal_moments(tensor: object) -> list:
    """Exact principal moments: the eigenvalues of the tensor, with multiplicity.

    Sorted ascending when they are numbers, else in SymPy's canonical order. A symbolic tensor
    whose characteristic polynomial has an irreducible cubic factor raises ``ValueError`` (its
    roots would be unwieldy): substitute numbers, or use :func:`principal_axes`.

    >>> principal_moments([[2, -1, 0], [-1, 2, 0], [0, 0, 3]])
    [1, 3, 3]
    """
    matrix = check_inertia(tensor, "tensor")
    if matrix.free_symbols and _has_cubic_factor(matrix):
        raise ValueError(
            "the principal moments of this symbolic tensor are roots of an irreducible cubic; "
            "substitute numbers, or use principal_axes"
        )
    moments = [sp.simplify(value) for value, count in matrix.eigenvals().items() for _ in range(count)]
    return _ascending(moments, lambda m: m)


def _has_cubic_factor(matrix):
    """True when the characteristic polynomial does not split into factors of degree <= 2."""
    lam = sp.Dummy("lambda")
    _, factors = sp.factor_list(sp.expand((matrix - lam * sp.eye(3)).det()), lam)
    return any(sp.degree(factor, lam) > 2 for factor, _ in factors)


def _ascending(items, moment):
    """Sort by principal moment: by value when all are numbers, else in SymPy's canonical order."""
    if all(moment(item).is_number for item in items):
        return sorted(items, key=lambda item: float(sp.re(moment(item))))
    return sorted(items, key=lambda item: sp.default_sort_key(moment(item)))


def exact_principal_axes(tensor: object) -> tuple:
    """Exact principal moments and axes, where SymPy can find them: ``tensor = Q diag Q^T``.

    The exact counterpart of :func:`principal_axes`. Equal moments share an eigenspace, in
    which SymPy's eigenvectors are made orthonormal (Gram-Schmidt); the last column is
    flipped if needed so that ``Q`` is a proper rotation.

    Returns
    -------
    moments : list of SymPy expressions, ascending when they are numbers
    axes : 3x3 SymPy Matrix ``Q``; column k is the unit principal axis of ``moments[k]``

    Raises ``ValueError`` when the characteristic polynomial has an irreducible cubic factor
    (as for a box about its corner) or SymPy cannot find three independent axes: use
    :func:`principal_axes` with numbers then.

    A cube of side 1 and mass 1 about its corner: the smallest moment is about the diagonal.

    >>> moments, axes = exact_principal_axes(box_inertia(1, 1, 1, 1, about="corner"))
    >>> moments
    [1/6, 11/12, 11/12]
    >>> axes[:, 0].T
    Matrix([[sqrt(3)/3, sqrt(3)/3, sqrt(3)/3]])
    """
    matrix = check_inertia(tensor, "tensor")
    if _has_cubic_factor(matrix):
        raise ValueError(
            "the principal moments are roots of an irreducible cubic, so exact axes would be "
            "unwieldy; use principal_axes with numbers instead"
        )
    moments, columns = [], []
    for value, count, vectors in _ascending(matrix.eigenvects(), lambda triple: triple[0]):
        if len(vectors) != count:
            raise ValueError(
                "SymPy found no complete set of principal axes for this tensor; use principal_axes with numbers instead"
            )
        moments += [sp.simplify(value)] * count
        columns += sp.GramSchmidt(vectors, orthonormal=True)
    axes = sp.Matrix.hstack(*columns).applyfunc(sp.simplify)
    det = sp.simplify(axes.det())
    if _vanishes(det + 1, 1):
        axes[:, 2] = -axes[:, 2]
    elif not _vanishes(det - 1, 1):
        raise ValueError(
            f"could not orient the principal axes as a rotation (det = {det}); use principal_axes with numbers instead"
        )
    return moments, axes


def principal_axes(tensor: object) -> tuple:
    """Numeric principal moments and axes: ``tensor = R diag(moments) R^T``.

    Parameters
    ----------
    tensor : 3x3 numeric tensor (substitute numbers for any symbols first)

    Returns
    -------
    moments : ndarray (3,), ascending
    axes : ndarray (3, 3), a proper rotation whose column k is the unit principal axis of
        ``moments[k]``, expressed in the tensor's frame; each column's largest component is
        made positive (the third column's sign then follows from ``det = +1``), so the result
        is reproducible.

    >>> moments, axes = principal_axes([[2, -1, 0], [-1, 2, 0], [0, 0, 3]])
    >>> moments
    array([1., 3., 3.])
    >>> np.allclose(axes[:, 0], [2**-0.5, 2**-0.5, 0])
    True
    """
    matrix = check_inertia(tensor, "tensor")
    if not _is_numeric(matrix):
        symbols = sorted(str(s) for s in matrix.free_symbols)
        raise ValueError(f"principal_axes needs a numeric tensor; substitute values for {', '.join(symbols)}")
    moments, axes = np.linalg.eigh(np.array(matrix.evalf(), dtype=float))
    for k in range(3):
        if axes[np.argmax(np.abs(axes[:, k])), k] < 0:
            axes[:, k] = -axes[:, k]
    if np.linalg.det(axes) < 0:
        axes[:, 2] = -axes[:, 2]
    return moments, axes


def rotate_inertia(tensor: object, rotation: object) -> sp.Matrix:
    """Re-express a tensor in rotated axes: ``B_I = R A_I R^T`` with ``R = B_R_A``.

    ``rotation`` maps coordinates in {A} to coordinates in {B} (its columns are A's axes
    written in B). Both frames share the point the tensor is taken about. Trace and
    principal moments are unchanged.

    >>> Rz = [[0, -1, 0], [1, 0, 0], [0, 0, 1]]
    >>> rotate_inertia([[1, 0, 0], [0, 2, 0], [0, 0, 3]], Rz)
    Matrix([
    [2, 0, 0],
    [0, 1, 0],
    [0, 0, 3]])
    """
    matrix = check_inertia(tensor, "tensor")
    rotation = check_rotation(rotation)
    return (rotation * matrix * rotation.T).applyfunc(sp.simplify)


# --- the pseudo-inertia matrix (used in section 3.3) --------------------------------------


def pseudo_inertia(mass: object, com: object, inertia: object, triangle: bool = True) -> sp.Matrix:
    """The 4x4 pseudo-inertia matrix ``J = integral of r r^T dm``, ``r = [x, y, z, 1]^T``.

    Built from the mass ``m``, the centre of mass ``c`` and the tensor ``C_I`` about the centre
    of mass, all in the body frame's axes:

        ``J = [[S + m c c^T, m c], [m c^T, m]]``,  ``S = tr(C_I)/2 E - C_I``,

    where ``S = integral of r' r'^T dm`` over positions ``r'`` relative to the centre of mass
    (its diagonal holds ``integral of x'**2 dm`` etc., its off-diagonal ``+I_xy``).

    Parameters
    ----------
    mass : positive scalar
    com : 3-vector, centre of mass in the body frame
    inertia : 3x3 tensor ABOUT THE CENTRE OF MASS, in the body frame's axes (the convention
        of (3.7); a point mass has the zero tensor)
    triangle : whether the tensor must obey the triangle inequality (:func:`check_inertia`)

    >>> m, a = sp.symbols("m a", positive=True)
    >>> pseudo_inertia(m, (a, 0, 0), sp.zeros(3))
    Matrix([
    [a**2*m, 0, 0, a*m],
    [     0, 0, 0,   0],
    [     0, 0, 0,   0],
    [   a*m, 0, 0,   m]])
    """
    mass = checks.positive_scalar("mass", mass)
    c = checks.vector3("com", com)
    inertia = check_inertia(inertia, triangle=triangle)
    spread = inertia.trace() / 2 * sp.eye(3) - inertia + mass * c * c.T
    top = spread.row_join(mass * c)
    return top.col_join((mass * c.T).row_join(sp.Matrix([[mass]]))).applyfunc(sp.simplify)


def inertia_from_pseudo(J: object) -> tuple:
    """Recover ``(mass, com, inertia_about_com)`` from a pseudo-inertia matrix.

    The inverse of :func:`pseudo_inertia`: ``m = J[3, 3]``, ``c = J[:3, 3] / m``,
    ``S = J[:3, :3] - m c c^T`` and ``C_I = tr(S) E - S``. ``J`` must be symmetric 4x4 with a
    positive mass, and the recovered tensor must pass :func:`check_inertia`.

    >>> m, a = sp.symbols("m a", positive=True)
    >>> inertia_from_pseudo(pseudo_inertia(m, (a, 0, 0), sp.eye(3)))
    (m, Matrix([
    [a],
    [0],
    [0]]), Matrix([
    [1, 0, 0],
    [0, 1, 0],
    [0, 0, 1]]))
    """
    J = _symmetric(checks.real_matrix("J", J, (4, 4)), "J")
    mass = J[3, 3]
    if mass.is_positive is False:
        raise ValueError(f"J[3, 3] is the mass and must be positive, got {mass}")
    com = (J[:3, 3] / mass).applyfunc(sp.simplify)
    spread = J[:3, :3] - mass * com * com.T
    inertia = (spread.trace() * sp.eye(3) - spread).applyfunc(sp.simplify)
    return mass, com, check_inertia(inertia, "inertia recovered from J")


@functools.lru_cache(maxsize=1)
def _box_tensor_function():
    """The box's tensor about a point, derived once by SymPy and compiled for numbers."""
    mass, width, length, height = sp.symbols("M W L H", positive=True)
    origin = sp.symbols("x_0 y_0 z_0", real=True)
    centre = sp.Matrix([width, length, height]) / 2
    # parallel_axis wants the centre of mass as seen from the new origin.
    about = parallel_axis(box_inertia(mass, width, length, height), mass, centre - sp.Matrix(origin))
    return sp.lambdify((mass, width, length, height, *origin), about, "numpy")


def box_tensor_about(
    width: float, length: float, height: float, origin: object = (0.0, 0.0, 0.0), mass: float = 1.0
) -> np.ndarray:
    """Numeric inertia tensor of the uniform box about ``origin``, axes parallel to its edges.

    The box fills ``0 <= x <= W, 0 <= y <= L, 0 <= z <= H`` (figure 3-4); ``origin`` is in
    those corner coordinates. The tensor is :func:`dynlib.inertia.box_inertia` moved by
    :func:`dynlib.inertia.parallel_axis`, derived symbolically once and then only evaluated,
    which keeps a slider responsive. Products of inertia enter with a minus sign (3.7).
    Units: m, kg, kg m^2.

    About the corner, ``I_xx = M (L**2 + H**2) / 3`` and the ``xy`` entry is ``-M W L / 4``
    (example 3-2):

    >>> tensor = box_tensor_about(0.3, 0.5, 0.2, mass=2.0)
    >>> print(round(tensor[0, 0], 6), round(tensor[0, 1], 6))
    0.193333 -0.075
    """
    sides = [checks.positive_number(n, v) for v, n in ((width, "width"), (length, "length"), (height, "height"))]
    origin = checks.vector("origin", origin, 3)
    return np.array(_box_tensor_function()(checks.positive_number("mass", mass), *sides, *origin), dtype=float)
