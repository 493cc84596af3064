"""Every notebook the built book offers for download runs outside the repository.

A new virtual environment under /tmp gets only the two files the book's page "Run the
notebooks yourself" links: ``run/requirements.txt`` (what the notebooks need, not the
repository's development list) and the wheel in ``run/``. pip must install exactly that list.
First, before the wheel is installed, a notebook must stop at its first code cell with the
two-line message that says how to install dynlib. Then, with the wheel (and pytest and nbval
as test tools, at the repository's pins), nbval runs each notebook a page's download button
offers (the files the site serves, copied to a folder of their own) in that environment: each
chapter must reproduce its stored outputs (cells tagged ``nbval-ignore-output`` excepted),
each exercise (stored without outputs) must run with no error. This is the chapters' one
nbval run (``make test-notebooks`` runs the exercise sources only).
Run after the book is built (``make test`` builds it first).
"""

import json
import os
import re
import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

import pytest
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
sys.path.insert(0, str(ROOT / "tools"))

from student_requirements import pins_of  # noqa: E402

# Installed beside the student's list to run the notebooks under nbval, at the repository's pins.
TEST_TOOLS = ("pytest", "pytest-xdist", "nbval")
# What the notebooks and dynlib import, and what runs them: read from the notebooks' import
# cells, pyproject's dependencies and its grading extra (the exercises' checker), not from
# tools/student_requirements.py.
# polib: check() reads dynlib's feedback catalogue with it (a Chinese notebook's feedback).
NOTEBOOK_NEEDS = (
    "sympy numpy scipy matplotlib pillow ipywidgets pin confusable-homoglyphs polib pyyaml nbformat nbclient "
    "ipykernel jupyterlab"
).split()
# The repository's development tools, which a student does not need.
DEVELOPMENT_ONLY = (
    "jupyter-book sphinx jupytext pytest pytest-xdist nbval playwright ruff sphinx-intl jieba numba".split()
)
# Runs one notebook with nbclient inside the new environment; prints the first error's output.
RUNNER = """
import sys, nbformat
from nbclient import NotebookClient
from nbclient.exceptions import CellExecutionError
nb = nbformat.read(sys.argv[1], as_version=4)
try:
    NotebookClient(nb, timeout=900, kernel_name="python3").execute()
except CellExecutionError:
    error = next(o for c in nb.cells for o in c.get("outputs", []) if o.output_type == "error")
    print("\\n".join(error.traceback))
    sys.exit(1)
"""


def offered_notebooks(edition=""):
    """The .ipynb files the download buttons of one edition's pages link (``edition`` "" for the
    English one, "zh/" for the Chinese one), as paths under the built site."""
    found = set()
    for page in (HTML / edition).rglob("*.html"):
        relative = page.relative_to(HTML).as_posix()
        if "_static" in page.parts or (edition == "" and relative.startswith("zh/")):
            continue
        for link in re.findall(
            r'<a href="([^"]+\.ipynb)"[^>]*btn-download-source-button', page.read_text(encoding="utf-8")
        ):
            found.add((page.parent / link).resolve().relative_to(HTML.resolve()).as_posix())
    return sorted(found)


def _pins(text):
    """``{canonical name: version}`` of ``name==version`` lines, comments left out."""
    pins = {}
    for line in text.splitlines():
        line = line.split("#", 1)[0].strip()
        if line:
            name, version = line.split("==")
            pins[canonicalize_name(name)] = version
    return pins


@pytest.fixture(scope="module")
def environment():
    if not (HTML / "run" / "requirements.txt").is_file():
        pytest.fail("the book is not built, or carries no run/requirements.txt: run `make book` first")
    (wheel,) = (HTML / "run").glob("*.whl")
    home = Path(tempfile.mkdtemp(prefix="run-elsewhere-", dir="/tmp"))
    try:
        venv = home / "venv"
        subprocess.run([sys._base_executable, "-m", "venv", str(venv)], check=True)
        # Without PYTHONDONTWRITEBYTECODE (set on some machines, CI's among them): pip compiles
        # nothing (--no-compile, below), so each module is compiled once, when a notebook first
        # imports it, and kept; with it every kernel compiled SymPy, SciPy and Matplotlib from
        # source again (about 4 s of CPU a kernel, for some 30 kernels and pytest processes).
        env = {
            key: value
            for key, value in os.environ.items()
            if key not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME", "PYTHONDONTWRITEBYTECODE")
            and not key.startswith("JUPYTER")
        }
        env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env['PATH']}"
        for variable in ("JUPYTER_CONFIG_DIR", "JUPYTER_DATA_DIR", "JUPYTER_RUNTIME_DIR", "IPYTHONDIR"):
            env[variable] = str(home / variable.lower())
        # --no-compile: Python compiles what the notebooks import when they import it; compiling
        # everything up front was a third of pip's time here (measured with the development list).
        pip = [
            str(venv / "bin" / "python"),
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-compile",
        ]
        listing = [str(venv / "bin" / "python"), "-m", "pip", "list", "--disable-pip-version-check", "--format=freeze"]

        def listed():
            return _pins(subprocess.run(listing, env=env, capture_output=True, text=True, check=True).stdout)

        bare = listed()  # what the new venv comes with: pip, and setuptools before Python 3.12
        subprocess.run(pip + ["-r", str(HTML / "run" / "requirements.txt")], check=True, env=env, cwd=home)
        # What pip installed for the list alone, before the test tools and the wheel join it.
        installed = {name: version for name, version in listed().items() if name not in bare}
        tools = pins_of()
        subprocess.run(pip + [f"{name}=={tools[name]}" for name in TEST_TOOLS], check=True, env=env, cwd=home)
        runner = home / "run_notebook.py"
        runner.write_text(RUNNER)
        yield {
            "home": home,
            "venv": venv,
            "env": env,
            "runner": runner,
            "wheel": wheel,
            "pip": pip,
            "installed": installed,
        }
    finally:
        shutil.rmtree(home, ignore_errors=True)


def run_notebook(environment, relative):
    """Copy a served notebook into its own folder outside the repository and run it there."""
    (environment["home"] / "notebooks").mkdir(exist_ok=True)
    folder = Path(tempfile.mkdtemp(prefix=Path(relative).stem + "-", dir=environment["home"] / "notebooks"))
    notebook = folder / Path(relative).name
    shutil.copy2(HTML / relative, notebook)
    return subprocess.run(
        [str(environment["venv"] / "bin" / "python"), str(environment["runner"]), notebook.name],
        cwd=folder,
        env=environment["env"],
        capture_output=True,
        text=True,
    )


@pytest.mark.parametrize("edition", ["", "zh/"])
def test_the_book_offers_every_chapter_and_exercise(edition):
    offered = offered_notebooks(edition)
    assert len([p for p in offered if "/chapters/" in f"/{p}"]) == len(list(ROOT.glob("chapters/*.ipynb")))
    assert len([p for p in offered if "/exercises/" in f"/{p}"]) == len(list(ROOT.glob("exercises/*.ipynb")))


def test_both_editions_offer_the_same_notebooks():
    """The Chinese edition's buttons give the same notebooks with their markdown in Chinese
    (book/_ext/edition_notebooks.py): the same code cells and outputs, and the same metadata
    but for the language marker the grader reads, so running the English edition's set runs both."""
    english = offered_notebooks()
    chinese = offered_notebooks("zh/")
    assert [p.removeprefix("zh/") for p in chinese] == english
    for path in english:
        ours, theirs = (json.loads((HTML / edition / path).read_text(encoding="utf-8")) for edition in ("zh", ""))
        assert [c for c in ours["cells"] if c["cell_type"] == "code"] == [
            c for c in theirs["cells"] if c["cell_type"] == "code"
        ], path
        assert ours["metadata"] == {**theirs["metadata"], "dynlib": {"language": "zh_CN"}}, path
        assert ours["cells"] != theirs["cells"], f"{path}: the Chinese edition offers the English notebook"


def test_without_dynlib_the_first_cell_says_how_to_install_it(environment):
    result = run_notebook(environment, next(p for p in offered_notebooks() if "3_2_2_pendulum" in p))
    assert result.returncode == 1, result.stdout + result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 2, result.stdout
    assert "needs dynlib" in lines[0]
    assert "pip install -r requirements.txt robot_dynamics_executable-*.whl" in lines[1]


def test_the_served_requirements_are_what_the_notebooks_need_at_the_repository_pins():
    served = _pins((HTML / "run" / "requirements.txt").read_text(encoding="utf-8"))
    repository = pins_of()
    assert [name for name in DEVELOPMENT_ONLY if name in served] == []
    for name in NOTEBOOK_NEEDS:
        assert served.get(name) == repository[name], name
    differ = {name: (v, repository[name]) for name, v in served.items() if name in repository and v != repository[name]}
    assert differ == {}


def test_pip_installs_exactly_the_served_requirements(environment):
    """pip resolves the list by itself: it must add no distribution the list lacks (a missed
    dependency would come unpinned) and install each at the listed version."""
    served = _pins((HTML / "run" / "requirements.txt").read_text(encoding="utf-8"))
    assert environment["installed"] == served


def test_every_offered_notebook_runs_and_each_chapter_reproduces_its_outputs(environment):
    subprocess.run(
        environment["pip"] + ["--no-deps", str(environment["wheel"])],
        check=True,
        env=environment["env"],
        cwd=environment["home"],
    )
    python = str(environment["venv"] / "bin" / "python")
    where = subprocess.run(
        [python, "-c", "import dynlib; print(dynlib.__file__)"],
        env=environment["env"],
        cwd=environment["home"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert where.stdout.startswith(str(environment["venv"])), where.stdout  # not the repository's dynlib
    folder = environment["home"] / "offered"
    copies = {"chapters": [], "exercises": []}
    for relative in offered_notebooks():
        kind = "exercises" if "/exercises/" in f"/{relative}" else "chapters"
        (folder / kind).mkdir(parents=True, exist_ok=True)
        copies[kind].append(shutil.copy2(HTML / relative, folder / kind / Path(relative).name))
    assert copies["chapters"] and copies["exercises"]
    (folder / "pytest.ini").write_text("[pytest]\n")  # no configuration from a folder above applies
    # One run of nbval for both kinds, its two workers sharing one queue (a run of its own for the
    # exercises started a third and a fourth worker). Chapters: outputs compared with the stored
    # ones. Exercises are stored unrun, without outputs: nbval compares no output of a cell stored
    # unrun (as --nbval-lax would not), so each of their cells must run without an error.
    result = subprocess.run(
        [python, "-m", "pytest", "-q", "-p", "no:cacheprovider", "-n", "2", "--dist", "loadfile"]
        + ["--nbval", "--nbval-current-env", "chapters", "exercises"],
        cwd=folder,
        env=environment["env"],
        capture_output=True,
        text=True,
    )
    assert result.returncode == 0, (result.stdout + result.stderr)[-6000:]
