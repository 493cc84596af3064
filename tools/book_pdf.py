"""Print the built book as one PDF per edition, with headless Chromium, offline.

    python tools/book_pdf.py _build/html      # _build/html/pdf/robot-dynamics-executable.{en,zh}.pdf

Each page of ``_toc.yml`` is opened in Chromium from a local server (every other host is
refused), typeset by MathJax at the printed column's width, and printed to A4 with the print
style ``book/_static/print.css`` (no sidebars, header buttons or footer; code wraps). A display
equation still wider than the column is scaled down to fit and none may be left wider;
an animation is printed as its last frame (its trace shows the whole motion) with a note in
the page's language; a widget is printed as the still picture the HTML book shows. The pages'
PDFs are then joined with pypdf in the order of ``_toc.yml``, with bookmarks (part, page and
its sections), page numbers at the foot of each sheet, and links between pages turned into
links inside the PDF. Both PDFs go into ``_build/html/pdf/`` and ``_build/html/zh/pdf/``
(the same files), where the front page of either edition links them as ``../pdf/...``;
``--link-into`` puts them where another built site's front page links them too (``make pdf``:
the instructor edition's, which is the same preface; it links the students' book on paper).
"""

import argparse
import asyncio
import functools
import html
import http.server
import io
import os
import posixpath
import re
import shutil
import subprocess
import sys
import threading
import time
from dataclasses import dataclass, field
from pathlib import Path
from urllib.parse import unquote, urlsplit

import yaml
from pypdf import PdfReader, PdfWriter
from pypdf.generic import ArrayObject, FloatObject, NameObject, NullObject, TextStringObject

sys.path.insert(0, str(Path(__file__).resolve().parent))
from browser_check import CHROMIUM_ARGS, WAIT_FOR_MATHJAX, find_chromium  # noqa: E402
from offline_chromium import OFFLINE_ARGS, report_outside_requests  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]
PRINT_CSS = ROOT / "book" / "_static" / "print.css"
# (file name, folder of the edition's pages under the HTML root, title, <html lang>)
EDITIONS = {
    "en": ("robot-dynamics-executable.en.pdf", "", "Robot Dynamics, executable", "en"),
    "zh": ("robot-dynamics-executable.zh.pdf", "zh/", "机器人动力学 · 可执行版", "zh-CN"),
}
ANIMATION_NOTE = {
    "en": "Animation: its last frame of {frames} is printed; it plays in the HTML book and in the notebook.",
    "zh": "动画：此处印出 {frames} 帧中的最后一帧；在网页版和笔记本中可以播放。",
}
CONTENTS = {"en": "Contents", "zh": "目录"}
# A4 with 16 mm side margins: the column is 178 mm, 673 CSS px at 96 px to the inch. The page
# is laid out (and MathJax breaks its lines) at exactly that width, so print changes nothing.
MARGIN_MM = {"top": 14, "bottom": 18, "left": 16, "right": 16}
COLUMN_PX = round((210 - MARGIN_MM["left"] - MARGIN_MM["right"]) / 25.4 * 96)
PAGES_AT_ONCE = 2
TIMEOUT_MS = 180_000

# Scale down each display equation whose typeset content is wider than its container, and each
# table that reaches past the article's edge, then report the equations still wider (cut at the margin):
# {scaled: how many, left: [{tex, width, column}]}.
FIT_DISPLAYS = """() => {
    const wide = () => Array.from(document.querySelectorAll('mjx-container[display="true"]')).map(box => {
        const range = document.createRange();
        range.selectNodeContents(box.querySelector('mjx-math') || box);
        const column = (box.closest('div.math, .cell_output, article') || box.parentElement).getBoundingClientRect();
        return {box, width: range.getBoundingClientRect().width, column: column.width};
    }).filter(found => found.width > found.column + 0.5);
    let scaled = 0;
    for (const {box, width, column} of wide()) {
        box.style.fontSize = `${Math.floor(1000 * column / width) / 10}%`;
        scaled++;
    }
    // A table whose cells cannot wrap (formulas) is zoomed out, padding and all, to the room
    // between its left edge and the article's right one.
    const article = document.querySelector('article') || document.body;
    const right = article.getBoundingClientRect().right;
    for (const table of article.querySelectorAll('table')) {
        const box = table.getBoundingClientRect();
        if (box.right > right + 0.5) {
            table.style.zoom = Math.floor(1000 * (right - box.left) / box.width) / 1000;
            scaled++;
        }
    }
    const left = wide().map(({box, width, column}) => ({
        tex: (MathJax.startup.document.math.find(item => item.typesetRoot === box) || {math: ''}).math,
        width: Math.round(width), column: Math.round(column)}));
    return {scaled, left};
}"""
# Whatever else would be cut at the margin: elements of the article reaching past its right edge
# (a table, an output, a picture), even inside a scroll box, which paper does not have.
PAST_THE_MARGIN = """() => {
    const article = document.querySelector('article') || document.body;
    const right = article.getBoundingClientRect().right;
    const found = [];
    for (const element of article.querySelectorAll('*')) {
        if (element.closest('mjx-assistive-mml, .print-anchor-links')) continue;
        const box = element.getBoundingClientRect();
        if (box.width > 0 && box.right > right + 1)
            found.push(`<${element.tagName.toLowerCase()} class="${element.className}">`
                + ` by ${Math.round(box.right - right)} px`);
    }
    return found;
}"""
# Each animation shows its last frame, and its player's controls give way to a note.
STILL_ANIMATIONS = """note => {
    const players = Array.from(document.querySelectorAll('.animation img[id^="_anim_img"]'));
    for (const image of players) {
        const key = image.id.slice('_anim_img'.length);
        const player = window['anim' + key];
        player.pause_animation();
        player.last_frame();
        const text = document.createElement('p');
        text.className = 'print-animation-note';
        text.textContent = note.replace('{frames}', player.frames.length);
        image.closest('.animation').after(text);
    }
    return players.length;
}"""
# Same-page links to the targets other pages link to: Chromium writes a named destination only
# for an element some link of the same page points to. Invisible, and dropped from the PDF.
ANCHOR_LINKS = """ids => {
    const holder = document.createElement('div');
    holder.className = 'print-anchor-links';
    holder.style.cssText = 'position:absolute;left:0;top:0;width:1px;height:1px;overflow:hidden;';
    for (const id of ids) {
        if (!document.getElementById(id)) continue;
        const link = document.createElement('a');
        link.href = '#' + id;
        link.textContent = '.';
        holder.appendChild(link);
    }
    document.body.appendChild(holder);
}"""
# The text of each printed heading, in order, as Chromium's outline lists them (a formula as
# the text a screen reader gets, MathJax's hidden MathML).
HEADINGS = """() => Array.from(document.querySelectorAll('h1, h2, h3, h4, h5, h6'))
    .filter(heading => heading.getClientRects().length > 0)
    .map(heading => {
        // The theme prints its own list of the page's sections under a "Contents" heading.
        if (heading.closest('#jb-print-toc')) return null;
        const copy = heading.cloneNode(true);
        copy.querySelectorAll('a.headerlink').forEach(link => link.remove());
        copy.querySelectorAll('mjx-container').forEach(math => {
            const spoken = math.querySelector('mjx-assistive-mml');
            math.replaceWith(spoken ? spoken.textContent : '');
        });
        return copy.textContent.replace(/\\s+/g, ' ').trim();
    })"""
# Whether the page links the print style itself (the book's pages do: html_css_files). Print
# media is emulated before the page loads, so MathJax then typesets at the printed column's
# width once; only a page without it is given the style afterwards and typeset again.
LINKS_PRINT_CSS = """() => Array.from(document.styleSheets)
    .some(sheet => (sheet.href || '').split('?')[0].endsWith('/_static/print.css'))"""
RETYPESET = """() => window.MathJax && MathJax.startup && MathJax.startup.document
    ? MathJax.startup.document.rerenderPromise(MathJax._.core.MathItem.STATE.METRICS).then(() => true) : false"""


@dataclass
class Printed:
    """One page printed: its PDF, its part's caption, and what the print found wrong."""

    docname: str
    caption: str | None
    pdf: bytes = b""
    headings: list = field(default_factory=list)
    problems: list = field(default_factory=list)
    scaled: int = 0
    animations: int = 0


def toc_pages(toc_path=ROOT / "_toc.yml"):
    """The book's pages in reading order, as ``[(docname, part caption or None), ...]``.

    >>> toc_pages()[0], toc_pages()[-1]
    (('book/preface', None), ('book/references', 'Back matter'))
    """
    toc = yaml.safe_load(Path(toc_path).read_text(encoding="utf-8"))
    pages = [(toc["root"], None)]
    for part in toc.get("parts", []):
        pages += [(chapter["file"], part["caption"]) for chapter in part["chapters"]]
    return pages


def part_captions(front_page):
    """The parts' captions as an edition shows them in its navigation (the Chinese edition
    translates them), in order, read from a built page ``front_page``."""
    found = re.findall(r'class="caption-text">([^<]*)<', Path(front_page).read_text(encoding="utf-8"))
    return [html.unescape(caption) for caption in found]


def _serve(root):
    handler = functools.partial(_Quiet, directory=str(root))
    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), handler)
    threading.Thread(target=server.serve_forever, daemon=True).start()
    return server


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


def _linked_fragments(edition_root):
    """{docname: set of ids} that some page of the edition links to as ``page.html#id``."""
    found = {}
    for source in edition_root.rglob("*.html"):
        if "_static" in source.parts:
            continue
        here = source.relative_to(edition_root).parent.as_posix()
        for target, fragment in re.findall(r'href="([^"#:]*\.html)#([^"]+)"', source.read_text(encoding="utf-8")):
            docname = posixpath.normpath(posixpath.join(here, target)).removesuffix(".html")
            found.setdefault(docname, set()).add(unquote(fragment))
    return found


async def _print_page(page, base_url, edition, printed, fragments):
    """Load one page of the book into ``page`` (a tab of :func:`_print_edition`), fit it to the
    printed column and print it into ``printed.pdf``."""
    await page.goto(f"{base_url}/{EDITIONS[edition][1]}{printed.docname}.html", wait_until="load")
    restyled = not await page.evaluate(LINKS_PRINT_CSS)
    if restyled:
        await page.add_style_tag(content=PRINT_CSS.read_text(encoding="utf-8"))
    status = await page.evaluate(WAIT_FOR_MATHJAX)
    if status == "MathJax did not load":
        printed.problems.append(status)
    printed.animations = await page.evaluate(STILL_ANIMATIONS, ANIMATION_NOTE[edition])
    await page.evaluate(ANCHOR_LINKS, sorted(fragments))
    if status == "typeset":
        if restyled:
            # The print style changed the column: MathJax breaks the lines again for its width.
            await page.evaluate(RETYPESET)
        fitted = await page.evaluate(FIT_DISPLAYS)
        printed.scaled = fitted["scaled"]
        for formula in fitted["left"]:
            printed.problems.append(
                f"display equation wider than the printed column ({formula['width']} px > "
                f"{formula['column']} px): {' '.join(formula['tex'].split())[:70]!r}"
            )
        errors = await page.locator("mjx-merror").count()
        if errors:
            printed.problems.append(f"{errors} formulas MathJax could not typeset")
    for element in (await page.evaluate(PAST_THE_MARGIN))[:5]:
        printed.problems.append(f"cut at the margin: {element}")
    printed.headings = await page.evaluate(HEADINGS)
    printed.pdf = await page.pdf(
        format="A4",
        margin={side: f"{mm}mm" for side, mm in MARGIN_MM.items()},
        print_background=True,
        outline=True,
        tagged=True,
    )


async def _print_edition(base_url, edition, pages, fragments):
    """Print every page, then the contents and the sheets' numbers; return the latter's PDF
    (see :func:`extras_html`).

    The pages are printed in :data:`PAGES_AT_ONCE` tabs of one browser context, each tab loading
    one page after another: the pages share the context's cache and each tab's renderer, so the
    theme's scripts and MathJax are fetched and compiled once, not once a page (a new context a
    page took twice the CPU). Nothing is intercepted (Playwright's routing turns Chromium's cache
    off): Chromium reaches no host but the local server (:data:`OFFLINE_ARGS`), and every
    request a page makes to another host is a problem of that page.
    """
    from playwright.async_api import async_playwright

    async with async_playwright() as playwright:
        browser = await playwright.chromium.launch(
            executable_path=find_chromium(), args=[*CHROMIUM_ARGS, *OFFLINE_ARGS]
        )
        context = await browser.new_context(viewport={"width": COLUMN_PX, "height": 1000})
        context.set_default_timeout(TIMEOUT_MS)
        waiting = list(pages)

        async def tab():
            page = await context.new_page()
            printing = Printed("", None)
            report_outside_requests(page, base_url, lambda problem: printing.problems.append(problem))
            page.on("pageerror", lambda error: printing.problems.append(f"page error: {error}"))
            await page.emulate_media(media="print")
            while waiting:
                printing = waiting.pop(0)
                await _print_page(page, base_url, edition, printing, fragments.get(printing.docname, set()))
            await page.close()

        await asyncio.gather(*(tab() for _ in range(PAGES_AT_ONCE)))
        page = await browser.new_page()
        await page.set_content(extras_html(pages, edition))
        extras = await page.pdf(format="A4", prefer_css_page_size=True, print_background=False)
        await browser.close()
    return extras


def _sheets(pages):
    """{docname: index of its first sheet in the joined PDF, before the contents}, and the total."""
    starts, total = {}, 0
    for printed in pages:
        starts[printed.docname] = total
        total += len(PdfReader(io.BytesIO(printed.pdf)).pages)
    return starts, total


def _outline_entries(reader, outline, depth=0):
    """Chromium's bookmarks of one page, flattened: [(depth, page index, top)]."""
    entries = []
    for item in outline:
        if isinstance(item, list):
            entries += _outline_entries(reader, item, depth + 1)
        else:
            entries.append((depth, reader.get_destination_page_number(item), item.top))
    return entries


def _to(writer, index, top):
    """An explicit destination: page ``index`` of ``writer``, scrolled to ``top`` (None: its top)."""
    return ArrayObject(
        [
            writer.pages[index].indirect_reference,
            NameObject("/XYZ"),
            NullObject(),
            FloatObject(top) if top is not None else NullObject(),
            NullObject(),
        ]
    )


def _append(writer, printed, parents):
    """Append one page's PDF: its bookmarks under its part's, its same-page links made explicit.

    Chromium names a destination after the element's id; ids repeat from page to page
    (``summary``), so every link within a page is resolved here against that page's own names.
    Returns ``(first sheet, {id: (sheet, top)})``.
    """
    reader = PdfReader(io.BytesIO(printed.pdf))
    start = len(writer.pages)
    writer.append(reader, import_outline=False)
    named = {
        str(name).lstrip("/"): (start + reader.get_destination_page_number(destination), destination.top)
        for name, destination in reader.named_destinations.items()
    }
    for page in writer.pages[start:]:
        for reference in page.get("/Annots") or []:
            annotation = reference.get_object()
            target = named.get(str(annotation.get("/Dest", "")).lstrip("/"))
            if target is not None:
                annotation[NameObject("/Dest")] = _to(writer, *target)
    parent = None
    if printed.caption:
        if printed.caption not in parents:
            parents[printed.caption] = writer.add_outline_item(title=printed.caption, page_number=start)
        parent = parents[printed.caption]
    # Chromium's outline holds the page's printed headings in order, but joins a heading's
    # wrapped lines without a space: the titles are the headings' text read from the page.
    entries = _outline_entries(reader, reader.outline)
    titles = printed.headings if len(printed.headings) == len(entries) else []
    if not titles:
        found = f"Chromium's outline has {len(entries)} headings, the page {len(printed.headings)}"
        printed.problems.append(f"bookmarks: {found}")
    levels = []
    for number, (depth, sheet, _) in enumerate(entries):
        title = titles[number] if titles else printed.docname
        if title is None:
            continue  # the theme's printed "Contents" list
        while len(levels) > depth:
            levels.pop()
        levels.append(
            writer.add_outline_item(title=title, page_number=start + sheet, parent=levels[-1] if levels else parent)
        )
    if not entries:
        writer.add_outline_item(title=printed.docname, page_number=start, parent=parent)
    return start, named


def _link_pages(writer, base_url, edition_prefix, starts, targets):
    """Turn each link to a page of the local server into a link inside the PDF (to the section
    it names, else to the page's first sheet); drop a link to a page the PDF does not hold."""
    for page in writer.pages:
        annotations = page.get("/Annots")
        if annotations is None:
            continue
        kept = ArrayObject()
        for reference in annotations:
            annotation = reference.get_object()
            action = annotation.get("/A")
            uri = str(action.get_object().get("/URI", "")) if action is not None else ""
            if uri.startswith(base_url):
                parts = urlsplit(uri)
                docname = unquote(parts.path).lstrip("/").removeprefix(edition_prefix).removesuffix(".html")
                if docname not in starts:
                    continue
                index, top = targets[docname].get(unquote(parts.fragment), (starts[docname], None))
                del annotation[NameObject("/A")]
                annotation[NameObject("/Dest")] = _to(writer, index, top)
            kept.append(reference)
        page[NameObject("/Annots")] = kept


def join(printed_pages, extras, title, language, base_url, edition_prefix):
    """One PDF of the pages' PDFs in order: the contents sheets first, then the pages with
    their numbers at the foot of each sheet (``extras``, see :func:`extras_html`), bookmarks,
    and links between pages kept inside the PDF."""
    writer = PdfWriter()
    starts, targets, parents = {}, {}, {}
    for printed in printed_pages:
        starts[printed.docname], targets[printed.docname] = _append(writer, printed, parents)
    sheets = len(writer.pages)
    numbers = PdfReader(io.BytesIO(extras))
    contents = len(numbers.pages) - sheets
    for sheet, page in enumerate(writer.pages):
        page.merge_page(numbers.pages[contents + sheet])
        page.compress_content_streams()  # merging leaves the sheet's drawing uncompressed
    _link_pages(writer, base_url, edition_prefix, starts, targets)
    # The contents sheets go in front; their links ("#sheet-12") lead to the numbered sheets.
    for index in range(contents):
        writer.insert_page(numbers.pages[index], index)
    for page in writer.pages[:contents]:
        for reference in page.get("/Annots") or []:
            annotation = reference.get_object()
            name = str(annotation.get("/Dest", "")).lstrip("/")
            if name.startswith("sheet-"):
                annotation[NameObject("/Dest")] = _to(writer, contents + int(name.removeprefix("sheet-")) - 1, None)
    if "/Names" in writer._root_object:
        del writer._root_object[NameObject("/Names")]  # the pages' own names, resolved above
    writer.add_metadata({"/Title": title, "/Creator": "tools/book_pdf.py (Chromium, pypdf)"})
    writer._root_object[NameObject("/Lang")] = TextStringObject(language)
    return writer, contents


def extras_html(printed_pages, edition):
    """A printable page: the book's contents (each page with the number of its first sheet),
    then one A4 sheet per page of the book holding only its number at the foot."""
    _, _, title, language = EDITIONS[edition]
    starts, sheets = _sheets(printed_pages)
    rows, caption = [], None
    for printed in printed_pages:
        if printed.caption != caption and printed.caption:
            rows.append(f'<li class="part">{html.escape(printed.caption)}</li>')
        caption = printed.caption
        heading = printed.headings[0] if printed.headings else printed.docname
        sheet = starts[printed.docname] + 1
        rows.append(
            f'<li class="page"><a href="#sheet-{sheet}"><span>{html.escape(heading)}</span>'
            f'<span class="dots"></span><span>{sheet}</span></a></li>'
        )
    numbers = "".join(f'<div class="sheet" id="sheet-{n}"><span>{n}</span></div>' for n in range(1, sheets + 1))
    return f"""<!DOCTYPE html><html lang="{language}"><head><meta charset="utf-8"><style>
@page {{ size: A4; margin: 0; }}
body {{ margin: 0; font-family: "DejaVu Sans", "Noto Sans CJK SC", sans-serif; color: #222; }}
.contents {{ padding: 25mm 20mm; break-after: page; }}
.contents h1 {{ font-size: 22pt; font-weight: 500; margin: 0 0 4mm; }}
.contents h2 {{ font-size: 14pt; font-weight: 500; margin: 10mm 0 4mm; }}
.contents ul {{ list-style: none; padding: 0; font-size: 10pt; }}
.contents li.part {{ font-weight: bold; margin-top: 4mm; }}
.contents li.page a {{ display: flex; color: inherit; text-decoration: none; margin: 1mm 0 1mm 5mm; }}
.contents .dots {{ flex: 1; border-bottom: 1px dotted #999; margin: 0 2mm 1mm; }}
.sheet {{ height: 297mm; position: relative; break-after: page; }}
.sheet span {{ position: absolute; bottom: 8mm; width: 100%; text-align: center; font-size: 9pt; color: #555; }}
</style></head><body><div class="contents"><h1>{html.escape(title)}</h1><h2>{CONTENTS[edition]}</h2>
<ul>{"".join(rows)}</ul></div>{numbers}</body></html>"""


def _check_cjk_font():
    """Both editions print Chinese: without a font that has its glyphs it would print as boxes."""
    if shutil.which("fc-list") is None:
        return
    listed = subprocess.run(["fc-list", ":lang=zh-cn", "family"], capture_output=True, text=True).stdout
    if not listed.strip():
        raise SystemExit("no font with Chinese glyphs is installed (Debian's fonts-noto-cjk: `make chromium`)")


def build(html_root, editions=("en", "zh"), folders=("pdf", "zh/pdf")):
    """Print each edition built in ``html_root`` into its first folder, and link the files into
    the others (relative to ``html_root``, or absolute: another built site, such as the instructor
    edition, whose front page links the same files); return ``{edition: (path, summary, problems)}``."""
    html_root = Path(html_root)
    if find_chromium() is None:
        raise SystemExit("Chromium is not installed (Debian package 'chromium'): run `make chromium`")
    _check_cjk_font()
    results = {}
    server = _serve(html_root)
    base_url = f"http://127.0.0.1:{server.server_address[1]}"
    try:
        for edition in editions:
            name, prefix, title, language = EDITIONS[edition]
            edition_root = html_root / prefix
            missing = [docname for docname, _ in toc_pages() if not (edition_root / f"{docname}.html").is_file()]
            if missing:
                raise SystemExit(f"{edition_root}: pages not built: {missing}; run `make book` first")
            started = time.monotonic()
            english = list(dict.fromkeys(caption for _, caption in toc_pages() if caption))
            shown = part_captions(edition_root / f"{toc_pages()[0][0]}.html")
            captions = dict(zip(english, shown)) if len(shown) == len(english) else {}
            pages = [Printed(docname, captions.get(caption, caption)) for docname, caption in toc_pages()]
            extras = asyncio.run(_print_edition(base_url, edition, pages, _linked_fragments(edition_root)))
            writer, _ = join(pages, extras, title, language, base_url, prefix)
            target = html_root / folders[0] / name
            target.parent.mkdir(parents=True, exist_ok=True)
            with open(target, "wb") as handle:
                writer.write(handle)
            problems = [f"{printed.docname}: {problem}" for printed in pages for problem in printed.problems]
            summary = (
                f"{len(writer.pages)} pages, {sum(p.scaled for p in pages)} wide equations or tables scaled to fit, "
                f"{sum(p.animations for p in pages)} animations as still frames, {time.monotonic() - started:.0f} s"
            )
            results[edition] = (target, summary, problems)
    finally:
        server.shutdown()
    for folder in folders[1:]:
        (html_root / folder).mkdir(parents=True, exist_ok=True)
        for target, *_ in results.values():
            twin = html_root / folder / target.name
            twin.unlink(missing_ok=True)
            try:
                os.link(target, twin)
            except OSError:  # another file system
                shutil.copy2(target, twin)
    return results


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("html_root", type=Path)
    parser.add_argument("--edition", choices=sorted(EDITIONS), action="append")
    parser.add_argument(
        "--link-into",
        type=Path,
        action="append",
        default=[],
        help="also link the PDFs into this folder (repeatable), e.g. the instructor edition's pdf/",
    )
    args = parser.parse_args(argv)
    folders = ("pdf", "zh/pdf", *(folder.resolve() for folder in args.link_into))
    results = build(args.html_root, editions=args.edition or ("en", "zh"), folders=folders)
    failed = False
    for path, summary, problems in results.values():
        print(f"{'ok  ' if not problems else 'FAIL'} {path} ({summary})")
        for problem in problems:
            print(f"     {problem}")
        failed |= bool(problems)
    return 1 if failed else 0


if __name__ == "__main__":
    sys.exit(main())
