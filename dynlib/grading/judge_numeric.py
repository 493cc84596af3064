"""Judging the numeric kinds: ``array`` (numbers against the reference's) and ``function`` (a
student's function called on hidden inputs, its outputs against the solution's).

>>> from dynlib.grading.case import Case
>>> case = Case.of({"name": "tau", "kind": "array", "points": 2, "policy": {"partial": "entries"}},
...                {"tree": ["Arr", [3], [1.0, 2.0, 3.0]]}, {})
>>> v = next(judge_array(case, ["Arr", [3], [1.0, 2.0, 4.0]]))
>>> v.points, v.status, v.feedback
(1.3333, <Status.PARTIAL: 'partial'>, ('1 of 3 values differ (first at index 2: yours is 4)',))
"""

from collections.abc import Iterator
from typing import Any

from . import feedback as fb
from .case import Case, awarded, entries, screen, verdict
from .status import Status
from .trees import Node, evaluate, parse
from .verdict import Verdict


def as_array(node: Node) -> tuple[tuple, tuple] | None:
    """(shape, values) of a numeric answer, or None."""
    if node.op == "Arr":
        return node.value
    if node.op in ("Mat", "List", "Int", "Rat", "Flt", "Const", "Add", "Mul", "Pow", "Fn"):
        found, shape = entries(node)
        if found is None:
            return None
        try:
            vals = tuple(evaluate(e, {}).real for e in found)
        except (ArithmeticError, ValueError):
            return None
        return tuple(shape), vals
    return None


def compare_arrays(case: Case, got: tuple[tuple, tuple], expected: tuple[tuple, tuple]) -> tuple[float, str | None]:
    """(fraction of matching elements, message or None) for two (shape, values) pairs."""
    shape, numbers = got
    ref_shape, ref_numbers = expected
    squeeze = lambda s: tuple(n for n in s if n != 1)  # noqa: E731
    if squeeze(shape) != squeeze(ref_shape):
        return 0.0, f"expected an array of shape {tuple(ref_shape)}, got {tuple(shape)}"
    scale = max((abs(x) for x in ref_numbers), default=0.0)
    limit = case.question.tolerance.atol + case.question.tolerance.rtol * scale
    good = [abs(x - y) <= limit for x, y in zip(numbers, ref_numbers)]
    if all(good):
        return 1.0, None
    dot = sum(x * y for x, y in zip(numbers, ref_numbers) if x == x)
    norm = sum(y * y for y in ref_numbers)
    if norm > 0 and all(x == x for x in numbers):
        c = dot / norm
        if all(abs(x - c * y) <= limit * max(1.0, abs(c)) for x, y in zip(numbers, ref_numbers)) and abs(c - 1) > 1e-6:
            return 0.0, fb.describe_factor(c)
    bad = good.index(False)
    shown = "nan" if numbers[bad] != numbers[bad] else f"{numbers[bad]:.6g}"
    message = f"{len(good) - sum(good)} of {len(good)} values differ (first at index {bad}: yours is {shown})"
    return sum(good) / len(good), message


def judge_array(case: Case, raw: Any) -> Iterator[Verdict]:
    """Numbers: the reference's shape (size-one axes aside), every value within the tolerance."""
    node = parse(raw)
    early = screen(case, node)
    if early:
        yield early
        return
    got = as_array(node)
    if got is None:
        yield verdict(case, 0, Status.INCORRECT, ["expected numbers (a NumPy array), got something else"])
        return
    expected = parse(case.reference["tree"]).value
    fraction, message = compare_arrays(case, got, expected)
    if fraction == 1.0:
        yield verdict(case, case.question.points, Status.CORRECT, [], f"numeric ({len(expected[1])} values)")
    elif case.question.policy.partial == "entries":
        yield awarded(case, fraction, [message], "numeric")
    else:
        yield verdict(case, 0, Status.INCORRECT, [message], "numeric")


def judge_function(case: Case, raw: Any) -> Iterator[Verdict]:
    """A function: its outputs on this student's hidden inputs (``context["probes"]``, indices into
    the key's pool) against the solution's; ``raw`` is the list of the calls' result trees."""
    question = case.question
    if not isinstance(raw, list) or not raw:
        yield verdict(case, 0, Status.UNANSWERED, [f"no function {question.name} to call"])
        return
    probes = case.context.get("probes", [])
    if len(raw) != len(probes):
        yield verdict(case, 0, Status.INVALID, ["the grader did not receive one result per test input"])
        return
    passed, messages = 0, []
    for index, result in zip(probes, raw):
        pool = case.reference["probes"][index]
        node = parse(result)
        if node.op == "Unanswered":
            yield verdict(case, 0, Status.UNANSWERED, [f"{question.name} is not defined as a function"])
            return
        if node.op == "Err":
            message = f"your function raised {fb.clean_text(node.value)}"
        else:
            got = as_array(node)
            fraction, message = (
                (0.0, "your function did not return numbers")
                if got is None
                else compare_arrays(case, got, parse(pool["out"]).value)
            )
            if fraction == 1.0:
                passed += 1
                continue
        if not messages and question.policy.counterexample:
            inputs = ", ".join(
                f"{a.name}=[{', '.join(f'{x:.6g}' for x in v)}]" for a, v in zip(question.args, pool["args"])
            )
            message += f" (for {inputs})"
        messages.append(message)
    total = len(probes)
    if passed == total:
        yield verdict(case, question.points, Status.CORRECT, [], f"{total} hidden test inputs")
        return
    fraction = passed / total if question.policy.partial == "probes" else 0
    summary = f"{passed} of {total} hidden test inputs correct"
    yield awarded(case, fraction, [summary, *messages[:2]], "numeric")
