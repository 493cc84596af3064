id: ex_3_2_1_spring_mass
title: "Exercises 3.2.1 · Kinetic and potential energy of a rigid body · 刚体的动能与位能"
params:
  x_axis: {choose: [down, up]}
  k: {min: 20, max: 400, step: 1}
  c: {min: "1/2", max: 20, step: "1/10"}
questions:
  - name: K
    kind: expr
    points: 1
    units: J
    symbols: {M0: positive, M1: positive, x0: function, x1: function, t: real}
    mistakes:
      - expr: "M1*Derivative(x1(t), t)**2 + M0*Derivative(x0(t), t)**2"
        feedback: "kinetic energy is one half of m v^2"
  - name: P
    kind: expr
    points: 1
    units: J
    symbols: {M0: positive, M1: positive, k: positive, g: positive, x0: function, x1: function, t: real}
    mistakes:
      - from: P_wrong_gravity
        feedback: "gravity's potential energy decreases in the direction gravity pulls: -M g x if your x points down, +M g x if it points up"
  - name: eom_fixed
    kind: equation
    points: 2
    symbols: {M1: positive, k: positive, c: positive, g: positive, F: real, x1: function, t: real}
  - name: eom_free
    kind: equation
    shape: [2, 1]
    points: 3
    symbols: {M0: positive, M1: positive, k: positive, c: positive, g: positive, F: real, x0: function, x1: function, t: real}
    policy: {partial: rows}
    mistakes:
      - from: eom_free_chapter
        feedback: "this is the pair of equations as the chapter prints it; the damping term of the second has the wrong sign (the dissipation function gives -c(x1' - x0') for x0)"
        points: 1.5
