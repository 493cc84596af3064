id: ex_3_2_2_pendulum
title: "Exercises 3.2.2 · Lagrange's equation of the simple pendulum · 单摆拉格朗日方程"
params:
  motion: {choose: ["0.5 sin(2t)", "0.3 sin(3t)", "0.4 cos(2t)"]}
  l_mine: {min: "1/5", max: 2, step: "1/100"}
questions:
  - name: L_pend
    kind: expr
    points: 1
    units: J
    symbols: {m: positive, l: positive, g: positive, theta: function, t: real}
    mistakes:
      - expr: "m*l**2*Derivative(theta(t), t)**2/2 - m*g*l*cos(theta(t))"
        feedback: "that is K + P; the Lagrangian is K - P, and P = -m g l cos(theta) with the pivot as zero"
  - name: eom_pend
    kind: equation
    points: 2
    symbols: {m: positive, l: positive, g: positive, tau: real, theta: function, t: real}
    mistakes:
      - expr: "Eq(tau, m*l**2*Derivative(theta(t), (t, 2)) - m*g*l*sin(theta(t)))"
        feedback: "the gravity term has the wrong sign: gravity pulls the mass back towards theta = 0"
  - name: tau_traj
    kind: array
    shape: [31]
    points: 2
    units: N m
    policy: {partial: entries}
    tolerance: {rtol: 1.0e-6, atol: 1.0e-9}
  - name: T_small
    kind: expr
    points: 1
    units: s
    symbols: {l_mine: positive}
    tolerance: {rtol: 1.0e-3, atol: 1.0e-9}
