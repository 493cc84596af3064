"""The book on paper: the PDF of each edition that ``make pdf`` prints (tools/book_pdf.py).

Run after ``make pdf`` (``make test-browser`` makes the PDFs first). What the reader of the
HTML book finds must be on paper too, so the expectations are read from the built HTML, not
from the tool: every heading of every page of ``_toc.yml`` (the Chinese edition's in Chinese),
every picture the pages show; and from the sources every equation number ``\\tag{3.x}``. A few sheets are rendered
to pictures with poppler's ``pdftoppm`` and looked at: the contents, a figure, an animation's
still frame. Every font is embedded.
"""

import functools
import re
import shutil
import subprocess
import sys
from html.parser import HTMLParser
from pathlib import Path

import numpy as np
import pytest
from PIL import Image

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
INSTRUCTOR = ROOT / "_build" / "instructor" / "_build" / "html"
sys.path.insert(0, str(ROOT / "tools"))

import book_pdf  # noqa: E402

EDITIONS = sorted(book_pdf.EDITIONS)
PAGES = [docname for docname, _ in book_pdf.toc_pages()]
TAG = re.compile(r"\\tag\*?\{([^{}]+)\}")
HEADINGS = ("h1", "h2", "h3", "h4")


class _Article(HTMLParser):
    """The headings of a built page's article, each as its pieces of text between formulas
    (a formula is typeset glyphs on paper, not its TeX), and the pictures it shows."""

    def __init__(self):
        super().__init__()
        self.headings, self.images = [], 0
        self._in_article = self._in_math = self._in_link = 0
        self._heading = None

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        classes = (attrs.get("class") or "").split()
        self._in_article += tag == "article"
        if not self._in_article:
            return
        if tag in HEADINGS:
            self._heading = [""]
        elif self._in_math or "math" in classes:
            self._in_math += tag in ("span", "div")
        elif tag == "a" and "headerlink" in classes:
            self._in_link = 1
        elif tag == "img" and attrs.get("src", "").startswith(("data:image/gif", "../_images/", "_images/")):
            self.images += 1  # a figure, a widget's still, an animation's frame (its GIF in HTML)

    def handle_endtag(self, tag):
        self._in_article -= tag == "article"
        if tag in HEADINGS and self._heading is not None:
            self.headings.append([part.strip() for part in self._heading if part.strip()])
            self._heading = None
        elif self._in_math and tag in ("span", "div"):
            self._in_math -= 1
            if not self._in_math and self._heading is not None:
                self._heading.append("")
        elif tag == "a":
            self._in_link = 0

    def handle_data(self, data):
        if self._heading is not None and not self._in_math and not self._in_link:
            self._heading[-1] += data


@functools.cache
def _article(edition, docname):
    """The built page's headings and pictures, parsed once for every test that reads them."""
    parser = _Article()
    parser.feed((HTML / book_pdf.EDITIONS[edition][1] / f"{docname}.html").read_text(encoding="utf-8"))
    return parser


def _pdf(edition):
    path = HTML / "pdf" / book_pdf.EDITIONS[edition][0]
    if not path.is_file():
        pytest.fail(f"{path} is missing: run `make pdf` (after `make book`)")
    return path


def _needs(tool):
    if shutil.which(tool) is None:
        pytest.skip(f"{tool} is not installed (Debian package poppler-utils: `make poppler`)")


@functools.cache
def _text(path):
    """The PDF's text in the order it is drawn (``-raw``: a bilingual heading stays one line),
    one sheet after another, separated by form feeds; extracted once a file."""
    _needs("pdftotext")
    return subprocess.run(["pdftotext", "-raw", str(path), "-"], capture_output=True, text=True, check=True).stdout


def _squeezed(text):
    """Text without white space: a heading wraps differently on paper and on screen."""
    return re.sub(r"\s+", "", text)


@pytest.fixture(scope="module", params=EDITIONS)
def edition(request):
    return request.param


@pytest.fixture(scope="module")
def text(edition):
    return _text(_pdf(edition))


def test_every_heading_of_every_page_is_printed_in_order(edition, text):
    printed, cursor, missing, headings = _squeezed(text), 0, [], 0
    for docname in PAGES:
        for parts in _article(edition, docname).headings:
            headings += 1
            for part in parts:
                found = printed.find(_squeezed(part), cursor)
                if found < 0:
                    missing.append(f"{docname}: {' … '.join(parts)}")
                    break
                cursor = found
    assert headings > 100, f"only {headings} headings found in the built pages: is the book built?"
    assert not missing, f"{len(missing)} headings not in the {edition} PDF in reading order, first: {missing[:5]}"


def _captions(edition):
    """The parts' captions the edition's navigation shows (translated in the Chinese one)."""
    front = (HTML / book_pdf.EDITIONS[edition][1] / "book" / "preface.html").read_text(encoding="utf-8")
    return re.findall(r'class="caption-text">([^<]*)<', front)


def test_the_chinese_edition_is_printed_in_chinese():
    printed = _squeezed(_text(_pdf("zh")))
    for title in ("惯性张量", "勘误", "术语对照", "目录", "动画：此处印出", *_captions("zh")):
        assert _squeezed(title) in printed
    # An English heading that the Chinese edition translates is not in its PDF.
    assert "Energiesandthe" not in printed


def _tags():
    """Every equation number the book's sources give a display, ``\\tag{3.4}`` -> ``3.4``."""
    sources = [*(ROOT / "chapters").glob("*.ipynb"), *(ROOT / "book").glob("*.md")]
    return {number for source in sources for number in TAG.findall(source.read_text(encoding="utf-8"))}


def test_every_numbered_equation_keeps_its_number(edition, text):
    numbers = _tags()
    assert len(numbers) >= 10, f"only {len(numbers)} equation numbers found in the sources"
    printed = _squeezed(text)
    missing = sorted(number for number in numbers if f"({number})" not in printed)
    assert not missing, f"equation numbers not printed in the {edition} PDF: {missing}"


def test_no_raw_tex(edition, text):
    # Code listings print TeX in strings (r"\\frac{...}"), so look for what only untypeset math
    # shows: MathJax's delimiters as the HTML carries them, $$ and \\tag (never in the code).
    for raw in ("$$", "\\(", "\\)", "\\[", "\\]", "\\tag{"):
        assert raw not in text, f"raw TeX {raw!r} in the {edition} PDF"


def _images(path, first=None, last=None):
    """The image objects drawn, as (sheet, width, height), from poppler's ``pdfimages -list``."""
    _needs("pdfimages")
    pages = ["-f", str(first), "-l", str(last)] if first else []
    listing = subprocess.run(["pdfimages", "-list", *pages, str(path)], capture_output=True, text=True, check=True)
    rows = [line.split() for line in listing.stdout.splitlines()[2:]]
    return [(int(row[0]), int(row[3]), int(row[4])) for row in rows if row[2] == "image"]


def test_every_picture_is_printed(edition):
    shown = sum(_article(edition, docname).images for docname in PAGES)
    printed = _images(_pdf(edition))
    assert shown > 30, f"only {shown} pictures found in the built pages"
    # One image object per picture: a figure, a widget's still, an animation's printed frame.
    assert len(printed) >= shown, f"{edition} PDF draws {len(printed)} images, its pages show {shown}"


def test_every_font_is_embedded(edition):
    _needs("pdffonts")
    listing = subprocess.run(["pdffonts", str(_pdf(edition))], capture_output=True, text=True, check=True).stdout
    rows = listing.splitlines()[2:]
    assert rows, "no fonts listed"
    not_embedded = [row for row in rows if row.split()[-5] != "yes"]
    assert not not_embedded, f"fonts not embedded in the {edition} PDF: {not_embedded}"


def _sheet_of(text, words):
    """The first sheet (1-based) whose text holds ``words``."""
    for sheet, content in enumerate(text.split("\f"), start=1):
        if _squeezed(words) in _squeezed(content):
            return sheet
    raise AssertionError(f"{words!r} is on no sheet")


def _ink(path, sheet, tmp_path):
    """Fraction of a sheet rendered at 40 dpi that is not white, and its picture."""
    _needs("pdftoppm")
    stem = tmp_path / f"sheet-{sheet}"
    subprocess.run(["pdftoppm", "-r", "40", "-gray", "-png", "-singlefile", "-f", str(sheet), "-l", str(sheet),
                    str(path), str(stem)], check=True)  # fmt: skip
    pixels = np.asarray(Image.open(f"{stem}.png"))
    return float((pixels < 230).mean()), pixels


def test_sheets_rendered_to_pictures_show_text_and_figures(edition, text, tmp_path):
    path = _pdf(edition)
    sheets = text.count("\f")
    animation = _sheet_of(text, book_pdf.ANIMATION_NOTE[edition].split("{frames}")[0])
    # The contents: text only, a little ink; a sheet with an animation's still frame: its image
    # and more ink; the last sheet (references): text.
    contents, _ = _ink(path, 1, tmp_path)
    assert 0.02 < contents < 0.3, f"contents sheet: {contents:.1%} ink"
    assert not _images(path, 1, 1), "the contents sheet draws an image"
    frame, pixels = _ink(path, animation, tmp_path)
    drawn = _images(path, animation, animation)
    assert drawn, f"sheet {animation} holds the note of an animation but draws no image"
    assert frame > contents / 2, f"sheet {animation} with an animation's frame: {frame:.1%} ink"
    # Its foot carries its number: the bottom band is not blank.
    assert (pixels[-int(pixels.shape[0] * 0.06) :] < 230).any(), f"nothing at the foot of sheet {animation}"
    last, _ = _ink(path, sheets, tmp_path)
    assert last > 0.003, f"the last sheet is blank ({last:.2%} ink)"


def test_every_sheet_after_the_contents_is_numbered(edition, text):
    last_lines = [content.strip().splitlines()[-1] if content.strip() else "" for content in text.split("\f")[:-1]]
    contents = next(sheet for sheet, line in enumerate(last_lines) if line == "1")
    assert 1 <= contents <= 3, f"{contents} sheets before the one numbered 1"
    assert last_lines[contents:] == [str(n) for n in range(1, len(last_lines) - contents + 1)]


def test_bookmarks_hold_every_part_and_page(edition):
    from pypdf import PdfReader

    reader = PdfReader(_pdf(edition))
    top = [item.title for item in reader.outline if not isinstance(item, list)]
    assert top[1:] == _captions(edition), f"top-level bookmarks of the {edition} PDF: {top}"
    titles = []
    for item in reader.outline:
        if isinstance(item, list):
            titles += [entry.title for entry in item if not isinstance(entry, list)]
    for docname in PAGES[1:]:
        heading = " ".join(_article(edition, docname).headings[0])
        assert any(_squeezed(heading) == _squeezed(title) for title in titles), f"no bookmark for {heading!r}"


def test_the_front_page_links_both_pdfs():
    for edition in EDITIONS:
        front = (HTML / book_pdf.EDITIONS[edition][1] / "book" / "preface.html").read_text(encoding="utf-8")
        for name, *_ in book_pdf.EDITIONS.values():
            assert f'href="../pdf/{name}"' in front, f"the {edition} front page does not link {name}"
            assert (HTML / book_pdf.EDITIONS[edition][1] / "pdf" / name).is_file()


def test_the_instructor_editions_front_page_links_pdfs_that_are_there():
    """The instructor edition shares the preface, with its links to ``../pdf/``: ``make pdf`` puts
    the students' book on paper there too (the same files), so no link of its front page is dead."""
    front = INSTRUCTOR / "book" / "preface.html"
    if not front.is_file():
        pytest.fail(f"{front} is missing: run `make book-instructor` (make test-book builds it)")
    links = re.findall(r'href="([^"]+\.pdf)"', front.read_text(encoding="utf-8"))
    assert sorted(links) == sorted(f"../pdf/{name}" for name, *_ in book_pdf.EDITIONS.values()), links
    for link in links:
        target = (front.parent / link).resolve()
        assert target.is_file(), f"the instructor edition's front page links {link}, which is not there"
        assert target.read_bytes() == (HTML / "pdf" / target.name).read_bytes(), f"{link} is not the book's PDF"


def test_a_page_that_reaches_for_the_network_is_reported_and_printed_offline(tmp_path):
    """The book prints offline (``tools/offline_chromium.py``): a page's request to another host
    fails and is a problem of that page, which ``make pdf`` fails on."""
    import asyncio

    from browser_check import find_chromium

    if find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium'): the offline print not checked")
    (tmp_path / "book").mkdir()
    outside = "https://cdn.example.invalid/figure.png"  # .invalid: a name that never resolves
    (tmp_path / "book" / "page.html").write_text(
        f'<!DOCTYPE html><html lang="en"><body><article><h1>Page</h1><img src="{outside}" alt="x">'
        "</article></body></html>",
        encoding="utf-8",
    )
    server = book_pdf._serve(tmp_path)
    try:
        printed = book_pdf.Printed("book/page", None)
        base_url = f"http://127.0.0.1:{server.server_address[1]}"
        asyncio.run(book_pdf._print_edition(base_url, "en", [printed], {}))
    finally:
        server.shutdown()
    assert printed.problems == [f"tried to reach the network: {outside}"]
    assert printed.headings == ["Page"] and printed.pdf.startswith(b"%PDF")
