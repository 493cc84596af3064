"""Open every page of the built book in headless Chromium, offline, as a reader would.

    python tools/browser_check.py _build/html --screenshots _build/screenshots

The pages are served from 127.0.0.1 and every request to any other host is refused, so a
page that would need the network fails here. For each page it checks that the math is
typeset by MathJax (no raw ``$$``, ``\\begin`` or ``\\frac`` left in the visible text, and
no formula MathJax rejected),
that every image has loaded, that every animation plays when its Play button is pressed,
and that the console shows no error; it saves a full-page
screenshot for a person to look at. The test suite calls :func:`check_book`.
"""

import argparse
import functools
import http.server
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
IMAGES_NOT_LOADED = """() => Array.from(document.images)
    .filter(img => !(img.complete && img.naturalWidth > 0))
    .map(img => img.getAttribute('src').slice(0, 80))"""


@dataclass
class PageReport:
    page: str
    problems: list = field(default_factory=list)
    math_elements: int = 0
    animations: int = 0


def _check_animations(page, report):
    """Press Play on every embedded animation (matplotlib's player) and see the frame change,
    then Pause and see it stay."""
    for image in page.locator('img[id^="_anim_img"]').all():
        key = image.get_attribute("id").removeprefix("_anim_img")
        before = image.get_attribute("src")
        page.locator(f'button[onclick="anim{key}.play_animation()"]').click()
        page.wait_for_timeout(500)
        after = image.get_attribute("src")
        page.locator(f'button[onclick="anim{key}.pause_animation()"]').click()
        paused = image.get_attribute("src")
        page.wait_for_timeout(500)
        report.animations += 1
        if after == before:
            report.problems.append(f"animation {key} does not play: its frame did not change after Play")
        elif image.get_attribute("src") != paused:
            report.problems.append(f"animation {key} does not pause: its frame still changes after Pause")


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


def _check_page(context, base_url, html_root, path, screenshots):
    relative = path.relative_to(html_root).as_posix()
    report = PageReport(relative)
    page = context.new_page()
    page.on("console", lambda msg: msg.type == "error" and report.problems.append(f"console error: {msg.text}"))
    page.on("pageerror", lambda error: report.problems.append(f"page error: {error}"))
    page.on("requestfailed", lambda request: report.problems.append(f"request failed: {request.url}"))
    page.goto(f"{base_url}/{relative}", wait_until="networkidle")
    status = page.evaluate(WAIT_FOR_MATHJAX)
    if status == "MathJax did not load":
        report.problems.append(status)
    report.math_elements = page.locator("mjx-container").count()
    if status == "typeset" and report.math_elements == 0:
        report.problems.append("page has math but MathJax produced no output")
    for error in page.locator("mjx-merror").all():
        report.problems.append(f"MathJax could not typeset: {error.get_attribute('data-mjx-error') or error.inner_text()}")
    text = page.evaluate(VISIBLE_PROSE)
    for raw in RAW_TEX:
        if raw in text:
            at = text.index(raw)
            report.problems.append(f"raw TeX {raw!r} in visible text: ...{text[max(0, at - 40):at + 40]!r}...")
    for src in page.evaluate(IMAGES_NOT_LOADED):
        report.problems.append(f"image not loaded: {src}")
    _check_animations(page, report)
    if screenshots is not None:
        shot = screenshots / (relative.removesuffix(".html") + ".png")
        shot.parent.mkdir(parents=True, exist_ok=True)
        page.screenshot(path=str(shot), full_page=True)
    page.close()
    return report


def check_book(html_root, screenshots=None, pages=None):
    """Check every page under ``html_root``; return one :class:`PageReport` per page.

    ``pages`` limits the check to some pages (paths relative to ``html_root``). Requests to
    any host but the local server are aborted and reported, so the check runs offline.
    """
    from playwright.sync_api import sync_playwright

    html_root = Path(html_root)
    paths = sorted(html_root.rglob("*.html"))
    paths = [p for p in paths if "_static" not in p.parts and p.name not in ("genindex.html", "search.html")]
    if pages is not None:
        paths = [html_root / p for p in pages]
    server = _serve(html_root)
    base_url = f"http://127.0.0.1:{server.server_address[1]}"
    reports = []
    try:
        with sync_playwright() as playwright:
            browser = playwright.chromium.launch(executable_path=find_chromium(), args=CHROMIUM_ARGS)
            context = browser.new_context(viewport={"width": 1280, "height": 900})
            offsite = []

            def only_local(route):
                if route.request.url.startswith(base_url):
                    route.continue_()
                else:
                    offsite.append(route.request.url)
                    route.abort()

            context.route("**/*", only_local)
            for path in paths:
                report = _check_page(context, base_url, html_root, path, screenshots)
                report.problems.extend(f"tried to reach the network: {url}" for url in offsite)
                offsite.clear()
                reports.append(report)
            browser.close()
    finally:
        server.shutdown()
    return reports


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
        print(f"{state} {report.page} ({report.math_elements} typeset formulas, {report.animations} animations played)")
        for problem in report.problems:
            print(f"     {problem}")
        failed += bool(report.problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
