# Exercise spec: see dynlib/grading/spec.py for every field.
id: ex_3_1_inertia
title: "Exercises 3.1 · Moment of inertia of a rigid body · 刚体的转动惯量"
params:
  rod_at: {min: "1/20", max: "2/5", step: "1/100"}
  box_x: {choose: [positive, negative]}
  box_y: {choose: [positive, negative]}
  disc_axis:
    choose:
      - "the axis through its centre, perpendicular to the disc"
      - "the axis through a point of its rim, perpendicular to the disc"
      - "a diameter"
      - "a line in the disc's plane that touches its rim"
  M_disc: {min: 1, max: 9, step: "1/10"}
  R_disc: {min: "1/10", max: 1, step: "1/100"}
questions:
  - name: I_disc
    kind: expr
    points: 2
    units: kg m^2
    symbols: {M: positive, R: positive}
    mistakes:
      - expr: "M*R**2/4"
        feedback: "that is the moment about a diameter of the disc; the question's axis is perpendicular to the disc"
      - expr: "M*R**2/3"
        feedback: "check the area element: in polar coordinates dm = rho r dr dtheta, so the integrand is r**3"
  - name: I_rod
    kind: expr
    points: 1
    units: kg m^2
    symbols: {M: positive, L: positive, rod_at: positive}
    policy: {floats: deny}
    mistakes:
      - expr: "M*L**2/12"
        feedback: "that is the moment about the centre; the parallel-axis theorem (3.5) adds M d^2, with d the distance from the centre to your axis"
      - from: I_rod_from_end
        feedback: "d in the parallel-axis theorem is the distance from the centre of mass to your axis, L/2 minus your point's distance from the end, not that distance itself"
        points: 0.5
      - from: I_rod_far_end
        feedback: "d in the parallel-axis theorem is the distance from the centre of mass to your axis, not from the rod's far end"
        points: 0.5
  - name: I_box
    kind: matrix
    shape: [3, 3]
    points: 3
    units: kg m^2
    properties: [symmetric]
    symbols: {M: positive, W: positive, L: positive, H: positive}
    policy: {partial: entries}
    mistakes:
      - from: I_box_products
        feedback: "the moments are right, but the tensor holds -I_xy, -I_xz, -I_yz off the diagonal (3.7)"
        points: 1.5
      - from: I_box_first_octant
        feedback: "mind which side of the axes your box lies on: over -W <= x <= 0 the integral of x dm is -M W/2, so the products of inertia with x change sign"
        points: 1.5
  - name: I_box_centre
    kind: matrix
    shape: [3, 3]
    points: 2
    units: kg m^2
    properties: [symmetric]
    symbols: {M: positive, W: positive, L: positive, H: positive}
    policy: {partial: entries}
    mistakes:
      - from: I_box_away
        feedback: "you moved the tensor away from the centre instead of towards it: the corner tensor is the centre tensor PLUS the shift"
  - name: I_disc_value
    kind: expr
    points: 1
    units: kg m^2
    symbols: {M_disc: positive, R_disc: positive}
    tolerance: {rtol: 1.0e-3, atol: 1.0e-9}
    mistakes:
      - from: I_disc_value_centre
        feedback: "that is the moment about the disc's own axis through its centre; move it to your axis (parallel-axis theorem, and for an axis in the disc's plane, the perpendicular-axis theorem)"
