"""The notebooks each edition offers: the Chinese edition's are the English ones with their
markdown translated from the same catalogues.

A page's message catalogue ``locale/zh_CN/LC_MESSAGES/<page>.po`` holds one message for each
heading, paragraph, list item and table cell of its markdown cells, the text MyST parsed it
from (``rawsource``, with its lines joined: Sphinx's ``extract_messages``). A notebook is
translated by parsing each markdown cell with MyST's own parser, finding each such block in
the cell's text and putting its translation in place; code cells, their outputs, the cells'
metadata and every other line (targets, displayed math, table rules) stay byte for byte as they
are. So the Chinese notebook runs, and is graded, exactly as the English one: the grader's marks
come from code cells only. The notebook's own metadata gains one marker,
``{"dynlib": {"language": "zh_CN"}}`` (:data:`LANGUAGE_MARKER`), from which ``check()`` and the
grader choose the language of their feedback (``dynlib.grading.i18n``). There is no second copy
of the prose to keep in step.

When the HTML build finishes, this extension

- in the Chinese edition, writes the translated notebook over the copy of its source that the
  page's download button links (``_sources/<page>.ipynb``);
- in both editions, writes ``run/notebooks-en.zip`` and ``run/notebooks-zh.zip``, every
  chapter and exercise notebook in its folder (``chapters/``, ``exercises/``, so the links
  between them work), the files ``book/run_yourself.md`` offers.

>>> translate_markdown("## Summary\\n\\n- one line\\n  more", {"Summary": "小结", "one line more": "一行"})
'## 小结\\n\\n- 一行'
"""

import io
import json
import zipfile
from collections.abc import Iterator
from pathlib import Path

from babel.messages.pofile import read_po
from markdown_it.renderer import RendererHTML
from myst_parser.config.main import MdParserConfig
from myst_parser.parsers.mdit import create_md_parser

LANGUAGE = "zh_CN"
ARCHIVES = {"en": "notebooks-en.zip", "zh": "notebooks-zh.zip"}
# A fixed time for the archives' entries, so one build gives the same bytes as the next.
ZIP_TIME = (2026, 1, 1, 0, 0, 0)
# The book's MyST syntax (_config.yml, parse.myst_enable_extensions): it decides what is a block.
PARSER = create_md_parser(
    MdParserConfig(enable_extensions={"amsmath", "dollarmath", "colon_fence", "deflist"}), RendererHTML
)


def catalogue_path(srcdir: Path, docname: str, locale_dirs=("locale",)) -> Path:
    """The catalogue of one page (the first of ``locale_dirs`` that has it)."""
    for directory in locale_dirs:
        path = Path(srcdir) / directory / LANGUAGE / "LC_MESSAGES" / f"{docname}.po"
        if path.is_file():
            return path
    return Path(srcdir) / locale_dirs[0] / LANGUAGE / "LC_MESSAGES" / f"{docname}.po"


def read_catalogue(path: Path) -> dict[str, str]:
    """``{msgid: msgstr}`` of a catalogue's translated messages; fuzzy ones are left out, as
    Sphinx leaves them out when it compiles the catalogue.

    >>> read_catalogue(Path("no/such.po"))
    {}
    """
    if not Path(path).is_file():
        return {}
    with open(path, "rb") as handle:
        catalogue = read_po(handle)
    return {m.id: m.string for m in catalogue if m.id and isinstance(m.id, str) and m.string and not m.fuzzy}


def messages(markdown: str) -> Iterator[tuple[int, int, str]]:
    """``(start, end, message)`` of each translatable block of a markdown text: its inline
    text runs from ``start`` to ``end`` in ``markdown``; ``message`` is its catalogue key.

    >>> [m for _, _, m in messages("# Title\\n\\n| a | b |\\n|---|---|\\n| c | d |\\n\\n$$x$$")]
    ['Title', 'a', 'b', 'c', 'd']
    """
    lines = markdown.split("\n")
    starts = [0]
    for line in lines:
        starts.append(starts[-1] + len(line) + 1)
    cursor = 0
    for token in PARSER.parse(markdown):
        if token.type != "inline" or not token.map or not token.content.strip():
            continue
        parts = token.content.split("\n")
        start = markdown.find(parts[0], max(starts[token.map[0]], cursor))
        last = markdown.find(parts[-1], start + len(parts[0]) if len(parts) > 1 else start)
        end = last + len(parts[-1])
        if start < 0 or last < 0 or end > starts[token.map[1]]:
            raise ValueError(f"markdown: cannot find the block {token.content[:60]!r} in its lines")
        cursor = end
        yield start, end, token.content.replace("\n", " ").strip()


def translate_markdown(markdown: str, catalogue: dict[str, str]) -> str:
    """``markdown`` with each block whose message ``catalogue`` translates replaced by its
    translation (on one line); every other character unchanged."""
    pieces, done = [], 0
    for start, end, message in messages(markdown):
        translation = catalogue.get(message)
        if translation and translation != message:
            pieces += [markdown[done:start], translation.replace("\n", " ")]
            done = end
    return "".join(pieces) + markdown[done:]


LANGUAGE_MARKER = {"dynlib": {"language": "zh_CN"}}


def translate_notebook(notebook: dict, catalogue: dict[str, str]) -> dict:
    """A copy of a notebook (as read by ``json``) with its markdown cells translated and the
    Chinese edition's :data:`LANGUAGE_MARKER` in its metadata."""
    translated = json.loads(json.dumps(notebook))
    translated.setdefault("metadata", {}).setdefault("dynlib", {}).update(LANGUAGE_MARKER["dynlib"])
    for cell in translated["cells"]:
        if cell["cell_type"] == "markdown":
            source = cell["source"] if isinstance(cell["source"], str) else "".join(cell["source"])
            cell["source"] = translate_markdown(source, catalogue).splitlines(keepends=True)
    return translated


def notebook_text(notebook: dict) -> str:
    """A notebook as Jupyter writes it (one-space indent, non-ASCII kept, final newline)."""
    return json.dumps(notebook, indent=1, ensure_ascii=False) + "\n"


def chinese_notebook(srcdir: Path, docname: str, locale_dirs=("locale",)) -> str:
    """The text of the Chinese edition's notebook of page ``docname`` (e.g. ``chapters/x``)."""
    notebook = json.loads((Path(srcdir) / f"{docname}.ipynb").read_text(encoding="utf-8"))
    return notebook_text(translate_notebook(notebook, read_catalogue(catalogue_path(srcdir, docname, locale_dirs))))


def _notebook_pages(app) -> list[str]:
    return sorted(d for d in app.env.found_docs if (Path(app.srcdir) / f"{d}.ipynb").is_file())


def _archive(files: dict[str, bytes]) -> bytes:
    buffer = io.BytesIO()
    with zipfile.ZipFile(buffer, "w", zipfile.ZIP_DEFLATED) as archive:
        for name in sorted(files):
            archive.writestr(zipfile.ZipInfo(name, ZIP_TIME), files[name])
    return buffer.getvalue()


def _write(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    srcdir, outdir, dirs = Path(app.srcdir), Path(app.outdir), tuple(app.config.locale_dirs)
    english = {f"{d}.ipynb": (srcdir / f"{d}.ipynb").read_bytes() for d in _notebook_pages(app)}
    chinese = {name: chinese_notebook(srcdir, name.removesuffix(".ipynb"), dirs).encode() for name in english}
    if app.config.language == LANGUAGE:
        for name, text in chinese.items():
            (outdir / "_sources" / name).write_bytes(text)
    (outdir / "run").mkdir(exist_ok=True)
    for files, archive in ((english, ARCHIVES["en"]), (chinese, ARCHIVES["zh"])):
        (outdir / "run" / archive).write_bytes(_archive(files))


def setup(app):
    app.connect("build-finished", _write)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
