"""Question specs: what each exercise asks for, and which of it a student may see.

An exercise's spec is a YAML file beside its source notebook (``exercises/src/``).
Each question names the notebook variable that holds the answer and its kind:

- ``expr``     a scalar SymPy expression (a moment of inertia)
- ``matrix``   a SymPy matrix of a given ``shape`` (an inertia tensor, M(q))
- ``equation`` an equation of motion, or a column of them; compared up to a non-zero factor
- ``array``    numbers (torques along a trajectory), compared with a tolerance
- ``function`` a Python function the grader calls on inputs the student never sees

A spec is checked against a schema (:func:`load_spec`): every field's type and value, and
no field the schema does not know, so a mistyped name is an error that names the field and
the question, never a setting silently ignored. The checked spec is an :class:`Exercise` of
:class:`Question` values; its dict form (:meth:`Exercise.to_dict`, what :func:`parse_spec`
returns) is what keys store, with every default filled in.

Fields of an exercise: ``id``, ``title``, ``params`` (per-student data, :func:`student_values`:
name -> ``{min, max, step}``, a number, or ``{choose: [a, b, ...]}``, a choice that changes the
work; :mod:`dynlib.grading.variants`), ``questions``. Fields of a question: ``name``, ``kind``,
``points`` (default 1), ``symbols`` (name -> domain, :mod:`dynlib.grading.domain`), ``shape``,
``properties`` (``[symmetric]``), ``policy`` (:data:`DEFAULT_POLICY`), ``tolerance``
(``rtol``, ``atol``), ``mistakes`` (``expr`` or ``from``, ``feedback``, ``points``), ``units``,
``prompt``, ``stub``; for a function, ``args`` (``name``, ``shape``, ``min``, ``max``),
``probes`` and ``pool``.

The *public* part of a spec (kinds, shapes, symbol names, properties, policy) is stored in
the package (:func:`public_path`) for the in-notebook ``check``; references and authored
mistakes go only into the key.

>>> spec = parse_spec({"id": "ex", "questions": [{"name": "I_disc", "kind": "expr",
...     "points": 2, "symbols": {"M": "positive", "R": "positive"}}]})
>>> spec["questions"][0]["policy"]["floats"]
'allow'
>>> load_spec(spec).questions[0].symbols["M"].is_constant
True
>>> parse_spec({"id": "ex", "questions": [{"name": "I", "kind": "expr", "tolerence": {"rtol": 1e-3}}]})
Traceback (most recent call last):
...
ValueError: spec ex: question 'I': unknown field 'tolerence' (did you mean 'tolerance'?)
>>> student_params({"M": {"min": 1, "max": 2, "step": "1/10"}}, "ex", "alice")
{'M': 13/10}
>>> student_values({"M": {"min": 1, "max": 2, "step": "1/10"}, "axis": {"choose": ["x", "y", "z"]}}, "ex", "alice")
{'M': 13/10, 'axis': 'y'}
>>> parse_spec({"id": "ex", "params": {"axis": {"choose": []}}, "questions": [{"name": "I", "kind": "expr"}]})
Traceback (most recent call last):
...
ValueError: spec ex: params.axis: 'choose' must be a non-empty list of distinct words, got []
"""

import difflib
import hashlib
import os
import re
from collections.abc import Mapping
from dataclasses import dataclass, field
from fractions import Fraction
from typing import Any

from .domain import NAMED, Domain

KINDS = ("expr", "matrix", "equation", "array", "function")
SYMBOLIC = ("expr", "matrix", "equation")  # kinds with a symbolic stage
PROPERTIES = ("symmetric",)
DEFAULT_POLICY = {
    "floats": "allow",  # "deny": an answer with floating-point numbers scores 0
    "unevaluated": "allow",  # "deny": an unevaluated Integral/Derivative scores 0
    "proof_required": False,  # True: full marks only when confirmed symbolically
    "counterexample": True,  # feedback may show a sample point and the student's value there
    "partial": "none",  # "entries" / "rows" / "probes": credit per part
}
POLICY_CHOICES = {
    "floats": ("allow", "deny"),
    "unevaluated": ("allow", "deny"),
    "proof_required": (False, True),
    "counterexample": (False, True),
    "partial": ("none", "entries", "rows", "probes"),
}
DEFAULT_TOLERANCE = {"rtol": 1e-7, "atol": 1e-10}
PUBLIC_KEYS = ("name", "kind", "points", "shape", "symbols", "properties", "policy", "args", "units", "prompt")
EXERCISE_FIELDS = ("id", "title", "params", "questions")
QUESTION_FIELDS = (
    "name",
    "kind",
    "points",
    "symbols",
    "shape",
    "properties",
    "policy",
    "tolerance",
    "mistakes",
    "units",
    "prompt",
    "stub",
    "args",
    "probes",
    "pool",
)
MISTAKE_FIELDS = ("expr", "from", "feedback", "points")
ARG_FIELDS = ("name", "shape", "min", "max")
PARAM_FIELDS = ("min", "max", "step")
CHOICE_FIELDS = ("choose",)


class _Where:
    """Where in a spec a field is, for an error message: ``spec ex: question 'I': policy.partial``."""

    def __init__(self, text: str):
        self.text = text

    def fail(self, message: str):
        raise ValueError(f"{self.text}: {message}")

    def fields(self, raw: Any, known: tuple[str, ...], what: str) -> Mapping:
        if not isinstance(raw, Mapping):
            self.fail(f"{what} must be a mapping of fields, got {type(raw).__name__}")
        for name in raw:
            if name not in known:
                close = difflib.get_close_matches(str(name), known, n=1)
                hint = f" (did you mean {close[0]!r}?)" if close else f" (known: {', '.join(known)})"
                inside = "" if what in ("a question", "the spec") else f" in {what}"
                self.fail(f"unknown field {name!r}{inside}{hint}")
        return raw


def _number(value: Any) -> bool:
    return isinstance(value, int | float) and not isinstance(value, bool)


def _shape(where: _Where, key: str, raw: Any, sizes: tuple[int, ...]) -> tuple[int, ...]:
    if not (
        isinstance(raw, list)
        and len(raw) in sizes
        and all(isinstance(n, int) and not isinstance(n, bool) and n > 0 for n in raw)
    ):
        counts = " or ".join(str(n) for n in sizes)
        where.fail(f"'{key}' must be a list of {counts} positive whole numbers, got {raw!r}")
    return tuple(raw)


@dataclass(frozen=True)
class Policy:
    """How strict a question is (the meaning of each field: :data:`DEFAULT_POLICY`)."""

    floats: str = "allow"
    unevaluated: str = "allow"
    proof_required: bool = False
    counterexample: bool = True
    partial: str = "none"


@dataclass(frozen=True)
class Tolerance:
    rtol: float = 1e-7
    atol: float = 1e-10


@dataclass(frozen=True)
class Mistake:
    """An authored wrong answer: written as ``expr`` (instructor's SymPy text) or taken ``from``
    another answer of the solution notebook; ``points`` it earns (None: not given, 0)."""

    feedback: str
    expr: str | None = None
    source: str | None = None  # the spec's field "from"
    points: float | None = None

    def to_dict(self) -> dict:
        out = {"expr": self.expr, "from": self.source, "feedback": self.feedback, "points": self.points}
        return {k: v for k, v in out.items() if v is not None}


@dataclass(frozen=True)
class Arg:
    """An argument of a function question: a vector of ``shape`` drawn in [min, max] (default [-1, 1])."""

    name: str
    shape: tuple[int, ...]
    min: float | None = None
    max: float | None = None

    @classmethod
    def of(cls, raw: Mapping) -> "Arg":
        """The argument a spec's ``args`` entry describes (checked against the schema)."""
        return _arg(_Where("argument"), 0, raw)

    @property
    def low(self) -> float:
        return -1 if self.min is None else self.min

    @property
    def high(self) -> float:
        return 1 if self.max is None else self.max

    def to_dict(self) -> dict:
        out = {"name": self.name, "shape": list(self.shape), "min": self.min, "max": self.max}
        return {k: v for k, v in out.items() if v is not None}


@dataclass(frozen=True)
class Param:
    """A per-student parameter: ``min + k*step`` up to ``max``, each as the spec writes it."""

    min: int | float | str
    max: int | float | str
    step: int | float | str

    def fractions(self) -> tuple[Fraction, Fraction, Fraction]:
        return tuple(Fraction(str(x)) for x in (self.min, self.max, self.step))

    def to_dict(self) -> dict:
        return {"min": self.min, "max": self.max, "step": self.step}


@dataclass(frozen=True)
class Choice:
    """A per-student choice that changes the work (which axis, which body): one of ``choose``."""

    choose: tuple[str, ...]

    def to_dict(self) -> dict:
        return {"choose": list(self.choose)}


@dataclass(frozen=True)
class Question:
    name: str
    kind: str
    points: float = 1
    symbols: Mapping[str, Domain] = field(default_factory=dict)
    shape: tuple[int, ...] | None = None
    properties: tuple[str, ...] = ()
    policy: Policy = Policy()
    tolerance: Tolerance = Tolerance()
    mistakes: tuple[Mistake, ...] = ()
    units: str | None = None
    prompt: str | None = None
    stub: str | None = None
    args: tuple[Arg, ...] | None = None
    probes: int | None = None
    pool: int | None = None

    @classmethod
    def from_dict(cls, raw: Any, exercise_id: str = "?") -> "Question":
        """Check one question of a spec against the schema; ValueError naming the field."""
        name = raw.get("name") if isinstance(raw, Mapping) else None
        where = _Where(f"spec {exercise_id}: question {name!r}")
        where.fields(raw, QUESTION_FIELDS, "a question")
        if not isinstance(name, str) or not name.isidentifier():
            where.fail("'name' must be a Python variable name")
        kind = raw.get("kind")
        if kind not in KINDS:
            where.fail(f"'kind' must be one of {', '.join(KINDS)}")
        points = raw.get("points", 1)
        if not _number(points) or points <= 0:
            where.fail("'points' must be a positive number")
        symbols = raw.get("symbols", {})
        if not isinstance(symbols, Mapping):
            where.fail(f"'symbols' must map names to domains, got {type(symbols).__name__}")
        domains = {}
        for symbol, dom in symbols.items():
            try:
                domains[symbol] = Domain.of(dom)
            except ValueError:
                where.fail(f"symbol {symbol!r}: domain must be one of {', '.join(sorted(NAMED))} or [lo, hi]")
        shape = None
        if "shape" in raw:
            shape = _shape(where, "shape", raw["shape"], (2,) if kind == "matrix" else (1, 2, 3, 4))
        properties = raw.get("properties", [])
        if not isinstance(properties, list) or any(p not in PROPERTIES for p in properties):
            where.fail(f"'properties' must be a list of {', '.join(PROPERTIES)}, got {properties!r}")
        policy_raw = where.fields(raw.get("policy", {}), tuple(DEFAULT_POLICY), "policy")
        for key, value in policy_raw.items():
            if value not in POLICY_CHOICES[key] or type(value) is not type(POLICY_CHOICES[key][0]):
                choices = ", ".join(str(c).lower() if isinstance(c, bool) else c for c in POLICY_CHOICES[key])
                where.fail(f"policy.{key} must be one of {choices}, got {value!r}")
        tolerance_raw = where.fields(raw.get("tolerance", {}), tuple(DEFAULT_TOLERANCE), "tolerance")
        for key, value in tolerance_raw.items():
            if not _number(value) or value < 0:
                where.fail(f"tolerance.{key} must be a number >= 0, got {value!r}")
        mistakes = raw.get("mistakes", [])
        if not isinstance(mistakes, list):
            where.fail(f"'mistakes' must be a list, got {type(mistakes).__name__}")
        args = raw.get("args")
        if kind == "function" and args is None:
            where.fail("a function question needs 'args' (name, shape, min, max of each argument)")
        if args is not None and not (isinstance(args, list) and args):
            where.fail(f"'args' must be a non-empty list, got {args!r}")
        for key in ("units", "prompt", "stub"):
            if key in raw and not isinstance(raw[key], str):
                where.fail(f"'{key}' must be text, got {raw[key]!r}")
        for key in ("probes", "pool"):
            value = raw.get(key)
            if value is not None and not (isinstance(value, int) and not isinstance(value, bool) and value > 0):
                where.fail(f"'{key}' must be a positive whole number, got {value!r}")
        return cls(
            name=name,
            kind=kind,
            points=points,
            symbols=domains,
            shape=shape,
            properties=tuple(properties),
            policy=Policy(**policy_raw),
            tolerance=Tolerance(**tolerance_raw),
            mistakes=tuple(_mistake(where, i, m) for i, m in enumerate(mistakes)),
            units=raw.get("units"),
            prompt=raw.get("prompt"),
            stub=raw.get("stub"),
            args=None if args is None else tuple(_arg(where, i, a) for i, a in enumerate(args)),
            probes=raw.get("probes"),
            pool=raw.get("pool"),
        )

    def to_dict(self) -> dict:
        """The question as keys store it: every default filled in, optional fields only when set."""
        out = {
            "name": self.name,
            "kind": self.kind,
            "points": self.points,
            "symbols": {name: dom.to_raw() for name, dom in self.symbols.items()},
            "properties": list(self.properties),
            "policy": {key: getattr(self.policy, key) for key in DEFAULT_POLICY},
            "tolerance": {key: getattr(self.tolerance, key) for key in DEFAULT_TOLERANCE},
            "mistakes": [m.to_dict() for m in self.mistakes],
        }
        if self.shape is not None:
            out["shape"] = list(self.shape)
        if self.args is not None:
            out["args"] = [a.to_dict() for a in self.args]
        for key in ("units", "prompt", "stub", "probes", "pool"):
            if getattr(self, key) is not None:
                out[key] = getattr(self, key)
        return out


def _mistake(where: _Where, index: int, raw: Any) -> Mistake:
    at = _Where(f"{where.text}: mistakes[{index}]")
    at.fields(raw, MISTAKE_FIELDS, "a mistake")
    if ("expr" in raw) == ("from" in raw):
        at.fail("a mistake needs exactly one of 'expr' (SymPy text) and 'from' (an answer's name)")
    for key in ("expr", "from", "feedback"):
        if key in raw and not isinstance(raw[key], str):
            at.fail(f"'{key}' must be text, got {raw[key]!r}")
    if "feedback" not in raw:
        at.fail("a mistake needs 'feedback' (what the student reads)")
    points = raw.get("points")
    if points is not None and (not _number(points) or points < 0):
        at.fail(f"'points' must be a number >= 0, got {points!r}")
    return Mistake(feedback=raw["feedback"], expr=raw.get("expr"), source=raw.get("from"), points=points)


def _arg(where: _Where, index: int, raw: Any) -> Arg:
    at = _Where(f"{where.text}: args[{index}]")
    at.fields(raw, ARG_FIELDS, "an argument")
    if not isinstance(raw.get("name"), str) or not raw["name"].isidentifier():
        at.fail("'name' must be a Python variable name")
    shape = _shape(at, "shape", raw.get("shape"), (1,))
    for key in ("min", "max"):
        if key in raw and not _number(raw[key]):
            at.fail(f"'{key}' must be a number, got {raw[key]!r}")
    arg = Arg(raw["name"], shape, raw.get("min"), raw.get("max"))
    if not arg.low < arg.high:
        at.fail(f"'min' must be below 'max', got [{arg.low}, {arg.high}]")
    return arg


def _param(where: _Where, name: str, raw: Any) -> "Param | Choice":
    at = _Where(f"{where.text}: params.{name}")
    if not isinstance(name, str) or not name.isidentifier():
        at.fail("a parameter's name must be a Python variable name")
    if isinstance(raw, Mapping) and "choose" in raw:
        at.fields(raw, CHOICE_FIELDS, "a choice")
        choices = raw["choose"]
        words = isinstance(choices, list) and all(isinstance(c, str) and c.strip() == c and c for c in choices)
        if not words or not choices or len(set(choices)) != len(choices):
            at.fail(f"'choose' must be a non-empty list of distinct words, got {choices!r}")
        return Choice(tuple(choices))
    at.fields(raw, PARAM_FIELDS, "a parameter")
    for key in PARAM_FIELDS:
        value = raw.get(key)
        try:
            Fraction(str(value))
        except (ValueError, ZeroDivisionError):
            at.fail(f"'{key}' must be a number (or a fraction as text, '1/10'), got {value!r}")
        if isinstance(value, bool):
            at.fail(f"'{key}' must be a number, got {value!r}")
    param = Param(raw["min"], raw["max"], raw["step"])
    lo, hi, step = param.fractions()
    if step <= 0 or hi < lo:
        at.fail(f"needs min <= max and step > 0, got min {raw['min']}, max {raw['max']}, step {raw['step']}")
    return param


@dataclass(frozen=True)
class Exercise:
    id: str
    questions: tuple[Question, ...]
    params: Mapping[str, "Param | Choice"] = field(default_factory=dict)
    title: str | None = None

    def question(self, name: str) -> Question:
        for q in self.questions:
            if q.name == name:
                return q
        raise ValueError(f"question: exercise {self.id} has no question {name!r}")

    def to_dict(self) -> dict:
        out = {
            "id": self.id,
            "params": {name: p.to_dict() for name, p in self.params.items()},
            "questions": [q.to_dict() for q in self.questions],
        }
        if self.title is not None:
            out["title"] = self.title
        return out


def load_spec(raw: Any) -> Exercise:
    """Check a spec (a dict read from YAML, or a key's stored spec) against the schema; raise
    ValueError naming the field, and the question it belongs to."""
    if not isinstance(raw, Mapping) or not isinstance(raw.get("id"), str):
        raise ValueError("spec : needs an 'id' string")
    where = _Where(f"spec {raw['id']}")
    where.fields(raw, EXERCISE_FIELDS, "the spec")
    if "title" in raw and not isinstance(raw["title"], str):
        where.fail(f"'title' must be text, got {raw['title']!r}")
    questions = raw.get("questions")
    if not isinstance(questions, list) or not questions:
        where.fail("needs a non-empty 'questions' list")
    parsed, seen = [], set()
    for q in questions:
        question = Question.from_dict(q, raw["id"])
        if question.name in seen:
            _Where(f"spec {raw['id']}: question {question.name!r}").fail("duplicate name")
        seen.add(question.name)
        parsed.append(question)
    params = raw.get("params", {})
    if not isinstance(params, Mapping):
        where.fail(f"'params' must map names to {{min, max, step}} or {{choose: [...]}}, got {type(params).__name__}")
    checked = {name: _param(where, name, p) for name, p in params.items()}
    for name, param in checked.items():
        clash = [q.name for q in parsed if name in q.symbols]
        if isinstance(param, Choice) and clash:
            where.fail(
                f"params.{name}: a choice is a word, not a symbol, but question {clash[0]!r} "
                f"declares a symbol {name!r}; rename one of them"
            )
    return Exercise(id=raw["id"], questions=tuple(parsed), params=checked, title=raw.get("title"))


def load_spec_file(path: str) -> Exercise:
    """The checked spec in the YAML file ``path``; ValueError naming the file, the line and the
    field: ``ex.yaml:14: question 'I': unknown field 'tolerence' (did you mean 'tolerance'?)``.

    The line is that of the field the message names, found in YAML's composed nodes (each
    carries its mark); a field that is missing is placed at what holds it. YAML syntax errors
    and a field written twice in one mapping (YAML would keep the last silently) are named
    the same way.
    """
    import yaml

    with open(path, encoding="utf-8") as handle:
        text = handle.read()
    loader = yaml.SafeLoader(text)
    try:
        node = loader.get_single_node()
        lines = _node_lines(node, path)
        raw = loader.construct_document(node) if node is not None else None
    except yaml.MarkedYAMLError as err:
        mark, context = err.problem_mark or err.context_mark, err.context_mark
        where = f"{path}:{mark.line + 1}" if mark else path
        began = f" ({err.context} on line {context.line + 1})" if context and err.problem and err.context else ""
        raise ValueError(f"{where}: YAML syntax: {err.problem or err.context}{began}") from None
    finally:
        loader.dispose()
    try:
        return load_spec(raw)
    except ValueError as err:
        message = re.sub(r"^spec [^:]*: ", "", str(err), count=1)  # the file names the exercise
        line = _error_line(message, raw, lines)
        written = re.search(r"got '([-+]?[\d.]+e[-+]?\d+)'$", message)
        if written:  # YAML 1.1 reads a number in e-notation without a dot as text
            mantissa, exponent = written.group(1).lower().split("e")
            dotted = f"{mantissa if '.' in mantissa else mantissa + '.0'}e{exponent}"
            message += f" (YAML reads {written.group(1)} as text: write {dotted})"
        raise ValueError(f"{path}:{line}: {message}" if line else f"{path}: {message}") from None


_SEGMENT = re.compile(r"question (?:'((?:[^'\\]|\\.)*)'|None)|(mistakes|args)\[(\d+)\]|params\.(\w+)|symbol '(\w+)'")
_FIELD = re.compile(
    r"^(?:unknown field '(\w+)'(?: in (policy|tolerance))?|(policy|tolerance)\.(\w+)|'(\w+)'|.*?'(\w+)')"
)


def _node_lines(node: Any, path: str, at: tuple = ()) -> dict[tuple, int]:
    """The 1-based line of every key and list item under ``node``, by its path of keys and
    indices; ValueError for a key written twice in one mapping."""
    import yaml

    lines = {at: node.start_mark.line + 1} if node is not None else {}
    if isinstance(node, yaml.MappingNode):
        for key, value in node.value:
            name = key.value if isinstance(key, yaml.ScalarNode) else None
            if at + (name,) in lines and name is not None:
                first = lines[at + (name,)]
                raise ValueError(
                    f"{path}:{key.start_mark.line + 1}: field {name!r} is written twice (also line {first})"
                )
            lines.update(_node_lines(value, path, at + (name,)))
            lines[at + (name,)] = key.start_mark.line + 1
    elif isinstance(node, yaml.SequenceNode):
        for index, item in enumerate(node.value):
            lines.update(_node_lines(item, path, at + (index,)))
    return lines


def _error_line(message: str, raw: Any, lines: Mapping[tuple, int]) -> int | None:
    """The line of the field a :func:`load_spec` message names: the path its parts spell
    (``question 'I'``, ``mistakes[0]``, ``params.m``, ``symbol 'M'``, then the field), cut back
    to the deepest part the file has."""
    at: tuple = ()
    parts = message.split(": ")
    rest = message
    for number, part in enumerate(parts):
        match = _SEGMENT.fullmatch(part)
        if match is None:
            rest = ": ".join(parts[number:])
            break
        name, listed, index, param, symbol = match.groups()
        if part.startswith("question"):
            at = ("questions", _question_index(raw, name, duplicate=message.endswith("duplicate name")))
        elif listed:
            at += (listed, int(index))
        elif param:
            at = ("params", param)
        else:
            at += ("symbols", symbol)
    found = _FIELD.match(rest)
    if found:
        unknown, inside, group, key, quoted, later = found.groups()
        if unknown:
            at += (inside, unknown) if inside else (unknown,)
        elif group:
            at += (group, key)
        else:
            at += (quoted or later,)
    if message.endswith("duplicate name"):
        at += ("name",)
    while at and at not in lines:
        at = at[:-1]
    return lines.get(at)


def _question_index(raw: Any, name: str | None, duplicate: bool) -> int | None:
    questions = raw.get("questions") if isinstance(raw, Mapping) else None
    if not isinstance(questions, list):
        return None
    found = [i for i, q in enumerate(questions) if isinstance(q, Mapping) and q.get("name") == name]
    return (found[-1] if duplicate else found[0]) if found else None


def parse_spec(raw: Any) -> dict:
    """Check a spec (a dict read from YAML) and fill in defaults: its dict form, as keys store it."""
    return load_spec(raw).to_dict()


def public_spec(spec: dict) -> dict:
    """The part of a spec a student may see (no references, no mistakes, no probes)."""
    return {
        "id": spec["id"],
        "params": spec.get("params", {}),
        "questions": [{k: q[k] for k in PUBLIC_KEYS if k in q} for q in spec["questions"]],
    }


def public_path(exercise_id: str) -> str:
    """Where the package keeps an exercise's public spec (read by ``check`` in any folder)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "public", f"{exercise_id}.public.json")


def _pick(exercise_id: str, student_id: str, name: str, count: int) -> int:
    digest = hashlib.sha256(f"{exercise_id}:{student_id}:{name}".encode()).digest()
    return int.from_bytes(digest[:8], "big") % count


def student_choices(params: Mapping, exercise_id: str, student_id: str) -> dict[str, str]:
    """This student's choices (``{choose: [...]}`` entries of ``params``), by the same public hash."""
    return {
        name: p["choose"][_pick(exercise_id, student_id, name, len(p["choose"]))]
        for name, p in params.items()
        if "choose" in p
    }


def student_values(params: Mapping, exercise_id: str, student_id: str) -> dict:
    """This student's data, in the spec's order: numbers (exact Rationals) and choices (words)."""
    numbers = student_params(params, exercise_id, student_id)
    choices = student_choices(params, exercise_id, student_id)
    return {name: numbers[name] if name in numbers else choices[name] for name in params}


def student_params(params: Mapping, exercise_id: str, student_id: str) -> dict:
    """Per-student numbers, derived from a hash of the exercise id and student id (choices,
    ``{choose: [...]}``, are left out: :func:`student_choices`).

    Each parameter ``{min, max, step}`` takes a value ``min + k*step`` picked by the hash,
    as an exact SymPy Rational, so the same student always gets the same numbers.
    """
    import sympy as sp

    values = {}
    for name, p in params.items():
        if "choose" in p:
            continue
        lo, hi, step = (Fraction(str(p[k])) for k in ("min", "max", "step"))
        count = int((hi - lo) / step) + 1
        value = lo + step * _pick(exercise_id, student_id, name, count)
        values[name] = sp.Rational(value.numerator, value.denominator)
    return values
