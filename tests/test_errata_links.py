"""The errata page keeps its promise: every entry links a place in a chapter where the line is checked.

For section 3.3 each target must head a markdown cell, be followed directly by a heading, and be
followed (in the next code cell) by a check: a cell with an ``assert``.
"""

import json
import re
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
REF = re.compile(r"\{ref\}`(?:[^`<]*<)?(errata-[a-z0-9-]+)>?`")


def targets():
    """Each MyST target in the chapters: (notebook, index of its cell, the lines after the target)."""
    found = {}
    for path in sorted((ROOT / "chapters").glob("*.ipynb")):
        cells = json.loads(path.read_text())["cells"]
        for index, cell in enumerate(cells):
            lines = "".join(cell["source"]).split("\n")
            for k, line in enumerate(lines):
                match = re.fullmatch(r"\((errata-[a-z0-9-]+)\)=", line.strip())
                if match and cell["cell_type"] == "markdown":
                    found[match.group(1)] = (path.name, cells, index, lines[k + 1 :])
    return found


def links(fragment):
    return sorted(set(REF.findall((ROOT / "book" / "errata" / fragment).read_text())))


@pytest.mark.parametrize("fragment", ["3_1.md", "3_2.md", "3_3.md"])
def test_every_errata_link_has_a_target_in_a_chapter(fragment):
    found = targets()
    assert links(fragment), f"{fragment} links nothing"
    missing = [name for name in links(fragment) if name not in found]
    assert not missing, f"{fragment}: no chapter defines {missing}"


@pytest.mark.parametrize("name", links("3_3.md"))
def test_each_3_3_entry_is_a_heading_followed_by_a_check(name):
    notebook, cells, index, after = targets()[name]
    assert after and after[0].startswith("#"), f"{name} in {notebook}: the target is not directly followed by a heading"
    following = next(cell for cell in cells[index + 1 :] if cell["cell_type"] == "code")
    assert "assert" in "".join(following["source"]), f"{name} in {notebook}: the next code cell checks nothing"
