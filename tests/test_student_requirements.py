"""tools/student_requirements.py: the closure it follows and the pins it writes.

Whether pip, given the list, installs exactly it is checked in a new venv by
tests/test_run_elsewhere.py; here, the pieces, each against what the installed metadata says.
"""

import doctest
import sys
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import student_requirements  # noqa: E402
from student_requirements import dependency_closure, pins_of  # noqa: E402


def test_doctests():
    assert doctest.testmod(student_requirements).failed == 0


def test_a_dependency_asked_for_with_an_extra_brings_the_extra_s_requirements():
    # jupyter-events asks for jsonschema[format-nongpl]; fqdn comes only through that extra.
    asks = [Requirement(text) for text in metadata.requires("jupyter-events")]
    assert any(r.name == "jsonschema" and "format-nongpl" in r.extras for r in asks)
    assert all(Requirement(t).marker is not None for t in metadata.requires("jsonschema") if t.startswith("fqdn"))
    assert "fqdn" not in dependency_closure({"jsonschema": ()})
    assert "fqdn" in dependency_closure({"jsonschema": ("format-nongpl",)})
    assert "fqdn" in dependency_closure({"jupyter-events": ()})


def test_dynlib_s_extras_bring_pinocchio_and_the_grader_while_the_checker_needs_only_the_base():
    plain = dependency_closure({student_requirements.DISTRIBUTION: ()})
    both = dependency_closure(student_requirements.TOP_LEVEL)
    # check() and its Chinese feedback run on the base install; the grader and Pinocchio are extras.
    assert {"confusable-homoglyphs", "polib"} <= set(plain)
    assert "pin" not in plain and "pyyaml" not in plain and "nbclient" not in plain
    assert {"pin", "confusable-homoglyphs", "pyyaml", "sympy", "jupyterlab"} <= set(both)


def test_every_line_is_the_repository_pin_or_the_installed_version():
    pins = pins_of()
    for line in student_requirements.student_requirements():
        name, version = line.split("==")
        assert version == pins.get(canonicalize_name(name), metadata.version(name)), line


@pytest.mark.parametrize(
    "text, problem",
    [("numpy>=2\n", "not an exact pin"), ("numpy==2.4.6\nNumPy==2.0.0\n", "pinned twice")],
)
def test_a_requirements_file_that_is_not_exact_pins_is_refused(tmp_path, text, problem):
    (tmp_path / "requirements.txt").write_text(text)
    with pytest.raises(ValueError, match=problem):
        pins_of(tmp_path / "requirements.txt")


def test_a_stale_environment_is_refused(tmp_path):
    (tmp_path / "requirements.txt").write_text("numpy==0.0.1\n")
    with pytest.raises(ValueError, match="numpy .* is installed but .* pins 0.0.1"):
        student_requirements.student_requirements(tmp_path / "requirements.txt")


def test_a_missing_distribution_is_named():
    with pytest.raises(ValueError, match="no-such-distribution-here is required but not installed"):
        dependency_closure({"no-such-distribution-here": ()})
