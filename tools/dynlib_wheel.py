"""Build the wheel of dynlib from its source checkout, for a machine without the repository.

Build tooling, kept out of the package it builds: the book's build (``book/_ext/offline_book.py``)
and ``dynlib-grade gradescope`` load this file from the checkout.

Both the book (its "Run the notebooks yourself" page offers the wheel for download) and the
Gradescope autograder (which installs it on Gradescope's machine) ship dynlib this way. The
distribution is named ``robot-dynamics-executable`` (PyPI's ``dynlib`` is another library);
the import name stays ``dynlib``. The wheel is built from a copy of the package in a
temporary folder, so no ``build/`` folder is left in the checkout.

>>> wheel = build_wheel(getfixture("tmp_path"))
>>> wheel.name.startswith("robot_dynamics_executable-"), wheel.suffix
(True, '.whl')

The figures' Chinese font travels in it, with its licence (``dynlib.notebook.CJK_FONT``):

>>> import zipfile
>>> sorted(name for name in zipfile.ZipFile(wheel).namelist() if name.startswith("dynlib/fonts/"))
['dynlib/fonts/NotoSansCJKsc-dynlib.otf', 'dynlib/fonts/OFL.txt']
"""

import shutil
import subprocess
import sys
import tempfile
from pathlib import Path

CHECKOUT = Path(__file__).resolve().parent.parent
PACKAGE = CHECKOUT / "dynlib"
PACKAGE_FILES = ("pyproject.toml", "README.md", "LICENSE")


def build_wheel(target: Path) -> Path:
    """Build the wheel of this dynlib into the folder ``target`` (made if missing; any older wheel
    there is removed) and return its path.

    Raises ``ValueError`` when dynlib is not a source checkout (an installed copy has no
    ``pyproject.toml`` beside it) or when pip cannot build the wheel.
    """
    target = Path(target)
    if not (CHECKOUT / "pyproject.toml").is_file():
        raise ValueError(
            f"dynlib at {PACKAGE} is not a source checkout (no pyproject.toml beside it): "
            "build from a clone of the course"
        )
    with tempfile.TemporaryDirectory(prefix="dynlib-wheel-") as folder:
        source = Path(folder) / "source"
        shutil.copytree(PACKAGE, source / "dynlib", ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
        for name in PACKAGE_FILES:
            shutil.copy2(CHECKOUT / name, source / name)
        built = Path(folder) / "wheel"
        result = subprocess.run(
            [
                sys.executable,
                "-m",
                "pip",
                "wheel",
                "--quiet",
                "--disable-pip-version-check",
                "--no-deps",
                "--no-build-isolation",
                "--wheel-dir",
                str(built),
                str(source),
            ],
            capture_output=True,
            text=True,
            check=False,
        )
        wheels = list(built.glob("*.whl")) if result.returncode == 0 else []
        if len(wheels) != 1:
            raise ValueError(f"could not build the wheel of dynlib: {result.stderr.strip()[-500:]}")
        target.mkdir(parents=True, exist_ok=True)
        for old in target.glob("*.whl"):
            old.unlink()
        return Path(shutil.copy2(wheels[0], target / wheels[0].name))
