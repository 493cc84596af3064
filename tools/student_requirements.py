"""The pinned requirements a student installs to run the book's notebooks in JupyterLab.

    python tools/student_requirements.py [--out FILE]

``requirements.txt`` pins everything the project uses: the book's build, the tests, the lint
(about 1.4 GB installed). A student who downloads the chapters and exercises needs only what
they import and what runs them: dynlib's ``students`` extra (``pyproject.toml``: dynlib's
dependencies with the ``grading`` extra for the exercises' checks and ``crosscheck`` for
Pinocchio in 3.3.2, JupyterLab and the kernel; :data:`TOP_LEVEL`), the group that
``requirements/students.txt`` pins (tools/requirements_lock.py). :func:`student_requirements` follows their
requirements, as the installed distributions' metadata states them, to every distribution they
need here, and pins each at ``requirements.txt``'s version, or, where ``requirements.txt`` does
not name it, at the version installed (which ``requirements.txt``'s own install chose). So the
student's environment holds the same versions as the one the stored outputs were made in.
``make book`` writes the list into the site as ``run/requirements.txt`` (book/_ext/offline_book.py).

>>> lines = student_requirements()
>>> "jupyterlab==" + pins_of(REQUIREMENTS)["jupyterlab"] in lines
True
>>> any(line.startswith(("jupyter-book==", "pytest==", "ruff==")) for line in lines)
False
"""

import argparse
import sys
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

REQUIREMENTS = Path(__file__).resolve().parents[1] / "requirements.txt"
DISTRIBUTION = "robot-dynamics-executable"  # dynlib (pyproject.toml); the book ships it as a wheel
# What a student's notebooks need: dynlib's `students` extra (its grading and crosscheck extras,
# JupyterLab and the kernel; pyproject.toml). The closure starts here.
TOP_LEVEL = {DISTRIBUTION: ("students",)}
HEADER = """\
# What the book's notebooks need to run in JupyterLab, pinned exactly (Python 3.11 or newer).
# Install it with the wheel of dynlib beside it:
#   pip install -r requirements.txt robot_dynamics_executable-*.whl
# Written by tools/student_requirements.py from the book's requirements.txt; do not edit.
"""


def pins_of(path=REQUIREMENTS) -> dict[str, str]:
    """``{canonical name: version}`` of the ``name==version`` lines of a requirements file.

    Raises ``ValueError`` for a line that is not an exact pin, or a name pinned at two versions.

    >>> import tempfile, os
    >>> with tempfile.NamedTemporaryFile("w", suffix=".txt", delete=False) as f:
    ...     _ = f.write("# comment\\nSymPy==1.14.0\\nsympy==1.14.0\\n")
    >>> pins_of(f.name)
    {'sympy': '1.14.0'}
    >>> os.remove(f.name)
    """
    pins = {}
    for number, line in enumerate(Path(path).read_text(encoding="utf-8").splitlines(), 1):
        text = line.split("#", 1)[0].strip()
        if not text:
            continue
        req = Requirement(text)
        (spec,) = req.specifier if len(req.specifier) == 1 else (None,)
        if spec is None or spec.operator != "==":
            raise ValueError(f"{path}:{number}: {text!r} is not an exact pin (name==version)")
        name = canonicalize_name(req.name)
        if pins.setdefault(name, spec.version) != spec.version:
            raise ValueError(f"{path}:{number}: {req.name} is pinned twice, at {pins[name]} and {spec.version}")
    return pins


def dependency_closure(top_level: dict[str, tuple[str, ...]]) -> dict[str, metadata.Distribution]:
    """``{canonical name: installed distribution}`` of the names in ``top_level`` (each with the
    extras asked for) and everything they require here, markers evaluated for this Python.

    Raises ``ValueError`` naming a required distribution that is not installed.

    >>> sorted(dependency_closure({"nbformat": ()}))[:3]
    ['attrs', 'fastjsonschema', 'jsonschema']
    """
    found, seen, todo = {}, set(), [(name, extra) for name, extras in top_level.items() for extra in ("", *extras)]
    while todo:
        name, extra = todo.pop()
        key = canonicalize_name(name)
        if (key, extra) in seen:
            continue
        seen.add((key, extra))
        try:
            found[key] = found.get(key) or metadata.distribution(name)
        except metadata.PackageNotFoundError:
            raise ValueError(f"{name} is required but not installed here: run `make .venv/.installed`") from None
        for text in found[key].requires or []:
            req = Requirement(text)
            if req.marker is None or req.marker.evaluate({"extra": extra}):
                todo.extend((req.name, wanted) for wanted in ("", *req.extras))
    return found


def student_requirements(requirements=REQUIREMENTS) -> list[str]:
    """``name==version`` lines, sorted, of what the notebooks need (the closure of :data:`TOP_LEVEL`
    without dynlib itself), at ``requirements``' pins where it has them, else as installed.

    Raises ``ValueError`` when an installed version differs from its pin (a stale ``.venv``).
    """
    pins = pins_of(requirements)
    lines = {}
    for key, dist in dependency_closure(TOP_LEVEL).items():
        if key == canonicalize_name(DISTRIBUTION):
            continue
        if pins.get(key, dist.version) != dist.version:
            raise ValueError(
                f"{dist.metadata['Name']} {dist.version} is installed but {requirements} pins {pins[key]}: "
                "run `make .venv/.installed`"
            )
        lines[key] = f"{dist.metadata['Name']}=={dist.version}"
    return [lines[key] for key in sorted(lines)]


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--out", type=Path, help="file to write (default: print)")
    args = parser.parse_args(argv)
    try:
        text = HEADER + "\n".join(student_requirements()) + "\n"
    except ValueError as error:
        sys.exit(f"student_requirements: {error}")
    if args.out:
        args.out.write_text(text, encoding="utf-8")
    else:
        sys.stdout.write(text)


if __name__ == "__main__":
    main()
