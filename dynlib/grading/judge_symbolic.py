"""Judging the symbolic kinds: ``expr`` and ``matrix`` entry by entry, ``equation`` up to a factor.

Each kind's judging function (:func:`judge_expr`, :func:`judge_matrix`, :func:`judge_equation`)
takes a :class:`~dynlib.grading.case.Case` and the raw, untrusted answer tree, and yields the
numeric verdict, then, for an answer that passed it, the verdict after the symbolic stage
(:func:`confirm`). The three share one pipeline (:func:`_judge`): read and screen the answer,
evaluate what is left unevaluated, fit its shape to the reference's, check its symbols, compare
at the sample points (:func:`compare_entries` or :func:`compare_equations`), then prove.

>>> import sympy as sp
>>> from dynlib.grading.serialize import to_tree
>>> M, R = sp.symbols("M R", positive=True)
>>> case = Case.of({"name": "I", "kind": "expr", "points": 2, "symbols": {"M": "positive", "R": "positive"}},
...                {"tree": to_tree(M * R**2 / 2)}, {"seed": 1})
>>> numeric = next(judge_expr(case, to_tree(M * R**2)))
>>> numeric.points, numeric.feedback
(0, ('off by a factor of 2',))
"""

from collections.abc import Iterator
from typing import Any

from . import feedback as fb
from . import sampling, symbolic
from .case import (
    Case,
    allowed_names,
    awarded,
    close,
    entries,
    mistake_verdict,
    reference_mistakes,
    sample_points,
    screen,
    sympy_symbols,
    unknown_symbols,
    values,
    verdict,
)
from .domain import derivative_name
from .status import Status
from .trees import Node, TreeError, evaluate, fit_shape, parse, symbol_names, to_sympy, walk
from .verdict import Verdict

OSCILLATING = ("sin", "cos", "tan", "cot", "sec", "csc", "sinh", "cosh", "tanh", "exp")
HIGH_FREQUENCY = 100  # a number this large inside sin(...) or exp(...) makes it vary too fast to sample
HUGE_POWER = 12
Shape = tuple  # () for a scalar, (rows, cols) for a matrix
Env = dict[str, float]  # a sample point: sampling variable -> value
Values = list[complex | None]  # an entry's values at the sample points (None: undefined there)
UNPROVEN = "your answer agrees at every sample point but could not be proved equal symbolically; simplify it"


def judge_expr(case: Case, raw: Any) -> Iterator[Verdict]:
    """A scalar expression: equal to the reference at every sample point, then proved."""
    yield from _judge(case, raw, equation=False)


def judge_matrix(case: Case, raw: Any) -> Iterator[Verdict]:
    """A matrix: its shape, then every entry as an expression (partial credit per entry by policy)."""
    yield from _judge(case, raw, equation=False)


def judge_equation(case: Case, raw: Any) -> Iterator[Verdict]:
    """An equation, or a column of them: each residual a non-zero multiple of the reference's,
    the factor depending only on the physical constants."""
    yield from _judge(case, raw, equation=True)


def _judge(case: Case, raw: Any, equation: bool) -> Iterator[Verdict]:
    node = parse(raw)
    early = screen(case, node)
    if early:
        yield early
        return
    node = resolve_unevaluated(case, node)
    if isinstance(node, Verdict):
        yield node
        return
    ref = parse(case.reference["tree"])
    ref_entries, ref_shape = entries(ref)
    if not equation:
        node = fit_shape(node, ref_shape)
    answer, shape = entries(node)
    if answer is None:
        yield verdict(case, 0, Status.INCORRECT, [expected_text(ref_shape, node)])
        return
    if shape != ref_shape:
        yield verdict(case, 0, Status.INCORRECT, [f"expected {shape_text(ref_shape)}, got {shape_text(shape)}"])
        return
    unknown = unknown_symbols(case, answer)
    if unknown:
        used = set().union(*(symbol_names(e) for e in answer))
        yield verdict(case, 0, Status.INCORRECT, fb.symbol_feedback(unknown, allowed_names(case), used))
        return
    points = sample_points(case)
    if equation:
        numeric, passed = compare_equations(case, answer, ref_entries, points)
    else:
        numeric, passed = compare_entries(case, answer, ref_entries, shape, points)
    if not (passed and numeric.status == Status.CORRECT):
        yield numeric
        return
    reasons = scrutiny(answer, ref_entries)
    # under scrutiny, the numeric verdict alone is not enough: if the symbolic stage
    # never reports (out of time), this provisional verdict is the one that stands
    yield needs_review(case, reasons, numeric.evidence) if reasons else numeric
    try:
        yield confirm(case, node, ref, numeric, reasons, points, shape)
    except (TreeError, TypeError, ValueError, ArithmeticError, RecursionError, AttributeError):
        if case.question.policy.proof_required:
            yield verdict(case, 0, Status.UNPROVEN, [UNPROVEN], numeric.evidence)
        elif not reasons:  # under scrutiny, the provisional 'needs review' stands
            yield numeric.with_evidence("; symbolic check failed")


def needs_review(case: Case, reasons: list[str], evidence: str) -> Verdict:
    why = "; ".join(reasons)
    return verdict(
        case,
        0,
        Status.NEEDS_REVIEW,
        [
            f"your answer agrees with the expected one at every sample point, but {why}, and the grader could "
            "not prove it equal; your instructor will review it (simplify it to avoid this)"
        ],
        evidence + "; not proved symbolically; needs review",
    )


def scrutiny(answer: list[Node], ref_entries: list[Node]) -> list[str]:
    """Why an answer that agrees at every sample point still needs a proof (empty if it does not)."""

    def functions(nodes):
        return {n.value if n.op == "Fn" else n.op for e in nodes for n in walk(e) if n.op in ("Fn", "Piecewise")}

    def powers(nodes):
        return {
            _size(n.args[1]) for e in nodes for n in walk(e) if n.op == "Pow" and n.args[1].op in ("Int", "Rat", "Flt")
        }

    reasons = []
    new = sorted(functions(answer) - functions(ref_entries))
    if new:
        reasons.append(f"it uses {', '.join(new)}, which the expected answer does not")
    fast = sorted(
        {
            n.value
            for e in answer
            for n in walk(e)
            if n.op == "Fn" and n.value in OSCILLATING and _largest_number(n) >= HIGH_FREQUENCY
        }
    )
    if fast:
        reasons.append(f"it has a rapidly varying {', '.join(fast)}")
    ref_powers = powers(ref_entries)
    if any(p > HUGE_POWER and p not in ref_powers for p in powers(answer)):
        reasons.append(f"it raises something to a power above {HUGE_POWER}")
    return reasons


def _largest_number(node):
    return max((_size(n) for n in walk(node) if n.op in ("Int", "Rat", "Flt")), default=0.0)


def _size(number_node):
    """|value| of a number node (infinite when it does not fit a float; 0 for NaN)."""
    try:
        size = abs(evaluate(number_node, {}))
    except ArithmeticError:
        return float("inf")
    return size if size == size else 0.0


def resolve_unevaluated(case: Case, node: Node) -> "Node | Verdict":
    """The answer with its integrals and derivatives (other than of q(t)) done, or a verdict when
    the policy denies them."""
    pending = [n for n in walk(node) if n.op == "Integral" or (n.op == "Der" and not _time_derivative(n))]
    if not pending:
        return node
    what = "integral" if pending[0].op == "Integral" else "derivative"
    if case.question.policy.unevaluated == "deny":
        return verdict(case, 0, Status.INCORRECT, [f"your answer contains an unevaluated {what}; call .doit() on it"])
    from .serialize import to_tree

    done = to_sympy(node, sympy_symbols(case)).doit()
    return parse(to_tree(done))


def _time_derivative(n):
    return n.args[0].op == "Undef" and len(n.value) == 1


def expected_text(ref_shape: Shape, node: Node) -> str:
    got = {"Arr": "a NumPy array", "List": "a list of lists"}.get(node.op, f"a {node.op}")
    return f"expected {shape_text(ref_shape)}, got {got}; build it with sp.Matrix(...)"


def shape_text(shape: Shape) -> str:
    if shape == ():
        return "a single expression"
    return f"a {shape[0]}x{shape[1]} matrix"


# -- expressions and matrices ----------------------------------------------------------------


def compare_entries(
    case: Case, answer: list[Node], ref_entries: list[Node], shape: Shape, points: list[Env]
) -> tuple[Verdict, bool]:
    """(the numeric verdict, whether the answer passed it) for an expression or a matrix."""
    ref_vals = [values(e, points) for e in ref_entries]
    keep = [i for i in range(len(points)) if all(v[i] is not None for v in ref_vals)]
    if len(keep) < 3:
        return verdict(
            case, 0, Status.ERROR, ["the grader could not evaluate the reference (tell your instructor)"]
        ), False
    points = [points[i] for i in keep]
    ref_vals = [[v[i] for i in keep] for v in ref_vals]
    ans_vals = [[v[i] for i in keep] for v in (values(e, points) for e in answer)]
    scales = [max(abs(v[i]) for v in ref_vals) for i in range(len(points))]
    ok = [all(close(case, a[i], r[i], scales[i]) for i in range(len(points))) for a, r in zip(ans_vals, ref_vals)]
    evidence = f"numeric ({len(points)} points)"
    if all(ok):
        return verdict(case, case.question.points, Status.CORRECT, [], evidence), True
    mistake = match_mistake(case, ans_vals, points, scales)
    if mistake:
        return mistake, False
    messages = diagnose(case, ans_vals, ref_vals, ref_entries, shape, points, scales, ok)
    nonzero = [any(abs(v) > case.question.tolerance.atol for v in r) for r in ref_vals]
    fraction = entry_fraction(ok, nonzero) if case.question.policy.partial == "entries" else 0
    return awarded(case, fraction, messages, evidence), False


def entry_fraction(ok: list[bool], nonzero: list[bool]) -> float:
    """Credit per entry, earned on the entries that are not zero in the reference; the zero
    entries only take credit away when wrong (a matrix of zeros earns nothing)."""
    hits = [good for good, nz in zip(ok, nonzero) if nz]
    zeros = [good for good, nz in zip(ok, nonzero) if not nz]
    if not hits:
        return sum(ok) / len(ok)
    return (sum(hits) / len(hits)) * (sum(zeros) / len(zeros) if zeros else 1.0)


def diagnose(
    case: Case,
    ans_vals: list[Values],
    ref_vals: list[Values],
    ref_entries: list[Node],
    shape: Shape,
    points: list[Env],
    scales: list[float],
    ok: list[bool],
) -> list[str]:
    """What a student can act on in a wrong expression or matrix: a factor, a transpose, per entry."""
    messages = []
    factor = common_factor(case, ans_vals, ref_vals, scales)
    if factor is not None and meaningful_factor(case, factor, ref_entries):
        return [fb.describe_factor(factor)]
    if shape and shape[0] == shape[1] and is_transpose(case, ans_vals, ref_vals, shape, scales):
        return ["your matrix is the transpose of the expected one"]
    if "symmetric" in case.question.properties and shape and not is_transpose(case, ans_vals, ans_vals, shape, scales):
        messages.append("your matrix is not symmetric, but it should be")
    for index, (a, r, good) in enumerate(zip(ans_vals, ref_vals, ok)):
        if good:
            continue
        where = "" if not shape else f"entry ({index // shape[1] + 1}, {index % shape[1] + 1}): "
        messages.append(where + entry_reason(case, a, r, ref_entries[index], points, scales))
        if len(messages) >= 4:
            messages.append("(more entries differ)")
            break
    return messages


def meaningful_factor(case: Case, factor: float, ref_entries: list[Node]) -> bool:
    """A factor tells something when the answer has symbols, or when it is a simple fraction."""
    if any(symbol_names(e) - set(case.params) for e in ref_entries):
        return True
    return fb.is_simple(factor)


def entry_reason(case: Case, a: Values, r: Values, ref_entry: Node, points: list[Env], scales: list[float]) -> str:
    factor = common_factor(case, [a], [r], scales)
    if factor is not None and meaningful_factor(case, factor, [ref_entry]):
        return fb.describe_factor(factor)
    missing = missing_term(case, a, ref_entry, points, scales, proportional=False)
    if missing:
        return missing
    text = "not equivalent to the expected answer"
    if case.question.policy.counterexample:
        bad = next(i for i in range(len(points)) if not close(case, a[i], r[i], scales[i]))
        text += counterexample(points[bad], a[bad], ref_entry)
    return text


def counterexample(env: Env, value: complex | None, ref_entry: Node, answer_entry: Node | None = None) -> str:
    """'; at M = 2.1, R = 0.3 your answer is 5' over the names the entry uses, nothing else."""
    names = symbol_names(ref_entry) | derivative_names(ref_entry)
    if answer_entry is not None:
        names |= symbol_names(answer_entry) | derivative_names(answer_entry)
    names |= {n for n in env if n.rstrip("'") in names}
    shown = {k: v for k, v in env.items() if k in names}
    text = "undefined" if value is None else fb.format_value(value)
    where = f"at {fb.format_point(shown)} " if shown else ""
    return f"; {where}your answer is {text}, which differs from the expected value"


def common_factor(case: Case, ans_vals: list[Values], ref_vals: list[Values], scales: list[float]) -> float | None:
    """A real constant c with answer = c * reference everywhere, or None."""
    ratios = []
    for a, r in zip(ans_vals, ref_vals):
        for i, (x, y) in enumerate(zip(a, r)):
            if x is None:
                return None
            if abs(y) > 1e-9 * max(scales[i], 1e-30):
                ratios.append(x / y)
            elif abs(x) > case.question.tolerance.atol + 1e-6 * scales[i]:
                return None
    if not ratios:
        return None
    c = ratios[0]
    if all(abs(z - c) <= 1e-6 * max(1.0, abs(c)) for z in ratios) and abs(c.imag) < 1e-9:
        return None if abs(c.real - 1) < 1e-6 else c.real
    return None


def is_transpose(case: Case, ans_vals: list[Values], ref_vals: list[Values], shape: Shape, scales: list[float]) -> bool:
    n = shape[0]
    for i in range(n):
        for j in range(n):
            a, r = ans_vals[i * n + j], ref_vals[j * n + i]
            if not all(close(case, a[k], r[k], scales[k]) for k in range(len(scales))):
                return False
    return True


def missing_term(
    case: Case, a: Values, ref_entry: Node, points: list[Env], scales: list[float] | None, proportional: bool
) -> str | None:
    """'missing the terms that contain g' when the answer is the reference with g = 0."""
    for name in sorted(symbol_names(ref_entry) | derivative_names(ref_entry)):
        zeroed = [{**env, name: 0.0} for env in points]
        r0 = values(ref_entry, zeroed)
        if any(v is None for v in r0) or all(abs(v) < 1e-12 for v in r0):
            continue
        if proportional:
            hit = group_ratio_ok(a, r0, points)
        else:
            hit = all(close(case, a[i], r0[i], scales[i]) for i in range(len(points)))
        if hit:
            return f"your answer is missing the terms that contain {fb.describe_name(name)}"
    return None


def derivative_names(node: Node) -> set[str]:
    names = set()
    for n in walk(node):
        if n.op == "Der" and _time_derivative(n):
            names.add(derivative_name(n.args[0].value, n.value[0][1]))
    return names


def match_mistake(case: Case, ans_vals: list[Values], points: list[Env], scales: list[float]) -> Verdict | None:
    for m_entries, mistake in reference_mistakes(case):
        m_vals = [values(e, points) for e in m_entries]
        if len(m_vals) != len(ans_vals) or any(None in v for v in m_vals):
            continue
        if all(close(case, a[i], m[i], scales[i]) for a, m in zip(ans_vals, m_vals) for i in range(len(points))):
            return mistake_verdict(case, mistake, f"numeric ({len(points)} points), authored mistake")
    return None


# -- equations -------------------------------------------------------------------------------


def residual(node: Node) -> Node:
    """``lhs - rhs`` of an equation; any other expression is its own residual (``expr = 0``)."""
    if node.op == "Eq":
        lhs, rhs = node.args
        return Node("Add", (lhs, Node("Mul", (Node("Int", value="-1"), rhs))))
    return node


def group_ratio_ok(a: Values, r: Values, points: list[Env]) -> bool:
    """answer = c * reference with c non-zero and constant inside each group of points."""
    size = sampling.STATES
    for start in range(0, len(points), size):
        ratios = []
        for i in range(start, min(start + size, len(points))):
            if a[i] is None or r[i] is None:
                return False
            if abs(r[i]) < 1e-12:
                if abs(a[i]) > 1e-9:
                    return False
                continue
            ratios.append(a[i] / r[i])
        if not ratios or abs(ratios[0]) < 1e-9:
            return False
        if any(abs(z - ratios[0]) > 1e-6 * abs(ratios[0]) for z in ratios):
            return False
    return True


def compare_equations(
    case: Case, answer: list[Node], ref_entries: list[Node], points: list[Env]
) -> tuple[Verdict, bool]:
    """(the numeric verdict, whether the answer passed it) for an equation or a column of them."""
    ans = [residual(e) for e in answer]
    ref = [residual(e) for e in ref_entries]
    evidence = f"numeric ({len(points)} points, up to a non-zero factor)"
    ref_vals = [values(e, points) for e in ref]
    ans_vals = [values(e, points) for e in ans]
    ok = [group_ratio_ok(a, r, points) for a, r in zip(ans_vals, ref_vals)]
    if all(ok):
        return verdict(case, case.question.points, Status.CORRECT, [], evidence), True
    for m_entries, mistake in reference_mistakes(case):
        m_vals = [values(residual(e), points) for e in m_entries]
        if len(m_vals) == len(ans_vals) and all(group_ratio_ok(a, m, points) for a, m in zip(ans_vals, m_vals)):
            return mistake_verdict(case, mistake, evidence), False
    messages = []
    for index, (a, good) in enumerate(zip(ans_vals, ok)):
        if good:
            continue
        where = f"equation {index + 1}: " if len(ans) > 1 else ""
        reason = missing_term(case, a, ref[index], points, None, proportional=True)
        messages.append(where + (reason or "not equivalent to the expected equation (even up to a factor)"))
    fraction = sum(ok) / len(ok) if case.question.policy.partial == "rows" else 0
    return awarded(case, fraction, messages, evidence), False


# -- the symbolic stage ----------------------------------------------------------------------


def confirm(
    case: Case, node: Node, ref: Node, numeric: Verdict, reasons: list[str], points: list[Env], shape: Shape
) -> Verdict:
    """The verdict after the symbolic stage, for an answer that passed the numeric one."""
    import sympy as sp

    table = sympy_symbols(case)
    a, r = to_sympy(node, table), to_sympy(ref, table)
    subs = {table[k]: sp.nsimplify(v) for k, v in case.context.get("params", {}).items() if k in table}
    if subs:
        r = r.subs(subs)
    symbols = case.question.symbols
    far = sampling.far_points(symbols, case.params, case.rng)
    equation = case.question.kind == "equation"
    if equation:
        found = {"outcome": "proved" if _proportional(a, r) else "undecided"}
    else:
        flat = lambda x: list(x) if isinstance(x, (sp.MatrixBase, list)) else [x]  # noqa: E731
        near = points[: sampling.STATES * 2]
        switches = symbolic.switch_points(flat(a) + flat(r), symbols, near) if reasons else []
        found = symbolic.compare(flat(a), flat(r), case.tol, far + near + switches)
    outcome = found["outcome"]
    if outcome == "proved":
        return numeric.with_evidence(" and symbolic")
    if outcome == "differs":
        return differs(case, found, node, ref, shape, numeric.evidence)
    if case.question.policy.proof_required:
        return verdict(case, 0, Status.UNPROVEN, [UNPROVEN], numeric.evidence + "; not proved")
    if outcome == "within tolerance":
        return numeric.with_evidence(" and symbolic (equal within the tolerance)")
    if reasons:
        return needs_review(case, reasons, numeric.evidence)
    extra = "" if equation else f", equal in high precision at {len(far)} far points"
    return numeric.with_evidence("; symbolic check inconclusive" + extra)


def differs(case: Case, found: dict, node: Node, ref: Node, shape: Shape, evidence: str) -> Verdict:
    """An answer equal at the sample points whose difference does not vanish somewhere else."""
    index = found["entry"]
    answer, _ = entries(node)
    ref_entries, _ = entries(ref)
    where = "" if not shape else f"entry ({index // shape[1] + 1}, {index % shape[1] + 1}): "
    text = where + "not equivalent to the expected answer on the whole domain of its symbols"
    if case.question.policy.counterexample:
        text += counterexample(found["point"], found["value"], ref_entries[index], answer[index])
    ok = [o != "differs" for o in found["outcomes"]]
    fraction = 0
    if case.question.policy.partial == "entries" and shape:
        fraction = entry_fraction(ok, [not _is_zero_tree(e) for e in ref_entries])
    return awarded(case, fraction, [text], evidence + "; symbolic: the difference does not vanish")


def _is_zero_tree(node):
    return node.op == "Int" and int(node.value) == 0


def _proportional(a, r):
    import sympy as sp

    residual_of = lambda e: e.lhs - e.rhs if isinstance(e, sp.Equality) else e  # noqa: E731
    rows_a = [residual_of(e) for e in (a if isinstance(a, (sp.MatrixBase, list)) else [a])]
    rows_r = [residual_of(e) for e in (r if isinstance(r, (sp.MatrixBase, list)) else [r])]
    constants = {s for s in sp.Matrix(rows_r).free_symbols if s.is_positive}
    for x, y in zip(rows_a, rows_r):
        ratio = sp.simplify(x / y)
        if ratio == 0 or not ratio.free_symbols <= constants or ratio.has(sp.Derivative, sp.Function):
            return False
    return True
