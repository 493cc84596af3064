"""A Gradescope autograder for one exercise: the zip to upload, and what runs inside it.

``dynlib-grade gradescope KEY --out autograder.zip`` (:func:`build_autograder`) writes a zip
with, at its top, ``setup.sh``, ``run_autograder``, ``key.json``, a wheel of ``dynlib`` and
``requirements.txt``: exact pins, as installed here, of every package the grader needs.
Gradescope unpacks it into ``$AUTOGRADER_ROOT/source`` (``/autograder/source``), runs
``setup.sh`` once, then ``run_autograder`` per submission, which calls :func:`run` to grade
``$AUTOGRADER_ROOT/submission/`` and write ``$AUTOGRADER_ROOT/results/results.json``.
``--language zh_CN`` stores the option ``"language"`` in the zip's ``key.json``: the feedback
on a notebook without a language marker is then in Chinese (:mod:`dynlib.grading.i18n`).

>>> student_id({"users": [{"email": "a.b@uni.edu", "sid": "s 123/4"}]})
's_123_4'
>>> student_id({"users": [{"email": "a.b@uni.edu"}]}), student_id({})
('a.b_uni.edu', 'student')
"""

import json
import os
import re
import shutil
import sys
import tempfile
import zipfile
from collections.abc import Iterable, Mapping
from importlib import metadata
from typing import Any

from .i18n import normalize, translate

# What the grader needs in the autograder's environment: the package's own dependencies
# (with ipykernel for the kernels), and everything those need in turn.
DISTRIBUTION = "robot-dynamics-executable"  # dynlib's distribution name (pyproject.toml)


def grader_requirements() -> tuple[str, ...]:
    """The names of what the grader needs: dynlib's dependencies with its ``grading`` extra, and
    the kernel that runs the notebooks."""
    from packaging.requirements import Requirement

    names = ["ipykernel"]
    for text in metadata.requires(DISTRIBUTION) or []:
        req = Requirement(text)
        if req.marker is None or req.marker.evaluate({"extra": "grading"}):
            names.append(req.name)
    return tuple(names)


SETUP_SH = r"""#!/usr/bin/env bash
# Gradescope runs this once, in the folder the zip was unpacked in, to build the image.
# It makes $AUTOGRADER_ROOT/venv with the exact pins and the dynlib wheel of this zip.
set -euo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
SOURCE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
PYTHON="${PYTHON:-python3}"
as_root_apt() {  # install Debian/Ubuntu packages when we may (root + apt); else say so and go on
  if [ "$(id -u)" = 0 ] && command -v apt-get >/dev/null 2>&1; then
    (apt-get update -q && DEBIAN_FRONTEND=noninteractive apt-get install -y -q "$@") >/dev/null \
      || echo "setup.sh: could not install $*"
  else
    echo "setup.sh: $* missing and cannot be installed here (needs root and apt)"
  fi
}
command -v bwrap >/dev/null 2>&1 || as_root_apt bubblewrap
"$PYTHON" -c 'import sys; sys.exit(sys.version_info < (3, 11) and "Python 3.11 or newer is needed (PYTHON=...)")'
"$PYTHON" -m venv --help >/dev/null 2>&1 || as_root_apt python3-venv
"$PYTHON" -m venv "$ROOT/venv"
"$ROOT/venv/bin/python" -m pip install --quiet --disable-pip-version-check -r "$SOURCE/requirements.txt"
"$ROOT/venv/bin/python" -m pip install --quiet --disable-pip-version-check --no-deps \
    "$SOURCE"/robot_dynamics_executable-*.whl
echo "setup.sh: the autograder is installed in $ROOT/venv"
"""

RUN_AUTOGRADER = r"""#!/usr/bin/env bash
# Gradescope runs this for each submission: grade $AUTOGRADER_ROOT/submission/, write
# $AUTOGRADER_ROOT/results/results.json.
set -uo pipefail
ROOT="${AUTOGRADER_ROOT:-/autograder}"
cd /
exec "$ROOT/venv/bin/python" -m dynlib.grading.gradescope "$ROOT" "$ROOT/source/key.json"
"""


def pinned_requirements(names: Iterable[str] | None = None) -> list[str]:
    """``name==version`` lines for ``names`` and all they require, as installed here (sorted)."""
    from packaging.requirements import Requirement

    pins, todo = {}, list(names if names is not None else grader_requirements())
    while todo:
        name = todo.pop()
        key = re.sub(r"[-_.]+", "-", name).lower()
        if key in pins:
            continue
        try:
            dist = metadata.distribution(name)
        except metadata.PackageNotFoundError:
            continue  # an optional dependency that is not installed here
        pins[key] = f"{dist.metadata['Name']}=={dist.version}"
        for text in dist.requires or []:
            req = Requirement(text)
            if req.marker is None or req.marker.evaluate({"extra": ""}):
                todo.append(req.name)
    return sorted(pins.values(), key=str.lower)


def _build_wheel(folder):
    """dynlib's wheel, by the checkout's build tool ``tools/dynlib_wheel.py`` (kept out of the package)."""
    import importlib.util

    tool = os.path.join(os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__)))), "tools")
    path = os.path.join(tool, "dynlib_wheel.py")
    if not os.path.isfile(path):
        raise ValueError(f"building the autograder needs dynlib's source checkout, with {path}: run it in a clone")
    spec = importlib.util.spec_from_file_location("dynlib_wheel", path)
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    return builder.build_wheel(folder)


def build_autograder(key_path: str, out_zip: str, language: str | None = None) -> list[str]:
    """Write the autograder zip for the key at ``key_path``; return the names it holds.

    ``language`` (``"zh_CN"``, ``"en"``) becomes the key's option ``language``: the feedback's
    language for notebooks that carry no marker."""
    with open(key_path, encoding="utf-8") as handle:
        key = json.load(handle)
    if not isinstance(key, dict) or "spec" not in key:
        raise ValueError(f"{key_path} is not a grading key (make one with dynlib-grade build)")
    language = normalize(language)
    with tempfile.TemporaryDirectory(prefix="dynlib-autograder-") as work:
        wheel = str(_build_wheel(work))
        entries = {
            "setup.sh": SETUP_SH,
            "run_autograder": RUN_AUTOGRADER,
            "requirements.txt": "\n".join(pinned_requirements()) + "\n",
        }
        os.makedirs(os.path.dirname(os.path.abspath(out_zip)), exist_ok=True)
        with zipfile.ZipFile(out_zip, "w", zipfile.ZIP_DEFLATED) as archive:
            for name, text in entries.items():
                info = zipfile.ZipInfo(name)
                info.external_attr = (0o755 if name != "requirements.txt" else 0o644) << 16
                archive.writestr(info, text)
            key_info = zipfile.ZipInfo("key.json")
            key_info.external_attr = 0o600 << 16
            if language:
                archive.writestr(key_info, json.dumps({**key, "language": language}))
            else:
                with open(key_path, "rb") as handle:
                    archive.writestr(key_info, handle.read())
            archive.write(wheel, os.path.basename(wheel))
        os.chmod(out_zip, 0o600)
        return [*entries, "key.json", os.path.basename(wheel)]


def student_id(meta: Any) -> str:
    """The student id of a Gradescope ``submission_metadata.json``: the first submitter's
    ``sid``, else their e-mail, else ``student``; made safe as a file name."""
    users = meta.get("users") if isinstance(meta, dict) else None
    user = users[0] if isinstance(users, list) and users and isinstance(users[0], dict) else {}
    raw = str(user.get("sid") or user.get("email") or "student")
    return re.sub(r"[^A-Za-z0-9_.-]", "_", raw).strip(".") or "student"


def gradescope_results(result: Mapping) -> dict:
    """Gradescope's ``results.json`` for one graded submission (one test per question)."""
    from .results import gradescope

    data = gradescope(result)
    for test in data["tests"]:
        test["visibility"] = "visible"
    return data


def run(root: str, key_path: str) -> dict:
    """Grade ``root/submission`` with the key; write ``root/results/results.json``; return it."""
    from .batch import Batch
    from .results import write_json

    results_path = os.path.join(root, "results", "results.json")
    try:
        with open(os.path.join(root, "submission_metadata.json"), encoding="utf-8") as handle:
            meta = json.load(handle)
    except (OSError, ValueError):
        meta = {}
    student = student_id(meta)
    with tempfile.TemporaryDirectory(prefix="dynlib-gradescope-") as work:
        subs = os.path.join(work, "submissions", student)
        os.makedirs(subs)
        for folder, dirs, files in os.walk(os.path.join(root, "submission")):
            dirs[:] = [d for d in dirs if not d.startswith(".")]
            for name in files:
                if name.endswith(".ipynb") and not name.startswith("."):
                    shutil.copy(os.path.join(folder, name), os.path.join(subs, _unique(subs, name)))
        out = os.path.join(work, "out")
        try:
            Batch(key_path, os.path.dirname(subs), out, jobs=1, log=lambda *_: None).run()
            with open(os.path.join(out, "submissions", f"{student}.json"), encoding="utf-8") as handle:
                data = gradescope_results(json.load(handle))
        except (OSError, ValueError) as err:
            message = translate(f"the autograder could not grade this submission: {err}", _key_language(key_path))
            data = {"score": 0, "output": message, "tests": []}
    write_json(results_path, data)
    return data


def _key_language(key_path):
    """The key's ``language`` option (None when the key cannot be read or has none)."""
    try:
        with open(key_path, encoding="utf-8") as handle:
            return normalize(json.load(handle).get("language"))
    except (OSError, ValueError, AttributeError):
        return None


def _unique(folder, name):
    stem, n = name[: -len(".ipynb")], 1
    while os.path.exists(os.path.join(folder, name)):
        n += 1
        name = f"{stem}-{n}.ipynb"
    return name


def main(argv: list[str] | None = None) -> int:
    """``python -m dynlib.grading.gradescope ROOT KEY``: what ``run_autograder`` calls."""
    argv = sys.argv[1:] if argv is None else argv
    data = run(argv[0], argv[1])
    print(f"score {data['score']}; results in {os.path.join(argv[0], 'results', 'results.json')}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
