"""Every number a chapter's prose glues in shows, formatted, on its page in both editions.

A sentence writes a number computed by a cell of the same notebook with
``{glue:text}`key:format``` (dynlib.prose). The English build looks the key up while it reads
the notebook; the Chinese one fills its translated sentences later (book/_ext/glue_translated.py).
A number lost on the way would leave a gap in a sentence and, at most, a warning. So for each
chapter page of each edition, the numbers shown (MyST-NB's ``pasted-text`` spans) must be exactly
those the markdown asks for, each formatted from the value stored in the notebook.
Run after the book is built (``make test`` builds it first).
"""

import html
import json
import re
from collections import Counter
from pathlib import Path

import pytest
from myst_nb.core.variables import format_plain_text

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
ROLE = re.compile(r"\{glue:text\}`([^`:]+)(?::([^`]*))?`")
PASTED = re.compile(r'<span class="pasted-text">(.*?)</span>', re.S)


def _glued(notebook):
    """{key: text/plain} of the values a notebook's cells stored with dynlib.prose.glue."""
    found = {}
    for cell in notebook["cells"]:
        for output in cell.get("outputs", []):
            scrapbook = output.get("metadata", {}).get("scrapbook")
            if scrapbook:
                found[scrapbook["name"]] = "".join(output["data"][scrapbook["mime_prefix"] + "text/plain"])
    return found


def expected(path):
    """The texts the page must show for its glue roles, as a multiset."""
    notebook = json.loads(path.read_text(encoding="utf-8"))
    values = _glued(notebook)
    wanted = Counter()
    for cell in notebook["cells"]:
        if cell["cell_type"] == "markdown":
            for key, spec in ROLE.findall("".join(cell["source"])):
                wanted[format_plain_text(values[key], spec or "s")] += 1
    return wanted


GLUING = sorted(p for p in (ROOT / "chapters").glob("*.ipynb") if ROLE.search(p.read_text(encoding="utf-8")))


def test_the_chapters_glue_numbers_into_their_prose():
    assert len(GLUING) >= 4, GLUING


@pytest.mark.parametrize("edition", ["", "zh/"])
@pytest.mark.parametrize("notebook", GLUING, ids=lambda p: p.stem)
def test_each_glued_number_shows_on_the_page(edition, notebook):
    page = HTML / edition / "chapters" / f"{notebook.stem}.html"
    if not page.is_file():
        pytest.fail(f"{page} is not built: run `make book` first")
    text = page.read_text(encoding="utf-8")
    shown = Counter(html.unescape(span) for span in PASTED.findall(text))
    assert shown == expected(notebook)
    assert "{glue" not in text  # no role left unparsed
