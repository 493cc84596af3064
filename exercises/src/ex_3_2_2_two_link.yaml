id: ex_3_2_2_two_link
title: "Exercises 3.2.2 · Lagrange's equations of the two-link arm · 二连杆机械手的拉格朗日方程"
params:
  angles_from: {choose: [the downward vertical, the horizontal]}
  m1_at: {choose: [end, middle]}
questions:
  - name: M_arm
    kind: matrix
    shape: [2, 2]
    points: 3
    units: kg m^2
    properties: [symmetric]
    symbols: {m1: positive, m2: positive, d1: positive, d2: positive, q1: angle, q2: angle}
    policy: {partial: entries}
  - name: G_arm
    kind: matrix
    shape: [2, 1]
    points: 2
    units: N m
    symbols: {m1: positive, m2: positive, d1: positive, d2: positive, g: positive, q1: angle, q2: angle}
    policy: {partial: entries}
    mistakes:
      - from: G_other_angles
        feedback: "sin and cos swapped: mind where your angle q1 is measured from (the downward vertical or the horizontal); the height of a mass is d cos(q1) below the joint in the one case, d sin(q1) above it in the other"
      - from: G_m1_at_end
        feedback: "your m1 sits at the middle of link 1, d1/2 from joint 1, not at its end"
  - name: inverse_dynamics
    kind: function
    points: 4
    shape: [2]
    units: N m
    args:
      - {name: q, shape: [2], min: -3.1, max: 3.1}
      - {name: qd, shape: [2], min: -2.0, max: 2.0}
      - {name: qdd, shape: [2], min: -5.0, max: 5.0}
    stub: |
      def inverse_dynamics(q, qd, qdd):
          """Joint torques (N m), shape (2,), for angles q, velocities qd, accelerations qdd."""
          raise NotImplementedError("write your function here")
    probes: 8
    policy: {partial: probes}
    tolerance: {rtol: 1.0e-6, atol: 1.0e-8}
