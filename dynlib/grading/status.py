"""Every status the grader writes, as one enum: of a question's verdict, a run, a cell, a submission.

A status is a :class:`~enum.StrEnum`: each member *is* the string that results files, the
gradebook's ``status`` column and Gradescope's output have always held (``"needs review"``,
``"kernel died"``), so ``json.dumps`` writes it unchanged and a result written by an older
grader reads back as the same member (``Status("graded")``). Which member may stand where:

- a question's verdict (:mod:`~dynlib.grading.judge`, :mod:`~dynlib.grading.limits`):
  :data:`VERDICT`, or the run's status when the notebook could not be run;
- a run of a notebook (:mod:`~dynlib.grading.runner`): :data:`RUN`;
- a cell of that run: :data:`CELL`;
- a submission in the gradebook (:mod:`~dynlib.grading.batch`): ``graded``, a run's status
  other than ``ok``, or :data:`UNRUNNABLE`.

>>> Status("needs review") is Status.NEEDS_REVIEW, Status.KERNEL_DIED == "kernel died"
(True, True)
>>> import json; json.dumps({"status": Status.GRADED})
'{"status": "graded"}'
"""

from enum import StrEnum


class Status(StrEnum):
    # a question's verdict
    CORRECT = "correct"
    PARTIAL = "partial"
    INCORRECT = "incorrect"
    UNANSWERED = "unanswered"
    INVALID = "invalid"  # the answer data could not be read
    NEEDS_REVIEW = "needs review"  # agrees everywhere, not proved, under scrutiny: 0 points until reviewed
    UNPROVEN = "unproven"  # the question requires a proof, and there is none
    ERROR = "error"  # of a verdict: the grader failed; of a cell: it raised
    TIMEOUT = "timeout"  # a verdict, a cell or a whole run out of time
    # a run of a notebook
    OK = "ok"  # also of a cell
    MALFORMED = "malformed"
    UNREADABLE = "unreadable"
    KERNEL_DIED = "kernel died"
    KERNEL_FAILED = "kernel failed"
    NO_ANSWERS = "no answers"
    RUNNER_FAILED = "runner failed"
    # a submission
    GRADED = "graded"
    SEVERAL_NOTEBOOKS = "several notebooks"
    NO_NOTEBOOK = "no notebook"
    NOT_GRADED = "not graded"  # grading or recording it failed; graded again next run


VERDICT = frozenset(
    {
        Status.CORRECT,
        Status.PARTIAL,
        Status.INCORRECT,
        Status.UNANSWERED,
        Status.INVALID,
        Status.NEEDS_REVIEW,
        Status.UNPROVEN,
        Status.ERROR,
        Status.TIMEOUT,
    }
)
RUN = frozenset(
    {
        Status.OK,
        Status.TIMEOUT,
        Status.MALFORMED,
        Status.UNREADABLE,
        Status.KERNEL_DIED,
        Status.KERNEL_FAILED,
        Status.NO_ANSWERS,
        Status.RUNNER_FAILED,
    }
)
CELL = frozenset({Status.OK, Status.ERROR, Status.TIMEOUT})
UNRUNNABLE = frozenset({Status.SEVERAL_NOTEBOOKS, Status.NO_NOTEBOOK})
