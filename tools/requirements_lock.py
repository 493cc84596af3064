"""Write the exact pins of each dependency group, from what is installed in ``.venv``.

    python tools/requirements_lock.py [--check]

The groups are ``pyproject.toml``'s extras of dynlib's distribution (names, no versions):

- ``dev``: everything the project's own work uses (the book's build, the tests, the lint, the
  translation tools) together with ``students``; pinned in ``requirements.txt``, which ``make``
  installs (and which is the constraint file for the other groups);
- ``students``: what the book's notebooks need in JupyterLab (``grading`` and ``crosscheck``
  with JupyterLab and the kernel); pinned in ``requirements/students.txt``, the list the book
  serves as ``run/requirements.txt`` (tools/student_requirements.py);
- the grader: the ``grading`` extra with the kernel that runs the notebooks (what
  ``dynlib/grading/gradescope.py`` installs in an autograder); pinned in
  ``requirements/grader.txt``.

Each file holds every distribution its group needs (the closure of its requirements as the
installed metadata states them, markers evaluated for this Python), so
``pip install --no-deps -r FILE`` is complete. Each line says which groups need it.

To add or upgrade a package: name it in the right extra of ``pyproject.toml``, install it into
``.venv`` with an exact version (``.venv/bin/pip install NAME==VERSION``), run this script and
commit the rewritten files; ``--check`` (run by tests/test_requirements.py) fails when a file
differs from what the installed environment says.

>>> sorted(GROUPS)
['dev', 'grader', 'students']
>>> render("grader").splitlines()[0].startswith("# The grader")
True
"""

import argparse
import functools
import sys
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from packaging.utils import canonicalize_name  # noqa: E402
from student_requirements import DISTRIBUTION, dependency_closure  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
# group: (file, what the closure starts from, the file's first line)
GROUPS = {
    "dev": (
        "requirements.txt",
        {DISTRIBUTION: ("dev",)},
        "# The development set: the book, the tests, the lint, the translations, and what students and the grader use.",
    ),
    "students": (
        "requirements/students.txt",
        {DISTRIBUTION: ("students",)},
        "# The students' set: what the book's notebooks need in JupyterLab (dynlib's grading and crosscheck extras).",
    ),
    "grader": (
        "requirements/grader.txt",
        {DISTRIBUTION: ("grading",), "ipykernel": ()},
        "# The grader's set: dynlib-grade (the grading extra) and the kernel that runs the notebooks.",
    ),
}
HEADER = """\
# Exact pins of every distribution the group needs, for Python 3.11 on Linux, so that
# `pip install --no-deps -r {file}` is complete; dynlib itself is installed beside it
# (`pip install --no-deps -e .`, or its wheel). Each line names the groups that need it.
# Written by tools/requirements_lock.py from the installed environment; to add a package,
# see that script's docstring (the groups are pyproject.toml's extras).
"""


@functools.cache
def closures() -> dict[str, dict]:
    """``{group: {canonical name: installed distribution}}``, dynlib itself left out (read once).

    >>> "pytest" in closures()["dev"], "pytest" in closures()["students"]
    (True, False)
    """
    out = {}
    for group, (_, top_level, _) in GROUPS.items():
        found = dependency_closure(top_level)
        found.pop(canonicalize_name(DISTRIBUTION), None)
        out[group] = found
    return out


def render(group: str) -> str:
    """The text of ``group``'s requirements file, from the installed metadata."""
    every = closures()
    file, _, first = GROUPS[group]
    lines = [first, HEADER.format(file=file)]
    for key in sorted(every[group]):
        dist = every[group][key]
        needed_by = ", ".join(name for name in GROUPS if key in every[name])
        lines.append(f"{dist.metadata['Name']}=={dist.version}  # {needed_by}")
    return "\n".join(lines) + "\n"


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--check", action="store_true", help="fail if a file differs; write nothing")
    args = parser.parse_args(argv)
    stale = []
    for group, (file, _, _) in GROUPS.items():
        path, text = ROOT / file, render(group)
        if args.check:
            if not path.is_file() or path.read_text(encoding="utf-8") != text:
                stale.append(file)
        else:
            path.parent.mkdir(exist_ok=True)
            path.write_text(text, encoding="utf-8")
    if stale:
        sys.exit(
            f"requirements_lock: {', '.join(stale)} differ from the installed environment: "
            "run `make .venv/.installed`, or python tools/requirements_lock.py after installing a package"
        )


if __name__ == "__main__":
    main()
