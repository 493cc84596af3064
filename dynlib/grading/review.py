"""The instructor's decisions on answers, applied without grading again.

One file in the results folder, ``reviews.csv`` (:data:`FILE`), edited in a spreadsheet, with a
header row and the columns :data:`COLUMNS`:

- ``student``, ``question``: whose answer, to which question (a student the batch finds in its
  submissions folder, a question of the key);
- ``decision``: ``accept`` or ``reject``; a row whose decision is empty is not decided yet and
  is skipped (``dynlib-grade report`` writes the undecided "needs review" answers in this form to
  ``report/reviews-todo.csv``, to paste in);
- ``points``: for ``accept``, the points given (empty: the question's full points; fewer give
  partial credit); for ``reject``, empty or 0;
- ``note``: a sentence for the student (optional); it is added to the question's feedback.

``dynlib-grade grade`` reads the file before it grades anything (a row naming an unknown student or
question, a decision it does not know, points that are not a number, below 0 or above the
question's, or a second row for the same answer is an error naming the file and the line), and
after grading applies every decision to the stored results (:func:`apply_reviews`): the
question's ``points`` and ``status`` become the decision's, its ``feedback`` says so, the judge's
own verdict stays beside it under ``judge`` and the decision under ``review``. Applying is
idempotent and undone when a row is removed, since the judge's verdict is kept.

>>> decisions = parse_reviews("student,question,decision,points,note\\nalice,I,accept,,fine\\n",
...                           {"alice"}, {"I": 2}, "reviews.csv")
>>> decisions["alice", "I"].points, decisions["alice", "I"].line
(2.0, 2)
>>> result = {"student": "alice", "score": 0, "questions": [
...     {"question": "I", "points": 0, "max_points": 2, "status": "needs review", "feedback": [], "evidence": "x"}]}
>>> reviewed = apply_reviews(result, decisions)
>>> reviewed["score"], str(reviewed["questions"][0]["status"]), reviewed["questions"][0]["judge"]["status"]
(2.0, 'correct', 'needs review')
>>> apply_reviews(reviewed, {}) == result
True
"""

import csv
import io
import math
from collections.abc import Collection, Mapping
from dataclasses import dataclass

from .i18n import say
from .status import Status

FILE = "reviews.csv"
COLUMNS = ("student", "question", "decision", "points", "note")
DECISIONS = ("accept", "reject")
# What a reviewed entry keeps of the judge's verdict.
JUDGED = ("points", "status", "feedback", "evidence")


@dataclass(frozen=True)
class Decision:
    student: str
    question: str
    decision: str  # one of DECISIONS
    points: float  # the points given, resolved (accept without points: the question's)
    note: str
    line: int  # the line of the file it is on (the header is line 1)


def read_reviews(
    path: str, students: Collection[str], questions: Mapping[str, float]
) -> dict[tuple[str, str], Decision]:
    """The decisions in the file ``path`` (none when it does not exist), checked against the
    ``students`` and the ``questions`` (name -> points); ValueError naming the line otherwise."""
    try:
        with open(path, encoding="utf-8-sig", newline="") as handle:  # -sig: a spreadsheet's byte-order mark
            text = handle.read()
    except FileNotFoundError:
        return {}
    return parse_reviews(text, students, questions, path)


def parse_reviews(
    text: str, students: Collection[str], questions: Mapping[str, float], path: str = FILE
) -> dict[tuple[str, str], Decision]:
    """The decisions in ``text`` (the file's content), as :func:`read_reviews`."""
    reader = csv.reader(io.StringIO(text))
    header = [name.strip().lower() for name in next(reader, [])]
    missing = [name for name in COLUMNS[:3] if name not in header]
    if missing:
        raise ValueError(
            f"{path} line 1: expected the columns {', '.join(COLUMNS)} (points and note may be left out), "
            f"got {', '.join(header) or 'nothing'}"
        )
    decisions = {}
    for row in reader:
        line = reader.line_num
        if len(row) > len(header) and any(cell.strip() for cell in row[len(header) :]):
            raise ValueError(
                f"{path} line {line}: {len(row)} cells, but the header has {len(header)} columns "
                "(put a note that holds a comma in double quotes)"
            )
        cells = {name: (row[i].strip() if i < len(row) else "") for i, name in enumerate(header)}
        if not any(cells.values()):
            continue
        found = _decision(cells, line, students, questions, path)
        if found is None:
            continue
        earlier = decisions.get((found.student, found.question))
        if earlier is not None:
            raise ValueError(
                f"{path} line {line}: a second decision on {found.question} of {found.student!r} "
                f"(the first is on line {earlier.line})"
            )
        decisions[found.student, found.question] = found
    return decisions


def _decision(cells, line, students, questions, path):
    where = f"{path} line {line}"
    student, question = cells.get("student", ""), cells.get("question", "")
    decision, text, note = cells.get("decision", "").lower(), cells.get("points", ""), cells.get("note", "")
    if student not in students:
        raise ValueError(f"{where}: no submission of a student {student!r} in this batch")
    if question not in questions:
        raise ValueError(f"{where}: no question {question!r} in the key (its questions: {', '.join(questions)})")
    if not decision:
        return None  # not decided yet
    if decision not in DECISIONS:
        raise ValueError(f"{where}: decision must be accept or reject, got {cells.get('decision')!r}")
    most = questions[question]
    try:
        points = float(text) if text else (most if decision == "accept" else 0.0)
    except ValueError:
        raise ValueError(f"{where}: points must be a number, got {text!r}") from None
    if not math.isfinite(points) or points < 0 or points > most:
        raise ValueError(f"{where}: points must be between 0 and {most} (the points of {question}), got {text!r}")
    if decision == "reject" and points != 0:
        raise ValueError(f"{where}: a rejected answer gets 0 points, got {text!r} (accept it to give points)")
    return Decision(student, question, decision, float(points), note, line)


def judged(entry: Mapping) -> dict:
    """A question's entry as the judge left it: without a decision applied to it."""
    restored = {k: v for k, v in entry.items() if k not in ("judge", "review")}
    restored.update(entry.get("judge", {}))
    return restored


def apply_reviews(result: Mapping, decisions: Mapping[tuple[str, str], Decision]) -> dict:
    """``result`` with the decisions on its answers applied (and any earlier decision no longer
    in ``decisions`` undone); its feedback in the result's ``language``."""
    entries = []
    for entry in result.get("questions", []):
        entry = judged(entry)
        decision = decisions.get((result["student"], entry["question"]))
        if decision is not None:
            entry = _decided(entry, decision, result.get("language"))
        entries.append(entry)
    score = round(sum(e["points"] for e in entries), 4)
    return {**result, "questions": entries, "score": score}


def _decided(entry, decision, language):
    most = entry["max_points"]
    status = Status.CORRECT if decision.points >= most else Status.PARTIAL if decision.points > 0 else Status.INCORRECT
    message = (
        "reviewed by the instructor: accepted ({points} of {max_points} points)"
        if decision.decision == "accept"
        else "reviewed by the instructor: rejected ({points} of {max_points} points)"
    )
    feedback = [say(message, language, points=number(decision.points), max_points=number(most))]
    return {
        **entry,
        "points": decision.points,
        "status": status,
        "feedback": feedback + ([decision.note] if decision.note else []),
        "judge": {k: entry.get(k) for k in JUDGED},
        "review": {
            "decision": decision.decision,
            "points": decision.points,
            "note": decision.note,
            "line": decision.line,
        },
    }


def number(x: float) -> str:
    """Points as people write them: ``9``, ``8.25``.

    >>> number(9.0), number(8.25)
    ('9', '8.25')
    """
    return f"{x:g}"
