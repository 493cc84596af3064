"""Open every page of the built book in headless Chromium, offline, as a reader would.

    python tools/browser_check.py _build/html --screenshots _build/screenshots

The pages are served from 127.0.0.1 and every request to any other host is refused, so a
page that would need the network fails here. Each page is opened at a laptop's width, then
resized to a phone's (:data:`VIEWPORTS`) and its math typeset again for that width. At the
laptop's width it checks that the math is typeset by MathJax
(no raw ``$$``, ``\\begin`` or ``\\frac`` and no stray ``$`` left in the visible text, no
formula MathJax rejected, no running prose typeset as one formula, every ``\\tag`` shown),
that every image has loaded, that every animation plays when its Play button is pressed,
that MathJax's speech engine stays off, and that the console shows no error. At both widths it
measures every display equation: none may be wider than the text column, except, on the phone,
a matrix that scrolls inside its own box with a visible cue. It saves a full-page screenshot at
each width for a person to look at. A few pages are checked at once (:data:`PAGES_AT_ONCE`).
The test suite calls :func:`check_book`.
"""

import argparse
import asyncio
import functools
import http.server
import posixpath
import re
import shutil
import sys
import threading
from dataclasses import dataclass, field
from pathlib import Path

CHROMIUM = "/usr/bin/chromium"
CHROMIUM_ARGS = [
    "--no-sandbox",
    "--disable-gpu",
    "--disable-quic",
    "--no-first-run",
    "--disable-background-networking",
    "--disable-component-update",
    "--disable-sync",
]
RAW_TEX = ("$$", "\\begin", "\\frac")
# (name, width, height): a laptop, and a phone held upright.
VIEWPORTS = [("desktop", 1366, 768), ("phone", 390, 844)]
TIMEOUT_MS = 120_000
# Pages open at once: while one waits on its load event, MathJax or a paused animation, another
# lays out or is screenshot, which keeps two cores busy.
PAGES_AT_ONCE = 2
# JPEG, not PNG: a full page is up to 1366 x 18000 pixels, and PNG's encoding of it took as long
# as loading the page; at this quality text and formulas read as sharply.
SCREENSHOT_QUALITY = 90
WAIT_FOR_MATHJAX = """async () => {
    if (!document.querySelector('.math, .MathJax_Preview, script[type^="math/tex"]')) return 'no math';
    for (let i = 0; i < 200 && !(window.MathJax && MathJax.startup && MathJax.startup.promise); i++)
        await new Promise(r => setTimeout(r, 50));
    if (!(window.MathJax && MathJax.startup)) return 'MathJax did not load';
    await MathJax.startup.promise;
    return 'typeset';
}"""
# Visible prose only: code listings may legitimately hold TeX in strings, and typeset
# formulas (mjx-container) carry their own accessible text.
VISIBLE_PROSE = """() => {
    const root = document.querySelector('main') || document.body;
    const skip = 'pre, code, script, style, mjx-container, .highlight';
    const walker = document.createTreeWalker(root, NodeFilter.SHOW_TEXT, {
        acceptNode: node => node.parentElement.closest(skip) ? NodeFilter.FILTER_REJECT : NodeFilter.FILTER_ACCEPT
    });
    const parts = [];
    while (walker.nextNode()) parts.push(walker.currentNode.nodeValue);
    return parts.join(' ');
}"""
# Every formula MathJax typeset: its TeX source, whether it is displayed, and (displays only) how
# its typeset content sits against the text column, whether its box scrolls sideways with a cue
# (a background on the box: book/_static/math.css) and whether it holds a matrix.
FORMULAS = """() => {
    const formulas = [];
    for (const item of MathJax.startup.document.math) {
        const box = item.typesetRoot, entry = {tex: item.math, display: item.display};
        formulas.push(entry);
        if (!item.display || !box || !box.isConnected) continue;
        const column = box.closest('article, main') || document.body;
        const style = getComputedStyle(column), edge = column.getBoundingClientRect();
        const left = edge.left + parseFloat(style.paddingLeft), right = edge.right - parseFloat(style.paddingRight);
        // The typeset formula only: the hidden MathML for screen readers keeps the unbroken width.
        const range = document.createRange();
        range.selectNodeContents(box.querySelector('mjx-math') || box);
        const content = range.getBoundingClientRect(), frame = box.getBoundingClientRect();
        const boxStyle = getComputedStyle(box);
        Object.assign(entry, {
            width: Math.round(content.width), column: Math.round(right - left),
            wide: content.right > right + 1 || content.left < left - 1,
            scrolls: ['auto', 'scroll'].includes(boxStyle.overflowX)
                && frame.right <= right + 1 && frame.left >= left - 1,
            cue: boxStyle.backgroundImage !== 'none',
            matrix: box.querySelector('mjx-mtable') !== null,
            tags: Array.from(box.querySelectorAll('mjx-mtd[id^="mjx-eqn"]'))
                .filter(label => label.getBoundingClientRect().width > 0).length,
        });
    }
    return formulas;
}"""
# Three or more words of two or more letters in a row, in a formula's source once commands and
# \\text{...} are taken out: prose that a lost `$` has turned into math ("agree with the CAS").
PROSE_IN_MATH = re.compile(r"(?:\b[A-Za-z]{2,}\b[ ,;:]+){2,}\b[A-Za-z]{2,}\b")
TEXT_IN_MATH = re.compile(r"\\(?:text|mathrm|operatorname|textrm|mbox)\s*\{[^{}]*\}|\\[A-Za-z]+")
TAG = re.compile(r"\\tag\*?\s*\{")
# After the page is resized to the phone's width: MathJax typesets again from the step where it
# measures each formula's container, so display equations break at the phone's column exactly as
# on a page loaded at that width (checked on every page of the book when this was written), at a
# quarter of the cost of loading the page again. TeX is not parsed again.
RETYPESET_AT_NEW_WIDTH = """() => MathJax.startup.document
    .rerenderPromise(MathJax._.core.MathItem.STATE.METRICS).then(() => true)"""
REFRESH = re.compile(r'<meta\s+http-equiv="refresh"\s+content="\d+;\s*url=([^"]+)"', re.IGNORECASE)
IMAGES_NOT_LOADED = """() => Array.from(document.images)
    .filter(img => !(img.complete && img.naturalWidth > 0))
    .map(img => img.getAttribute('src').slice(0, 80))"""


@dataclass
class PageReport:
    page: str
    problems: list = field(default_factory=list)
    math_elements: int = 0
    animations: int = 0
    # per viewport name: (display equations measured, how many are wider than the text column)
    displays: dict = field(default_factory=dict)


def _short(tex, limit=70):
    tex = " ".join(tex.split())
    return tex if len(tex) <= limit else tex[: limit - 3] + "..."


def prose_in_math(tex):
    """The run of plain words in a formula's TeX source, or None: prose a lost ``$`` typeset.

    >>> prose_in_math(r"{ijk}$, {ijk}$ and $ agree with the CAS when {ijk}")
    'agree with the CAS when'
    >>> prose_in_math(r"\\frac{\\partial L}{\\partial \\dot\\theta} \\quad \\text{for the link} \\sin(q) m g l") is None
    True
    """
    found = PROSE_IN_MATH.search(TEXT_IN_MATH.sub(" ", tex))
    return found.group(0).strip(" ,;:") if found else None


def _check_formulas(formulas, report):
    """Formulas MathJax typeset at the laptop's width: prose inside them, and their tags."""
    for formula in formulas:
        words = prose_in_math(formula["tex"])
        if words:
            report.problems.append(f"prose typeset as math ({words!r}): {_short(formula['tex'])!r}")
        if formula["display"] and "tags" in formula and formula["tags"] < len(TAG.findall(formula["tex"])):
            report.problems.append(f"equation tag not shown: {_short(formula['tex'])!r}")


def _check_display_widths(formulas, viewport, report):
    """No display equation wider than the text column; on the phone, a matrix may scroll in its box."""
    measured = [f for f in formulas if f["display"] and "wide" in f]
    wide = [f for f in measured if f["wide"]]
    report.displays[viewport] = (len(measured), len(wide))
    for formula in wide:
        if viewport == "phone" and formula["matrix"] and formula["scrolls"] and formula["cue"]:
            continue
        how = ", with no cue that it scrolls" if formula["scrolls"] and not formula["cue"] else ""
        how = how if formula["scrolls"] else ", spilling past or cut off at the column's edge"
        report.problems.append(
            f"display equation wider than the text column at {viewport} width "
            f"({formula['width']} px > {formula['column']} px{how}): {_short(formula['tex'])!r}"
        )


# Every embedded animation (matplotlib's player): press Play and see the frame change, then
# Pause and see it stay. One script, so that the async book check and the (sync) JupyterLab
# test press the same buttons: `record_animations(await page.evaluate(PLAY_ANIMATIONS), report)`.
PLAY_ANIMATIONS = """async () => {
    const wait = ms => new Promise(done => setTimeout(done, ms));
    const found = [];
    for (const image of document.querySelectorAll('img[id^="_anim_img"]')) {
        const key = image.id.slice('_anim_img'.length);
        const press = action => document.querySelector(`button[onclick="anim${key}.${action}_animation()"]`).click();
        const before = image.src;
        press('play');
        await wait(500);
        const after = image.src;
        press('pause');
        const paused = image.src;
        await wait(500);
        found.push({key, plays: after !== before, pauses: image.src === paused});
    }
    return found;
}"""


def record_animations(found, report):
    """Count the animations :data:`PLAY_ANIMATIONS` found and report each that does not play or pause.

    >>> report = PageReport("p.html")
    >>> record_animations([{"key": "a1", "plays": True, "pauses": False}], report)
    >>> report.animations, report.problems
    (1, ['animation a1 does not pause: its frame still changes after Pause'])
    """
    for animation in found:
        report.animations += 1
        if not animation["plays"]:
            report.problems.append(f"animation {animation['key']} does not play: its frame did not change after Play")
        elif not animation["pauses"]:
            report.problems.append(f"animation {animation['key']} does not pause: its frame still changes after Pause")


def find_chromium():
    """Return the path of Chromium, or None when it is not installed."""
    return shutil.which("chromium") or (CHROMIUM if Path(CHROMIUM).exists() else None)


class _QuietHandler(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def _serve(root: Path):
    handler = functools.partial(_QuietHandler, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


def _speech_engine(url, report):
    """MathJax's speech engine (its ``sre/`` folder) must not load: it re-parses every formula in
    a worker, many times the cost of typesetting (``menuOptions`` in ``_config.yml``)."""
    problem = "MathJax started its speech engine (sre/): turn speech, Braille and enrichment off"
    if "/mathjax/sre/" in url and problem not in report.problems:
        report.problems.append(problem)


def _landing(relative, html):
    """The page a reader lands on when opening ``relative``, whose source is ``html``: where its
    ``<meta http-equiv="Refresh">`` sends them (Jupyter Book's one-line ``index.html``), else itself.

    >>> _landing("zh/index.html", '<meta http-equiv="Refresh" content="0; url=book/preface.html" />')
    'zh/book/preface.html'
    >>> _landing("book/preface.html", "<html><body>...</body></html>")
    'book/preface.html'
    """
    found = REFRESH.search(html)
    return posixpath.normpath(posixpath.join(posixpath.dirname(relative), found.group(1))) if found else relative


async def _open(browser, base_url, relative, landing, report):
    """A new page at the laptop's size in its own context, whose every request to another host
    than the local server is refused and reported against this page; loaded up to the load event
    of the page it lands on (``landing``, see :func:`_landing`)."""
    _, width, height = VIEWPORTS[0]
    context = await browser.new_context(viewport={"width": width, "height": height})
    # Several pages load side by side on a runner with two cores: give each time.
    context.set_default_timeout(TIMEOUT_MS)

    async def only_local(route):
        if route.request.url.startswith(base_url):
            await route.continue_()
        else:
            report.problems.append(f"tried to reach the network: {route.request.url}")
            await route.abort()

    await context.route("**/*", only_local)
    page = await context.new_page()
    page.on("console", lambda msg: msg.type == "error" and report.problems.append(f"console error: {msg.text}"))
    page.on("pageerror", lambda error: report.problems.append(f"page error: {error}"))
    page.on("requestfailed", lambda request: report.problems.append(f"request failed: {request.url}"))
    page.on("request", lambda request: _speech_engine(request.url, report))
    await page.goto(f"{base_url}/{relative}", wait_until="load")  # images included; MathJax is awaited next
    if landing != relative:
        await page.wait_for_url(f"{base_url}/{landing}", wait_until="load")
    return page


async def _typeset(page, report):
    """Wait for the page's math; return what MathJax typeset (empty when there is no math)."""
    status = await page.evaluate(WAIT_FOR_MATHJAX)
    if status == "MathJax did not load" and status not in report.problems:
        report.problems.append(status)
    return await page.evaluate(FORMULAS) if status == "typeset" else []


async def _check_reading(page, report, formulas):
    """Everything that does not depend on the width: typeset math, prose, images, animations."""
    report.math_elements = await page.locator("mjx-container").count()
    if formulas and report.math_elements == 0:
        report.problems.append("page has math but MathJax produced no output")
    for error in await page.locator("mjx-merror").all():
        report.problems.append(
            f"MathJax could not typeset: {await error.get_attribute('data-mjx-error') or await error.inner_text()}"
        )
    _check_formulas(formulas, report)
    text = await page.evaluate(VISIBLE_PROSE)
    for raw in RAW_TEX:
        if raw in text:
            at = text.index(raw)
            report.problems.append(f"raw TeX {raw!r} in visible text: ...{text[max(0, at - 40) : at + 40]!r}...")
    if "$" in text.replace("$$", ""):
        at = text.replace("$$", "  ").index("$")
        report.problems.append(f"stray '$' in visible text: ...{text[max(0, at - 40) : at + 40]!r}...")
    for src in await page.evaluate(IMAGES_NOT_LOADED):
        report.problems.append(f"image not loaded: {src}")
    record_animations(await page.evaluate(PLAY_ANIMATIONS), report)


async def _screenshot(page, screenshots, viewport, report):
    if screenshots is not None:
        shot = screenshots / viewport / (report.page.removesuffix(".html") + ".jpg")
        shot.parent.mkdir(parents=True, exist_ok=True)
        await page.screenshot(path=str(shot), full_page=True, type="jpeg", quality=SCREENSHOT_QUALITY)


async def _check_page(browser, base_url, report, landing, screenshots):
    """One page: everything at the laptop's width, then the display widths again at the phone's."""
    page = await _open(browser, base_url, report.page, landing, report)
    formulas = await _typeset(page, report)
    await _check_reading(page, report, formulas)
    (laptop, *_), (phone, width, height) = VIEWPORTS
    _check_display_widths(formulas, laptop, report)
    await _screenshot(page, screenshots, laptop, report)
    await page.set_viewport_size({"width": width, "height": height})
    if formulas:
        await page.evaluate(RETYPESET_AT_NEW_WIDTH)
        formulas = await page.evaluate(FORMULAS)
    _check_display_widths(formulas, phone, report)
    await _screenshot(page, screenshots, phone, report)
    await page.context.close()


async def _check_pages(html_root, base_url, reports, screenshots):
    from playwright.async_api import async_playwright

    async with async_playwright() as playwright:
        browser = await playwright.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
        open_pages = asyncio.Semaphore(PAGES_AT_ONCE)

        async def check(report):
            landing = _landing(report.page, (html_root / report.page).read_text(encoding="utf-8", errors="replace"))
            async with open_pages:
                await _check_page(browser, base_url, report, landing, screenshots)

        await asyncio.gather(*(check(report) for report in reports))
        await browser.close()


def check_book(html_root, screenshots=None, pages=None):
    """Check every page under ``html_root``; return one :class:`PageReport` per page.

    ``pages`` limits the check to some pages (paths relative to ``html_root``). Requests to
    any host but the local server are aborted and reported, so the check runs offline.
    :data:`PAGES_AT_ONCE` pages are open at once, each in its own browser context. Screenshots are
    JPEG files, ``<screenshots>/<viewport>/<page>.jpg``.
    """
    html_root = Path(html_root)
    paths = sorted(html_root.rglob("*.html"))
    paths = [p for p in paths if "_static" not in p.parts and p.name not in ("genindex.html", "search.html")]
    if pages is not None:
        paths = [html_root / p for p in pages]
    reports = [PageReport(path.relative_to(html_root).as_posix()) for path in paths]
    server = _serve(html_root)
    try:
        asyncio.run(_check_pages(html_root, f"http://127.0.0.1:{server.server_address[1]}", reports, screenshots))
    finally:
        server.shutdown()
    return reports


SEARCH_FINISHED = """() => {
    const summary = document.querySelector('#search-results .search-summary');
    return summary !== null && summary.innerText.trim() !== '';
}"""
SEARCH_RESULTS = """() => Array.from(document.querySelectorAll('#search-results ul.search li a'))
    .map(a => a.getAttribute('href').split('#')[0].split('?')[0])"""


def search(html_root, queries):
    """Type each query into the built book's search page, offline; return {query: [page, ...]}.

    Pages are given relative to ``html_root`` (``chapters/3_2_2_pendulum.html``), best match first.
    """
    from urllib.parse import quote

    from playwright.sync_api import sync_playwright

    server = _serve(Path(html_root))
    base_url = f"http://127.0.0.1:{server.server_address[1]}"
    found = {}
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
            context = browser.new_context()
            context.route(
                "**/*", lambda route: route.continue_() if route.request.url.startswith(base_url) else route.abort()
            )
            page = context.new_page()
            for query in queries:
                page.goto(f"{base_url}/search.html?q={quote(query)}", wait_until="load")
                page.wait_for_function(SEARCH_FINISHED)
                found[query] = list(dict.fromkeys(page.evaluate(SEARCH_RESULTS)))
            browser.close()
    finally:
        server.shutdown()
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html_root", type=Path)
    parser.add_argument("--screenshots", type=Path, default=None)
    args = parser.parse_args(argv)
    if find_chromium() is None:
        print("Chromium is not installed (Debian package 'chromium')", file=sys.stderr)
        return 2
    failed = 0
    for report in check_book(args.html_root, args.screenshots):
        state = "ok  " if not report.problems else "FAIL"
        widths = ", ".join(
            f"{name}: {wide} of {total} displays too wide" for name, (total, wide) in report.displays.items()
        )
        print(
            f"{state} {report.page} ({report.math_elements} typeset formulas, "
            f"{report.animations} animations played; {widths})"
        )
        for problem in report.problems:
            print(f"     {problem}")
        failed += bool(report.problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
