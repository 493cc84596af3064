"""What a result keeps of each answer, for the report after grading (:mod:`dynlib.grading.report`).

A question's entry in ``submissions/<student>.json`` gains ``answer``: the student's answer
tree as the kernel sent it (format in :mod:`dynlib.grading.wire`; untrusted data, read back only
through :func:`dynlib.grading.trees.parse`), unless the question is a ``function`` (its answer is
the outputs on hidden inputs, not a form) or the student left it unanswered. A tree longer than
:data:`MAX_ANSWER_CHARS` characters of JSON is left out, and ``answer_omitted`` gives its length.
An answer that is one of the key's authored mistakes gains ``mistake``: that mistake's index in
the question's ``mistakes``, so the report can count authored mistakes whatever language their
feedback was translated into.

>>> key = {"spec": {"questions": [{"name": "I", "kind": "expr"}]},
...        "references": {"I": {"mistakes": [{"feedback": "off by 2", "points": 0}]}}}
>>> verdict = {"question": "I", "points": 0, "status": "incorrect", "feedback": ["off by 2"]}
>>> keep_answers([verdict], {"answers": {"I": ["Sym", "M"]}}, key)[0]
{'question': 'I', 'points': 0, 'status': 'incorrect', 'feedback': ['off by 2'], 'answer': ['Sym', 'M'], 'mistake': 0}
"""

import json
from collections.abc import Mapping, Sequence

from . import feedback as fb
from .status import Status

MAX_ANSWER_CHARS = 20_000


def keep_answers(verdicts: Sequence[Mapping], payload: object, key: Mapping) -> list[dict]:
    """``verdicts`` (before their feedback is translated), each with its answer and its authored
    mistake added (see the module's doc); ``payload`` is what the kernel sent."""
    answers = payload.get("answers") if isinstance(payload, Mapping) else None
    answers = answers if isinstance(answers, Mapping) else {}
    kinds = {q["name"]: q["kind"] for q in key["spec"]["questions"]}
    kept = []
    for verdict in verdicts:
        entry = dict(verdict)
        name = entry["question"]
        tree = answers.get(name)
        if kinds.get(name) != "function" and tree is not None and tree != ["Unanswered"]:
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
