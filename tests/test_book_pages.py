"""The built book, as a reader sees it: every page in headless Chromium, offline.

Run after the book is built (``make test`` builds it first). Each page of both editions
(English in ``_build/html``, Chinese in ``_build/html/zh``) must show typeset math, load
every image, reach no other host than the local server, and log no console error; each
must declare its language and link to its twin in the other edition. Screenshots are saved
under ``_build/screenshots/`` (``zh/`` for the Chinese edition) for a person to look at.
"""

import posixpath
import re
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
sys.path.insert(0, str(ROOT / "tools"))

import browser_check  # noqa: E402

PAGES = sorted(
    p.relative_to(HTML).as_posix()
    for p in HTML.rglob("*.html")
    if "_static" not in p.parts and p.name not in ("genindex.html", "search.html")
)
ENGLISH = [page for page in PAGES if not page.startswith("zh/")]
EDITIONS = {"": "en", "zh/": "zh-CN"}  # page prefix: the <html lang> of its pages
REDIRECTS = {"index.html", "zh/index.html"}  # Jupyter Book's one-line redirects to the first page


@pytest.fixture(scope="module")
def reports():
    if not HTML.is_dir():
        pytest.fail("the book is not built: run `make book` first")
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed and could not be (Debian package 'chromium'); pages not checked")
    found = browser_check.check_book(HTML, screenshots=ROOT / "_build" / "screenshots", pages=PAGES)
    return {report.page: report for report in found}


def test_the_book_has_its_pages():
    names = set(PAGES)
    for page in ("book/preface.html", "book/notation.html", "book/errata.html", "book/references.html"):
        assert page in names
    assert [page.removeprefix("zh/") for page in PAGES if page.startswith("zh/")] == ENGLISH, (
        "the Chinese edition (_build/html/zh) must have the pages of the English one"
    )


@pytest.mark.parametrize("page", [page for page in PAGES if page not in REDIRECTS])
def test_page_declares_its_language_and_links_its_twin(page):
    prefix = "zh/" if page.startswith("zh/") else ""
    twin = ("" if prefix else "zh/") + page.removeprefix(prefix)
    html = (HTML / page).read_text(encoding="utf-8")
    assert re.search(r"<html[^>]* lang=\"([^\"]+)\"", html).group(1) == EDITIONS[prefix]
    links = re.findall(r'<a class="btn btn-sm language-switch" href="([^"]+)"', html)
    assert len(links) == 1, f"{page}: expected one language switch in the header, found {len(links)}"
    assert posixpath.normpath(posixpath.join(posixpath.dirname(page), links[0])) == twin
    assert (HTML / twin).is_file()


@pytest.mark.parametrize("page", PAGES)
def test_page_renders_offline(reports, page):
    report = reports[page]
    assert report.problems == [], "\n".join(report.problems)


@pytest.mark.parametrize("edition", EDITIONS)
def test_math_is_typeset_somewhere(reports, edition):
    assert reports[f"{edition}book/notation.html"].math_elements > 20


def test_check_detects_raw_tex(tmp_path):
    """The check itself must be able to fail: a page with untypeset TeX is reported."""
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed")
    (tmp_path / "raw.html").write_text(
        "<html><body><main><p>$$\\frac{1}{2} m v^2$$</p><img src='missing.png'></main></body></html>"
    )
    (report,) = browser_check.check_book(tmp_path, pages=["raw.html"])
    problems = "\n".join(report.problems)
    assert "raw TeX" in problems and "image not loaded" in problems


def test_check_detects_math_that_mathjax_rejects(tmp_path):
    """A formula MathJax cannot typeset (here \\tag inside split) is reported, with its reason."""
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed")
    mathjax = HTML / "_static" / "mathjax"
    (tmp_path / "_static").mkdir()
    (tmp_path / "_static" / "mathjax").symlink_to(mathjax)
    (tmp_path / "bad.html").write_text(
        '<html><head><script defer src="_static/mathjax/tex-mml-chtml.js"></script></head><body><main>'
        '<div class="math">\\[\\begin{split}a \\\\ b \\tag{3.1}\\end{split}\\]</div></main></body></html>'
    )
    (report,) = browser_check.check_book(tmp_path, pages=["bad.html"])
    assert any("MathJax could not typeset" in problem for problem in report.problems), report.problems


@pytest.mark.parametrize("edition", EDITIONS)
def test_animations_play(reports, edition):
    assert reports[f"{edition}chapters/3_2_2_pendulum.html"].animations >= 1
    assert reports[f"{edition}chapters/3_2_3_two_link_simulation.html"].animations >= 2


def test_check_detects_an_animation_that_does_not_play(tmp_path):
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed")
    (tmp_path / "frozen.html").write_text(
        '<html><body><main><img id="_anim_imgX" src="data:image/gif;base64,R0lGODlhAQABAAAAACw=">'
        '<button onclick="animX.play_animation()">play</button><button onclick="animX.pause_animation()">'
        "pause</button><script>var animX = {play_animation() {}, pause_animation() {}};</script></main></body></html>"
    )
    (report,) = browser_check.check_book(tmp_path, pages=["frozen.html"])
    assert report.animations == 1
    assert any("does not play" in problem for problem in report.problems), report.problems


def test_check_detects_an_animation_that_does_not_pause(tmp_path):
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed")
    (tmp_path / "runaway.html").write_text(
        '<html><body><main><img id="_anim_imgX" src="data:image/gif;base64,R0lGODlhAQABAAAAACw=">'
        '<button onclick="animX.play_animation()">play</button><button onclick="animX.pause_animation()">'
        "pause</button><script>var animX = {play_animation() { let k = 0; setInterval(() => "
        "document.getElementById('_anim_imgX').setAttribute('src', 'data:,' + k++), 50); },"
        " pause_animation() {}};</script></main></body></html>"
    )
    (report,) = browser_check.check_book(tmp_path, pages=["runaway.html"])
    assert any("does not pause" in problem for problem in report.problems), report.problems
