"""The judge's symbolic stage: prove an answer equal, or find where it is not.

Run only on answers that already agree with the reference at every sample point. Entry
by entry, the difference ``answer - reference`` is simplified:

- it simplifies to 0: **proved**;
- with the answer's decimal numbers read as the nearest simple fractions (within the
  question's ``rtol``) it simplifies to 0, or it is a constant multiple of the reference
  no larger than ``rtol``: **within tolerance** (``0.5004*M*R**2`` against ``M*R**2/2`` with
  ``rtol = 1e-3``);
- otherwise the (simplified) difference is evaluated in 40-digit arithmetic at points
  far out in the domain as well as at sample points: where it exceeds the tolerance, or,
  for an answer without decimal numbers, where it is clearly not zero (relative size above
  1e-25, far above the rounding of a true zero), the answer **differs** there;
- else **undecided**: the judge decides what that means (:mod:`dynlib.grading.judge`).

>>> import sympy as sp
>>> M, R = sp.symbols("M R", positive=True)
>>> tol = {"rtol": 1e-7, "atol": 1e-10}
>>> compare([M * R**2 * (sp.sin(M)**2 + sp.cos(M)**2) / 2], [M * R**2 / 2], tol, [])["outcome"]
'proved'
>>> found = compare([M * R**2 / 2 + (M / 10**4)**50], [M * R**2 / 2], tol, [{"M": 1e6, "R": 1.0}])
>>> found["outcome"], found["entry"], found["point"]
('differs', 0, {'M': 1000000.0, 'R': 1.0})
"""

from collections.abc import Mapping

import sympy as sp
import sympy.physics.units  # noqa: F401  (simplify imports it on first use, which takes seconds: paid
from sympy.core.function import AppliedUndef  # here once, in the grading process, not in every judge fork)

from .domain import Domain, derivative_name
from .trees import SWITCHING

DIGITS = 40
EXACT_ZERO = 1e-25  # relative size below which a 40-digit value of an exact difference counts as 0


def compare(answers: list, references: list, tol: Mapping[str, float], points: list[dict]) -> dict:
    """Outcome for lists of SymPy scalars: {"outcome", "entry", "point", "value", "outcomes"}.

    ``outcome`` is "proved", "within tolerance", "differs" or "undecided" (the weakest over
    the entries); for "differs", ``entry`` is the first entry that differs, ``point`` where,
    ``value`` the answer's value there; ``outcomes`` lists every entry's outcome.
    """
    outcomes, found = [], None
    for index, (a, r) in enumerate(zip(answers, references)):
        outcome, where = _compare_one(a, r, tol, points)
        outcomes.append(outcome)
        if outcome == "differs" and found is None:
            found = {"entry": index, **where}
    for outcome in ("differs", "undecided", "within tolerance"):
        if outcome in outcomes:
            return {"outcome": outcome, "outcomes": outcomes, **(found if outcome == "differs" else {})}
    return {"outcome": "proved", "outcomes": outcomes}


def _compare_one(a, r, tol, points):
    exact = not a.has(sp.Float) and not r.has(sp.Float)
    diff = _simplified(a - r)
    if diff == 0:
        return "proved", None
    if not exact and _simplified(_rationalize(a, tol["rtol"]) - r) == 0:
        return "within tolerance", None
    as_symbols = _functions_as_symbols(diff, r)
    for env in points:
        d, ref = (_at(e, env) for e in as_symbols)
        if d is None or ref is None:
            continue
        if abs(d) > tol["atol"] + tol["rtol"] * abs(ref) or (exact and abs(d) > EXACT_ZERO * (abs(ref) + abs(d))):
            return "differs", {"point": env, "value": ref + d}
    if not exact and r != 0:
        ratio = _simplified(diff / r)
        if ratio.is_number and abs(complex(ratio.evalf(DIGITS))) <= tol["rtol"]:
            return "within tolerance", None
    return "undecided", None


def _simplified(expr):
    expr = sp.expand(expr.doit())
    if expr != 0 and expr.has(*_SWITCHING):  # Max(M, 0) is M once M is known positive
        expr = sp.piecewise_fold(sp.refine(expr))
    return expr if expr == 0 else sp.simplify(expr)


_SWITCHING = tuple(getattr(sp, name) for name in SWITCHING)
_ROUNDING = (sp.floor, sp.ceiling)
SIDES = (1e-9, 1e-6, 1e-3, 1e-1)  # relative distances from a switching point, on both sides
MAX_SWITCH_POINTS = 240


def switch_points(exprs: list, domains: Mapping, base_points: list[dict]) -> list[dict[str, float]]:
    """Points on both sides of where the expressions switch branch or jump.

    For every place an expression may switch (a Piecewise condition's comparison, two
    arguments of Max or Min becoming equal, the argument of Heaviside, sign or Abs passing
    0, the argument of floor, ceiling or Mod passing -1, 0 or 1), each symbol of that
    boundary with a declared domain (``domains``: name -> domain, as in a spec) is solved
    for, the other symbols taken from each of ``base_points``; the points just below and
    above every root inside the domain are returned. A part of the domain where an answer
    is wrong, however narrow, starts at such a point.

    >>> M, R = sp.symbols("M R", positive=True)
    >>> found = switch_points([sp.Piecewise((0, M > 700), (M, True))], {"M": "positive"}, [{"M": 1.0}])
    >>> min(p["M"] for p in found if p["M"] > 700) - 700 < 1e-3
    True
    """
    points = []
    for boundary in _boundaries(exprs):
        for symbol in sorted(boundary.free_symbols, key=lambda s: s.name):
            if symbol.name not in domains or Domain.of(domains[symbol.name]).is_function:
                continue
            dom = Domain.of(domains[symbol.name])
            try:
                roots = sp.solve(boundary, symbol)[:4]
            except (NotImplementedError, ValueError, TypeError):
                continue
            for root in roots:
                for env in base_points[:2]:
                    at = _at(root, env)
                    if at is None or abs(at.imag) > 1e-12 * max(1.0, abs(at.real)):
                        continue
                    for side in SIDES:
                        for value in _beside(at.real, side):
                            if dom.contains(value):
                                points.append({**env, symbol.name: value})
                    if len(points) >= MAX_SWITCH_POINTS:
                        return points[:MAX_SWITCH_POINTS]
    return points


def _boundaries(exprs):
    found = []
    for expr in exprs:
        for node in sp.preorder_traversal(expr):
            if isinstance(node, sp.Piecewise):
                found += [r.lhs - r.rhs for _, c in node.args for r in c.atoms(sp.core.relational.Relational)]
            elif isinstance(node, (sp.Max, sp.Min)):
                found += [a - b for i, a in enumerate(node.args) for b in node.args[i + 1 :]]
            elif isinstance(node, (sp.Heaviside, sp.sign, sp.Abs)):
                found.append(node.args[0])
            elif isinstance(node, _ROUNDING + (sp.Mod,)):
                arg = node.args[0] / node.args[1] if isinstance(node, sp.Mod) else node.args[0]
                found += [arg - k for k in (-1, 0, 1)]
    unique = []
    for b in found:
        if b.free_symbols and b not in unique:
            unique.append(b)
    return unique[:20]


def _beside(x, side):
    step = side * abs(x) if x != 0 else side
    return (x - step, x + step)


def _rationalize(expr, rtol):
    """The expression with each decimal number replaced by the simplest fraction within rtol."""
    floats = expr.atoms(sp.Float)
    return expr.xreplace({f: sp.nsimplify(f, tolerance=rtol * max(1.0, abs(float(f))), rational=True) for f in floats})


def _functions_as_symbols(*exprs):
    """The expressions with q(t) and its time derivatives replaced by symbols q, q', q''."""
    out = []
    for expr in exprs:
        derivatives = {
            d: sp.Symbol(derivative_name(d.expr.func.__name__, d.variable_count[0][1]))
            for d in expr.atoms(sp.Derivative)
            if isinstance(d.expr, AppliedUndef) and len(d.variable_count) == 1
        }
        expr = expr.xreplace(derivatives)
        expr = expr.xreplace({f: sp.Symbol(f.func.__name__) for f in expr.atoms(AppliedUndef)})
        out.append(expr)
    return out


def _at(expr, env):
    """The value of ``expr`` at ``env`` (name -> float) in high precision, or None if undefined."""
    subs = {s: sp.Float(env[s.name], DIGITS) for s in expr.free_symbols if s.name in env}
    if len(subs) != len(expr.free_symbols):
        return None
    try:
        value = complex(expr.evalf(DIGITS, subs=subs))
    except (TypeError, ValueError, ArithmeticError):
        return None
    if value != value or abs(value) == float("inf"):
        return None
    return value
