"""Honest answers to ``ex_3_1_inertia``, worked out by hand for the student's own data, as
cells written into a student notebook (which has ``mine``, the student's data, and the
symbols ``M, R, L, W, H``), never read from the key.

- The rod's axis is at ``rod_at * L`` from one end, so ``d = L/2 - rod_at*L`` from its centre
  and ``I = M L^2/12 + M d^2`` (3.5).
- The box fills ``0..W`` or ``-W..0`` in x (``sx = +1`` or ``-1``), likewise y (``sy``), and
  ``0..H`` in z: ``rho * integral of x y dv = sx*sy*M*W*L/4``, ``... x z ... = sx*M*W*H/4``,
  ``... y z ... = sy*M*L*H/4``; the diagonal, ``M(L^2 + H^2)/3`` and so on, does not change.
- About the centre the box's tensor is ``diag(M(L^2+H^2)/12, M(W^2+H^2)/12, M(W^2+L^2)/12)``
  whatever the sides.
- The disc: ``M R^2/2`` about its axis; ``+ M R^2`` through a rim point (parallel axes);
  ``M R^2/4`` about a diameter (perpendicular axes); ``+ M R^2`` for a tangent in its plane.
"""

SIGNS = "sx = 1 if mine['box_x'] == 'positive' else -1; sy = 1 if mine['box_y'] == 'positive' else -1; "
CORNER = (
    "sp.Matrix([[M*(L**2 + H**2)/3, -sx*sy*M*W*L/4, -sx*M*W*H/4], [-sx*sy*M*W*L/4, M*(W**2 + H**2)/3, -sy*M*L*H/4],"
    " [-sx*M*W*H/4, -sy*M*L*H/4, M*(W**2 + L**2)/3]])"
)
CENTRE = "sp.diag(M*(L**2 + H**2)/12, M*(W**2 + H**2)/12, M*(W**2 + L**2)/12)"
DISC_FACTOR = (
    "{'the axis through its centre, perpendicular to the disc': sp.Rational(1, 2),"
    " 'the axis through a point of its rim, perpendicular to the disc': sp.Rational(3, 2),"
    " 'a diameter': sp.Rational(1, 4), \"a line in the disc's plane that touches its rim\": sp.Rational(5, 4)}"
    "[mine['disc_axis']]"
)
ROD = "M * L**2 / 12 + M * (L / 2 - mine['rod_at'] * L) ** 2"
HONEST = {
    "I_disc": "I_disc = M * R**2 / 2",
    "I_rod": f"I_rod = {ROD}",
    "I_box": f"{SIGNS}I_box = {CORNER}",
    "I_box_centre": f"I_box_centre = {CENTRE}",
    "I_disc_value": f"I_disc_value = {DISC_FACTOR} * mine['M_disc'] * mine['R_disc'] ** 2",
}
