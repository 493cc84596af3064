"""Students install what students run: an exercise notebook's ``check`` and the answers' wire
format work with dynlib's base dependencies alone. A fresh Python is started in which every
module of the ``grading`` extra's distributions (read from pyproject.toml) cannot be imported,
and it does what an exercise notebook does."""

import subprocess
import sys
import tomllib
from importlib import metadata
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]

NOTEBOOK = r"""
import importlib.abc, sys

class Refuse(importlib.abc.MetaPathFinder):
    def find_spec(self, name, path, target=None):
        if name.split(".")[0] in BLOCKED:
            raise ModuleNotFoundError(f"{name} is in the grading extra", name=name)

sys.meta_path.insert(0, Refuse())

import sympy as sp
from dynlib.grading import Checker

check = Checker.load("ex_3_1_inertia")
M, R = sp.symbols("M R", positive=True)
check("I_disc", M * R**2 / 2)
check("I_disc", sp.Symbol("\u039c") * R**2 / 2)  # a Greek capital Mu for M
print(check.params("alice")["M_disc"] > 0)

from dynlib.grading import serialize, trees, wire
tree = serialize.to_tree(M * R**2 / 2)
print(trees.evaluate(trees.parse(tree), {"M": 2.0, "R": 3.0}), wire.ANSWER_MIME)
print(sorted(name for name in sys.modules if name.split(".")[0] in BLOCKED))
"""


def grading_extra_modules():
    """The top-level modules of the distributions the ``grading`` extra names."""
    project = tomllib.loads((ROOT / "pyproject.toml").read_text(encoding="utf-8"))["project"]
    extra = {canonicalize_name(Requirement(r).name) for r in project["optional-dependencies"]["grading"]}
    base = {canonicalize_name(Requirement(r).name) for r in project["dependencies"]}
    assert extra and not extra & base
    modules = {
        module
        for module, dists in metadata.packages_distributions().items()
        if any(canonicalize_name(d) in extra for d in dists)
    }
    assert {"nbclient", "yaml"} <= modules, modules  # the extra's distributions are installed here
    return modules


def test_check_and_the_wire_format_need_only_the_base_dependencies(tmp_path):
    blocked = grading_extra_modules()
    code = f"BLOCKED = {sorted(blocked)!r}\n" + NOTEBOOK
    done = subprocess.run(
        [sys.executable, "-c", code], cwd=tmp_path, capture_output=True, text=True, timeout=120, check=False
    )
    assert done.returncode == 0, done.stderr
    lines = done.stdout.splitlines()
    assert lines[0].startswith("I_disc: ✓ a single expression in M, R"), lines
    assert "Greek capital letter Mu" in lines[1] and "type the Latin letter M" in lines[1], lines
    assert lines[2] == "True"
    assert lines[3] == f"(9+0j) {'application/vnd.dynlib.answers+json'}"
    assert lines[4] == "[]", "no module of the grading extra was imported"
