"""Grade a folder of submissions against one key, two kernels at a time, resumably.

For each submission the batch hands a job to a runner process (:mod:`dynlib.grading.runner`),
and when it finishes judges its answers in this process (each question in a killable
fork, :mod:`dynlib.grading.limits`) and writes ``<out>/submissions/<student>.json`` at
once. Run again, it keeps every result whose status is ``graded`` for the same notebook
hash, key and grader version, and grades the rest again (it says how many it retries), so
an interrupted batch loses nothing and a failure is never final. A runner that outlives its
limit is ended; a submission that cannot be graded scores 0 with its status, and the batch
goes on. SIGINT (Ctrl-C) and SIGTERM end every runner, its kernel and everything the kernel
started, and remove their folders, before the batch stops. At the end it writes
``gradebook.csv`` and one Gradescope ``results.json`` per submission under ``<out>/gradescope/``.

Submissions: ``<folder>/<student>.ipynb``, or ``<folder>/<student>/<any>.ipynb`` (one notebook
per student folder, as Gradescope and LMS exports have it). Hidden files and folders (such as
``.ipynb_checkpoints``) are ignored. A student with two notebooks (``alice.ipynb`` and
``alice/resubmit.ipynb``, or two in one folder) scores 0 with status ``several notebooks``
naming them: the grader never picks one.
"""

import datetime
import hashlib
import json
import multiprocessing.connection
import os
import signal
import subprocess
import sys
import threading
import time

from . import GRADER_VERSION
from .answers import keep_answers
from .budget import Limits
from .copies import flag_copies
from .i18n import ENGLISH, normalize, notebook_language, translate
from .keyed import batch_salt, probe_indices, student_seed
from .limits import judge_submission
from .results import (
    gradebook_csv,
    gradescope,
    load_results,
    printable,
    read_json,
    versions,
    write_atomic,
    write_json,
)
from .review import FILE as REVIEWS
from .review import apply_reviews, read_reviews
from .runner import DEFAULTS as RUN_DEFAULTS
from .runner import sweep_state
from .sandbox import check_kernel_dynlib, sweep_claims
from .spec import public_spec, student_choices
from .starter import choose
from .status import Status
from .variants import student_key

PROBES = 8


def find_submissions(folder):
    """(student id, list of that student's notebook paths) pairs, sorted by student id.

    A file name that is not UTF-8 gives the student id its :func:`printable` form (``dave\\udcff``
    for the bytes ``dave\\xff``), which can be hashed, written and shown; the paths stay as they
    are. Hidden names (``.ipynb_checkpoints``, ``.DS_Store``, ...) are skipped. A student
    folder's notebooks are the ``*.ipynb`` files directly in it; the list may hold none
    (an empty folder) or several (a problem the batch reports, never resolves).
    """
    found = {}
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if name.startswith("."):
            continue
        if name.endswith(".ipynb") and os.path.isfile(path):
            found.setdefault(printable(name[: -len(".ipynb")]), []).append(path)
        elif os.path.isdir(path):
            inside = sorted(n for n in os.listdir(path) if n.endswith(".ipynb") and not n.startswith("."))
            found.setdefault(printable(name), []).extend(
                os.path.join(path, n) for n in inside if os.path.isfile(os.path.join(path, n))
            )
    return sorted((student, sorted(paths)) for student, paths in found.items())


def files_hash(paths):
    """SHA-256 of one file, or of the list of the files' hashes (None if one is unreadable)."""
    hashes = [file_hash(p) for p in paths]
    if None in hashes or not hashes:
        return None
    return hashes[0] if len(hashes) == 1 else hashlib.sha256(" ".join(hashes).encode()).hexdigest()


class Interrupted(Exception):
    """The batch got SIGINT or SIGTERM; everything it started has been ended."""


def file_hash(path):
    try:
        with open(path, "rb") as handle:
            return hashlib.sha256(handle.read()).hexdigest()
    except OSError:
        return None


class Batch:
    def __init__(
        self,
        key_path: str,
        submissions: str,
        out: str,
        jobs: int = 2,
        limits: dict | None = None,
        seed: int | None = None,
        log=print,
        language: str | None = None,
        start: str | None = None,
    ) -> None:
        with open(key_path, encoding="utf-8") as handle:
            self.key = json.load(handle)
        self.key_path = os.path.abspath(key_path)
        self.key_sha = file_hash(key_path)
        self.submissions = os.path.abspath(submissions)
        self.out = os.path.abspath(out)
        self.jobs = max(1, jobs)
        self.limits = Limits.of(limits).overrides()  # a limit of a name that does not exist is an error
        self.seed = batch_salt(self.key, seed)  # refuses a key without a secret
        self.log = log
        self.start = start  # how kernels start (dynlib.grading.starter); None: choose() decides
        self.spec = self.key["spec"]
        # the feedback's language when a notebook carries no marker: --language, else the key's option
        self.language = normalize(language) or normalize(self.key.get("language")) or ENGLISH
        check_kernel_dynlib()
        for sub in ("submissions", "gradescope", ".work"):
            os.makedirs(os.path.join(self.out, sub), exist_ok=True)
        os.chmod(self.out, 0o700)

    # -- which probes, which job -----------------------------------------------------------

    def probes(self, student):
        """Indices into each function question's hidden pool, from the key's secret and the student id."""
        chosen = {}
        for q in self.spec["questions"]:
            if q["kind"] == "function":
                pool = len(self.key["references"][q["name"]]["probes"])
                chosen[q["name"]] = probe_indices(
                    self.key, student, self.seed, q["name"], pool, q.get("probes", PROBES)
                )
        return chosen

    def job(self, student, path):
        probes = self.probes(student)
        calls = {name: [self.key["references"][name]["probes"][i]["args"] for i in idx] for name, idx in probes.items()}
        hide = sorted(
            {os.path.dirname(self.key_path), self.submissions, self.out, self.key.get("source_dir", "")} - {""}
        )
        public = json.dumps(public_spec(self.spec))
        work = os.path.join(self.out, ".work")
        return {
            "notebook": path,
            "names": [q["name"] for q in self.spec["questions"] if q["kind"] != "function"],
            "calls": calls,
            "files": {f"{self.spec['id']}.public.json": public},
            "limits": self.limits,
            "hide": hide,
            "state": os.path.join(work, f"{_work_name(student)}.state.json"),
        }, probes

    def result_path(self, student):
        return os.path.join(self.out, "submissions", f"{student}.json")

    def previous(self, student):
        """The stored result of ``student`` (None if there is none or it cannot be read)."""
        return read_json(self.result_path(student))

    def done(self, student, paths):
        """Whether ``student`` was graded (status ``graded``) from these very files, key and grader,
        in the language their feedback would be in now."""
        old = self.previous(student)
        return (
            isinstance(old, dict)
            and old.get("status") == Status.GRADED
            and old.get("sha256") == files_hash(paths)
            and old.get("key_sha256") == self.key_sha
            and old.get("versions", {}).get("dynlib-grade") == GRADER_VERSION
            and old.get("language", ENGLISH) == (notebook_language(paths[0] if paths else None) or self.language)
        )

    # -- the loop ------------------------------------------------------------------------------

    def run(self):
        """Grade every submission not yet graded; return the time spent per stage (seconds).

        Raises :class:`Interrupted` after SIGINT or SIGTERM, once every process the batch
        started is ended and its folders removed (results written so far are kept).
        """
        self.sweep()
        found = find_submissions(self.submissions)
        decisions = self.reviews(found)  # a wrong line stops the batch before any kernel starts
        todo = [(s, p) for s, p in found if not self.done(s, p)]
        retried = sum(1 for s, _ in todo if (self.previous(s) or {}).get("status", Status.GRADED) != Status.GRADED)
        self.log(
            f"{len(todo)} submissions to grade ({self.jobs} at a time): {retried} retried "
            f"(their earlier status was not 'graded'), {len(found) - len(todo)} kept from earlier runs"
        )
        limits = {**RUN_DEFAULTS, **self.limits}
        timing = {"runner": 0.0, "start": 0.0, "execute": 0.0, "judge": 0.0}
        for student, paths in [t for t in todo if len(t[1]) != 1]:
            self.log(self.report(self.unrunnable(student, paths)))
        todo = [(s, p[0]) for s, p in todo if len(p) == 1]
        runners = min(self.jobs, len(todo))
        start = self.start or choose(len(todo), runners)
        slots = [_Worker(os.path.join(self.out, ".work"), start) for _ in range(runners)]
        with _signals_raise(Interrupted):
            try:
                while todo or any(w.busy for w in slots):
                    for worker in slots:
                        if not worker.busy and todo:
                            student, path = todo.pop(0)
                            job, probes = self.job(student, path)
                            worker.submit(job, (student, path, job, probes))
                    _Worker.wait([w for w in slots if w.busy], limits["total_seconds"] + 60)
                    for worker in [w for w in slots if w.busy and w.finished(limits["total_seconds"] + 60)]:
                        (student, path, job, probes), elapsed, run = worker.take()
                        timing["runner"] += elapsed
                        result = self.finish_safely(student, path, job, probes, run)
                        for part in ("start", "execute", "judge"):
                            timing[part] += result["timings"].get(part, 0.0)
                        self.log(self.report(result))
            finally:
                for worker in slots:
                    worker.stop()
                for worker in slots:
                    worker.close()
                self.sweep()
        self.apply_reviews(decisions)
        self.write_summaries()
        return timing

    def reviews(self, found):
        """The instructor's decisions in ``<out>/reviews.csv`` (:mod:`dynlib.grading.review`)."""
        points = {q["name"]: q["points"] for q in self.spec["questions"]}
        return read_reviews(os.path.join(self.out, REVIEWS), {s for s, _ in found}, points)

    def apply_reviews(self, decisions):
        """Apply ``decisions`` to every stored result of this key (and undo dropped ones):
        data only, no kernel; each changed result and its Gradescope file is written again."""
        changed = 0
        for result in load_results(os.path.join(self.out, "submissions")):
            if result.get("key_sha256") != self.key_sha:
                continue
            reviewed = apply_reviews(result, decisions)
            if reviewed != result:
                changed += 1
                write_json(self.result_path(result["student"]), reviewed)
                write_json(os.path.join(self.out, "gradescope", f"{result['student']}.json"), gradescope(reviewed))
        if decisions or changed:
            self.log(f"{len(decisions)} decisions in {REVIEWS} applied; {changed} results changed")

    @staticmethod
    def report(result):
        return printable(f"{result['student']}: {result['score']}/{result['max_score']} ({result['status']})")

    def finish_safely(self, student: str, path: str, job: dict | None, probes: dict, run: dict | None = None) -> dict:
        """:meth:`finish`, and when that fails (nothing a submission sends may stop the batch),
        the student's result with status ``not graded`` naming the student and the failure."""
        try:
            return self.finish(student, path, job, probes, run)
        except Exception as err:  # noqa: BLE001 - one student's failure is that student's status
            message = (
                f"the grader could not grade or record the submission of {printable(student)!r} "
                f"({type(err).__name__}: {printable(str(err))[:200]}); it is graded again next run"
            )
            self.log(message)
            run = {"status": Status.NOT_GRADED, "message": message, "payload": None, "cells": [], "timings": {}}
            try:
                return self.finish(student, path, None, probes, run)
            except Exception as again:  # noqa: BLE001 - e.g. a full disk: said, and the batch goes on
                self.log(printable(f"{student}: not even that could be written ({type(again).__name__}: {again})"))
                return {
                    "student": student,
                    "score": 0,
                    "max_score": 0,
                    "status": Status.NOT_GRADED,
                    "timings": {},
                }

    def sweep(self) -> None:
        """End and remove what runners killed earlier left behind (their state files say what,
        and sandbox user ids' claim files no one holds), and drop the job and result files that
        graders before the runners' connection left; results are never touched. Never raises:
        what cannot be removed now is left for the next sweep, and the batch goes on."""
        work = os.path.join(self.out, ".work")
        sweep_claims()
        for name in os.listdir(work):
            path = os.path.join(work, name)
            try:
                if name.endswith(".state.json"):
                    sweep_state(path)
                elif name.endswith((".job.json", ".run.json", ".tmp")) and not _Worker.live(work):
                    os.remove(path)
            except Exception as err:  # noqa: BLE001 - a sweep must never stop a batch
                self.log(printable(f"warning: could not clean up {path} ({type(err).__name__}: {err})"))

    def unrunnable(self, student, paths):
        """The result of a student who handed in no notebook, or several: 0, with a status naming them."""
        names = [os.path.relpath(p, self.submissions) for p in paths]
        if names:
            status = Status.SEVERAL_NOTEBOOKS
            message = (
                f"{len(names)} notebooks were handed in for {student}: {', '.join(names)}; "
                "hand in exactly one (the grader does not choose)"
            )
        else:
            status = Status.NO_NOTEBOOK
            message = f"the folder {student}/ holds no notebook (.ipynb)"
        run = {
            "status": status,
            "message": message,
            "payload": None,
            "cells": [],
            "timings": {},
            "sha256": files_hash(paths),
        }
        return self.finish(student, paths[0] if paths else os.path.join(self.submissions, student), None, {}, run)

    def finish(self, student, path, job, probes, run=None):
        if run is None:
            run = {  # the runner gave no result: it died, or overran its time
                "status": Status.RUNNER_FAILED,
                "message": "the runner stopped unexpectedly",
                "payload": None,
                "cells": [],
                "timings": {},
                "sha256": file_hash(path),
            }
        began = time.monotonic()
        questions = self.spec["questions"]
        params = {}
        if run["status"] == Status.OK:
            choices = student_choices(self.spec.get("params", {}), self.spec["id"], student)
            key = student_key(self.key, choices)  # the references of this student's variant
            verdicts, params = judge_submission(
                key, run["payload"], student, student_seed(self.key, student, self.seed), probes, self.limits
            )
            params = {**params, **choices}
            status = Status.GRADED
        else:
            verdicts = [
                {
                    "question": q["name"],
                    "points": 0,
                    "max_points": q["points"],
                    "status": run["status"],
                    "feedback": [run.get("message") or f"the notebook could not be graded ({run['status']})"],
                    "evidence": "",
                }
                for q in questions
            ]
            status = run["status"]
        verdicts = [_explain_unanswered(v, run.get("cells", [])) for v in verdicts]
        verdicts = keep_answers(verdicts, run.get("payload"), self.key)  # for the copy pass and the report
        notes = []
        claimed = (run.get("payload") or {}).get("student_id") if isinstance(run.get("payload"), dict) else None
        if self.spec.get("params") and claimed != student:
            notes.append(
                f"STUDENT_ID in the notebook is {str(claimed)[:40]!r}, but this submission is "
                f"{student!r}; it was graded with the parameters of {student!r}"
            )
        timings = {**run.get("timings", {}), "judge": round(time.monotonic() - began, 3)}
        language = notebook_language(path) or self.language
        verdicts = [{**v, "feedback": [translate(m, language) for m in v["feedback"]]} for v in verdicts]
        notes = [translate(note, language) for note in notes]
        result = {
            "student": student,
            "exercise": self.spec["id"],
            "notebook": os.path.basename(path),
            "sha256": run.get("sha256") or file_hash(path),
            "key_sha256": self.key_sha,
            "score": round(sum(v["points"] for v in verdicts), 4),
            "max_score": sum(q["points"] for q in questions),
            "status": status,
            "message": translate(run.get("message"), language),
            "language": language,
            "notes": notes,
            "questions": verdicts,
            "cells": run.get("cells", []),
            "sandbox": run.get("sandbox"),
            "runner": run.get("runner"),
            "params": params,
            "seed": self.seed,
            "probes": probes,
            "versions": versions(),
            "timings": timings,
            "graded_at": datetime.datetime.now(datetime.UTC).isoformat(timespec="seconds"),
        }
        write_json(self.result_path(student), result)
        write_json(os.path.join(self.out, "gradescope", f"{student}.json"), gradescope(result))
        return result

    def write_summaries(self):
        results = [
            r for r in load_results(os.path.join(self.out, "submissions")) if r.get("key_sha256") == self.key_sha
        ]
        try:
            flagged = flag_copies(self.key, results, self.limits)
        except Exception as err:  # noqa: BLE001 - the copy pass is a hint: it must never cost the gradebook
            self.log(printable(f"warning: the copy pass failed ({type(err).__name__}: {err}); no copy flags this run"))
            flagged = []
        for changed in flagged:
            write_json(self.result_path(changed["student"]), changed)
        names = [q["name"] for q in self.spec["questions"]]
        write_atomic(os.path.join(self.out, "gradebook.csv"), gradebook_csv(results, names))


def _work_name(student):
    """The name of a student's state file: ASCII whatever the student id is, and one of its own
    for each student.

    >>> _work_name("alice")
    'alice-2bd806c9'
    """
    ascii_part = "".join(c if c.isascii() and (c.isalnum() or c in "-_.") else "_" for c in student)[:40]
    return f"{ascii_part}-{hashlib.sha256(student.encode()).hexdigest()[:8]}"


def _explain_unanswered(verdict, cells):
    """Say so when an unanswered question's cell failed: the student did answer, the cell broke."""
    failed = [c for c in cells if c.get("status") != Status.OK and verdict.get("question") in c.get("sets", ())]
    if verdict.get("status") != Status.UNANSWERED or not failed:
        return verdict
    cell = failed[0]
    what = (
        f"{cell.get('error', '')}: {cell.get('message', '')}" if cell["status"] == Status.ERROR else "ran out of time"
    )
    return {
        **verdict,
        "feedback": [
            f"{verdict['question']} was not set because the cell starting {cell.get('line', '')!r} failed ({what})"
        ],
    }


class _signals_raise:
    """Within ``with``, SIGINT and SIGTERM raise ``error`` (in the main thread only)."""

    def __init__(self, error):
        self.error, self.saved, self.fired = error, {}, False

    def __enter__(self):
        if threading.current_thread() is threading.main_thread():
            for signum in (signal.SIGINT, signal.SIGTERM):
                self.saved[signum] = signal.signal(signum, self.handle)
        return self

    def handle(self, signum, frame):
        if not self.fired:  # a second Ctrl-C must not cut the clean-up short
            self.fired = True
            raise self.error(f"stopped by {signal.Signals(signum).name}")

    def __exit__(self, *exc):
        for signum, handler in self.saved.items():
            signal.signal(signum, handler)
        return False


class _Worker:
    """One runner process (``runner --serve FD --start NAME``) kept for many submissions,
    replaced when it dies or overruns; ``submit`` sends it a job, :meth:`wait` sleeps until a
    worker has news, ``finished`` says when the job is over and ``take`` gives its result.

    The runner answers on a :mod:`multiprocessing.connection` of its own (FD, a socket pair),
    and its stdin, stdout and stderr are /dev/null, so no output of a kernel can be mistaken
    for an answer. Its end is seen at once by a pidfd, as readable as the connection. It runs
    in a session of its own, so a Ctrl-C in the terminal reaches the batch only; ``close`` ends
    it with SIGTERM (it then ends its kernel and removes its folder), or SIGKILL after a grace
    period (the batch then sweeps what its state file names).
    """

    GRACE_SECONDS = 10
    _alive = {}

    def __init__(self, work, start):
        self.work, self.start, self.proc, self.item = work, start, None, None
        self.conn, self.pidfd, self.result, self.started = None, None, None, 0.0

    @classmethod
    def live(cls, work):
        return any(w.proc is not None and w.proc.poll() is None for w in cls._alive.get(work, ()))

    @property
    def busy(self):
        return self.item is not None

    def submit(self, job, item):
        if self.proc is None or self.proc.poll() is not None:
            self.close()
            ours, theirs = multiprocessing.connection.Pipe()
            try:
                self.proc = subprocess.Popen(
                    [sys.executable, "-m", "dynlib.grading.runner", "--serve", str(theirs.fileno())]
                    + ["--start", self.start],
                    stdin=subprocess.DEVNULL,
                    stdout=subprocess.DEVNULL,
                    stderr=subprocess.DEVNULL,
                    pass_fds=(theirs.fileno(),),
                    start_new_session=True,
                )
            except BaseException:
                ours.close()
                raise
            finally:
                theirs.close()
            self.conn, self.pidfd = ours, os.pidfd_open(self.proc.pid)
            self._alive.setdefault(self.work, set()).add(self)
        self.item, self.started, self.result = item, time.monotonic(), None
        try:
            self.conn.send_bytes(json.dumps(job).encode("ascii"))
        except OSError:
            pass  # the runner died just now: finished() sees it and the job gets its status

    @staticmethod
    def wait(workers, limit):
        """Sleep until one of ``workers`` has an answer, or its runner ended, or its job has run
        for ``limit`` seconds."""
        if not workers:
            return
        left = min(w.started + limit - time.monotonic() for w in workers)
        multiprocessing.connection.wait([x for w in workers for x in (w.conn, w.pidfd)], max(0.0, left))

    def finished(self, limit):
        if self.conn.poll(0):
            try:
                self.result = json.loads(self.conn.recv_bytes())
                return True
            except (EOFError, OSError, ValueError):
                self.close()  # the runner ended mid-answer: the job has no result
                return True
        if self.proc.poll() is not None or time.monotonic() - self.started > limit:
            self.close()
            return True
        return False

    def stop(self):
        """Ask the runner to end (SIGTERM); ``close`` waits for it."""
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()

    def take(self):
        """(the job's item, seconds since it was sent, the runner's result or None)."""
        item, self.item = self.item, None
        return item, time.monotonic() - self.started, self.result

    def close(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.terminate()
            try:
                self.proc.wait(self.GRACE_SECONDS)
            except subprocess.TimeoutExpired:
                self.proc.kill()
                self.proc.wait()
        for closing in (self.conn, self.pidfd):
            if isinstance(closing, int):
                os.close(closing)
            elif closing is not None:
                closing.close()
        self.proc, self.conn, self.pidfd = None, None, None
        self._alive.get(self.work, set()).discard(self)
