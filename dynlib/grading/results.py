"""What grading leaves behind: one JSON per submission, a CSV gradebook, Gradescope files.

Every file is written atomically (a temporary file, then a rename), so an interrupted
batch leaves either a finished result or none, never half of one.

>>> row = gradebook_row({"student": "alice", "score": 3, "max_score": 4, "status": "graded",
...     "questions": [{"question": "I_disc", "points": 2}, {"question": "I_rod", "points": 1}]})
>>> row["I_disc"], row["total"]
(2, 3)
"""

import csv
import functools
import io
import json
import os
import platform
import tempfile
from importlib import metadata

from . import GRADER_VERSION
from .i18n import translate
from .status import Status

LIBRARIES = ("sympy", "numpy", "nbclient", "jupyter_client", "ipykernel")


def versions():
    """The versions of the grader, Python and LIBRARIES (None for one not installed)."""
    return dict(_versions())


@functools.cache
def _versions():  # read once per process: each look-up scans site-packages (20 ms per result)
    found = {"dynlib-grade": GRADER_VERSION, "python": platform.python_version()}
    for name in LIBRARIES:
        try:
            found[name] = metadata.version(name)
        except metadata.PackageNotFoundError:
            found[name] = None
    return found


def read_json(path):
    """The JSON document in the file ``path``, or None when it is missing or cannot be read."""
    try:
        with open(path, encoding="utf-8") as handle:
            return json.load(handle)
    except (OSError, ValueError):
        return None


def write_atomic(path, text):
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    with os.fdopen(fd, "w", encoding="utf-8") as handle:
        handle.write(text)
    os.chmod(tmp, 0o600)
    os.replace(tmp, path)


def write_json(path, data):
    write_atomic(path, json.dumps(data, indent=1, ensure_ascii=False, sort_keys=True) + "\n")


def load_results(folder):
    results = []
    if not os.path.isdir(folder):
        return results
    for name in sorted(os.listdir(folder)):
        if name.endswith(".json"):
            try:
                with open(os.path.join(folder, name), encoding="utf-8") as handle:
                    results.append(json.load(handle))
            except (OSError, ValueError):
                continue  # a result that cannot be read is graded again next time
    return results


def gradebook_row(result):
    row = {"student": result["student"]}
    for verdict in result.get("questions", []):
        row[verdict["question"]] = verdict["points"]
    row["total"] = result["score"]
    row["max"] = result["max_score"]
    review = [v["question"] for v in result.get("questions", []) if v.get("status") == Status.NEEDS_REVIEW]
    row["status"] = result["status"] + (f"; needs review: {' '.join(review)}" if review else "")
    return row


def gradebook_csv(results, question_names):
    buffer = io.StringIO()
    writer = csv.DictWriter(
        buffer, fieldnames=["student", *question_names, "total", "max", "status"], lineterminator="\n"
    )
    writer.writeheader()
    for result in sorted(results, key=lambda r: r["student"]):
        writer.writerow(gradebook_row(result))
    return buffer.getvalue()


def gradescope(result):
    """A Gradescope autograder ``results.json`` for one submission, in the result's ``language``."""
    language = result.get("language")
    tests = []
    for verdict in result.get("questions", []):
        tests.append(
            {
                "name": verdict["question"],
                "score": verdict["points"],
                "max_score": verdict["max_points"],
                "status": "passed" if verdict["points"] >= verdict["max_points"] else "failed",
                "output": "\n".join(verdict["feedback"]) or translate(verdict["status"], language),
            }
        )
    return {
        "score": result["score"],
        "output": result.get("message") or translate(f"status: {result['status']}", language),
        "tests": tests,
        "visibility": "visible",
    }
