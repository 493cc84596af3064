# Table of contents of the student book (see exercises/ for the instructor build).
format: jb-book
root: book/preface
parts:
  - caption: Front matter
    chapters:
      - file: book/notation
      - file: book/run_yourself
  - caption: 3.1 Moment of inertia of a rigid body · 刚体的转动惯量
    chapters:
      - file: chapters/3_1_1_moment_of_inertia
      - file: chapters/3_1_2_inertia_tensor
  - caption: 3.2 Rigid-body dynamics · 刚体动力学
    chapters:
      - file: chapters/3_2_1_energy_spring_mass
      - file: chapters/3_2_2_pendulum
      - file: chapters/3_2_2_two_link_arm
      - file: chapters/3_2_3_two_link_simulation
  - caption: 3.3 Dynamic equations of a manipulator · 机械手动力学方程
    chapters:
      - file: chapters/3_3_1_trace_form
      - file: chapters/3_3_2_real_arms
      - file: chapters/3_3_3_cost_of_methods
  - caption: Exercises · 练习
    chapters:
      - file: exercises/ex_3_1_inertia
      - file: exercises/ex_3_2_1_spring_mass
      - file: exercises/ex_3_2_2_pendulum
      - file: exercises/ex_3_2_2_two_link
      - file: exercises/ex_3_3_trace_form
      - file: exercises/GRADING
  - caption: Back matter
    chapters:
      - file: book/errata
      - file: book/references
