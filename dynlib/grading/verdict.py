"""A verdict: what the judge found for one question of one submission.

Every verdict is built here, by :meth:`Verdict.of`, which caps the feedback a student reads
(:func:`dynlib.grading.feedback.cap`); its dict form (:meth:`Verdict.to_dict`) is what a result
file holds for the question, as it always has: ``question``, ``points``, ``max_points``,
``status`` (a :class:`~dynlib.grading.status.Status`), ``feedback`` (a list of sentences) and
``evidence`` (how the judge decided, for the instructor).

>>> v = Verdict.of("I_disc", 2, 2, Status.CORRECT, [], "numeric (32 points)")
>>> v.with_evidence(" and symbolic").to_dict()["evidence"]
'numeric (32 points) and symbolic'
>>> Verdict.of("I_disc", 0, 2, Status.INCORRECT, ["x" * 400]).feedback[0][-3:]
'...'
"""

from collections.abc import Iterable
from dataclasses import dataclass, replace

from . import feedback as fb
from .status import Status


@dataclass(frozen=True)
class Verdict:
    question: str
    points: float
    max_points: float
    status: Status
    feedback: tuple[str, ...] = ()
    evidence: str = ""

    @classmethod
    def of(
        cls,
        question: str,
        points: float,
        max_points: float,
        status: Status,
        messages: Iterable[str],
        evidence: str = "",
    ) -> "Verdict":
        """The verdict, its feedback capped in count and length."""
        return cls(question, points, max_points, Status(status), tuple(fb.cap(list(messages))), evidence)

    def with_evidence(self, more: str) -> "Verdict":
        """The same verdict, ``more`` added to its evidence."""
        return replace(self, evidence=self.evidence + more)

    def to_dict(self) -> dict:
        return {
            "question": self.question,
            "points": self.points,
            "max_points": self.max_points,
            "status": self.status,
            "feedback": list(self.feedback),
            "evidence": self.evidence,
        }
