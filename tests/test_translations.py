"""The Chinese catalogue is complete and in step with the English pages.

The messages of every English page are extracted afresh (``tools/zh_edition.py pot``, the
step ``make translations`` starts with) and compared with ``locale/zh_CN/LC_MESSAGES``:
an English sentence changed without its translation, a new page without a catalogue, an
empty or fuzzy translation, each fails here. A translation must also keep the message's
markup: the same math, code, roles (targets) and link addresses, since MyST parses it again
(each piece at least once: a bilingual English heading may name a symbol twice).
"""

import re
import subprocess
import sys
from pathlib import Path

import polib
import pytest

ROOT = Path(__file__).resolve().parents[1]
CATALOGUE = ROOT / "locale" / "zh_CN" / "LC_MESSAGES"
PO_FILES = sorted(p.relative_to(CATALOGUE).with_suffix("").as_posix() for p in CATALOGUE.rglob("*.po"))
UPDATE = "run `make translations`, then translate the new or changed messages (CONTRIBUTING.md)"

ROLE = re.compile(r"\{[\w:-]+\}`([^`]*)`")
CODE = re.compile(r"``[^`].*?``|`[^`]+`")
MATH = re.compile(r"\$\$.+?\$\$|\$[^$]+\$", re.DOTALL)
LINK = re.compile(r"\]\(([^)\s]+)\)")


def _role_target(match):
    """``{ref}`text <target>``` -> ``{ref}<target>``: link text is translated, its target is not."""
    content = match.group(1)
    target = re.search(r"<([^<>]+)>$", content)
    return match.group(0).split("`")[0] + (target.group(1) if target else content)


def markup(text):
    """The set of pieces of a MyST message that a translation must keep unchanged.

    >>> sorted(markup("See {ref}`the box <errata-box>`, where $I_{xy}$ is `I_xy` ([doc](a.md))."))
    ['$I_{xy}$', '([a.md])', '`I_xy`', '{ref}errata-box']
    """
    roles = [_role_target(m) for m in ROLE.finditer(text)]
    text = ROLE.sub(" ", text)
    code = CODE.findall(text)
    text = CODE.sub(" ", text)
    links = [f"([{address}])" for address in LINK.findall(text)]
    return frozenset(roles + code + MATH.findall(text) + links)


@pytest.fixture(scope="module")
def english(tmp_path_factory):
    """{page: set of msgids} extracted from the English pages as they are now."""
    pots = tmp_path_factory.mktemp("gettext")
    subprocess.run([sys.executable, str(ROOT / "tools" / "zh_edition.py"), "pot", str(pots)], check=True)
    return {
        p.relative_to(pots).with_suffix("").as_posix(): {entry.msgid for entry in polib.pofile(str(p))}
        for p in pots.rglob("*.pot")
        if ".doctrees" not in p.parts
    }


def _catalogue(page):
    return polib.pofile(str(CATALOGUE / f"{page}.po"))


def test_every_page_has_a_catalogue_and_no_other(english):
    missing = sorted(set(english) - set(PO_FILES))
    stale = sorted(set(PO_FILES) - set(english))
    assert not missing, f"pages with no Chinese catalogue: {missing}; {UPDATE}"
    assert not stale, f"catalogues of pages the book no longer has: {stale}; delete them"


@pytest.mark.parametrize("page", PO_FILES)
def test_catalogue_is_in_step_with_the_english_page(english, page):
    current = english.get(page, set())
    catalogued = {entry.msgid for entry in _catalogue(page) if not entry.obsolete}
    missing = sorted(current - catalogued)
    stale = sorted(catalogued - current)
    assert not missing, f"{page}: {len(missing)} English messages not in the catalogue, first: {missing[0]!r}; {UPDATE}"
    assert not stale, f"{page}: {len(stale)} messages no longer in the English page, first: {stale[0]!r}; {UPDATE}"


@pytest.mark.parametrize("page", PO_FILES)
def test_every_message_is_translated(page):
    catalogue = _catalogue(page)
    untranslated = [entry.msgid for entry in catalogue.untranslated_entries()]
    fuzzy = [entry.msgid for entry in catalogue.fuzzy_entries()]
    assert not untranslated, f"{page}: {len(untranslated)} messages untranslated, first: {untranslated[0]!r}"
    assert not fuzzy, f"{page}: {len(fuzzy)} fuzzy translations to check, first: {fuzzy[0]!r}"


@pytest.mark.parametrize("page", PO_FILES)
def test_translations_keep_the_markup(page):
    changed = [
        (
            entry.msgid,
            sorted(markup(entry.msgid) - markup(entry.msgstr)),
            sorted(markup(entry.msgstr) - markup(entry.msgid)),
        )
        for entry in _catalogue(page).translated_entries()
        if markup(entry.msgid) != markup(entry.msgstr)
    ]
    assert not changed, (
        f"{page}: {len(changed)} translations change the markup, first (msgid, lost, added): {changed[0]}"
    )


def test_markup_check_can_fail():
    assert markup("the tensor $I$ (3.7)") != markup("张量 $J$ (3.7)")
    assert markup("{ref}`box <errata-a>`") != markup("{ref}`盒子 <errata-b>`")
    assert markup("{ref}`box <errata-a>`") == markup("{ref}`盒子 <errata-a>`")
