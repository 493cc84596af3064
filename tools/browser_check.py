"""Open every page of the built book in headless Chromium, offline, as a reader would.

    python tools/browser_check.py _build/html --screenshots _build/screenshots

The pages are served from 127.0.0.1 and every request to any other host is refused, so a
page that would need the network fails here. Each page is opened at a laptop's width, then
resized to a phone's (:data:`VIEWPORTS`) and its math typeset again for that width. At the
laptop's width it checks that the math is typeset by MathJax
(no raw ``$$``, ``\\begin`` or ``\\frac`` and no stray ``$`` left in the visible text, no
formula MathJax rejected, no running prose typeset as one formula, every ``\\tag`` shown),
that every image has loaded, that every animation plays when its Play button is pressed,
that every animation can be played, paused and stepped by keyboard (Tab to its controls,
Enter, Space and the arrow keys), that MathJax's speech engine stays off while its hidden MathML
for screen readers stays on, and that the console shows no error. At both widths it measures
every display equation: none may be wider than the text column, except, on the phone, a matrix
that scrolls inside its own box with a visible cue, and that box must be reachable by Tab and
scroll with the arrow keys. At both widths it runs axe-core's WCAG 2.2 AA rules (:data:`AXE_TAGS`)
in the theme's light mode, and at the laptop's their colour rules (:data:`COLOUR_RULES`) in its
dark mode, and reports each violation with its rule and the elements it was found on. With ``--screenshots``
it saves a full-page screenshot at each width (light mode) for a person to look at (the tests save them
only when ``BOOK_SCREENSHOTS=1``: nothing reads them). A few pages are checked at once
(:data:`PAGES_AT_ONCE`). The test suite calls :func:`check_book`.
"""

import argparse
import asyncio
import contextlib
import functools
import http.server
import posixpath
import re
import shutil
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path

from offline_chromium import OFFLINE_ARGS, report_outside_requests

CHROMIUM = "/usr/bin/chromium"
# axe-core, pinned in package-lock.json and installed by `npm ci`, injected into each page from
# this file (no request: the page cannot tell it from its own scripts).
AXE = Path(__file__).resolve().parents[1] / "node_modules" / "axe-core" / "axe.min.js"
# WCAG 2.2 at level AA: axe tags each rule with the version and level that brought it in, so
# the five tags together are every A and AA rule of WCAG 2.0, 2.1 and 2.2 (2.1's level A holds
# "label-content-name-mismatch").
AXE_TAGS = ["wcag2a", "wcag2aa", "wcag21a", "wcag21aa", "wcag22aa"]
# Each violation is reported with the first few elements it was found on, and how many more.
AXE_NODES_LISTED = 3
RUN_AXE = """([type, values, skip]) => axe.run({include: [document], exclude: skip.map(selector => [selector])},
        {runOnly: {type, values}, resultTypes: ['violations']})
    .then(results => results.violations.map(rule => ({
        id: rule.id, help: rule.help, nodes: rule.nodes.map(node => node.target.join(' '))})))"""
# The theme's own switch (pydata-sphinx-theme: light, dark, system), pressed until the page is in
# ``mode``; false when the page has no switch or it never reaches that mode.
SET_THEME = """async mode => {
    const button = document.querySelector('.theme-switch-button');
    for (let i = 0; button && i < 3 && document.documentElement.dataset.theme !== mode; i++) {
        button.click();
        await new Promise(done => requestAnimationFrame(() => requestAnimationFrame(done)));
    }
    // Bootstrap's buttons fade their colours from one mode to the other: judge them once the fades
    // are over (transitions only: an endless CSS animation would never finish).
    const fades = document.getAnimations().filter(fade => fade instanceof CSSTransition);
    await Promise.all(fades.map(fade => fade.finished.catch(() => null)));
    return document.documentElement.dataset.theme === mode;
}"""
THEMES = ("light", "dark")
# The rules whose verdict a colour mode can change; the others (names, roles, structure, sizes) are
# the same in both modes, so the dark mode runs only these, at the laptop's width (the colours do
# not change with the width), and without the typeset formulas' glyphs, which take the colour of
# their text (the book sets no colour in its math) and are two thirds of a long page's elements.
COLOUR_RULES = ["color-contrast", "link-in-text-block"]
# Each axe.run builds its own model of the whole page first, whatever it is asked to judge: measured
# on 3.3.1 (cgroup), the phone's pass cost more CPU split in two runs (the width's rules on the page,
# every rule on the elements the width changes) than as one run of every rule; and leaving the glyphs
# out of the light mode's colour rules bought nothing. So each width and mode is one run.
DARK_MODE_SKIPS = ["mjx-container > mjx-math"]
# Formulas whose typeset output has no hidden MathML beside it: a screen reader would read nothing.
WITHOUT_ASSISTIVE_MML = """() => Array.from(document.querySelectorAll('mjx-container'))
    .filter(box => !box.querySelector('mjx-assistive-mml math')).length"""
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
# pydata-sphinx-theme updates the Tab stops of scrolling code blocks 300 ms after a resize.
RESIZE_SETTLES_MS = 600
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
    # wall-clock seconds of the accessibility checks (axe-core in both modes at both widths, the
    # keyboard's walks), to keep their cost in view
    accessibility_seconds: float = 0.0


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
        // the first new frame, within 5 s (CHANGE_MS): a loaded machine may be slow to paint it
        for (let waited = 0; image.src === before && waited < 5000; waited += 50) await wait(50);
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


# Where the keyboard is: the focused element's tag, the player action its onclick calls (Matplotlib's
# player: `anim<key>.<action>()`), and whether it is the frame slider of the animation ``key``.
FOCUSED = """key => {
    const element = document.activeElement;
    const action = (element.getAttribute('onclick') || '').match(new RegExp(`anim${key}\\\\.(\\\\w+)\\\\(`));
    return {tag: element.tagName.toLowerCase(), action: action ? action[1] : null,
            slider: element.id === `_anim_slider${key}`};
}"""
# Tab presses allowed from an animation's picture to the control sought (Matplotlib's player has 13).
KEY_STOPS = 16


async def _tab_to(page, key, wanted, backwards=False):
    """Press Tab (Shift+Tab) until the focused control is ``wanted`` (an action or "slider")."""
    for _ in range(KEY_STOPS):
        await page.keyboard.press("Shift+Tab" if backwards else "Tab")
        focused = await page.evaluate(FOCUSED, key)
        if (wanted == "slider" and focused["slider"]) or focused["action"] == wanted:
            return True
    return False


REWIND_AT_END = """key => {
    const player = window['anim' + key];
    if (player && player.current_frame === player.frames.length - 1) player.set_frame(0);
}"""


# How long a control may take to change an animation's frame: the player's timers and painting
# are slow on a loaded machine, and a check must fail only when the frame never changes.
CHANGE_MS = 5000


async def _frame_after(page, image, ms):
    await page.wait_for_timeout(ms)
    return await image.get_attribute("src")


async def _frame_changes(image, before):
    """Whether the animation's picture shows another frame than ``before`` within CHANGE_MS."""
    return await image.evaluate(
        """(img, [before, ms]) => new Promise(done => {
            const start = performance.now();
            const look = () => {
                if (img.src !== before) done(true);
                else if (performance.now() - start > ms) done(false);
                else setTimeout(look, 25);
            };
            look();
        })""",
        [before, CHANGE_MS],
    )


async def _check_animation_keys(page, report):
    """Each animation by keyboard alone: from its picture, Tab to the frame slider and step with
    the right arrow; Tab to Play and press Enter (it plays); Shift+Tab to Pause and press Space (it
    stays); Tab to Next frame and press Enter (one step)."""
    for image in await page.locator('img[id^="_anim_img"]').all():
        key = (await image.get_attribute("id")).removeprefix("_anim_img")
        await image.scroll_into_view_if_needed()
        # A click on the picture (which does nothing) is where the next Tab starts from.
        await image.click()
        problem = None
        before = await image.get_attribute("src")
        if not await _tab_to(page, key, "slider"):
            problem = "Tab does not reach its frame slider"
        else:
            await page.keyboard.press("ArrowRight")
            if not await _frame_changes(image, before):
                problem = "the right arrow on its frame slider does not step it"
        if problem is None:
            if not await _tab_to(page, key, "play_animation"):
                problem = "Tab does not reach its Play button"
            else:
                before = await image.get_attribute("src")
                await page.keyboard.press("Enter")
                if not await _frame_changes(image, before):
                    problem = "Enter on its Play button does not play it"
        if problem is None:
            if not await _tab_to(page, key, "pause_animation", backwards=True):
                problem = "Shift+Tab from Play does not reach its Pause button"
            else:
                await page.keyboard.press(" ")
                paused = await _frame_after(page, image, 50)
                if await _frame_after(page, image, 500) != paused:
                    problem = "Space on its Pause button does not pause it"
        if problem is None:
            if not await _tab_to(page, key, "next_frame"):
                problem = "Tab does not reach its Next frame button"
            else:
                # A short animation may have played to its last frame, where Next frame rightly does
                # nothing (Matplotlib's player): the step is judged from its first frame then.
                await page.evaluate(REWIND_AT_END, key)
                before = await image.get_attribute("src")
                await page.keyboard.press("Enter")
                if not await _frame_changes(image, before):
                    problem = "Enter on its Next frame button does not step it"
        if problem is not None:
            report.problems.append(f"animation {key} cannot be used by keyboard: {problem}")


# Every display equation that scrolls sideways in its box (math.css), with what the keyboard needs:
# a place in the Tab order, a role and a name.
SCROLL_BOXES = """() => Array.from(document.querySelectorAll('mjx-container[display="true"]'))
    .filter(box => box.scrollWidth > box.clientWidth + 1)
    .map((box, k) => { box.dataset.checkScroll = k; return {
        k, tabindex: box.tabIndex, role: box.getAttribute('role'), label: box.getAttribute('aria-label'),
        tex: (Array.from(MathJax.startup.document.math).find(item => item.typesetRoot === box)
            || {math: ''}).math}; })"""
FOCUSED_SCROLL_BOX = """() => document.activeElement && document.activeElement.dataset
    ? document.activeElement.dataset.checkScroll ?? null : null"""
SCROLLED = """k => document.querySelector(`[data-check-scroll="${k}"]`).scrollLeft"""
# Focus the last control before the scroll box ``k`` (or, when there is none, the top of the page),
# so that the next Tab lands on the box if it is in the Tab order.
FOCUS_BEFORE_BOX = """k => {
    const box = document.querySelector(`[data-check-scroll="${k}"]`);
    const controls = Array.from(
        document.querySelectorAll('a[href], button, input, select, textarea, summary, [tabindex]'))
        .filter(e => e !== box && e.tabIndex >= 0 && !e.disabled && e.getClientRects().length > 0
            && getComputedStyle(e).visibility !== 'hidden'
            && (e.compareDocumentPosition(box) & Node.DOCUMENT_POSITION_FOLLOWING));
    const before = controls.pop();
    if (before) before.focus();
    else { document.body.tabIndex = -1; document.body.focus(); document.body.removeAttribute('tabindex'); }
}"""
# Tab presses allowed from there to the box (a control the list above missed may come between).
TABS_TO_BOX = 4


async def _check_scroll_boxes(page, viewport, report):
    """Each display equation that scrolls in its box is a labelled region, Tab reaches it from the
    control before it, and once focused it scrolls with the right arrow key."""
    boxes = await page.evaluate(SCROLL_BOXES)
    if not boxes:
        return
    started = time.monotonic()
    try:
        await _tab_through_scroll_boxes(page, viewport, boxes, report)
    finally:
        report.accessibility_seconds += time.monotonic() - started


async def _tab_through_scroll_boxes(page, viewport, boxes, report):
    for box in boxes:
        if box["tabindex"] < 0 or box["role"] != "region" or not box["label"]:
            report.problems.append(
                f"display equation scrolls in its box at {viewport} width but is not a labelled region in the "
                f"Tab order (tabindex {box['tabindex']}, role {box['role']}, label {box['label']!r}): "
                f"{_short(box['tex'])!r}"
            )
    for box in boxes:
        await page.evaluate(FOCUS_BEFORE_BOX, box["k"])
        for _ in range(TABS_TO_BOX):
            await page.keyboard.press("Tab")
            if await page.evaluate(FOCUSED_SCROLL_BOX) == str(box["k"]):
                break
        else:
            report.problems.append(
                f"display equation scrolls in its box at {viewport} width but Tab never reaches it: "
                f"{_short(box['tex'])!r}"
            )
            continue
        before = await page.evaluate(SCROLLED, box["k"])
        await page.keyboard.press("ArrowRight")
        await page.wait_for_timeout(100)
        if await page.evaluate(SCROLLED, box["k"]) <= before:
            report.problems.append(
                f"display equation's scroll box at {viewport} width does not scroll with the right arrow key: "
                f"{_short(box['tex'])!r}"
            )


async def _check_accessibility(page, viewport, report):
    """axe-core's WCAG 2.2 AA rules on the page as it is in the theme's light mode, and at the
    laptop's width its colour rules in the dark mode; the page is left in light mode."""
    started = time.monotonic()
    try:
        await _run_axe(page, viewport, report)
    finally:
        report.accessibility_seconds += time.monotonic() - started


async def _run_axe(page, viewport, report):
    if not AXE.is_file():
        report.problems.append(f"axe-core is missing ({AXE}): run `npm ci` (make node_modules/.installed)")
        return
    if not await page.evaluate("() => typeof axe !== 'undefined'"):
        await page.add_script_tag(path=str(AXE))
    switch = await page.locator(".theme-switch-button").count()
    for theme in THEMES if switch and viewport == VIEWPORTS[0][0] else THEMES[:1]:
        if not await page.evaluate(SET_THEME, theme) and theme != "light":
            report.problems.append(f"the theme's switch does not reach its {theme} mode")
            continue
        rules = ["tag", AXE_TAGS, []] if theme == "light" else ["rule", COLOUR_RULES, DARK_MODE_SKIPS]
        for rule in await page.evaluate(RUN_AXE, rules):
            nodes, more = rule["nodes"][:AXE_NODES_LISTED], len(rule["nodes"]) - AXE_NODES_LISTED
            where = "; ".join(nodes) + (f"; and {more} more" if more > 0 else "")
            report.problems.append(
                f"accessibility, {viewport} width, {theme} mode: {rule['id']} ({rule['help']}) at {where}"
            )
    await page.evaluate(SET_THEME, "light")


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


async def _book_context(browser, timeout_ms=None):
    """A context whose pages open at the laptop's size, in a Chromium started with
    :data:`OFFLINE_ARGS`: a request to another host than the local server goes to a proxy where
    nothing listens and fails (:func:`_open` reports it). Unlike Playwright's routing this keeps the
    context's cache on, so the pages checked one after another in it fetch and compile the theme's
    scripts and MathJax once (tools/offline_chromium.py)."""
    _, width, height = VIEWPORTS[0]
    context = await browser.new_context(viewport={"width": width, "height": height})
    # Several pages load side by side on a runner with two cores: give each time.
    context.set_default_timeout(timeout_ms or TIMEOUT_MS)
    return context


def _page_error(message):
    """Whether a console message is an error of the page's own: not Chromium's own request for
    ``/favicon.ico``, which it makes of every site that names no icon (the book names none), once a
    context's cache is kept, and which no page asked for."""
    return message.type == "error" and not message.location.get("url", "").endswith("/favicon.ico")


async def _open(context, base_url, relative, landing, report):
    """A new page of ``context`` (:func:`_book_context`), its problems reported against this
    page; loaded up to the load event of the page it lands on (``landing``, see :func:`_landing`)."""
    page = await context.new_page()
    report_outside_requests(page, base_url, report.problems.append)
    page.on("console", lambda msg: _page_error(msg) and report.problems.append(f"console error: {msg.text}"))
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
    if formulas and (silent := await page.evaluate(WITHOUT_ASSISTIVE_MML)):
        report.problems.append(
            f"{silent} of {report.math_elements} formulas have no hidden MathML for screen readers: keep MathJax's "
            "assistive MathML on (menuOptions.settings.assistiveMml in _config.yml)"
        )
    for src in await page.evaluate(IMAGES_NOT_LOADED):
        report.problems.append(f"image not loaded: {src}")
    record_animations(await page.evaluate(PLAY_ANIMATIONS), report)
    started = time.monotonic()
    await _check_animation_keys(page, report)
    report.accessibility_seconds += time.monotonic() - started


async def _screenshot(page, screenshots, viewport, report):
    if screenshots is not None:
        shot = screenshots / viewport / (report.page.removesuffix(".html") + ".jpg")
        shot.parent.mkdir(parents=True, exist_ok=True)
        await page.screenshot(path=str(shot), full_page=True, type="jpeg", quality=SCREENSHOT_QUALITY)


async def _check_page(context, base_url, report, landing, screenshots):
    """One page: everything at the laptop's width, then the display widths again at the phone's."""
    page = await _open(context, base_url, report.page, landing, report)
    formulas = await _typeset(page, report)
    await _check_reading(page, report, formulas)
    (laptop, *_), (phone, width, height) = VIEWPORTS
    _check_display_widths(formulas, laptop, report)
    await _check_scroll_boxes(page, laptop, report)
    await _check_accessibility(page, laptop, report)
    await _screenshot(page, screenshots, laptop, report)
    await page.set_viewport_size({"width": width, "height": height})
    # The theme puts a code block that now scrolls into the Tab order 300 ms after the last resize.
    await page.wait_for_timeout(RESIZE_SETTLES_MS)
    if formulas:
        await page.evaluate(RETYPESET_AT_NEW_WIDTH)
        formulas = await page.evaluate(FORMULAS)
    _check_display_widths(formulas, phone, report)
    await _check_scroll_boxes(page, phone, report)
    await _check_accessibility(page, phone, report)
    await _screenshot(page, screenshots, phone, report)
    await page.close()


async def _check_pages(html_root, base_url, reports, screenshots):
    from playwright.async_api import async_playwright

    async with async_playwright() as playwright:
        browser = await playwright.chromium.launch(
            executable_path=find_chromium(), args=[*CHROMIUM_ARGS, *OFFLINE_ARGS]
        )
        # One context for each page checked at once, each page in it after the one before: the
        # theme's mode a check leaves (light) is all that a page hands on to the next.
        contexts = asyncio.Queue()
        for _ in range(PAGES_AT_ONCE):
            contexts.put_nowait(await _book_context(browser))

        async def check(report):
            landing = _landing(report.page, (html_root / report.page).read_text(encoding="utf-8", errors="replace"))
            context = await contexts.get()
            try:
                await _check_page(context, base_url, report, landing, screenshots)
            finally:
                contexts.put_nowait(context)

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


@contextlib.contextmanager
def offline_context(allowed: str = "file:"):
    """A headless Chromium context (synchronous Playwright) that may load only URLs starting with
    ``allowed`` (the page's own files, or the test's local server): any other request is aborted,
    so a page that would need the network shows it by failing."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
        context = browser.new_context()
        context.route(
            "**/*", lambda route: route.continue_() if route.request.url.startswith(allowed) else route.abort()
        )
        try:
            yield context
        finally:
            browser.close()


def search(html_root, queries):
    """Type each query into the built book's search page, offline; return {query: [page, ...]}.

    Pages are given relative to ``html_root`` (``chapters/3_2_2_pendulum.html``), best match first.
    """
    from urllib.parse import quote

    server = _serve(Path(html_root))
    base_url = f"http://127.0.0.1:{server.server_address[1]}"
    found = {}
    try:
        with offline_context(base_url) as context:
            page = context.new_page()
            for query in queries:
                page.goto(f"{base_url}/search.html?q={quote(query)}", wait_until="load")
                page.wait_for_function(SEARCH_FINISHED)
                found[query] = list(dict.fromkeys(page.evaluate(SEARCH_RESULTS)))
    finally:
        server.shutdown()
    return found


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html_root", type=Path)
    parser.add_argument("--screenshots", type=Path, default=None)
    parser.add_argument("--page", action="append", dest="pages", help="check only this page (repeatable)")
    args = parser.parse_args(argv)
    if find_chromium() is None:
        print("Chromium is not installed (Debian package 'chromium')", file=sys.stderr)
        return 2
    failed = 0
    for report in check_book(args.html_root, args.screenshots, args.pages):
        state = "ok  " if not report.problems else "FAIL"
        widths = ", ".join(
            f"{name}: {wide} of {total} displays too wide" for name, (total, wide) in report.displays.items()
        )
        print(
            f"{state} {report.page} ({report.math_elements} typeset formulas, "
            f"{report.animations} animations played; {widths}; accessibility {report.accessibility_seconds:.1f} s)"
        )
        for problem in report.problems:
            print(f"     {problem}")
        failed += bool(report.problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
