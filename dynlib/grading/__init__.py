"""The exercise grader: formative checks in the notebook, equivalence judging outside it.

What students run (dynlib's base dependencies only):

- :mod:`~dynlib.grading.checker`   ``check(...)`` in a student's notebook (public information only)
- :mod:`~dynlib.grading.wire`      the wire format both sides agree on: answer trees, the payload
- :mod:`~dynlib.grading.serialize` answers -> trees, in the kernel; :mod:`~dynlib.grading.trees`
  validates, evaluates and rebuilds that untrusted data
- :mod:`~dynlib.grading.spec`      the spec's schema as frozen dataclasses; per-student parameters;
  :mod:`~dynlib.grading.domain` what a symbol's domain means, in one place
- :mod:`~dynlib.grading.i18n`      the student's language, and the grader's sentences in it (gettext)

The judging side (typed values, pure functions):

- :mod:`~dynlib.grading.judge`     the registry of judging functions, one per question kind
  (:mod:`~dynlib.grading.judge_symbolic`, :mod:`~dynlib.grading.judge_numeric`), over a
  :mod:`~dynlib.grading.case`; each yields a :mod:`~dynlib.grading.verdict`
- :mod:`~dynlib.grading.status`    the one ``Status`` enum of verdicts, runs, cells and submissions
- :mod:`~dynlib.grading.budget`    every limit of a batch, typed, with its default

The instructor's side (the ``grading`` extra):

- :mod:`~dynlib.grading.build`     sources -> student notebooks + grading key
- :mod:`~dynlib.grading.variants`  per-student data: the references of a student's combination of choices
- :mod:`~dynlib.grading.copies`    after a batch: answers that fit another student's variant
- :mod:`~dynlib.grading.runner`    runs a submission in a sandboxed kernel, collects answers as data
- :mod:`~dynlib.grading.starter`   how a kernel starts (by exec or from the
  :mod:`~dynlib.grading.zygote`), one interface chosen once per batch, in the box of
  :mod:`~dynlib.grading.sandbox` (with :mod:`~dynlib.grading.cgroup` and
  :mod:`~dynlib.grading.syscalls`); :mod:`~dynlib.grading.privileges` the one privilege drop;
  :mod:`~dynlib.grading.kernel` the kernel itself
- :mod:`~dynlib.grading.limits`    runs the judge killably, one forked process per question
- :mod:`~dynlib.grading.batch`     grades a folder; :mod:`~dynlib.grading.results` writes what it found
- :mod:`~dynlib.grading.report`    the page after grading (:mod:`~dynlib.grading.charts`,
  :mod:`~dynlib.grading.typeset`); :mod:`~dynlib.grading.review` the instructor's decisions
- :mod:`~dynlib.grading.cli`       the ``dynlib-grade`` command
- :mod:`~dynlib.grading.export`    results -> the gradebook import file of Canvas or Moodle
- :mod:`~dynlib.grading.template`  the source notebook and spec ``dynlib-grade new`` writes

This package is imported inside students' kernels, so importing it must stay cheap and
must never touch a key.
"""

from .checker import Checker

GRADER_VERSION = "1.0.0"

__all__ = ["Checker", "GRADER_VERSION"]
