id: ex_3_3_trace_form
title: "Exercises 3.3 · Dynamic equations of a manipulator, trace form · 机械手动力学方程"
params:
  lies: {choose: [negative, positive]}
  joint: {choose: [revolute, prismatic]}
  d1: {min: "1/5", max: 2, step: "1/100"}
  d2: {min: "1/5", max: 2, step: "1/100"}
questions:
  - name: J_rod
    kind: matrix
    shape: [4, 4]
    points: 3
    units: kg m^2, kg m, kg
    properties: [symmetric]
    symbols: {m: positive, a: positive}
    policy: {partial: entries}
    mistakes:
      - from: J_rod_flipped
        feedback: "mind which side of the origin your rod lies on: the first moment, integral of x dm, is -m a/2 from -a to 0 and +m a/2 from 0 to a"
        points: 2
      - expr: "Matrix([[m*a**2/12, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, 0], [0, 0, 0, m]])"
        feedback: "that is the pseudo-inertia about the rod's centre; the frame is at the far end of the link"
        points: 1
  - name: dT1
    kind: matrix
    shape: [4, 4]
    points: 2
    symbols: {a: positive, q1: angle}
    policy: {partial: entries}
  - name: K_rod
    kind: expr
    points: 2
    units: J
    symbols: {m: positive, a: positive, q1: angle, qd1: real}
    mistakes:
      - from: K_rod_twice
        feedback: "that is twice the kinetic energy: keep the factor 1/2 in front of the trace"
  - name: D11
    kind: expr
    points: 2
    units: kg m^2
    symbols: {m1: positive, m2: positive, d1: positive, d2: positive, q1: angle, q2: angle}
    policy: {proof_required: true}
