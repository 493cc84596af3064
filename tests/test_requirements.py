"""The requirements files pin every distribution of their group, each once, as installed.

``requirements.txt`` (the development set), ``requirements/students.txt`` and
``requirements/grader.txt`` are written by tools/requirements_lock.py from the installed
metadata. That a new venv made from one of them with ``pip install --no-deps`` is complete
(``pip check`` clean) is what the closure below promises; here each file is compared with the
closure of its group's requirements, as the installed distributions state them.
"""

import sys
from pathlib import Path

import pytest
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import requirements_lock  # noqa: E402
from student_requirements import pins_of, student_requirements  # noqa: E402


@pytest.mark.parametrize("group", sorted(requirements_lock.GROUPS))
def test_each_group_pins_exactly_its_closure_as_installed(group):
    file = ROOT / requirements_lock.GROUPS[group][0]
    pins = pins_of(file)  # exact pins only, no name twice
    closure = requirements_lock.closures()[group]
    assert set(pins) == set(closure), (sorted(set(closure) - set(pins)), sorted(set(pins) - set(closure)))
    assert {key: dist.version for key, dist in closure.items()} == pins
    assert file.read_text(encoding="utf-8") == requirements_lock.render(group), (
        f"{file.name} is not what tools/requirements_lock.py writes: run it after installing a package"
    )


def test_the_groups_nest_and_the_students_list_is_the_students_group():
    pins = {group: pins_of(ROOT / file) for group, (file, _, _) in requirements_lock.GROUPS.items()}
    assert pins["students"].items() <= pins["dev"].items()
    assert pins["grader"].items() <= pins["students"].items()
    assert {"pytest", "ruff", "jupyter-book"} <= set(pins["dev"]) - set(pins["students"])
    assert {"jupyterlab", "pin"} <= set(pins["students"]) - set(pins["grader"])
    assert {"nbclient", "ipykernel", "confusable-homoglyphs"} <= set(pins["grader"])
    served = dict(line.split("==") for line in student_requirements())
    served = {canonicalize_name(name): version for name, version in served.items()}
    assert served == pins["students"]
