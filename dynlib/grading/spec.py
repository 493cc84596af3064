"""Question specs: what each exercise asks for, and which of it a student may see.

An exercise's spec is a YAML file beside its source notebook (``exercises/src/``).
Each question names the notebook variable that holds the answer and its kind:

- ``expr``     a scalar SymPy expression (a moment of inertia)
- ``matrix``   a SymPy matrix of a given ``shape`` (an inertia tensor, M(q))
- ``equation`` an equation of motion, or a column of them; compared up to a non-zero factor
- ``array``    numbers (torques along a trajectory), compared with a tolerance
- ``function`` a Python function the grader calls on inputs the student never sees

The *public* part of a spec (kinds, shapes, symbol names, properties, policy) is stored in
the package (:func:`public_path`) for the in-notebook ``check``; references and authored
mistakes go only into the key.

>>> spec = parse_spec({"id": "ex", "questions": [{"name": "I_disc", "kind": "expr",
...     "points": 2, "symbols": {"M": "positive", "R": "positive"}}]})
>>> spec["questions"][0]["policy"]["floats"]
'allow'
>>> student_params({"M": {"min": 1, "max": 2, "step": "1/10"}}, "ex", "alice")
{'M': 13/10}
"""

import hashlib
import os
from fractions import Fraction

KINDS = ("expr", "matrix", "equation", "array", "function")
DOMAINS = {"positive": (0.5, 2.0), "real": (-2.0, 2.0), "angle": (-3.0, 3.0), "function": (-2.0, 2.0)}
DEFAULT_POLICY = {
    "floats": "allow",  # "deny": an answer with floating-point numbers scores 0
    "unevaluated": "allow",  # "deny": an unevaluated Integral/Derivative scores 0
    "proof_required": False,  # True: full marks only when confirmed symbolically
    "counterexample": True,  # feedback may show a sample point and the student's value there
    "partial": "none",  # "entries" / "rows" / "probes": credit per part
}
PUBLIC_KEYS = ("name", "kind", "points", "shape", "symbols", "properties", "policy", "args", "units", "prompt")


def _fail(where, message):
    raise ValueError(f"spec {where}: {message}")


def parse_spec(raw):
    """Check a spec (a dict read from YAML) and fill in defaults; raise ValueError naming the field."""
    if not isinstance(raw, dict) or not isinstance(raw.get("id"), str):
        _fail("", "needs an 'id' string")
    questions = raw.get("questions")
    if not isinstance(questions, list) or not questions:
        _fail(raw["id"], "needs a non-empty 'questions' list")
    seen = set()
    parsed = []
    for q in questions:
        where = f"{raw['id']}: question {q.get('name')!r}"
        if not isinstance(q.get("name"), str) or not q["name"].isidentifier():
            _fail(where, "'name' must be a Python variable name")
        if q["name"] in seen:
            _fail(where, "duplicate name")
        seen.add(q["name"])
        if q.get("kind") not in KINDS:
            _fail(where, f"'kind' must be one of {', '.join(KINDS)}")
        points = q.get("points", 1)
        if not isinstance(points, (int, float)) or points <= 0:
            _fail(where, "'points' must be a positive number")
        policy = {**DEFAULT_POLICY, **q.get("policy", {})}
        if set(policy) - set(DEFAULT_POLICY):
            _fail(where, f"unknown policy keys {sorted(set(policy) - set(DEFAULT_POLICY))}")
        symbols = q.get("symbols", {})
        for name, domain in symbols.items():
            if not (domain in DOMAINS or (isinstance(domain, list) and len(domain) == 2)):
                _fail(where, f"symbol {name!r}: domain must be one of {sorted(DOMAINS)} or [lo, hi]")
        parsed.append(
            {
                **q,
                "points": points,
                "policy": policy,
                "symbols": symbols,
                "properties": q.get("properties", []),
                "tolerance": {"rtol": 1e-7, "atol": 1e-10, **q.get("tolerance", {})},
                "mistakes": q.get("mistakes", []),
            }
        )
    return {**raw, "params": raw.get("params", {}), "questions": parsed}


def public_spec(spec):
    """The part of a spec a student may see (no references, no mistakes, no probes)."""
    return {
        "id": spec["id"],
        "params": spec.get("params", {}),
        "questions": [{k: q[k] for k in PUBLIC_KEYS if k in q} for q in spec["questions"]],
    }


def public_path(exercise_id):
    """Where the package keeps an exercise's public spec (read by ``check`` in any folder)."""
    return os.path.join(os.path.dirname(os.path.abspath(__file__)), "public", f"{exercise_id}.public.json")


def domain(spec_domain):
    """The sampling interval (lo, hi) of a symbol's declared domain."""
    if isinstance(spec_domain, list):
        return float(spec_domain[0]), float(spec_domain[1])
    return DOMAINS[spec_domain]


def student_params(params, exercise_id, student_id):
    """Per-student parameter values, derived from a hash of the exercise id and student id.

    Each parameter ``{min, max, step}`` takes a value ``min + k*step`` picked by the hash,
    as an exact SymPy Rational, so the same student always gets the same numbers.
    """
    import sympy as sp

    values = {}
    for name, p in params.items():
        lo, hi, step = (Fraction(str(p[k])) for k in ("min", "max", "step"))
        count = int((hi - lo) / step) + 1
        digest = hashlib.sha256(f"{exercise_id}:{student_id}:{name}".encode()).digest()
        value = lo + step * (int.from_bytes(digest[:8], "big") % count)
        values[name] = sp.Rational(value.numerator, value.denominator)
    return values
