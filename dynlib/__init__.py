"""dynlib: the code behind "Robot Dynamics, executable".

One module per job; import the one you need, e.g. ``from dynlib import inertia``.

- ``dynlib.inertia``      section 3.1: moments of inertia, inertia tensors, pseudo-inertia
- ``dynlib.lagrange``     section 3.2: Lagrange's equations and the manipulator form, symbolically
- ``dynlib.numeric_models`` section 3.2: those equations with numbers bound, for simulation
- ``dynlib.models``       section 3.2: the spring-mass-damper, the pendulum, the two-link arm
- ``dynlib.generated``    the numeric-model protocol and the one class of compiled models
- ``dynlib.simulate``     forward and inverse dynamics, numerically, for any model
- ``dynlib.description``  section 3.3: ``Link`` and ``SerialChain``, the frozen description of a chain
- ``dynlib.formulas``     each chain formula once (DH matrix, joint variable, potential energy)
- ``dynlib.kinematics``   the 4x4 transforms of a chain, below every algorithm
- ``dynlib.trace_form``   the chapter's five steps and trace terms (one-based indices)
- ``dynlib.newton_euler`` the chain-level Newton-Euler algorithms (mass matrix, bias, gravity)
- ``dynlib.rnea``         recursive Newton-Euler, for NumPy batches of states and for SymPy
- ``dynlib.codegen``      closed forms, compiled chains, operation counts
- ``dynlib.crosscheck``   the same chain in Pinocchio
- ``dynlib.robots``       published arms (PUMA 560, Stanford arm, ...) with cited parameters
- ``dynlib.random_arms``  seeded random arms for tests and timings
- ``dynlib.tables``       a chain's parameters as a Markdown table
- ``dynlib.trajectories`` joint motions (a rest-to-rest move)
- ``dynlib.checks``       argument checks, one message style
- ``dynlib.draw``         figures: bodies, Fig 3-5, chains from DH tables; the box explorer
- ``dynlib.animate``      drawing and animating planar arms and pendulums
- ``dynlib.animation_html`` an animation as self-contained HTML (GIF and player)
- ``dynlib.plots``        torque splits, phase portraits, energy plots
- ``dynlib.notebook``     the set-up, display and live-widget helpers every notebook uses
- ``dynlib.grading``      the exercise grader (command ``dynlib-grade``)
"""

__version__ = "0.1.0"
