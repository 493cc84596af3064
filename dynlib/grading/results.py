"""What grading leaves behind: one JSON per submission, a CSV gradebook, Gradescope files.

Every file is written atomically (a temporary file, then a rename), so an interrupted
batch leaves either a finished result or none, never half of one.

>>> row = gradebook_row({"student": "alice", "score": 3, "max_score": 4, "status": "graded",
...     "questions": [{"question": "I_disc", "points": 2}, {"question": "I_rod", "points": 1}]})
>>> row["I_disc"], row["total"]
(2, 3)
>>> gradebook_row({"student": "bob", "score": 0, "max_score": 2, "status": "graded",
...     "questions": [{"question": "I_disc", "points": 0, "fits_variant_of": ["alice"]}]})["status"]
"graded; fits another's variant: I_disc"
"""

import csv
import functools
import io
import json
import os
import platform
import re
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


_SURROGATE = re.compile("[\ud800-\udfff]")


def printable(text: str) -> str:
    """``text`` with every lone surrogate written as its escape ``\\udcff``. Text from a
    kernel's message, a notebook's JSON or a file name that is not UTF-8 can hold them, and
    such text cannot be encoded as UTF-8, so it could be written nowhere.

    >>> printable("boom " + chr(0xDCFF))
    'boom \\\\udcff'
    """
    return _SURROGATE.sub(lambda m: f"\\u{ord(m.group()):04x}", text)


def write_atomic(path, text):
    """Write ``text`` to ``path`` through a temporary file beside it and a rename; the
    temporary file never outlives a failure."""
    folder = os.path.dirname(os.path.abspath(path))
    os.makedirs(folder, exist_ok=True)
    data = text.encode("utf-8")  # fails here, before any file exists, on text that cannot be written
    fd, tmp = tempfile.mkstemp(dir=folder, suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as handle:
            handle.write(data)
        os.chmod(tmp, 0o600)
        os.replace(tmp, path)
    except BaseException:
        os.remove(tmp)
        raise


def write_json(path, data):
    """Write ``data`` as JSON, atomically. A lone surrogate can stand only inside a JSON string
    here, where its escape is the same JSON: the file is UTF-8 and reads back as it was."""
    write_atomic(path, printable(json.dumps(data, indent=1, ensure_ascii=False, sort_keys=True)) + "\n")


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
    reviewed = [v["question"] for v in result.get("questions", []) if v.get("review")]
    row["status"] += f"; reviewed: {' '.join(reviewed)}" if reviewed else ""
    # a copy flag (dynlib.grading.copies): whose variant it fits is in the result, for the instructor
    copied = [v["question"] for v in result.get("questions", []) if v.get("fits_variant_of")]
    row["status"] += f"; fits another's variant: {' '.join(copied)}" if copied else ""
    return row


def gradebook_csv(results, question_names):
    """The gradebook as CSV text (one row a student, sorted); its text is :func:`printable`."""
    buffer = io.StringIO()
    writer = csv.DictWriter(
        buffer, fieldnames=["student", *question_names, "total", "max", "status"], lineterminator="\n"
    )
    writer.writeheader()
    for result in sorted(results, key=lambda r: r["student"]):
        writer.writerow({k: printable(v) if isinstance(v, str) else v for k, v in gradebook_row(result).items()})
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
