"""Every notebook the built book offers for download runs outside the repository.

A new virtual environment under /tmp gets only the two files the book's page "Run the
notebooks yourself" links: ``run/requirements.txt`` and the wheel in ``run/``. First, before
the wheel is installed, a notebook must stop at its first code cell with the two-line message
that says how to install dynlib. Then, with the wheel, each notebook a page's download button
offers (the file the site serves, copied to a folder of its own) must run with no error.
Run after the book is built (``make test`` builds it first).
"""

import os
import re
import shutil
import subprocess
import sys
import tempfile
from concurrent.futures import ThreadPoolExecutor
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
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


@pytest.fixture(scope="module")
def environment():
    if not (HTML / "run" / "requirements.txt").is_file():
        pytest.fail("the book is not built, or carries no run/requirements.txt: run `make book` first")
    (wheel,) = (HTML / "run").glob("*.whl")
    home = Path(tempfile.mkdtemp(prefix="run-elsewhere-", dir="/tmp"))
    try:
        venv = home / "venv"
        subprocess.run([sys._base_executable, "-m", "venv", str(venv)], check=True)
        env = {
            key: value
            for key, value in os.environ.items()
            if key not in ("VIRTUAL_ENV", "PYTHONPATH", "PYTHONHOME") and not key.startswith("JUPYTER")
        }
        env["PATH"] = f"{venv / 'bin'}{os.pathsep}{env['PATH']}"
        for variable in ("JUPYTER_CONFIG_DIR", "JUPYTER_DATA_DIR", "JUPYTER_RUNTIME_DIR", "IPYTHONDIR"):
            env[variable] = str(home / variable.lower())
        # --no-compile: Python compiles what the notebooks import when they import it; compiling
        # all 1.2 GB up front was a third of pip's time here.
        pip = [
            str(venv / "bin" / "python"),
            "-m",
            "pip",
            "install",
            "--quiet",
            "--disable-pip-version-check",
            "--no-compile",
        ]
        subprocess.run(pip + ["-r", str(HTML / "run" / "requirements.txt")], check=True, env=env, cwd=home)
        runner = home / "run_notebook.py"
        runner.write_text(RUNNER)
        yield {"home": home, "venv": venv, "env": env, "runner": runner, "wheel": wheel, "pip": pip}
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
    """The Chinese edition's buttons give the same notebooks (the English sources), so running
    the English edition's set runs both."""
    english = offered_notebooks()
    chinese = offered_notebooks("zh/")
    assert [p.removeprefix("zh/") for p in chinese] == english
    for path in english:
        assert (HTML / "zh" / path).read_bytes() == (HTML / path).read_bytes(), path


def test_without_dynlib_the_first_cell_says_how_to_install_it(environment):
    result = run_notebook(environment, next(p for p in offered_notebooks() if "3_2_2_pendulum" in p))
    assert result.returncode == 1, result.stdout + result.stderr
    lines = result.stdout.strip().splitlines()
    assert len(lines) == 2, result.stdout
    assert "needs dynlib" in lines[0]
    assert "pip install -r requirements.txt robot_dynamics_executable-*.whl" in lines[1]


def test_every_offered_notebook_runs_with_only_the_wheel_and_requirements(environment):
    subprocess.run(
        environment["pip"] + ["--no-deps", str(environment["wheel"])],
        check=True,
        env=environment["env"],
        cwd=environment["home"],
    )
    where = subprocess.run(
        [str(environment["venv"] / "bin" / "python"), "-c", "import dynlib; print(dynlib.__file__)"],
        env=environment["env"],
        cwd=environment["home"],
        capture_output=True,
        text=True,
        check=True,
    )
    assert where.stdout.startswith(str(environment["venv"])), where.stdout  # not the repository's dynlib
    offered = offered_notebooks()
    with ThreadPoolExecutor(max_workers=2) as pool:
        results = dict(zip(offered, pool.map(lambda p: run_notebook(environment, p), offered)))
    failed = {path: (r.stdout + r.stderr)[-1500:] for path, r in results.items() if r.returncode != 0}
    assert failed == {}, "\n\n".join(f"{path}:\n{text}" for path, text in failed.items())
