"""The Chinese catalogue is complete and in step with the English pages.

The messages of every English page are extracted afresh (``tools/zh_edition.py pot``, the
step ``make translations`` starts with) and compared with ``locale/zh_CN/LC_MESSAGES``:
an English sentence changed without its translation, a new page without a catalogue, an
empty or fuzzy translation, each fails here. A translation must also keep the message's
markup: the same math, code, roles (targets) and link addresses, since MyST parses it again
(each piece at least once: a bilingual English heading may name a symbol twice). And it
must read as one paragraph when parsed alone, as Sphinx parses it: otherwise Sphinx drops it
without a warning and the page shows the English (a heading translated as "1. ..." reads as
a list). The Chinese build itself warns, an error in ``make test-book``, wherever a page
shows a message in English that its catalogue translates (``book/_ext/editions.py``); the
last test here builds a small book to see that it does.
"""

import re
import subprocess
import sys
from pathlib import Path

import polib
import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "book" / "_ext"))

from edition_notebooks import PARSER  # noqa: E402  (MyST's parser, with the book's syntax)

CATALOGUE = ROOT / "locale" / "zh_CN" / "LC_MESSAGES"
PO_FILES = sorted(p.relative_to(CATALOGUE).with_suffix("").as_posix() for p in CATALOGUE.rglob("*.po"))
# The furniture of every page (theme, Sphinx, the book's settings), not a page's messages.
FURNITURE = "sphinx"
PAGES = [page for page in PO_FILES if page != FURNITURE]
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
    missing = sorted(set(english) - set(PAGES))
    stale = sorted(set(PAGES) - set(english))
    assert not missing, f"pages with no Chinese catalogue: {missing}; {UPDATE}"
    assert not stale, f"catalogues of pages the book no longer has: {stale}; delete them"


@pytest.mark.parametrize("page", PAGES)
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


def reads_as_a_paragraph(text):
    r"""Whether MyST reads ``text`` alone as one paragraph (what Sphinx needs of a translation).

    >>> reads_as_a_paragraph(r"1\. 刚体的动力学方程"), reads_as_a_paragraph("1. 刚体的动力学方程")
    (True, False)
    """
    blocks = [token.type for token in PARSER.parse(text) if token.level == 0]
    return blocks == ["paragraph_open", "paragraph_close"]


@pytest.mark.parametrize("page", PO_FILES)
def test_translations_read_as_paragraphs(page):
    dropped = [
        (entry.msgid, entry.msgstr)
        for entry in _catalogue(page).translated_entries()
        if entry.msgstr != entry.msgid and not reads_as_a_paragraph(entry.msgstr)
    ]
    assert not dropped, (
        f"{page}: {len(dropped)} translations that Sphinx would drop (they do not read as a paragraph; "
        f"escape a leading '1.' as '1\\.'), first (msgid, msgstr): {dropped[0]}"
    )


def _build_small_book(folder, heading_translation):
    """Build a one-page MyST book in Chinese with the book's ``editions`` extension; return
    its warnings."""
    import io

    from sphinx import locale
    from sphinx.application import Sphinx

    (folder / "locale" / "zh_CN" / "LC_MESSAGES").mkdir(parents=True)
    (folder / "conf.py").write_text(
        f"import sys\nsys.path.insert(0, {str(ROOT / 'book' / '_ext')!r})\n"
        "extensions = ['myst_parser', 'editions']\nlanguage = 'zh_CN'\nlocale_dirs = ['locale']\n"
        "gettext_compact = False\nhtml_theme_options = {}\n",
        encoding="utf-8",
    )
    (folder / "index.md").write_text("# Title\n\n## 1. A heading\n\nA paragraph.\n", encoding="utf-8")
    catalogue = polib.POFile()
    for msgid, msgstr in (("Title", "标题"), ("1. A heading", heading_translation), ("A paragraph.", "一段。")):
        catalogue.append(polib.POEntry(msgid=msgid, msgstr=msgstr))
    catalogue.save(str(folder / "locale" / "zh_CN" / "LC_MESSAGES" / "index.po"))
    warnings = io.StringIO()
    locale.translators.clear()  # Sphinx keeps a catalogue per domain ("index") for the process
    Sphinx(folder, folder, folder / "_out", folder / "_doctrees", "dummy", status=None, warning=warnings).build()
    return warnings.getvalue()


def test_the_chinese_build_warns_of_a_translation_it_drops(tmp_path):
    dropped = _build_small_book(tmp_path / "dropped", "1. 一个标题")
    assert "was not used" in dropped and "1. A heading" in dropped, dropped
    assert "was not used" not in _build_small_book(tmp_path / "kept", "1\\. 一个标题")


# One term for one thing, the chapter's own (seed chapter: 哥氏加速度系数, 伪惯量矩阵, 支架, 匀质杆),
# and the calques a Chinese-reading review found. A variant may stand in a translation only as
# often as in its English message (the glossary names the variants on purpose).
TERMS = {  # variant (a regular expression): the book's word
    "科里奥利|科氏": "哥氏 (哥氏力, 哥氏加速度系数)",
    "伪惯性矩阵": "伪惯量矩阵",
    "(?<!伪)惯性矩阵|(?<!伪)惯量矩阵": "质量矩阵 (the mass matrix M)",
    "支座": "支架",
    "均质|均匀(?!分布)": "匀质",
    "关于质心": "对质心",
    "小手臂": "连杆少的机械手",
    "次小矩阵乘法": "小矩阵乘法的次数",
    "命名物体": "圆盘专用函数",
    "前置部分": "说明",
    "有敌意": "恶意",
    "列印": "打印",
}


@pytest.mark.parametrize("page", PO_FILES)
def test_one_term_for_one_thing(page):
    strays = [
        (variant, term, entry.msgstr[:80])
        for entry in _catalogue(page).translated_entries()
        for variant, term in TERMS.items()
        if len(re.findall(variant, entry.msgstr)) > len(re.findall(variant, entry.msgid))
    ]
    assert not strays, f"{page}: {len(strays)} translations use a variant, first (variant, use, msgstr): {strays[0]}"
