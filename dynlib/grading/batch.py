"""Grade a folder of submissions against one key, two kernels at a time, resumably.

For each submission the batch starts a runner process (:mod:`dynlib.grading.runner`),
and when it finishes judges its answers in this process (each question in a killable
fork, :mod:`dynlib.grading.limits`) and writes ``<out>/submissions/<student>.json`` at
once. Run again, it skips every submission whose result exists for the same notebook
hash, key and grader version, so an interrupted batch loses nothing. A runner that
outlives its limit is ended; a submission that cannot be graded scores 0 with its
status, and the batch goes on. At the end it writes ``gradebook.csv`` and one
Gradescope ``results.json`` per submission under ``<out>/gradescope/``.

Submissions: ``<folder>/<student>.ipynb``, or ``<folder>/<student>/<any>.ipynb``
(one notebook per student folder, as Gradescope and LMS exports have it).
"""

import datetime
import hashlib
import json
import os
import subprocess
import sys
import time

from . import GRADER_VERSION
from .keyed import batch_salt, probe_indices, student_seed
from .limits import judge_submission
from .results import gradebook_csv, gradescope, load_results, versions, write_atomic, write_json
from .runner import DEFAULTS as RUN_DEFAULTS
from .spec import public_spec

PROBES = 8


def find_submissions(folder):
    """(student id, notebook path) pairs, sorted by student id."""
    found = []
    for name in sorted(os.listdir(folder)):
        path = os.path.join(folder, name)
        if name.endswith(".ipynb") and os.path.isfile(path):
            found.append((name[: -len(".ipynb")], path))
        elif os.path.isdir(path):
            notebooks = sorted(n for n in os.listdir(path) if n.endswith(".ipynb"))
            found.append((name, os.path.join(path, notebooks[0]) if notebooks else path))
    return found


def file_hash(path):
    try:
        with open(path, "rb") as handle:
            return hashlib.sha256(handle.read()).hexdigest()
    except OSError:
        return None


class Batch:
    def __init__(self, key_path, submissions, out, jobs=2, limits=None, seed=None, log=print):
        with open(key_path, encoding="utf-8") as handle:
            self.key = json.load(handle)
        self.key_path = os.path.abspath(key_path)
        self.key_sha = file_hash(key_path)
        self.submissions = os.path.abspath(submissions)
        self.out = os.path.abspath(out)
        self.jobs = max(1, jobs)
        self.limits = limits or {}
        self.seed = batch_salt(self.key, seed)  # refuses a key without a secret
        self.log = log
        self.spec = self.key["spec"]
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
                chosen[q["name"]] = probe_indices(self.key, student, self.seed, q["name"], pool, q.get("probes", PROBES))
        return chosen

    def job(self, student, path):
        probes = self.probes(student)
        calls = {name: [self.key["references"][name]["probes"][i]["args"] for i in idx] for name, idx in probes.items()}
        hide = sorted({os.path.dirname(self.key_path), self.submissions, self.out, self.key.get("source_dir", "")} - {""})
        public = json.dumps(public_spec(self.spec))
        work = os.path.join(self.out, ".work")
        return {
            "notebook": path,
            "names": [q["name"] for q in self.spec["questions"] if q["kind"] != "function"],
            "calls": calls,
            "files": {f"{self.spec['id']}.public.json": public},
            "limits": self.limits,
            "hide": hide,
            "out": os.path.join(work, f"{student}.run.json"),
        }, probes

    def result_path(self, student):
        return os.path.join(self.out, "submissions", f"{student}.json")

    def done(self, student, path):
        try:
            with open(self.result_path(student), encoding="utf-8") as handle:
                old = json.load(handle)
        except (OSError, ValueError):
            return False
        return (old.get("sha256") == file_hash(path) and old.get("key_sha256") == self.key_sha
                and old.get("versions", {}).get("dynlib-grade") == GRADER_VERSION)

    # -- the loop ------------------------------------------------------------------------------

    def run(self):
        todo = [(s, p) for s, p in find_submissions(self.submissions) if not self.done(s, p)]
        self.log(f"{len(todo)} submissions to grade ({self.jobs} at a time)")
        limits = {**RUN_DEFAULTS, **self.limits}
        slots = [_Worker() for _ in range(min(self.jobs, len(todo)))]
        timing = {"runner": 0.0, "start": 0.0, "execute": 0.0, "judge": 0.0}
        try:
            while todo or any(w.busy for w in slots):
                for worker in slots:
                    if not worker.busy and todo:
                        student, path = todo.pop(0)
                        job, probes = self.job(student, path)
                        job_path = job["out"][: -len(".run.json")] + ".job.json"
                        write_atomic(job_path, json.dumps(job))
                        worker.submit(job_path, (student, path, job, probes))
                finished = [w for w in slots if w.busy and w.finished(limits["total_seconds"] + 60)]
                if not finished:
                    time.sleep(0.02)
                    continue
                for worker in finished:
                    (student, path, job, probes), elapsed = worker.take()
                    timing["runner"] += elapsed
                    result = self.finish(student, path, job, probes)
                    for part in ("start", "execute", "judge"):
                        timing[part] += result["timings"].get(part, 0.0)
                    self.log(f"{student}: {result['score']}/{result['max_score']} ({result['status']})")
        finally:
            for worker in slots:
                worker.close()
        self.write_summaries()
        return timing

    def finish(self, student, path, job, probes):
        run = _read_json(job["out"]) or {"status": "runner failed", "message": "the runner stopped unexpectedly",
                                         "payload": None, "cells": [], "timings": {}, "sha256": file_hash(path)}
        began = time.monotonic()
        questions = self.spec["questions"]
        params = {}
        if run["status"] == "ok":
            verdicts, params = judge_submission(self.key, run["payload"], student,
                                                student_seed(self.key, student, self.seed), probes, self.limits)
            status = "graded"
        else:
            verdicts = [{"question": q["name"], "points": 0, "max_points": q["points"], "status": run["status"],
                         "feedback": [run.get("message") or f"the notebook could not be graded ({run['status']})"],
                         "evidence": ""} for q in questions]
            status = run["status"]
        notes = []
        claimed = (run.get("payload") or {}).get("student_id") if isinstance(run.get("payload"), dict) else None
        if self.spec.get("params") and claimed != student:
            notes.append(f"STUDENT_ID in the notebook is {str(claimed)[:40]!r}, but this submission is "
                         f"{student!r}; it was graded with the parameters of {student!r}")
        timings = {**run.get("timings", {}), "judge": round(time.monotonic() - began, 3)}
        result = {
            "student": student,
            "exercise": self.spec["id"],
            "notebook": os.path.basename(path),
            "sha256": run.get("sha256") or file_hash(path),
            "key_sha256": self.key_sha,
            "score": round(sum(v["points"] for v in verdicts), 4),
            "max_score": sum(q["points"] for q in questions),
            "status": status,
            "message": run.get("message"),
            "notes": notes,
            "questions": verdicts,
            "cells": run.get("cells", []),
            "sandbox": run.get("sandbox"),
            "params": params,
            "seed": self.seed,
            "probes": probes,
            "versions": versions(),
            "timings": timings,
            "graded_at": datetime.datetime.now(datetime.timezone.utc).isoformat(timespec="seconds"),
        }
        write_json(self.result_path(student), result)
        write_json(os.path.join(self.out, "gradescope", f"{student}.json"), gradescope(result))
        for leftover in (job["out"], job["out"][: -len(".run.json")] + ".job.json"):
            if os.path.exists(leftover):
                os.remove(leftover)
        return result

    def write_summaries(self):
        results = [r for r in load_results(os.path.join(self.out, "submissions")) if r.get("key_sha256") == self.key_sha]
        names = [q["name"] for q in self.spec["questions"]]
        write_atomic(os.path.join(self.out, "gradebook.csv"), gradebook_csv(results, names))


class _Worker:
    """One runner process (``runner --serve``) kept for many submissions, replaced when it dies
    or overruns; ``submit`` hands it a job file, ``finished`` says when the job is over."""

    def __init__(self):
        self.proc = None
        self.item = None

    @property
    def busy(self):
        return self.item is not None

    def submit(self, job_path, item):
        if self.proc is None or self.proc.poll() is not None:
            self.proc = subprocess.Popen([sys.executable, "-m", "dynlib.grading.runner", "--serve"],
                                         stdin=subprocess.PIPE, stdout=subprocess.PIPE,
                                         stderr=subprocess.DEVNULL, text=True)
            os.set_blocking(self.proc.stdout.fileno(), False)
        self.item, self.started = item, time.monotonic()
        self.proc.stdin.write(job_path + "\n")
        self.proc.stdin.flush()

    def finished(self, limit):
        if self.proc.poll() is not None:
            return True
        line = self.proc.stdout.readline()
        if line:
            return True
        if time.monotonic() - self.started > limit:
            self.close()
            return True
        return False

    def take(self):
        item, self.item = self.item, None
        return item, time.monotonic() - self.started

    def close(self):
        if self.proc is not None and self.proc.poll() is None:
            self.proc.kill()
            self.proc.wait()
        self.proc = None


def _read_json(path):
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except (OSError, ValueError):
        return None
