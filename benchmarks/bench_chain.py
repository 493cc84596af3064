"""Speed of dynlib's chain algorithms on the PUMA 560, with Pinocchio and sympy.physics.mechanics beside it.

    python benchmarks/bench_chain.py

Prints, from one run, the median of several repeats of each measurement (of at least 0.2 s of them):

1. building the closed-form D, h, c of the PUMA 560 for symbolic joint variables and compiling
   them to numeric functions (target: under 3 s), and the same job by SymPy's KanesMethod,
   run in a subprocess capped at 120 s;
2. batched inverse dynamics over 10,000 random states (target: at most 1 us per state; with the
   `fast` extra, at most 0.3 us), by the compiled closed form, the same closed form compiled by
   Numba (dynlib.fast), the vectorized Newton-Euler recursion and the trace form, against
   Pinocchio's rnea called once per state from Python;
3. a 1 s forward simulation from rest (dynlib.simulate's default tolerance; target: under
   150 ms; with the `fast` extra, within 2x of Pinocchio's aba), with the compiled equations,
   with dynlib.fast and with Pinocchio's aba as the model.

Every result is checked against Pinocchio (or the pure-Python reference) before its time is
printed; dynlib.fast's compile time (its first call) is printed apart from its steady state.
Without Numba its rows say so and the rest runs.
"""

import subprocess
import sys
import time

import numpy as np

from dynlib import codegen, fast, newton_euler, robots, simulate, trace_form
from dynlib.codegen import count_operations
from dynlib.crosscheck import pinocchio_model
from dynlib.generated import GeneratedModel

STATES = 10_000
REPEATS = 5
KANE_TIMEOUT = 120
FAST_ID = "dynlib closed form, Numba (fast extra), batched"

KANE_SCRIPT = r"""
import time
import numpy as np
import sympy as sp
from sympy.physics import mechanics as me
from dynlib import newton_euler, robots

start = time.perf_counter()
chain = robots.puma560()
n = chain.n
q, u = me.dynamicsymbols(f"q1:{n + 1}"), me.dynamicsymbols(f"u1:{n + 1}")
base = me.ReferenceFrame("F0")
origin = me.Point("O0")
origin.set_vel(base, 0)
frame, point, bodies, loads = base, origin, [], []
g = base.x * chain.gravity[0] + base.y * chain.gravity[1] + base.z * chain.gravity[2]
for i, link in enumerate(chain.links):
    theta, d, a, alpha = link.dh
    turned = frame.orientnew(f"Z{i + 1}", "Axis", (theta + q[i], frame.z))
    frame = turned.orientnew(f"F{i + 1}", "Axis", (alpha, turned.x))
    frame.set_ang_vel(base, frame.ang_vel_in(base).subs({qi.diff(): ui for qi, ui in zip(q, u)}))
    nxt = point.locatenew(f"O{i + 1}", d * turned.z + a * frame.x)
    nxt.v2pt_theory(point, base, frame)
    axes = (frame.x, frame.y, frame.z)
    com = nxt.locatenew(f"C{i + 1}", sum((float(c) * e for c, e in zip(link.com, axes)), 0 * frame.x))
    com.v2pt_theory(nxt, base, frame)
    I = link.inertia
    dyadic = me.inertia(frame, I[0, 0], I[1, 1], I[2, 2], I[0, 1], I[1, 2], I[2, 0])
    bodies.append(me.RigidBody(f"B{i + 1}", com, frame, float(link.mass), (dyadic, com)))
    loads.append((com, float(link.mass) * g))
    point = nxt
kane = me.KanesMethod(base, q_ind=q, u_ind=u, kd_eqs=[qi.diff() - ui for qi, ui in zip(q, u)])
kane.kanes_equations(bodies, loads)
built = time.perf_counter()
functions = sp.lambdify((q, u), [kane.mass_matrix, kane.forcing], cse=True)
compiled = time.perf_counter()
M, _ = functions(np.linspace(0.1, 0.6, n), np.zeros(n))
actuators = np.diag([float(l.actuator_inertia) for l in chain.links])
ours = newton_euler.mass_matrix(chain, np.linspace(0.1, 0.6, n)) - actuators
print(f"{built - start:.2f} {compiled - built:.2f} {np.max(np.abs(np.array(M, dtype=float) - ours)):.1e}")
"""


def median_time(function, repeats=REPEATS, at_least=0.2):
    """Median of ``repeats`` timings, or of more until ``at_least`` seconds have passed (at most 50).

    A run of a few milliseconds is easily cut by another process on a busy machine; more repeats
    keep its median at the unhindered time, as a long run's is.
    """
    times = []
    while len(times) < repeats or (sum(times) < at_least and len(times) < 50):
        start = time.perf_counter()
        function()
        times.append(time.perf_counter() - start)
    return float(np.median(times))


def closed_form_build():
    start = time.perf_counter()
    puma = robots.puma560()
    codegen.closed_form(puma)
    codegen.closed_form_torques(puma)
    built = time.perf_counter()
    codegen.compile_chain(puma)
    return puma, built - start, time.perf_counter() - built


def kane_build():
    try:
        run = subprocess.run([sys.executable, "-c", KANE_SCRIPT], capture_output=True, text=True, timeout=KANE_TIMEOUT)
    except subprocess.TimeoutExpired:
        return f"> {KANE_TIMEOUT} s (stopped)"
    if run.returncode != 0:
        return "failed: " + run.stderr.strip().splitlines()[-1]
    build, compile_, difference = run.stdout.split()
    return f"{build} s build + {compile_} s lambdify (M differs from ours by {difference}, actuators left out)"


def main():
    print("PUMA 560 (dynlib.robots.puma560), one run, medians of at least", REPEATS, "repeats (0.2 s of them)\n")
    puma, build, compile_ = closed_form_build()
    print("1. closed-form D, h, c for symbolic q (target < 3 s)")
    print(
        f"   dynlib   symbolic Newton-Euler, named subexpressions: {build:.2f} s build + "
        f"{compile_:.2f} s compile = {build + compile_:.2f} s"
    )
    print(f"   SymPy    KanesMethod: {kane_build()}")

    rng = np.random.default_rng(0)
    q, qd, qdd = rng.uniform(-np.pi, np.pi, size=(3, STATES, 6))
    model = pinocchio_model(puma)
    data = model.createData()
    import pinocchio as pin

    def pinocchio_loop():
        for k in range(STATES):
            pin.rnea(model, data, q[k], qd[k], qdd[k])

    expected = np.array([pin.rnea(model, data, q[k], qd[k], qdd[k]) for k in range(STATES)])
    # dynlib.fast, compiled on its first call (timed apart from the steady state below)
    fast_arm = fast.fast_chain(puma, cache=False) if fast.numba_available() else None
    methods = {
        "dynlib closed form, compiled, batched": (
            lambda: codegen.compile_chain(puma).inverse_dynamics(q, qd, qdd),
            STATES,
        ),
        FAST_ID: (
            fast_arm and (lambda: fast_arm.inverse_dynamics(q, qd, qdd)),
            STATES,
        ),
        "dynlib Newton-Euler, vectorized over states": (
            lambda: newton_euler.inverse_dynamics(puma, q, qd, qdd),
            STATES,
        ),
        "dynlib trace form (1,000 states)": (
            lambda: trace_form.inverse_dynamics(puma, q[:1000], qd[:1000], qdd[:1000]),
            1000,
        ),
        "Pinocchio rnea, one call per state": (pinocchio_loop, STATES),  # the reference itself
    }
    print(f"\n2. inverse dynamics, {STATES} states (target <= 1 us/state; fast extra <= 0.3 us/state)")
    if fast_arm is None:
        print("   (dynlib.fast: Numba, the `fast` extra, is not installed; its rows are left out)")
    else:
        print(f"   dynlib.fast compile, first call (cache off, both functions): {fast_arm.compile_seconds:.2f} s")
    per_state = {}
    for name, (function, count) in methods.items():
        if function is None:
            continue
        result = function()
        if result is None:
            checked = "(the reference)"
        else:
            error = np.max(np.abs(result - expected[:count])) / np.max(np.abs(expected))
            assert error < 1e-9, f"{name}: differs from Pinocchio's rnea by {error:.1e} (relative)"
            checked = f"(checked: {error:.0e} from Pinocchio)"
        per_state[name] = median_time(function, REPEATS if count == STATES else 3) / count
        print(f"   {name:<48} {per_state[name] * 1e6:8.2f} us/state  {checked}")

    times = np.linspace(0.0, 1.0, 101)
    start_pose = np.array([0.0, np.pi / 4, np.pi, 0.0, np.pi / 4, 0.0])  # the Toolbox's "qn"
    compiled = codegen.compile_chain(puma)

    class PinocchioArm(simulate.MatrixModel):
        n = 6

        def mass_matrix(self, q):
            return pin.crba(model, data, q)

        def bias(self, q, qd):
            return pin.nle(model, data, q, qd)

        def forward_dynamics(self, q, qd, tau):
            return pin.aba(model, data, q, qd, tau)

        def energy(self, q, qd):
            return compiled.energy(q, qd)

    class Counted(simulate.MatrixModel):
        """The model, counting the integrator's right-hand-side evaluations."""

        def __init__(self, arm):
            self.arm, self.n, self.calls = arm, arm.n, 0
            self.mass_matrix, self.bias, self.energy = arm.mass_matrix, arm.bias, arm.energy

        def forward_dynamics(self, q, qd, tau):
            self.calls += 1
            return self.arm.forward_dynamics(q, qd, tau)

    state = (start_pose, np.full(6, 0.3), np.zeros(6))
    reference = pin.aba(model, data, *state)
    assert np.allclose(compiled.forward_dynamics(*state), reference, rtol=1e-9, atol=1e-9), "closed form != aba"

    arms = {"dynlib compiled closed form": compiled, "dynlib.fast (Numba)": fast_arm, "Pinocchio aba": PinocchioArm()}
    arms = {name: arm for name, arm in arms.items() if arm is not None}
    paths = {
        name: simulate.forward_dynamics_trajectory(arm, start_pose, np.zeros(6), times) for name, arm in arms.items()
    }
    for name, path in paths.items():
        error = np.max(np.abs(path.q - paths["Pinocchio aba"].q))
        assert error < 1e-6, f"{name}: its simulation differs from Pinocchio's aba by {error:.1e} rad"

    print("\n3. forward simulation, 1 s from rest at qn, dynlib.simulate defaults (target < 150 ms;")
    print("   fast extra: within 2x of Pinocchio's aba); each checked against aba's trajectory first")
    print(f"   {'':<30} {'total':>9} {'RHS calls':>10} {'per RHS':>9} {'RHS share':>10}")
    results = {}
    for name, arm in arms.items():
        seconds = median_time(lambda arm=arm: simulate.forward_dynamics_trajectory(arm, start_pose, np.zeros(6), times))
        counted = Counted(arm)
        simulate.forward_dynamics_trajectory(counted, start_pose, np.zeros(6), times)
        rhs = arm.state_rate(lambda time, q, qd: state[2]) if isinstance(arm, GeneratedModel) else None
        if rhs is None:
            per_call = median_time(lambda arm=arm: [arm.forward_dynamics(*state) for _ in range(1000)]) / 1000
        else:  # what the integrator calls: the model's lean right-hand side
            per_call = median_time(lambda rhs=rhs: [rhs(np.concatenate(state[:2]), 0.0) for _ in range(1000)]) / 1000
        results[name] = (seconds, counted.calls, per_call)
        print(
            f"   {name:<30} {seconds * 1e3:7.1f} ms {counted.calls:10d} {per_call * 1e6:6.1f} us "
            f"{per_call * counted.calls / seconds:9.0%}"
        )
    if fast_arm is not None:
        theirs = results["Pinocchio aba"][0]
        print(f"   ratios to Pinocchio's aba: pure Python {results['dynlib compiled closed form'][0] / theirs:.1f}x,")
        print(f"   dynlib.fast {results['dynlib.fast (Numba)'][0] / theirs:.2f}x (target <= 2x);")
        ours_id, theirs_id = (per_state[name] * 1e6 for name in (FAST_ID, "Pinocchio rnea, one call per state"))
        print(f"   batched inverse dynamics, dynlib.fast {ours_id:.2f} us/state against Pinocchio's {theirs_id:.2f}.")
    (ours, calls, per_call), (theirs, _, their_call) = results["dynlib compiled closed form"], results["Pinocchio aba"]
    form = codegen.closed_form(puma)
    terms = [*form.mass_matrix, *form.velocity_terms, *form.gravity_terms]
    mults, adds = count_operations([expr for _, expr in form.steps] + terms)
    overhead = (theirs - calls * their_call) / calls * 1e6
    print(f"   ratio {ours / theirs:.1f}x. Floor: both integrate with the same LSODA calls ({calls}); the rest")
    print(f"   of a step (odeint's Python callback, state slicing, tau) costs {overhead:.1f} us per call either way.")
    print(f"   One closed-form RHS is {mults} multiplications and {adds} additions run as Python bytecode on floats")
    print(f"   ({per_call / (mults + adds) * 1e9:.0f} ns per operation), against compiled C++ for aba: in pure")
    print("   Python the closed form's per-call cost is the floor; the `fast` extra (Numba, LLVM in its wheels,")
    print("   no compiler at install time) compiles the same named subexpressions to machine code.")


if __name__ == "__main__":
    main()
