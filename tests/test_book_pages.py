"""The built book, as a reader sees it: every page in headless Chromium, offline.

Run after the book is built (``make test`` builds both editions and the instructor edition
first). Each page of both editions (English in ``_build/html``, Chinese in ``_build/html/zh``)
must show typeset math, load every image, reach no other host than the local server, log no
console error, fit its display equations into the text column at a laptop's and a phone's
width, and pass axe-core's WCAG 2.2 AA rules at both widths (its colour rules in the dark theme
too), with its animations usable by keyboard and its scrolling equations reachable by Tab; each must
declare its language and link to its twin in the other edition. With ``BOOK_SCREENSHOTS=1`` in
the environment, full-page screenshots are saved under ``_build/screenshots/<viewport>/`` for a
person to look at (no test reads them; off by default). The instructor edition's pages are opened
too.
"""

import os
import posixpath
import re
import shutil
import sys
from pathlib import Path

import numpy as np
import pytest

from dynlib import animate

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
INSTRUCTOR = ROOT / "_build" / "instructor" / "_build" / "html"
sys.path.insert(0, str(ROOT / "tools"))

import browser_check  # noqa: E402


def _pages(root):
    return sorted(
        p.relative_to(root).as_posix()
        for p in root.rglob("*.html")
        if "_static" not in p.parts and p.name not in ("genindex.html", "search.html")
    )


PAGES = _pages(HTML)
ENGLISH = [page for page in PAGES if not page.startswith("zh/")]
EDITIONS = {"": "en", "zh/": "zh-CN"}  # page prefix: the <html lang> of its pages
REDIRECTS = {"index.html", "zh/index.html"}  # Jupyter Book's one-line redirects to the first page
# The instructor edition shares every other page with the student book: open only its own.
SOLUTION_PAGES = [p for p in _pages(INSTRUCTOR) if p.startswith("exercises/src/")]
# The book's own MathJax settings that matter here (_config.yml): its font, no speech engine or
# explorer (with it MathJax puts every formula in the Tab order), and the hidden MathML that
# screen readers read.
MATHJAX_CONFIG = (
    "<script>window.MathJax = {loader: {paths: {fonts: '[mathjax]/fonts'}}, options: {enableExplorer: false,"
    " enableEnrichment: false, enableSpeech: false, enableBraille: false, enableComplexity: false, menuOptions:"
    " {settings: {assistiveMml: true, enrich: false, speech: false, braille: false}}}};</script>"
)


def _needs_chromium():
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed")


# Full-page screenshots at both widths are for a person to look at: no test reads them, and they cost
# about an eighth of the check's CPU. Saved only when asked for: `BOOK_SCREENSHOTS=1 make test-browser`
# (or `python tools/browser_check.py _build/html --screenshots _build/screenshots`).
SCREENSHOTS = ROOT / "_build" / "screenshots" if os.environ.get("BOOK_SCREENSHOTS") == "1" else None


def _emptied(screenshots):
    """``screenshots`` with its viewports' folders removed, so that a person looks at this run's
    pages only (not at a page since renamed, or an older run's PNG files); None stays None."""
    if screenshots is None:
        return None
    for viewport, *_ in browser_check.VIEWPORTS:
        shutil.rmtree(screenshots / viewport, ignore_errors=True)
    return screenshots


def _page(body, head="", lang="en"):
    """A made page that, but for ``body``, passes the accessibility rules (language, title)."""
    return f'<html lang="{lang}"><head><title>A made page</title>{head}</head><body><main>{body}</main></body></html>'


def _with_mathjax(body, head="", config=MATHJAX_CONFIG, lang="en"):
    """A made page that loads the built book's MathJax (the book's settings unless ``config``)."""
    return _page(body, f"{config}{head}<script defer src='_static/mathjax/tex-mml-chtml.js'></script>", lang)


ANIMATION = (  # matplotlib's player, reduced to an image and its two buttons; {play} starts it
    '<html><body><main><img id="_anim_imgX" src="data:image/gif;base64,R0lGODlhAQABAAAAACw=">'
    '<button onclick="animX.play_animation()">play</button><button onclick="animX.pause_animation()">'
    "pause</button><script>var animX = {{play_animation() {{{play}}}, pause_animation() {{}}}};</script>"
    "</main></body></html>"
)
SHORT_SWING = np.linspace(0.0, 1.0, 21)
# dynlib's own player (small frames), in each edition's language.
PLAYER = animate.animate_pendulum(SHORT_SWING, 0.3 * np.cos(np.pi * SHORT_SWING), 1.0, frames=6, dpi=30, size=2.0)
PLAYER_ALT = animate.describe_motion(
    np.linspace(0.0, 1.0, 6), 0.3 * np.cos(np.pi * np.linspace(0.0, 1.0, 6))[:, None], [1.0], trace=False
)
# The theme's light/dark switch, made: in dark mode the text is dark grey on black.
DARK_SWITCH = (
    "<style>html[data-theme=dark] p { color: #333; background: #000; }</style>"
    '<button class="theme-switch-button" onclick="const root = document.documentElement; '
    "root.dataset.theme = root.dataset.theme === 'dark' ? 'light' : 'dark'\">Colour mode</button>"
)
BOOK_STATIC = ROOT / "book" / "_static"
WIDE_MATRIX_PAGE = '<p>Before.</p><div class="math">\\[{matrix}\\]</div><p><a href="#">After</a></p>'

LONG_SUM = " + ".join(f"m_{{{i}}} \\dot q_{{{i}}}^2" for i in range(80))
WIDE_MATRIX = "\\begin{bmatrix}" + " & ".join(f"a_{{{i}}} + b_{{{i}}}" for i in range(8)) + "\\end{bmatrix}"
SCROLL_BOX = (
    "<style>mjx-container { overflow-x: auto;"
    " background: linear-gradient(to left, #ccc, #fff) right / 1em 100% no-repeat; }</style>"
)
# Pages made to fail (or pass) one check each, for the tests of the check itself below.
MADE_PAGES = {
    "raw.html": "<html><body><main><p>$$\\frac{1}{2} m v^2$$</p><img src='missing.png'></main></body></html>",
    # \\tag inside split: MathJax rejects it.
    "bad.html": _with_mathjax('<div class="math">\\[\\begin{split}a \\\\ b \\tag{3.1}\\end{split}\\]</div>'),
    # MathJax 4's default settings, which start its speech engine.
    "speech.html": _with_mathjax(
        "<p>\\(E = m c^2\\)</p>",
        config="<script>window.MathJax = {loader: {paths: {fonts: '[mathjax]/fonts'}}};</script>",
    ),
    "frozen.html": ANIMATION.format(play=""),
    "runaway.html": ANIMATION.format(
        play="let k = 0; setInterval(() => "
        "document.getElementById('_anim_imgX').setAttribute('src', 'data:,' + k++), 50);"
    ),
    # The garbled errata entry: `$d_1` lost, so a `$` is left in the prose and the rest of the
    # sentence is typeset as one formula.
    "garbled.html": _with_mathjax(
        "<p>The book writes the link lengths , d_2$ throughout; the printed coefficients {ij}$, {ijk}$ and "
        '<span class="math">\\( agree with the CAS when {ijk}\\)</span> is read as the symmetric coefficient.</p>'
    ),
    "fine.html": _with_mathjax(
        '<div class="math">\\[\\tau = m l^2 \\ddot\\theta \\quad \\text{of the rod} \\tag{3.10}\\]</div>'
    ),
    "long.html": _with_mathjax(f'<div class="math">\\[K = {LONG_SUM}\\]</div>'),
    "bare.html": _with_mathjax(f'<div class="math">\\[{WIDE_MATRIX}\\]</div>'),
    "boxed.html": _with_mathjax(f'<div class="math">\\[{WIDE_MATRIX}\\]</div>', head=SCROLL_BOX),
    # Three of the violations the book had: a picture with no text alternative, a slider with no
    # label, a button whose name leaves out what it shows.
    "unlabelled.html": _page(
        '<img src="data:image/gif;base64,R0lGODlhAQABAAAAACw="><input type="range" min="0" max="5">'
        '<button aria-label="Search">Search Ctrl+K</button>'
    ),
    "dark.html": _page(f"{DARK_SWITCH}<p>Readable in light mode only.</p>"),
    # Defects of the phone's width only, as the theme's header has its controls: a button shown only
    # there, with no name, and a button whose only text the phone's layout hides.
    "phone_only.html": _page(
        "<style>@media (min-width: 600px) { .phone-only { display: none; } }"
        " @media (max-width: 599px) { .laptop-only { display: none; } }</style>"
        '<button class="phone-only"></button><button><span class="laptop-only">Contents</span></button>'
    ),
    # A script from another host: the check runs offline, and says which request tried to leave.
    "outside.html": _page('<script src="http://example.invalid/answers.js"></script><p>Offline?</p>'),
    # MathJax with its hidden MathML for screen readers turned off.
    "silent.html": _with_mathjax(
        '<p><span class="math">\\(E = m c^2\\)</span></p>',
        config="<script>window.MathJax = {loader: {paths: {fonts: '[mathjax]/fonts'}}, options: {menuOptions:"
        " {settings: {assistiveMml: false, enrich: false, speech: false, braille: false}}}};</script>",
    ),
    # A player whose buttons work by mouse but are not in the Tab order, and has no slider.
    "keyless.html": ANIMATION.format(
        play="setInterval(() => document.getElementById('_anim_imgX').setAttribute('src', 'data:,' + Date.now()), 50);"
    ).replace("<button ", '<button tabindex="-1" '),
    "player_en.html": _page(PLAYER.html),
    "player_zh.html": _page(PLAYER.html, lang="zh-CN"),
    # A wide matrix at the phone's width, in the book's scroll box with and without its script.
    "scrolls.html": _with_mathjax(
        WIDE_MATRIX_PAGE.format(matrix=WIDE_MATRIX),
        head="<link rel='stylesheet' href='_static/math.css'><script src='_static/math-scroll.js'></script>",
    ),
    # MathJax puts each formula in the Tab order (for its menu) unless told not to, as here.
    "stuck.html": _with_mathjax(
        WIDE_MATRIX_PAGE.format(matrix=WIDE_MATRIX),
        head="<link rel='stylesheet' href='_static/math.css'>",
        config=MATHJAX_CONFIG.replace("assistiveMml: true", "assistiveMml: true, inTabOrder: false"),
    ),
}


@pytest.fixture(scope="module")
def reports():
    if not HTML.is_dir():
        pytest.fail("the book is not built: run `make book` first")
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed and could not be (Debian package 'chromium'); pages not checked")
    found = browser_check.check_book(HTML, screenshots=_emptied(SCREENSHOTS), pages=PAGES)
    return {report.page: report for report in found}


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    """The reports of :data:`MADE_PAGES`, checked together in one browser."""
    _needs_chromium()
    folder = tmp_path_factory.mktemp("made_pages")
    (folder / "_static").mkdir()
    (folder / "_static" / "mathjax").symlink_to(HTML / "_static" / "mathjax")
    for name in ("math.css", "math-scroll.js"):
        (folder / "_static" / name).symlink_to(BOOK_STATIC / name)
    for name, html in MADE_PAGES.items():
        (folder / name).write_text(html)
    return {report.page: report for report in browser_check.check_book(folder, pages=list(MADE_PAGES))}


@pytest.fixture(scope="module")
def solution_reports():
    if not SOLUTION_PAGES:
        pytest.fail("the instructor edition is not built: run `make book-instructor` first")
    _needs_chromium()
    found = browser_check.check_book(
        INSTRUCTOR, screenshots=_emptied(SCREENSHOTS and SCREENSHOTS / "instructor"), pages=SOLUTION_PAGES
    )
    return {report.page: report for report in found}


# --- The student book: every page ---------------------------------------------------------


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


# --- The check itself must be able to fail ------------------------------------------------


def test_check_detects_raw_tex(made):
    """The check itself must be able to fail: a page with untypeset TeX is reported."""
    problems = "\n".join(made["raw.html"].problems)
    assert "raw TeX" in problems and "image not loaded" in problems


def test_check_detects_math_that_mathjax_rejects(made):
    """A formula MathJax cannot typeset (here \\tag inside split) is reported, with its reason."""
    assert any("MathJax could not typeset" in problem for problem in made["bad.html"].problems), made["bad.html"]


def test_check_detects_the_speech_engine(made):
    """MathJax 4 with its default settings starts its speech engine: reported, since it would
    multiply the typesetting time of every page."""
    assert any("speech engine" in problem for problem in made["speech.html"].problems), made["speech.html"]


@pytest.mark.parametrize("edition", EDITIONS)
def test_animations_play(reports, edition):
    assert reports[f"{edition}chapters/3_2_2_pendulum.html"].animations >= 1
    assert reports[f"{edition}chapters/3_2_3_two_link_simulation.html"].animations >= 2


def test_check_detects_an_animation_that_does_not_play(made):
    report = made["frozen.html"]
    assert report.animations == 1
    assert any("does not play" in problem for problem in report.problems), report.problems


def test_check_detects_an_animation_that_does_not_pause(made):
    assert any("does not pause" in problem for problem in made["runaway.html"].problems), made["runaway.html"]


def test_check_detects_a_stray_dollar_and_prose_typeset_as_math(made):
    problems = "\n".join(made["garbled.html"].problems)
    assert "stray '$'" in problems, problems
    assert "prose typeset as math ('agree with the CAS when')" in problems, problems


def test_check_passes_words_set_as_text_in_math(made):
    report = made["fine.html"]
    assert report.problems == [] and report.displays["desktop"] == (1, 0), (report.problems, report.displays)


def test_check_measures_displays_at_both_widths(made):
    """A long sum with no line breaking is too wide at both widths; a wide matrix may exceed the
    phone's column only inside a box that scrolls and shows a cue."""
    too_wide = {
        page: [p for p in made[page].problems if "wider than the text column" in p]
        for page in ("long.html", "bare.html", "boxed.html")
    }
    assert any("desktop width" in p for p in too_wide["long.html"]) and any(
        "phone width" in p for p in too_wide["long.html"]
    )
    assert [p for p in too_wide["bare.html"] if "phone width" in p] and not [
        p for p in too_wide["bare.html"] if "desktop" in p
    ]
    assert too_wide["boxed.html"] == [] and made["boxed.html"].displays["phone"] == (1, 1), made["boxed.html"]


# --- Display equations, titles and search of the built book ---------------------------------


def test_every_display_equation_was_measured_at_both_widths(reports):
    for viewport in ("desktop", "phone"):
        measured = sum(r.displays.get(viewport, (0, 0))[0] for r in reports.values())
        assert measured > 100, (viewport, measured)


def _titles(root):
    found = {}
    for page in _pages(root):
        title = re.search(r"<title>(.*?)</title>", (root / page).read_text(encoding="utf-8"), re.S)
        found[page] = title.group(1).strip() if title else ""
    return found


def test_every_page_has_its_own_title():
    titles = {page: title for page, title in _titles(HTML).items() if page not in REDIRECTS}
    repeated = {t for t in titles.values() if list(titles.values()).count(t) > 1}
    assert not repeated, {p: t for p, t in titles.items() if t in repeated}


# The chapter's own headings (read from the printed chapter), each of which heads a page or a
# section of one.
CHAPTER_HEADINGS = [
    "刚体的转动惯量",
    "刚体定轴转动与惯性矩",
    "刚体的惯性张量",
    "刚体动力学",
    "刚体的动能与位能",
    "刚体的动力学方程",
    "拉格朗日方程",
    "单摆拉格朗日方程",
    "二连杆机械手的拉格朗日方程",
    "机械手动力学方程",
    "速度的计算",
    "动能的计算",
    "位能的计算",
    "拉格朗日函数的建立",
    "动力学方程的推导",
]


def test_titles_carry_the_chapters_headings():
    headings = []
    for page in _pages(HTML):
        html = (HTML / page).read_text(encoding="utf-8")
        headings += [re.sub(r"<[^>]+>", "", h) for h in re.findall(r"<h[1-3][^>]*>(.*?)</h[1-3]>", html, re.S)]
    headings += re.findall(r"caption-text\">(.*?)<", (HTML / "book" / "preface.html").read_text(encoding="utf-8"))
    missing = [h for h in CHAPTER_HEADINGS if not any(h in line for line in headings)]
    assert not missing, missing
    chapters = [t for page, t in _titles(HTML).items() if page.startswith("chapters/")]
    assert any(t.startswith("3.2.2 The simple pendulum · 单摆拉格朗日方程") for t in chapters), chapters


def test_chapter_titles_are_short():
    """A page's title is its number, a short English title and the Chinese one (so that on a phone
    it does not fill the first screen); the long form is the page's first sentence."""
    for root in (HTML, HTML / "zh"):
        for page in _pages(root):
            if page.startswith("chapters/"):
                heading = re.search(r"<h1[^>]*>(.*?)</h1>", (root / page).read_text(encoding="utf-8"), re.S)
                text = re.sub(r"<[^>]+>|¶|#", "", heading.group(1)).strip()
                assert re.match(r"3\.\d\.\d ", text) and len(text) <= 45, (root, page, text)


def test_search_finds_chinese_and_english_words_offline():
    _needs_chromium()
    found = browser_check.search(HTML, ["摆", "科氏", "pendulum", "inertia"])
    assert "chapters/3_2_2_pendulum.html" in found["摆"], found["摆"]
    assert {"chapters/3_2_2_two_link_arm.html", "book/notation.html"} <= set(found["科氏"]), found["科氏"]
    assert "chapters/3_2_2_pendulum.html" in found["pendulum"], found["pendulum"]
    assert "chapters/3_1_2_inertia_tensor.html" in found["inertia"], found["inertia"]


# --- The instructor edition ------------------------------------------------------------------


@pytest.mark.parametrize("page", SOLUTION_PAGES)
def test_solution_page_renders_offline(solution_reports, page):
    report = solution_reports[page]
    assert report.problems == [], "\n".join(report.problems)


def test_instructor_chapters_link_to_the_solution_pages():
    if not SOLUTION_PAGES:
        pytest.fail("the instructor edition is not built: run `make book-instructor` first")
    links = {}
    for page in _pages(INSTRUCTOR):
        if page.startswith("chapters/"):
            for href in re.findall(
                r'href="([^"#]*exercises/(?:src/)?ex_[^"#]*)', (INSTRUCTOR / page).read_text(encoding="utf-8")
            ):
                links[page] = links.get(page, []) + [href]
    assert links, "no chapter of the instructor edition links to an exercise page"
    for page, hrefs in links.items():
        for href in hrefs:
            target = (INSTRUCTOR / page).parent / href
            assert "exercises/src/" in target.as_posix() and target.resolve().is_file(), (page, href)


# --- Accessibility: the check must be able to fail, and dynlib's player must pass it ---------


def test_check_reports_accessibility_violations_with_rule_and_element(made):
    problems = "\n".join(made["unlabelled.html"].problems)
    for rule, element in [("image-alt", "img"), ("label", "input"), ("label-content-name-mismatch", "button")]:
        assert re.search(rf"accessibility, desktop width, light mode: {rule} \(.*\) at {element}\b", problems), problems
        assert re.search(rf"accessibility, phone width, light mode: {rule} \(", problems), problems


def test_check_catches_a_defect_the_phones_width_brings(made):
    """A button the phone's width shows with no name, and one whose text the phone's layout hides:
    reported at the phone's width, not at the laptop's."""
    problems = made["phone_only.html"].problems
    named = [p for p in problems if "button-name" in p]
    assert len(named) == 1 and named[0].startswith("accessibility, phone width, light mode: button-name"), problems
    assert named[0].count("; ") == 1, problems  # both buttons, no more
    assert not [p for p in problems if "desktop width" in p], problems


def test_check_reports_a_request_to_another_host(made):
    problems = made["outside.html"].problems
    assert "tried to reach the network: http://example.invalid/answers.js" in problems, problems
    assert not any("tried to reach the network" in p for p in made["fine.html"].problems)


def test_check_runs_the_rules_in_dark_mode_too(made):
    problems = made["dark.html"].problems
    assert any(p.startswith("accessibility, desktop width, dark mode: color-contrast") for p in problems), problems
    assert not any("light mode" in p for p in problems), problems


def test_check_detects_formulas_without_hidden_mathml(made):
    problems = made["silent.html"].problems
    assert any("no hidden MathML for screen readers" in p for p in problems), problems
    assert not any("MathML" in p for p in made["fine.html"].problems)


def test_check_detects_an_animation_the_keyboard_cannot_reach(made):
    problems = made["keyless.html"].problems
    assert any("cannot be used by keyboard: Tab does not reach its frame slider" in p for p in problems), problems


@pytest.mark.parametrize("page", ["player_en.html", "player_zh.html"])
def test_dynlibs_player_passes_by_keyboard_and_for_screen_readers(made, page):
    """dynlib's player in a page of each language: it plays, pauses and steps by keyboard, and
    axe-core finds nothing (text alternative, labelled controls, their names)."""
    report = made[page]
    assert report.animations == 1 and report.problems == [], "\n".join(report.problems)


def _player_texts(page_html=None, url=None):
    """The first player's picture alt and its controls' labels, as the browser shows them, on a
    made page (``page_html``) or at ``url``."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=browser_check.find_chromium(), args=browser_check.CHROMIUM_ARGS
        )
        page = browser.new_page()
        if url is None:
            page.set_content(page_html)
        else:
            page.goto(url)
        page.wait_for_selector('img[id^="_anim_img"]')
        found = page.evaluate(
            """() => ({alt: document.querySelector('img[id^="_anim_img"]').alt,
                       labels: Array.from(document.querySelectorAll('.animation [aria-label]'))
                           .map(control => control.getAttribute('aria-label')),
                       modes: Array.from(document.querySelectorAll('.animation label')).map(l => l.textContent)})"""
        )
        browser.close()
    return found


def test_the_player_speaks_the_language_of_its_page():
    """The same stored output, in an English and in a Chinese page: the picture's text
    alternative and the controls' labels follow the page's language."""
    _needs_chromium()
    english, chinese = (_player_texts(_page(PLAYER.html, lang=lang)) for lang in ("en", "zh-CN"))
    assert english["alt"] == PLAYER_ALT["en"] and chinese["alt"] == PLAYER_ALT["zh"]
    assert {"Play", "Pause", "Next frame", "Frame", "Repetition mode"} <= set(english["labels"])
    assert {"播放", "暂停", "下一帧", "帧", "重复方式"} <= set(chinese["labels"]), chinese["labels"]
    assert chinese["modes"] == ["播放一次", "循环", "往返"]


def test_a_scrolling_equation_is_reached_by_tab_and_scrolled_by_arrow_keys(made):
    """At the phone's width the wide matrix scrolls in its box: with the book's script the box is
    in the Tab order and scrolls with the arrow keys; without it, the check and axe-core say so."""
    assert made["scrolls.html"].displays["phone"] == (1, 1)
    assert made["scrolls.html"].problems == [], made["scrolls.html"].problems
    problems = "\n".join(made["stuck.html"].problems)
    assert "at phone width but is not a labelled region in the Tab order" in problems, problems
    assert "at phone width but Tab never reaches it" in problems, problems
    assert "phone width, light mode: scrollable-region-focusable" in problems, problems


@pytest.mark.parametrize("edition, words", [("", "simple pendulum"), ("zh/", "单摆")])
def test_the_books_animations_are_described_in_the_editions_language(edition, words):
    _needs_chromium()
    found = _player_texts(url=(HTML / edition / "chapters" / "3_2_2_pendulum.html").as_uri())
    assert words in found["alt"], found["alt"]


def test_axe_gives_the_formulas_glyphs_no_colour_verdict(tmp_path):
    """Why the dark mode's colour rules leave out the typeset glyphs (browser_check.DARK_MODE_SKIPS):
    axe-core judges the pale words beside a formula but none of the formula's glyphs, though they are
    just as pale. If a new axe-core judged them, this fails: then the glyphs belong in those rules."""
    _needs_chromium()
    (tmp_path / "_static").mkdir()
    (tmp_path / "_static" / "mathjax").symlink_to(HTML / "_static" / "mathjax")
    (tmp_path / "pale.html").write_text(
        _with_mathjax('<p style="color: #ddd">Pale words and <span class="math">\\(E = m c^2 + \\dot q\\)</span></p>')
    )
    with browser_check.offline_context() as context:
        page = context.new_page()
        page.goto((tmp_path / "pale.html").as_uri(), wait_until="load")
        assert page.evaluate(browser_check.WAIT_FOR_MATHJAX) == "typeset"
        page.add_script_tag(path=str(browser_check.AXE))
        judged = page.evaluate(
            """async () => {
                const results = await axe.run(document, {runOnly: {type: 'rule', values: ['color-contrast']}});
                return ['violations', 'passes'].flatMap(kind => results[kind].flatMap(rule => rule.nodes))
                    .map(node => document.querySelector(node.target[0]).closest('mjx-math') ? 'glyph' : 'text');
            }"""
        )
    assert judged == ["text"], judged
