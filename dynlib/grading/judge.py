"""The equivalence engine: is a student's answer the reference answer, in any form?

Decision by numbers over the whole domain, then by symbols. Both sides are evaluated
at 32 unrounded random points spread over each symbol's whole declared domain, drawn
per student from the key's secret (:mod:`dynlib.grading.sampling`); an answer that
differs anywhere (beyond the question's tolerance) is wrong. One that agrees everywhere
goes to the symbolic stage (:mod:`dynlib.grading.symbolic`) under a time limit set by the
caller (:mod:`dynlib.grading.limits`): proved equal, or equal within the tolerance, it
gets full marks; a difference that does not vanish makes it wrong, with the point where
it does not. An answer under *scrutiny* (it uses a function the reference does not use,
such as ``Abs`` or ``sign``, a rapidly varying ``sin(10000*pi*M)``, or a huge power) gets
full marks only when proved, else status ``needs review`` (0 points, flagged for the
instructor); so does one whose symbolic stage runs out of time. An ordinary answer that
simplification cannot settle, but that also agrees in 40-digit arithmetic far out in the
domain, keeps its marks. Shapes are checked before values; an equation of motion may
differ from the reference by a non-zero factor that depends only on the physical
constants (the ``positive`` symbols).

When an answer is wrong the judge looks for the reason a student can act on: a
constant factor or a sign, terms missing (the answer equals the reference with one
symbol set to zero), a transposed matrix, an authored mistake from the spec (which may
carry partial points), or a symbol the question does not define.

Symbols are matched by *name*: an answer built from ``Symbol('M')`` without
assumptions is compared with a reference built from ``Symbol('M', positive=True)``.

:func:`judge_question` yields one verdict (numeric) and, if it can, a second
(symbolically confirmed) verdict.

>>> from dynlib.grading.serialize import to_tree
>>> import sympy as sp
>>> M, R = sp.symbols("M R", positive=True)
>>> q = {"name": "I_disc", "kind": "expr", "points": 2, "symbols": {"M": "positive", "R": "positive"},
...      "policy": {"floats": "allow", "unevaluated": "allow", "proof_required": False,
...                 "counterexample": True, "partial": "none"},
...      "properties": [], "tolerance": {"rtol": 1e-7, "atol": 1e-10}, "mistakes": []}
>>> ref = {"tree": to_tree(M * R**2 / 2), "mistakes": []}
>>> m, r = sp.symbols("M R")  # no assumptions: still the same symbols by name
>>> verdicts = list(judge_question(q, ref, to_tree(m * r * r / 2), {"seed": 1}))
>>> verdicts[-1]["points"], verdicts[-1]["evidence"]
(2, 'numeric (32 points) and symbolic')
>>> v = list(judge_question(q, ref, to_tree(m * r**2), {"seed": 1}))[-1]
>>> v["points"], v["feedback"]
(0, ['off by a factor of 2'])
"""

import hashlib
import random

from . import feedback as fb
from . import sampling, symbolic
from .domain import Domain, derivative_name
from .status import Status
from .trees import TreeError, evaluate, fit_shape, has_op, parse, symbol_names, to_sympy, walk

OSCILLATING = ("sin", "cos", "tan", "cot", "sec", "csc", "sinh", "cosh", "tanh", "exp")
HIGH_FREQUENCY = 100  # a number this large inside sin(...) or exp(...) makes it vary too fast to sample
HUGE_POWER = 12


def judge_question(question, reference, answer, context):
    """Yield verdict dicts for one question; the last one yielded is the best evidence.

    ``reference`` comes from the key (trusted); ``answer`` is raw untrusted data (a tree,
    or for a ``function`` question the list of probe results); ``context`` holds the
    grading ``seed``, per-student ``params`` (name -> number) and, for functions, the
    ``probes`` (indices into the reference probe pool) that were called.
    """
    judge = _Judge(question, reference, context)
    try:
        yield from judge.run(answer)
    except TreeError as err:
        yield judge.verdict(0, Status.INVALID, [f"could not read your answer: {fb.clean_text(err)}"])


class _Judge:
    def __init__(self, question, reference, context):
        self.q = question
        self.ref = reference
        self.ctx = context
        self.tol = question["tolerance"]
        self.policy = question["policy"]
        # only this question's parameters: another question's values never reach its feedback
        self.params = {k: float(v) for k, v in context.get("params", {}).items() if k in question["symbols"]}
        seed_text = f"{context.get('seed', 0)}:{question['name']}"
        self.rng = random.Random(hashlib.sha256(seed_text.encode()).hexdigest())

    def verdict(self, points, status, messages, evidence=""):
        return {
            "question": self.q["name"],
            "points": points,
            "max_points": self.q["points"],
            "status": status,
            "feedback": fb.cap(messages),
            "evidence": evidence,
        }

    # -- pipeline -------------------------------------------------------------

    def run(self, raw):
        kind = self.q["kind"]
        if kind == "function":
            yield self.judge_function(raw)
            return
        if kind == "array":
            yield self.judge_array(parse(raw))
            return
        node = parse(raw)
        early = self.screen(node)
        if early:
            yield early
            return
        node = self.resolve_unevaluated(node)
        if isinstance(node, dict):
            yield node
            return
        ref = parse(self.ref["tree"])
        ref_entries, ref_shape = self.entries(ref)
        if kind != "equation":
            node = fit_shape(node, ref_shape)
        entries, shape = self.entries(node)
        if entries is None:
            yield self.verdict(0, Status.INCORRECT, [self.expected_text(ref_shape, node)])
            return
        if shape != ref_shape:
            yield self.verdict(
                0, Status.INCORRECT, [f"expected {self.shape_text(ref_shape)}, got {self.shape_text(shape)}"]
            )
            return
        unknown = self.unknown_symbols(entries)
        if unknown:
            used = set().union(*(symbol_names(e) for e in entries))
            yield self.verdict(0, Status.INCORRECT, fb.symbol_feedback(unknown, self.allowed_names(), used))
            return
        points = self.sample_points()
        if kind == "equation":
            verdict, confirm = self.compare_equations(entries, ref_entries, points)
        else:
            verdict, confirm = self.compare_entries(entries, ref_entries, shape, points)
        if not (confirm and verdict["status"] == Status.CORRECT):
            yield verdict
            return
        reasons = self.scrutiny(entries, ref_entries)
        # under scrutiny, the numeric verdict alone is not enough: if the symbolic stage
        # never reports (out of time), this provisional verdict is the one that stands
        yield self.needs_review(reasons, verdict["evidence"]) if reasons else verdict
        try:
            yield self.confirm(node, ref, verdict, reasons, points, shape)
        except (TreeError, TypeError, ValueError, ArithmeticError, RecursionError, AttributeError):
            if self.policy["proof_required"]:
                yield self.verdict(
                    0,
                    Status.UNPROVEN,
                    [
                        "your answer agrees at every sample point but could not be "
                        "proved equal symbolically; simplify it"
                    ],
                    verdict["evidence"],
                )
            elif not reasons:  # under scrutiny, the provisional 'needs review' stands
                yield {**verdict, "evidence": verdict["evidence"] + "; symbolic check failed"}

    def needs_review(self, reasons, evidence):
        why = "; ".join(reasons)
        return self.verdict(
            0,
            Status.NEEDS_REVIEW,
            [
                f"your answer agrees with the expected one at every sample point, but {why}, and the grader could "
                "not prove it equal; your instructor will review it (simplify it to avoid this)"
            ],
            evidence + "; not proved symbolically; needs review",
        )

    def scrutiny(self, entries, ref_entries):
        """Why an answer that agrees at every sample point still needs a proof (empty if it does not)."""

        def functions(nodes):
            return {n.value if n.op == "Fn" else n.op for e in nodes for n in walk(e) if n.op in ("Fn", "Piecewise")}

        def powers(nodes):
            return {
                _size(n.args[1])
                for e in nodes
                for n in walk(e)
                if n.op == "Pow" and n.args[1].op in ("Int", "Rat", "Flt")
            }

        reasons = []
        new = sorted(functions(entries) - functions(ref_entries))
        if new:
            reasons.append(f"it uses {', '.join(new)}, which the expected answer does not")
        fast = sorted(
            {
                n.value
                for e in entries
                for n in walk(e)
                if n.op == "Fn" and n.value in OSCILLATING and self.largest_number(n) >= HIGH_FREQUENCY
            }
        )
        if fast:
            reasons.append(f"it has a rapidly varying {', '.join(fast)}")
        ref_powers = powers(ref_entries)
        if any(p > HUGE_POWER and p not in ref_powers for p in powers(entries)):
            reasons.append(f"it raises something to a power above {HUGE_POWER}")
        return reasons

    @staticmethod
    def largest_number(node):
        return max((_size(n) for n in walk(node) if n.op in ("Int", "Rat", "Flt")), default=0.0)

    def screen(self, node):
        if node.op == "Unanswered":
            return self.verdict(0, Status.UNANSWERED, [f"no answer: {self.q['name']} is not set"])
        if node.op == "Err":
            return self.verdict(0, Status.INVALID, [f"could not read your answer: {fb.clean_text(node.value)}"])
        if self.policy["floats"] == "deny" and has_op(node, "Flt"):
            return self.verdict(
                0,
                Status.INCORRECT,
                [
                    "your answer contains floating-point numbers; write exact "
                    "numbers (e.g. sp.Rational(1, 2) instead of 0.5)"
                ],
            )
        return None

    def resolve_unevaluated(self, node):
        pending = [n for n in walk(node) if n.op == "Integral" or (n.op == "Der" and not self._time_derivative(n))]
        if not pending:
            return node
        what = "integral" if pending[0].op == "Integral" else "derivative"
        if self.policy["unevaluated"] == "deny":
            return self.verdict(
                0, Status.INCORRECT, [f"your answer contains an unevaluated {what}; call .doit() on it"]
            )
        from .serialize import to_tree

        done = to_sympy(node, self.sympy_symbols()).doit()
        return parse(to_tree(done))

    @staticmethod
    def _time_derivative(n):
        return n.args[0].op == "Undef" and len(n.value) == 1

    # -- shapes and symbols -----------------------------------------------------

    def entries(self, node):
        """Flatten an answer into scalar entries and a shape; (None, None) if it has no such form.

        Call :func:`~dynlib.grading.trees.fit_shape` first, so that a list of lists or a 1x1
        matrix is already in the reference's form."""
        if node.op == "Mat":
            return list(node.args), node.value
        if node.op == "List":
            if any(a.op in ("Mat", "List", "Arr") for a in node.args):
                return None, None
            return list(node.args), (len(node.args), 1)
        if node.op in ("Arr", "Unanswered", "Err"):
            return None, None
        return [node], ()

    def expected_text(self, ref_shape, node):
        got = {"Arr": "a NumPy array", "List": "a list of lists"}.get(node.op, f"a {node.op}")
        return f"expected {self.shape_text(ref_shape)}, got {got}; build it with sp.Matrix(...)"

    @staticmethod
    def shape_text(shape):
        if shape == ():
            return "a single expression"
        return f"a {shape[0]}x{shape[1]} matrix"

    def allowed_names(self):
        names = set(self.q["symbols"]) - set(self.params)
        return names

    def unknown_symbols(self, entries):
        used = set().union(*(symbol_names(e) for e in entries))
        return used - self.allowed_names()

    def sympy_symbols(self):
        symbols = {name: Domain.of(dom).sympy_symbol(name) for name, dom in self.q["symbols"].items()}
        return {name: symbol for name, symbol in symbols.items() if symbol is not None}

    # -- sampling ---------------------------------------------------------------

    def sample_points(self):
        """Environments over the whole domain, in groups with the 'positive' constants fixed."""
        return sampling.sample_points(self.q["symbols"], self.params, self.rng)

    def values(self, node, points):
        out = []
        for env in points:
            try:
                out.append(evaluate(node, env))
            except (ArithmeticError, ValueError) as err:
                if isinstance(err, TreeError) and "no value" not in str(err):
                    raise
                out.append(None)
        return out

    def close(self, a, r, scale):
        return a is not None and abs(a - r) <= self.tol["atol"] + self.tol["rtol"] * scale

    # -- expressions and matrices ----------------------------------------------------

    def compare_entries(self, entries, ref_entries, shape, points):
        ref_vals = [self.values(e, points) for e in ref_entries]
        keep = [i for i in range(len(points)) if all(v[i] is not None for v in ref_vals)]
        if len(keep) < 3:
            return self.verdict(
                0, Status.ERROR, ["the grader could not evaluate the reference (tell your instructor)"]
            ), False
        points = [points[i] for i in keep]
        ref_vals = [[v[i] for i in keep] for v in ref_vals]
        ans_vals = [[v[i] for i in keep] for v in (self.values(e, points) for e in entries)]
        scales = [max(abs(v[i]) for v in ref_vals) for i in range(len(points))]
        ok = [all(self.close(a[i], r[i], scales[i]) for i in range(len(points))) for a, r in zip(ans_vals, ref_vals)]
        evidence = f"numeric ({len(points)} points)"
        if all(ok):
            return self.verdict(self.q["points"], Status.CORRECT, [], evidence), True
        mistake = self.match_mistake(ans_vals, points, scales)
        if mistake:
            return mistake, False
        messages = self.diagnose(entries, ans_vals, ref_vals, ref_entries, shape, points, scales, ok)
        nonzero = [any(abs(v) > self.tol["atol"] for v in r) for r in ref_vals]
        fraction = self.entry_fraction(ok, nonzero) if self.policy["partial"] == "entries" else 0
        points_awarded = round(self.q["points"] * fraction, 4)
        status = Status.PARTIAL if points_awarded > 0 else Status.INCORRECT
        return self.verdict(points_awarded, status, messages, evidence), False

    @staticmethod
    def entry_fraction(ok, nonzero):
        """Credit per entry, earned on the entries that are not zero in the reference; the zero
        entries only take credit away when wrong (a matrix of zeros earns nothing)."""
        hits = [good for good, nz in zip(ok, nonzero) if nz]
        zeros = [good for good, nz in zip(ok, nonzero) if not nz]
        if not hits:
            return sum(ok) / len(ok)
        return (sum(hits) / len(hits)) * (sum(zeros) / len(zeros) if zeros else 1.0)

    def diagnose(self, entries, ans_vals, ref_vals, ref_entries, shape, points, scales, ok):
        messages = []
        factor = self.common_factor(ans_vals, ref_vals, scales)
        if factor is not None and self.meaningful_factor(factor, ref_entries):
            return [fb.describe_factor(factor)]
        if shape and shape[0] == shape[1] and self.is_transpose(ans_vals, ref_vals, shape, scales):
            return ["your matrix is the transpose of the expected one"]
        if "symmetric" in self.q["properties"] and shape and not self.is_transpose(ans_vals, ans_vals, shape, scales):
            messages.append("your matrix is not symmetric, but it should be")
        for index, (a, r, good) in enumerate(zip(ans_vals, ref_vals, ok)):
            if good:
                continue
            where = "" if not shape else f"entry ({index // shape[1] + 1}, {index % shape[1] + 1}): "
            reason = self.entry_reason(a, r, ref_entries[index], points, scales)
            messages.append(where + reason)
            if len(messages) >= 4:
                messages.append("(more entries differ)")
                break
        return messages

    def meaningful_factor(self, factor, ref_entries):
        """A factor tells something when the answer has symbols, or when it is a simple fraction."""
        if any(symbol_names(e) - set(self.params) for e in ref_entries):
            return True
        return fb.is_simple(factor)

    def entry_reason(self, a, r, ref_entry, points, scales):
        factor = self.common_factor([a], [r], scales)
        if factor is not None and self.meaningful_factor(factor, [ref_entry]):
            return fb.describe_factor(factor)
        missing = self.missing_term(a, ref_entry, points, scales, proportional=False)
        if missing:
            return missing
        text = "not equivalent to the expected answer"
        if self.policy["counterexample"]:
            bad = next(i for i in range(len(points)) if not self.close(a[i], r[i], scales[i]))
            text += self.counterexample(points[bad], a[bad], ref_entry)
        return text

    def counterexample(self, env, value, ref_entry, answer_entry=None):
        """'; at M = 2.1, R = 0.3 your answer is 5' over the names the entry uses, nothing else."""
        names = symbol_names(ref_entry) | self.derivative_names(ref_entry)
        if answer_entry is not None:
            names |= symbol_names(answer_entry) | self.derivative_names(answer_entry)
        names |= {n for n in env if n.rstrip("'") in names}
        shown = {k: v for k, v in env.items() if k in names}
        text = "undefined" if value is None else fb.format_value(value)
        where = f"at {fb.format_point(shown)} " if shown else ""
        return f"; {where}your answer is {text}, which differs from the expected value"

    def common_factor(self, ans_vals, ref_vals, scales):
        """A real constant c with answer = c * reference everywhere, or None."""
        ratios = []
        for a, r in zip(ans_vals, ref_vals):
            for i, (x, y) in enumerate(zip(a, r)):
                if x is None:
                    return None
                if abs(y) > 1e-9 * max(scales[i], 1e-30):
                    ratios.append(x / y)
                elif abs(x) > self.tol["atol"] + 1e-6 * scales[i]:
                    return None
        if not ratios:
            return None
        c = ratios[0]
        if all(abs(z - c) <= 1e-6 * max(1.0, abs(c)) for z in ratios) and abs(c.imag) < 1e-9:
            return None if abs(c.real - 1) < 1e-6 else c.real
        return None

    def is_transpose(self, ans_vals, ref_vals, shape, scales):
        n = shape[0]
        for i in range(n):
            for j in range(n):
                a, r = ans_vals[i * n + j], ref_vals[j * n + i]
                if not all(self.close(a[k], r[k], scales[k]) for k in range(len(scales))):
                    return False
        return True

    def missing_term(self, a, ref_entry, points, scales, proportional):
        """'missing the terms that contain g' when the answer is the reference with g = 0."""
        for name in sorted(symbol_names(ref_entry) | self.derivative_names(ref_entry)):
            zeroed = [{**env, name: 0.0} for env in points]
            r0 = self.values(ref_entry, zeroed)
            if any(v is None for v in r0) or all(abs(v) < 1e-12 for v in r0):
                continue
            if proportional:
                hit = self.group_ratio_ok(a, r0, points)
            else:
                hit = all(self.close(a[i], r0[i], scales[i]) for i in range(len(points)))
            if hit:
                return f"your answer is missing the terms that contain {fb.describe_name(name)}"
        return None

    def derivative_names(self, node):
        names = set()
        for n in walk(node):
            if n.op == "Der" and self._time_derivative(n):
                names.add(derivative_name(n.args[0].value, n.value[0][1]))
        return names

    def match_mistake(self, ans_vals, points, scales):
        for mistake in self.ref.get("mistakes", []):
            tree = parse(mistake["tree"])
            m_entries, _ = self.entries(tree)
            m_vals = [self.values(e, points) for e in m_entries]
            if len(m_vals) != len(ans_vals) or any(None in v for v in m_vals):
                continue
            if all(self.close(a[i], m[i], scales[i]) for a, m in zip(ans_vals, m_vals) for i in range(len(points))):
                awarded = min(mistake.get("points", 0), self.q["points"])
                return self.verdict(
                    awarded,
                    Status.PARTIAL if awarded else Status.INCORRECT,
                    [mistake["feedback"]],
                    f"numeric ({len(points)} points), authored mistake",
                )
        return None

    # -- equations ---------------------------------------------------------------------

    def residuals(self, entries):
        return [self._residual(e) for e in entries]

    @staticmethod
    def _residual(node):
        from .trees import Node

        if node.op == "Eq":
            lhs, rhs = node.args
            return Node("Add", (lhs, Node("Mul", (Node("Int", value="-1"), rhs))))
        return node

    def group_ratio_ok(self, a, r, points):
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

    def compare_equations(self, entries, ref_entries, points):
        ans = self.residuals(entries)
        ref = self.residuals(ref_entries)
        evidence = f"numeric ({len(points)} points, up to a non-zero factor)"
        ref_vals = [self.values(e, points) for e in ref]
        ans_vals = [self.values(e, points) for e in ans]
        ok = [self.group_ratio_ok(a, r, points) for a, r in zip(ans_vals, ref_vals)]
        if all(ok):
            return self.verdict(self.q["points"], Status.CORRECT, [], evidence), True
        for mistake in self.ref.get("mistakes", []):
            m_entries, _ = self.entries(parse(mistake["tree"]))
            m_vals = [self.values(e, points) for e in self.residuals(m_entries)]
            if len(m_vals) == len(ans_vals) and all(
                self.group_ratio_ok(a, m, points) for a, m in zip(ans_vals, m_vals)
            ):
                awarded = min(mistake.get("points", 0), self.q["points"])
                return self.verdict(
                    awarded, Status.PARTIAL if awarded else Status.INCORRECT, [mistake["feedback"]], evidence
                ), False
        messages = []
        for index, (a, good) in enumerate(zip(ans_vals, ok)):
            if good:
                continue
            where = f"equation {index + 1}: " if len(ans) > 1 else ""
            reason = self.missing_term(a, ref[index], points, None, proportional=True)
            messages.append(where + (reason or "not equivalent to the expected equation (even up to a factor)"))
        fraction = sum(ok) / len(ok) if self.policy["partial"] == "rows" else 0
        awarded = round(self.q["points"] * fraction, 4)
        return self.verdict(awarded, Status.PARTIAL if awarded else Status.INCORRECT, messages, evidence), False

    # -- symbolic confirmation ------------------------------------------------------------

    def confirm(self, node, ref, numeric, reasons, points, shape):
        """The verdict after the symbolic stage, for an answer that passed the numeric one."""
        import sympy as sp

        table = self.sympy_symbols()
        a, r = to_sympy(node, table), to_sympy(ref, table)
        subs = {table[k]: sp.nsimplify(v) for k, v in self.ctx.get("params", {}).items() if k in table}
        if subs:
            r = r.subs(subs)
        evidence = numeric["evidence"]
        far = sampling.far_points(self.q["symbols"], self.params, self.rng)
        if self.q["kind"] == "equation":
            found = {"outcome": "proved" if self._proportional(a, r) else "undecided"}
        else:
            flat = lambda x: list(x) if isinstance(x, (sp.MatrixBase, list)) else [x]  # noqa: E731
            near = points[: sampling.STATES * 2]
            switches = symbolic.switch_points(flat(a) + flat(r), self.q["symbols"], near) if reasons else []
            found = symbolic.compare(flat(a), flat(r), self.tol, far + near + switches)
        outcome = found["outcome"]
        if outcome == "proved":
            return {**numeric, "evidence": evidence + " and symbolic"}
        if outcome == "differs":
            return self.differs(found, node, ref, shape, evidence)
        if self.policy["proof_required"]:
            return self.verdict(
                0,
                Status.UNPROVEN,
                ["your answer agrees at every sample point but could not be proved equal symbolically; simplify it"],
                evidence + "; not proved",
            )
        if outcome == "within tolerance":
            return {**numeric, "evidence": evidence + " and symbolic (equal within the tolerance)"}
        if reasons:
            return self.needs_review(reasons, evidence)
        extra = "" if self.q["kind"] == "equation" else f", equal in high precision at {len(far)} far points"
        return {**numeric, "evidence": evidence + "; symbolic check inconclusive" + extra}

    def differs(self, found, node, ref, shape, evidence):
        """An answer equal at the sample points whose difference does not vanish somewhere else."""
        index = found["entry"]
        entries, _ = self.entries(node)
        ref_entries, _ = self.entries(ref)
        where = "" if not shape else f"entry ({index // shape[1] + 1}, {index % shape[1] + 1}): "
        text = where + "not equivalent to the expected answer on the whole domain of its symbols"
        if self.policy["counterexample"]:
            text += self.counterexample(found["point"], found["value"], ref_entries[index], entries[index])
        ok = [o != "differs" for o in found["outcomes"]]
        fraction = 0
        if self.policy["partial"] == "entries" and shape:
            fraction = self.entry_fraction(ok, [not self.is_zero_tree(e) for e in ref_entries])
        awarded = round(self.q["points"] * fraction, 4)
        return self.verdict(
            awarded,
            Status.PARTIAL if awarded else Status.INCORRECT,
            [text],
            evidence + "; symbolic: the difference does not vanish",
        )

    @staticmethod
    def is_zero_tree(node):
        return node.op == "Int" and int(node.value) == 0

    def _proportional(self, a, r):
        import sympy as sp

        residual = lambda e: e.lhs - e.rhs if isinstance(e, sp.Equality) else e  # noqa: E731
        rows_a = [residual(e) for e in (a if isinstance(a, (sp.MatrixBase, list)) else [a])]
        rows_r = [residual(e) for e in (r if isinstance(r, (sp.MatrixBase, list)) else [r])]
        constants = {s for s in sp.Matrix(rows_r).free_symbols if s.is_positive}
        for x, y in zip(rows_a, rows_r):
            ratio = sp.simplify(x / y)
            if ratio == 0 or not ratio.free_symbols <= constants or ratio.has(sp.Derivative, sp.Function):
                return False
        return True

    # -- arrays and functions --------------------------------------------------------------

    def as_array(self, node):
        """(shape, values) of a numeric answer, or None."""
        if node.op == "Arr":
            return node.value
        if node.op in ("Mat", "List", "Int", "Rat", "Flt", "Const", "Add", "Mul", "Pow", "Fn"):
            entries, shape = self.entries(node)
            if entries is None:
                return None
            try:
                vals = tuple(evaluate(e, {}).real for e in entries)
            except (ArithmeticError, ValueError):
                return None
            return tuple(shape), vals
        return None

    def compare_arrays(self, got, expected):
        """(fraction of matching elements, message or None) for two (shape, values) pairs."""
        shape, values = got
        ref_shape, ref_values = expected
        squeeze = lambda s: tuple(n for n in s if n != 1)  # noqa: E731
        if squeeze(shape) != squeeze(ref_shape):
            return 0.0, f"expected an array of shape {tuple(ref_shape)}, got {tuple(shape)}"
        scale = max((abs(x) for x in ref_values), default=0.0)
        limit = self.tol["atol"] + self.tol["rtol"] * scale
        good = [abs(x - y) <= limit for x, y in zip(values, ref_values)]
        if all(good):
            return 1.0, None
        dot = sum(x * y for x, y in zip(values, ref_values) if x == x)
        norm = sum(y * y for y in ref_values)
        if norm > 0 and all(x == x for x in values):
            c = dot / norm
            if (
                all(abs(x - c * y) <= limit * max(1.0, abs(c)) for x, y in zip(values, ref_values))
                and abs(c - 1) > 1e-6
            ):
                return 0.0, fb.describe_factor(c)
        bad = good.index(False)
        shown = "nan" if values[bad] != values[bad] else f"{values[bad]:.6g}"
        return sum(good) / len(
            good
        ), f"{len(good) - sum(good)} of {len(good)} values differ (first at index {bad}: yours is {shown})"

    def judge_array(self, node):
        early = self.screen(node)
        if early:
            return early
        got = self.as_array(node)
        if got is None:
            return self.verdict(0, Status.INCORRECT, ["expected numbers (a NumPy array), got something else"])
        expected = parse(self.ref["tree"]).value
        fraction, message = self.compare_arrays(got, expected)
        if fraction == 1.0:
            return self.verdict(self.q["points"], Status.CORRECT, [], f"numeric ({len(expected[1])} values)")
        awarded = round(self.q["points"] * fraction, 4) if self.policy["partial"] == "entries" else 0
        return self.verdict(awarded, Status.PARTIAL if awarded else Status.INCORRECT, [message], "numeric")

    def judge_function(self, raw):
        if not isinstance(raw, list) or not raw:
            return self.verdict(0, Status.UNANSWERED, [f"no function {self.q['name']} to call"])
        probes = self.ctx.get("probes", [])
        if len(raw) != len(probes):
            return self.verdict(0, Status.INVALID, ["the grader did not receive one result per test input"])
        passed, messages = 0, []
        for index, result in zip(probes, raw):
            pool = self.ref["probes"][index]
            node = parse(result)
            if node.op == "Unanswered":
                return self.verdict(0, Status.UNANSWERED, [f"{self.q['name']} is not defined as a function"])
            if node.op == "Err":
                message = f"your function raised {fb.clean_text(node.value)}"
            else:
                got = self.as_array(node)
                fraction, message = (
                    (0.0, "your function did not return numbers")
                    if got is None
                    else self.compare_arrays(got, parse(pool["out"]).value)
                )
                if fraction == 1.0:
                    passed += 1
                    continue
            if not messages and self.policy["counterexample"]:
                inputs = ", ".join(
                    f"{a['name']}=[{', '.join(f'{x:.6g}' for x in v)}]" for a, v in zip(self.q["args"], pool["args"])
                )
                message += f" (for {inputs})"
            messages.append(message)
        total = len(probes)
        if passed == total:
            return self.verdict(self.q["points"], Status.CORRECT, [], f"{total} hidden test inputs")
        fraction = passed / total if self.policy["partial"] == "probes" else 0
        awarded = round(self.q["points"] * fraction, 4)
        summary = f"{passed} of {total} hidden test inputs correct"
        return self.verdict(
            awarded, Status.PARTIAL if awarded else Status.INCORRECT, [summary, *messages[:2]], "numeric"
        )


def _size(number_node):
    """|value| of a number node (infinite when it does not fit a float; 0 for NaN)."""
    try:
        size = abs(evaluate(number_node, {}))
    except ArithmeticError:
        return float("inf")
    return size if size == size else 0.0
