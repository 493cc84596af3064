"""What a result keeps of each answer, for the report after grading (:mod:`dynlib.grading.report`).

A question's entry in ``submissions/<student>.json`` gains ``kind`` (the question's) and
``answer``: the student's answer tree as the kernel sent it (format in :mod:`dynlib.grading.wire`;
untrusted data, read back only through :func:`dynlib.grading.trees.parse`), or, for a
``function``, its outputs on the hidden inputs (no form to show, but what the copy pass of
:mod:`dynlib.grading.copies` compares), unless the student left it unanswered. A tree longer than
:data:`MAX_ANSWER_CHARS` characters of JSON is left out, and ``answer_omitted`` gives its length.
An answer that is one of the key's authored mistakes gains ``mistake``: that mistake's index in
the question's ``mistakes``, so the report can count authored mistakes whatever language their
feedback was translated into.

>>> key = {"spec": {"questions": [{"name": "I", "kind": "expr"}]},
...        "references": {"I": {"mistakes": [{"feedback": "off by 2", "points": 0}]}}}
>>> verdict = {"question": "I", "points": 0, "status": "incorrect", "feedback": ["off by 2"]}
>>> entry = keep_answers([verdict], {"answers": {"I": ["Sym", "M"]}}, key)[0]
>>> entry["kind"], entry["answer"], entry["mistake"]
('expr', ['Sym', 'M'], 0)
"""

import json
from collections.abc import Mapping, Sequence

from . import feedback as fb
from .status import Status

MAX_ANSWER_CHARS = 100_000  # a larger answer is judged, but neither kept, shown nor compared


def keep_answers(verdicts: Sequence[Mapping], payload: object, key: Mapping) -> list[dict]:
    """``verdicts`` (before their feedback is translated), each with its answer and its authored
    mistake added (see the module's doc); ``payload`` is what the kernel sent."""
    payload = payload if isinstance(payload, Mapping) else {}
    tables = {table: payload.get(table) for table in ("answers", "calls")}
    tables = {table: value if isinstance(value, Mapping) else {} for table, value in tables.items()}
    kinds = {q["name"]: q["kind"] for q in key["spec"]["questions"]}
    kept = []
    for verdict in verdicts:
        entry = dict(verdict)
        name = entry["question"]
        kind = entry["kind"] = kinds.get(name)
        tree = tables["calls" if kind == "function" else "answers"].get(name)
        if tree is not None and tree != ["Unanswered"]:
            text = json.dumps(tree)
            if len(text) <= MAX_ANSWER_CHARS:
                entry["answer"] = tree
            else:
                entry["answer_omitted"] = f"{len(text)} characters"
        index = mistake_index(entry, key["references"].get(name, {}))
        if index is not None:
            entry["mistake"] = index
        kept.append(entry)
    return kept


def mistake_index(verdict: Mapping, reference: Mapping) -> int | None:
    """The index of the authored mistake whose verdict this is (its feedback, as the judge
    caps it, and its points), or None."""
    if verdict.get("status") not in (Status.INCORRECT, Status.PARTIAL):
        return None
    for index, mistake in enumerate(reference.get("mistakes", [])):
        if list(verdict.get("feedback", [])) == fb.cap([mistake["feedback"]]) and verdict.get("points") == min(
            mistake.get("points", 0), verdict.get("max_points", mistake.get("points", 0))
        ):
            return index
    return None
