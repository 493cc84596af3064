"""Bad input at every public door of dynlib's physics: one test, probing every public callable.

The physics modules are found by listing ``dynlib/`` (each module is either physics or named in
:data:`NOT_PHYSICS` with the reason), their public callables by introspection: module-level
functions, classes (their constructors) and the public methods of classes. So a new function is
probed without anyone remembering to: its arguments are recognised by name (:data:`ARGUMENTS`,
each with a good value and the kind of value it takes), and a name the table does not know fails
the test until it is added there or, with a reason, to :data:`NOT_PROBED`.

For each argument of a kind, the probe calls the callable with good values for all other
arguments and, for that one, NaN, an infinity, a negative number, zero, text, a complex number and
a value of the wrong shape (for arrays, put into one entry; text and shape replace the whole
value). What the kind refuses must raise ``ValueError`` or ``TypeError`` whose message names the
argument, never an exception from deep inside SymPy or NumPy, never a silent result; what it
accepts (a negative joint angle, a zero actuator inertia) must give a result without NaN.
"""

import dataclasses
import functools
import inspect
import math
import pkgutil
import re
from dataclasses import dataclass
from functools import cached_property
from importlib import import_module

import numpy as np
import pytest
import sympy as sp

import dynlib
from dynlib import codegen, description, fast, generated, lagrange, models, numeric_models, random_arms, robots

# The FastChain probed here compiled once per run, by whichever worker asks first (conftest).
pytestmark = pytest.mark.usefixtures("fast_cache")

# Modules that are not physics, and why they are left to their own tests.
NOT_PHYSICS = {
    "checks": "the checks themselves: every refusal below is one of them, and their doctests show each",
    "plots": "figures of results already computed; their argument checks are tested in tests/test_plots.py",
    "draw": "figures; their argument checks are tested in tests/test_draw.py",
    "animate": "animations of computed trajectories; tested in tests/test_animate.py",
    "animation_html": "the HTML and GIF encoding of an animation; tested in tests/test_animate.py",
    "notebook": "notebook display helpers (widgets, PNGs), no physics",
    "prose": "numbers glued into a chapter's prose (any value a cell computed); tested in tests/test_prose.py",
    "grading": "the grader, which judges students' answers (tests/test_grading_*.py)",
}

# Whole callables left out, and why.
NOT_PROBED = {
    "rnea.recursion": "the Newton-Euler kernel on checked Parameters, run on floats, arrays and SymPy alike; "
    "its callers (newton_euler, codegen) check the states first",
    **dict.fromkeys(
        ("formulas.joint_values", "formulas.dh_matrix", "formulas.potential_energy", "formulas.kinetic_energy"),
        "a formula on values its callers checked (Links, states), run on floats, arrays and SymPy alike "
        "(tests/test_formulas.py holds each to a derivation by hand)",
    ),
    "rnea.rnea": "the batched kernel behind newton_euler.inverse_dynamics, which checks its states",
    "kinematics.link_index": "the index check itself (its doctest shows the refusal)",
    "generated.GeneratedFunction": "made by GeneratedModel from SymPy expressions, not from user numbers",
    "generated.GeneratedModel": "its arguments are SymPy expressions made by numeric_model and compile_chain",
    "generated.GeneratedModel.state_rate": "the integrator's unchecked inner function (its docstring); "
    "forward_dynamics_trajectory checks the state and forces it is given",
    "fast.FastChain.state_rate": "the integrator's unchecked inner function (its docstring); "
    "forward_dynamics_trajectory checks the state and forces it is given",
    "generated.needed_steps": "bookkeeping of SymPy subexpressions",
    "codegen.Tape": "a record of SymPy subexpressions",
    "codegen.Tape.needed_by": "bookkeeping of SymPy subexpressions",
    "codegen.ClosedForm": "a result record, made by closed_form",
    "codegen.ClosedForm.explicit": "a result record's view, no arguments",
    "codegen.count_operations": "counts the operations of SymPy expressions",
    "codegen.solve_on_tape": "symbolic elimination on a Tape, for code generation",
    "lagrange.LagrangeResult": "a result record, made by lagrange_equations",
    "lagrange.LinearForm": "a result record, made by linear_form",
    "lagrange.ManipulatorForm": "a result record, made by manipulator_form",
    "numeric_models.NumericModel": "made by numeric_model, whose params are probed",
    "simulate.Trajectory": "a result record, made by forward_dynamics_trajectory",
    "rnea.Parameters": "a record made by SerialChain from checked Links",
    "description.SerialChain.remember": "a memo keyed by the algorithms' own keys",
    "description.SerialChain.subs": "substitutes a mapping into checked Links, which check the result",
}

LABELS = ("nan", "inf", "negative", "zero", "text", "complex", "shape")
BAD_SCALAR = {"nan": math.nan, "inf": math.inf, "negative": -1.5, "zero": 0.0, "text": "abc", "complex": 1 + 2j}


@dataclass(frozen=True)
class Kind:
    """What an argument takes: which probes it refuses (the others it must accept), and, for
    arrays, which entry the scalar probes go into."""

    refuses: frozenset
    entry: tuple | None = None  # None: a scalar

    def probe(self, good, label):
        if label == "text":
            return "abc"
        if self.entry is None:
            if label == "shape":
                return [good, good]
            value = BAD_SCALAR[label]
            return int(value) if isinstance(good, int) and label in ("negative", "zero") else value
        array = np.array(good, dtype=object)
        if label == "shape":
            return array[tuple(slice(0, s - 1) for s in array.shape)].tolist() if array.ndim > 1 else [*good, *good]
        array[self.entry] = BAD_SCALAR[label]
        return array.tolist() if isinstance(good, list) else tuple(array.tolist())


ALL = frozenset(LABELS)
POSITIVE = Kind(ALL)
NONNEGATIVE = Kind(ALL - {"zero"})
REAL = Kind(ALL - {"negative", "zero"})
INDEX = Kind(ALL)
STATE = Kind(ALL - {"negative", "zero"}, entry=(0,))
VECTOR3 = Kind(ALL - {"negative", "zero"}, entry=(0,))
TENSOR = Kind(ALL - {"zero"}, entry=(0, 0))  # a zero principal moment is allowed (a rod about its axis)
ROTATION = Kind(ALL, entry=(0, 0))
DH_ROW = Kind(ALL - {"negative", "zero"}, entry=(2,))  # the probes go into a, the link length
TIMES = Kind(ALL - {"negative", "zero"}, entry=(0,))  # an earlier first time is still increasing

N = 2  # the chain and the models below have two joints


# Built once: descriptions and models are immutable, and building the symbolic model takes seconds.
@functools.cache
def _chain():
    return random_arms.random_arm(N, seed=3)


@functools.cache
def _model():
    params = {"m1": 1.0, "m2": 0.5, "d1": 1.0, "d2": 0.8, "g": 9.81}
    return numeric_models.numeric_model(models.two_link_arm(), params)


# Arguments by name: (kind, good value). A callable whose argument takes another kind names
# the exception in OVERRIDES.
TENSOR_VALUE = ((0.1, 0, 0), (0, 0.2, 0), (0, 0, 0.2))
ARGUMENTS = {
    **dict.fromkeys(("mass", "length", "radius", "width", "height"), (POSITIVE, 1.5)),
    **dict.fromkeys(("duration", "rtol", "atol"), (POSITIVE, 0.5)),
    "g": (POSITIVE, 9.81),
    "l": (POSITIVE, 1.0),
    "moment_com": (NONNEGATIVE, 0.1),
    "actuator_inertia": (NONNEGATIVE, 0.1),
    **dict.fromkeys(("axis_at", "distance", "theta", "d", "a", "alpha", "theta1", "theta2"), (REAL, 0.25)),
    **dict.fromkeys(("d1", "d2"), (POSITIVE, 0.5)),
    **dict.fromkeys(("q", "qd", "qdd", "tau", "q0", "qd0", "q_start", "q_end"), (STATE, [0.3, -0.2])),
    **dict.fromkeys(("com", "offset", "gravity", "r", "origin"), (VECTOR3, (0.1, -0.2, 0.3))),
    **dict.fromkeys(("tensor", "inertia", "inertia_com"), (TENSOR, TENSOR_VALUE)),
    "rotation": (ROTATION, ((1, 0, 0), (0, 1, 0), (0, 0, 1))),
    "dh": (DH_ROW, (0.1, 0.2, 0.5, 0.3)),
    **dict.fromkeys(("i", "j", "k"), (INDEX, 1)),
    "t": (TIMES, [0.0, 0.05, 0.1, 0.15]),
    "amplitude": (POSITIVE, 0.5),
    "samples": (POSITIVE, 50),
}

# Arguments given good values but not probed, and why.
GIVEN = {
    "chain": (_chain, "a SerialChain, built from checked Links (its constructor is probed)"),
    "model": (_model, "a numeric model, made by numeric_model (params probed) or compile_chain"),
    "form": (lambda: lagrange.manipulator_form(models.simple_pendulum()), "made by manipulator_form"),
    "result": (models.simple_pendulum, "a LagrangeResult, made by lagrange_equations"),
    "links": (lambda: [description.Link(dh=(0, 0, 1, 0))] * N, "Links, each probed as Link"),
    "name": (lambda: None, "text for messages"),
    "triangle": (lambda: True, "a switch of the check"),
    "physical": (lambda: True, "a switch of the check"),
    "joint": (lambda: "revolute", "a choice; an unknown one is refused (tests/test_chain.py)"),
    "about": (lambda: "centre", "a choice; an unknown one is refused (tests/test_inertia.py)"),
    "method": (lambda: "rnea", "a choice; an unknown one is refused (tests/test_chain.py)"),
    "free_support": (lambda: False, "a switch between two models"),
    "n": (lambda: N, "a count of links for a test arm"),
    "seed": (lambda: 0, "a random seed"),
    "cache": (lambda: True, "a switch: keep Numba's machine code on disk"),
    "prismatic": (lambda: (), "the indices of sliding joints"),
    "damping": (lambda: None, "optional, refused when not finite (tests/test_simulate.py)"),
    "free": (lambda: (), "names of parameters, checked against the model's (tests/test_lagrange.py)"),
    "params": (lambda: {"m": 1.0, "l": 1.0, "g": 9.81}, "a mapping, each value a finite_number check"),
    "values": (lambda: {}, "a mapping of SymPy substitutions"),
    "names": (lambda: "x", "names of coordinates"),
    "expr": (lambda: sp.Integer(1), "a SymPy expression in the chain's symbols"),
    **{
        key: (lambda: None, "a SymPy expression of a derivation (symbols stand for any value)")
        for key in ("K", "P", "W", "forces", "dissipation", "x", "y", "integrand", "distance_squared")
    },
    **{
        key: (lambda: 1, "a SymPy expression of a derivation (symbols stand for any value)")
        for key in ("density", "jacobian")
    },
    "region": (lambda: [(sp.Symbol("x"), 0, 1)], "SymPy integration limits"),
    "position": (lambda: None, "SymPy expressions of the integration variables"),
    "components": (lambda: None, "a mapping of SymPy integrals, each a real_scalar check"),
    "J": (lambda: None, "a 4x4 pseudo-inertia; made by pseudo_inertia"),
    "p": (lambda: _chain().numeric_parameters[0], "Parameters, made by SerialChain"),
}

# Per callable: arguments whose kind or good value differ from ARGUMENTS and GIVEN.
x = sp.Symbol("x")
theta_t = lagrange.coordinates("theta")[0]
OVERRIDES = {
    "inertia.body_integral": {"integrand": (None, x**2)},
    "inertia.moment_of_inertia": {"distance_squared": (None, x**2)},
    "inertia.inertia_components": {"region": (None, [(x, 0, 1)]), "position": (None, (x, 0, 0))},
    "inertia.inertia_tensor": {"region": (None, [(x, 0, 1)]), "position": (None, (x, 0, 0))},
    "inertia.tensor_from_components": {"components": (None, dict(xx=1, yy=2, zz=2, xy=0, xz=0, yz=0))},
    "inertia.inertia_from_pseudo": {"J": (None, sp.diag(1, 1, 1, 2))},
    "inertia.check_inertia": {"name": (None, "tensor")},
    "inertia.check_rotation": {"name": (None, "rotation")},
    "trace_form.U": {"i": (INDEX, 2)},
    "trace_form.U2": {"i": (INDEX, 2)},
    "crosscheck.split_at_joint": {"i": (Kind(ALL - {"zero"}), 1)},  # zero-based, for Pinocchio's joints
    "lagrange.linear_form": {"result": (None, models.spring_mass_damper)},
    "lagrange.coordinates": {"names": (None, "x")},
    "lagrange.lagrange_equations": {
        "K": (None, theta_t.diff(lagrange.t) ** 2 / 2),
        "P": (None, sp.cos(theta_t)),
        "q": (None, [theta_t]),
        "W": (None, None),
        "forces": (None, None),
        "dissipation": (None, 0),
    },
    "models.point_kinetic_energy": {"x": (None, sp.sin(theta_t)), "y": (None, sp.cos(theta_t))},
    "models.pendulum_position": {"theta": (None, theta_t)},
    "models.two_link_positions": {"theta1": (None, theta_t), "theta2": (None, theta_t)},
    # released to either side, or at the bottom (the small-swing limit); one period per amplitude
    "models.pendulum_period": {"amplitude": (Kind(ALL - {"negative", "zero", "shape"}), 0.5)},
    "simulate.forward_dynamics_trajectory": {"t": (TIMES, [0.0, 0.05, 0.1])},
    "simulate.simulated_period": {
        "model": (
            None,
            lambda: numeric_models.numeric_model(models.simple_pendulum(), {"m": 1.0, "l": 1.0, "g": 9.81}),
        ),
        "amplitude": (Kind(ALL - {"negative"}), 0.5),
        "duration": (POSITIVE, 3.0),
        "samples": (POSITIVE, 300),
    },
    # any sample times: before the start and after the end the arm rests
    "trajectories.joint_move": {"t": (Kind(ALL - {"negative", "zero", "shape"}, entry=(0,)), [0.0, 0.5, 1.0])},
    "tables.parameter_table": {"chain": (None, robots.two_link_chain)},
}

INSTANCES = {
    "description.Link": lambda: description.Link(dh=(0, 0, 1, 0)),
    "generated.GeneratedModel": _model,
    "generated.MatrixModel": functools.cache(lambda: _TwoSprings()),
    "numeric_models.NumericModel": _model,
    "codegen.CompiledChain": functools.cache(lambda: codegen.compile_chain(random_arms.random_arm(N, seed=3))),
    # Numba compiles it once per run (seconds), in the session's cache (fixture session_cache).
    "fast.FastChain": functools.cache(lambda: fast.fast_chain(random_arms.random_arm(N, seed=3))),
}


class _TwoSprings(generated.MatrixModel):
    """A model written by hand: two unit masses on springs of stiffness 2 and 3."""

    n = N

    def mass_matrix(self, q):
        return np.eye(N)

    def bias(self, q, qd):
        return np.array([2.0, 3.0]) * q

    def energy(self, q, qd):
        return 0.5 * (qd @ qd + np.array([2.0, 3.0]) @ q**2)


def _modules():
    return {m.name for m in pkgutil.iter_modules(dynlib.__path__)}


def _physics_modules():
    """Every module of dynlib not named in NOT_PHYSICS: a new module is physics until said otherwise."""
    return sorted(_modules() - set(NOT_PHYSICS))


def _public_callables():
    """``{"module.name": callable or (class, method name)}`` of every public callable of the physics."""
    found = {}
    for module_name in _physics_modules():
        module = import_module(f"dynlib.{module_name}")
        for name, value in vars(module).items():
            if name.startswith("_") or getattr(value, "__module__", None) != module.__name__:
                continue
            key = f"{module_name}.{name}"
            if inspect.isfunction(value):
                found[key] = value
            elif inspect.isclass(value) and not getattr(value, "_is_protocol", False):
                # A Protocol only declares what models offer; its implementations are probed.
                found[key] = value
                for attribute, member in vars(value).items():
                    if attribute.startswith("_"):
                        continue
                    if isinstance(member, (property, cached_property)):
                        continue
                    if inspect.isfunction(member) or isinstance(member, classmethod):
                        found[f"{key}.{attribute}"] = (value, attribute)
    return found


CALLABLES = _public_callables()


def _parameters(target):
    signature = inspect.signature(target)
    return [p for p in signature.parameters.values() if p.kind not in (p.VAR_POSITIONAL, p.VAR_KEYWORD)]


def _resolve(key):
    """The bound callable for ``key``, with an instance for a method."""
    target = CALLABLES[key]
    if not isinstance(target, tuple):
        return target
    cls, attribute = target
    if isinstance(vars(cls)[attribute], classmethod):
        return getattr(cls, attribute)
    owner = f"{key.rsplit('.', 2)[0]}.{cls.__name__}"
    if owner not in INSTANCES:
        pytest.fail(f"{key}: give test_bad_input.INSTANCES an instance of {cls.__name__} to probe its methods")
    return getattr(INSTANCES[owner](), attribute)


def _has_nan(value):
    if isinstance(value, np.ndarray):
        return value.dtype.kind in "fc" and bool(np.isnan(value).any())
    if isinstance(value, sp.MatrixBase):
        return any(_has_nan(entry) for entry in value)
    if isinstance(value, sp.Basic):
        return value.has(sp.nan)
    if isinstance(value, float):
        return math.isnan(value)
    if isinstance(value, (tuple, list)):
        return any(_has_nan(item) for item in value)
    if isinstance(value, dict):
        return any(_has_nan(item) for item in value.values())
    if dataclasses.is_dataclass(value) and not isinstance(value, type):
        return any(_has_nan(getattr(value, f.name)) for f in dataclasses.fields(value))
    return False


def _unbound_parameters(key):
    """The parameters of ``key``'s callable that a caller gives (no ``self``), without an instance."""
    target = CALLABLES[key]
    if isinstance(target, tuple):
        cls, attribute = target
        member = vars(cls)[attribute]
        if isinstance(member, classmethod):
            return _parameters(getattr(cls, attribute))
        return _parameters(member)[1:]
    return _parameters(target)


def _kinds(key):
    """``{argument: Kind, or None when it is given but not probed}`` for one callable, and the
    arguments the tables do not know."""
    kinds, unknown = {}, []
    overrides = OVERRIDES.get(key, {})
    for parameter in _unbound_parameters(key):
        name = parameter.name
        if name in overrides:
            kinds[name] = overrides[name][0]
        elif name in ARGUMENTS:
            kinds[name] = ARGUMENTS[name][0]
        elif name in GIVEN:
            if parameter.default is parameter.empty:
                kinds[name] = None
            # else: an optional argument that is not probed keeps its default
        else:
            unknown.append(name)
    return kinds, unknown


def _good(key, kinds):
    """Good keyword arguments for one callable (see :func:`_kinds`)."""
    good, overrides = {}, OVERRIDES.get(key, {})
    for name in kinds:
        if name in overrides:
            value = overrides[name][1]
            good[name] = value() if callable(value) and not isinstance(value, (sp.Basic, type)) else value
        elif name in ARGUMENTS:
            good[name] = ARGUMENTS[name][1]
        else:
            good[name] = GIVEN[name][0]()
    return good


PROBED = sorted(
    key for key in CALLABLES if key not in NOT_PROBED and any(kind is not None for kind in _kinds(key)[0].values())
)


def test_the_probe_knows_every_argument_of_the_physics():
    """Every public callable is probed or left out with a reason, and every argument is known;
    the tables name only what exists (so they cannot rot)."""
    problems = []
    for key in sorted(set(CALLABLES) - set(NOT_PROBED)):
        _, unknown = _kinds(key)
        if unknown:
            problems.append(
                f"{key}: test_bad_input does not know the argument(s) {unknown}: add them to ARGUMENTS "
                "(a kind and a good value) or to GIVEN (a good value and why it is not probed)"
            )
    for table, keys in (("NOT_PROBED", NOT_PROBED), ("OVERRIDES", OVERRIDES), ("INSTANCES", INSTANCES)):
        problems += [
            f"{table} names {key}, which is not a public callable of the physics"
            for key in keys
            if key not in CALLABLES
        ]
    for key, overrides in OVERRIDES.items():
        names = {p.name for p in _unbound_parameters(key)} if key in CALLABLES else set()
        problems += [f"OVERRIDES[{key!r}] names {name!r}, not an argument" for name in overrides if name not in names]
    problems += [f"NOT_PHYSICS names {name}, not a module of dynlib" for name in NOT_PHYSICS if name not in _modules()]
    assert not problems, "\n".join(problems)
    # The introspection finds the doors of the examples (a link's mass and DH length, the moments).
    assert {
        "description.Link",
        "inertia.rod_moment",
        "inertia.disc_moment",
        "simulate.forward_dynamics_trajectory",
    } <= set(PROBED)


def _names(message, name):
    return re.search(rf"(?<![\w.]){re.escape(name)}(?!\w)", message) is not None


@pytest.mark.parametrize("key", PROBED)
def test_every_public_callable_refuses_bad_numbers_naming_the_argument(key):
    target = _resolve(key)
    kinds, _ = _kinds(key)
    good = _good(key, kinds)
    kinds = {name: kind for name, kind in kinds.items() if kind is not None}
    baseline = target(**good)
    assert not _has_nan(baseline), f"{key} gives NaN for good arguments {good}"
    problems = []
    for name, kind in kinds.items():
        messages = {}
        for label in LABELS:
            value = kind.probe(good[name], label)
            call = f"{key}({name}={value!r})"
            try:
                result = target(**{**good, name: value})
            except (ValueError, TypeError) as error:
                messages[label] = str(error)
                if label not in kind.refuses:
                    problems.append(f"{call} refused a valid value: {error}")
                elif not _names(str(error), name):
                    problems.append(f"{call}: the message does not name {name!r}: {error}")
                elif error.__traceback__ is not None and _raised_outside_dynlib(error):
                    problems.append(f"{call}: raised from inside {_origin(error)}: {error}")
            except Exception as error:  # noqa: BLE001 - any other exception is the finding
                problems.append(f"{call} raised {type(error).__name__} from {_origin(error)}: {error}")
            else:
                if label in kind.refuses:
                    problems.append(f"{call} was accepted (gave {_short(result)})")
                elif _has_nan(result):
                    problems.append(f"{call} gave NaN: {_short(result)}")
        nan, inf = (_without_the_value(messages.get(label, "")) for label in ("nan", "inf"))
        if nan != inf:
            problems.append(f"{key}({name}=...): NaN and inf are refused in different words: {nan!r} and {inf!r}")
    assert not problems, "\n".join(problems)


def _without_the_value(message):
    """The message with the bad value itself (nan, inf, oo, in any spelling) blanked out."""
    return re.sub(r"(?<![\w.])(nan|inf|oo|NaN|Infinity)(?!\w)", "<value>", message)


def _origin(error):
    frames = [code.co_filename for code in _frames(error)]
    return frames[-1] if frames else "?"


def _frames(error):
    tb = error.__traceback__
    while tb is not None:
        yield tb.tb_frame.f_code
        tb = tb.tb_next


def _raised_outside_dynlib(error):
    """True when the innermost frame is not dynlib's: a check would raise in dynlib itself."""
    codes = list(_frames(error))
    return bool(codes) and "/dynlib/" not in codes[-1].co_filename.replace("\\", "/")


def _short(value):
    text = repr(value)
    return text if len(text) < 120 else text[:117] + "..."
