"""The Chinese edition in the browser: its furniture is Chinese, its download button gives the
Chinese notebook, and the language switch keeps the reader's place.

The built book (``make book``) is served from 127.0.0.1 and opened in headless Chromium. On a
Chinese page the search box's placeholder, the header's tooltips (as a reader sees them, on
hovering a button), the names of its landmarks and controls (aria-label) and the footer must
read in Chinese, in mainland usage (打印, not 列印); the same checks on the English page must
find English, so they can tell. The language switch, clicked with a section in view, must land
on that section of the twin page.
"""

import functools
import http.server
import json
import re
import sys
import threading
import zipfile
from pathlib import Path

import polib
import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
sys.path.insert(0, str(ROOT / "tools"))

import browser_check  # noqa: E402

PAGE = "chapters/3_2_1_energy_spring_mass.html"
# Words that stay Latin in Chinese text: names, formats, licences, keys, the switch to English.
LATIN = {"PDF", "MIT", "CC", "BY", "SA", "English", "Ctrl", "ipynb", "pdf"}
# The names a screen reader announces for the page's landmarks and controls ("Main" for the book's
# navigation, "Page" for its printed contents, ...): every aria-label, as the page's scripts leave them.
LABELS = """() => [...document.querySelectorAll('[aria-label]')].map(e => e.getAttribute('aria-label'))"""
TOOLTIPS = """() => [...document.querySelectorAll(
        '.bd-header-article [data-bs-toggle="tooltip"], .bd-header-article .dropdown-item')]
    .map(e => e.getAttribute('data-bs-original-title') || e.getAttribute('data-bs-title')
              || e.getAttribute('title') || '')"""


def english_words(text):
    """The Latin words of ``text`` that a Chinese page should not show.

    >>> english_words("打印成 PDF；Search this book...")
    ['Search', 'this', 'book']
    """
    return [word for word in re.findall(r"[A-Za-z]{2,}", text) if word not in LATIN]


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def browser():
    if not (HTML / "zh" / PAGE).is_file() or not (HTML / PAGE).is_file():
        pytest.fail("the book is not built: run `make book` first")
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium')")
    from playwright.sync_api import sync_playwright

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(HTML)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    with sync_playwright() as playwright:
        chromium = playwright.chromium.launch(
            executable_path=browser_check.find_chromium(), args=browser_check.CHROMIUM_ARGS
        )
        context = chromium.new_context(viewport={"width": 1366, "height": 768})
        context.base = f"http://127.0.0.1:{server.server_address[1]}"
        yield context
        chromium.close()
    server.shutdown()


def _open(context, edition):
    """A page of the book as a reader meets it: loaded, its math typeset (which moves the text)."""
    page = context.new_page()
    page.goto(f"{context.base}/{edition}{PAGE}")
    page.evaluate(browser_check.WAIT_FOR_MATHJAX)
    return page


def _furniture(context, edition):
    page = _open(context, edition)
    page.locator(".bd-header-article .primary-toggle").hover()
    page.wait_for_selector(".tooltip .tooltip-inner")
    shown = page.inner_text(".tooltip .tooltip-inner")
    furniture = {
        "placeholder": " ".join(page.eval_on_selector_all("input[name='q']", "els => els.map(e => e.placeholder)")),
        "tooltip on hover": shown,
        "tooltips": " ".join(page.evaluate(TOOLTIPS)),
        "footer": page.inner_text("footer.bd-footer-content"),
        "labels": " ".join(page.evaluate(LABELS)),
    }
    page.close()
    return furniture


def test_a_chinese_pages_furniture_is_chinese(browser):
    furniture = _furniture(browser, "zh/")
    assert {part: english_words(text) for part, text in furniture.items()} == dict.fromkeys(furniture, [])
    assert "打印" in furniture["tooltips"] and "列印" not in furniture["tooltips"]
    assert "搜索" in furniture["placeholder"]
    assert "全书导航" in furniture["labels"] and "本页目录" in furniture["labels"], furniture["labels"]


def test_an_english_pages_furniture_is_english(browser):
    furniture = _furniture(browser, "")
    assert all(english_words(text) for text in furniture.values()), furniture
    assert "Search this book..." in furniture["placeholder"]
    assert {"Main", "Page"} <= set(furniture["labels"].split()), furniture["labels"]


@pytest.mark.parametrize(
    ("edition", "twin", "section"), [("", "zh/", "case-1-the-support-held-fixed"), ("zh/", "", "the-motion")]
)
def test_the_language_switch_keeps_the_section_in_view(browser, edition, twin, section):
    page = _open(browser, edition)
    page.eval_on_selector(f"section#{section}", "s => s.scrollIntoView()")
    # Clicked where it is, as a reader does (Playwright's click would first scroll the sticky header's link).
    box = page.locator("a.language-switch").bounding_box()
    with page.expect_navigation():
        page.mouse.click(box["x"] + box["width"] / 2, box["y"] + box["height"] / 2)
    assert page.url == f"{browser.base}/{twin}{PAGE}#{section}"
    page.evaluate(browser_check.WAIT_FOR_MATHJAX)
    top = page.eval_on_selector(f"section#{section}", "s => s.getBoundingClientRect().top")
    assert 0 <= top < 768 / 3, top
    page.close()


def test_the_download_button_gives_the_notebook_of_the_pages_language(browser):
    notebooks = {}
    for edition in ("", "zh/"):
        page = browser.new_page()
        page.goto(f"{browser.base}/{edition}{PAGE}")
        href = page.eval_on_selector(".btn-download-source-button", "a => a.href")
        notebooks[edition] = json.loads(page.request.get(href).text())
        page.close()
    first = {edition: "".join(nb["cells"][0]["source"]).splitlines()[0] for edition, nb in notebooks.items()}
    source = json.loads((ROOT / PAGE.replace(".html", ".ipynb")).read_text(encoding="utf-8"))
    title = "".join(source["cells"][0]["source"]).splitlines()[0]
    catalogue = polib.pofile(str(ROOT / "locale" / "zh_CN" / "LC_MESSAGES" / PAGE.replace(".html", ".po")))
    assert first[""] == title
    assert first["zh/"] == "# " + catalogue.find(title.removeprefix("# ")).msgstr != title
    code = {edition: [c for c in nb["cells"] if c["cell_type"] == "code"] for edition, nb in notebooks.items()}
    assert code[""] == code["zh/"]


def test_run_yourself_offers_both_archives_of_the_offered_notebooks():
    offered = sorted(p.relative_to(ROOT).as_posix() for p in ROOT.glob("[ce][hx]*/*.ipynb"))
    for edition in ("", "zh/"):
        page = (HTML / edition / "book" / "run_yourself.html").read_text(encoding="utf-8")
        for language, served in (("en", ""), ("zh", "zh/")):
            assert f'href="../run/notebooks-{language}.zip"' in page
            with zipfile.ZipFile(HTML / edition / "run" / f"notebooks-{language}.zip") as archive:
                assert sorted(archive.namelist()) == offered
                for name in offered:
                    assert archive.read(name) == (HTML / served / "_sources" / name).read_bytes(), name
