"""Make the built book work with no network (MathJax served locally, no thebe), and carry
what its notebooks need to run elsewhere (a wheel of dynlib and the pinned requirements).

MathJax 4 (for its line breaking of long display equations) and its default font come from
the npm registry, pinned with their hashes in ``package-lock.json``; ``make book`` installs
them into ``node_modules`` with ``npm ci`` (nothing third-party is kept in this repository;
no PyPI package ships MathJax 4's browser files). When the build finishes, the ``mathjax``
package is copied into ``_build/html/_static/mathjax`` and the font's CHTML files into
``_static/mathjax/fonts/mathjax-newcm-font``, where ``_config.yml``'s ``loader.paths.fonts``
points (MathJax 4 would otherwise fetch its font from a CDN). They are copied rather than
listed in ``html_static_path``: Jupyter Book adds every ``.js`` and ``.css`` file of a static
path to every page, and MathJax has hundreds of them, of which a page needs exactly one
entry script (set by ``mathjax_path`` in ``_config.yml``).

Jupyter Book always loads sphinx-thebe, whose only job is to fetch a live kernel from the
network; under Sphinx 7 it also declares its script twice, a console error on every page.
The book runs offline, so its scripts are dropped from each page.

A downloaded notebook needs dynlib and the pinned libraries: the build puts a wheel of the
repository's dynlib and a ``requirements.txt`` into ``_build/html/run/``, where the page
``book/run_yourself.md`` links them. That ``requirements.txt`` holds only what the notebooks need
in JupyterLab, at the repository's pins (written by ``tools/student_requirements.py``; the
repository's own list also pins the book's build, the tests and the lint). The wheel is built
from a copy of the package in a temporary folder (setuptools would leave a ``build/`` folder in
the working tree), and the build fails if the page does not name the wheel just built (e.g.
after a version change).
"""

import importlib.util
import shutil
import subprocess
import sys
from pathlib import Path

from sphinx.errors import ExtensionError

MATHJAX_FONT = "mathjax-newcm-font"


def _mathjax_sources(srcdir) -> tuple[Path, Path]:
    """(MathJax package, its font package) under the book's ``node_modules``."""
    modules = Path(srcdir) / "node_modules"
    mathjax, font = modules / "mathjax", modules / "@mathjax" / MATHJAX_FONT
    for folder, entry in ((mathjax, "tex-mml-chtml.js"), (font, "chtml.js")):
        if not (folder / entry).is_file():
            raise ExtensionError(
                f"offline_mathjax: {folder / entry} is missing; run `make book` "
                "(it installs package-lock.json with `npm ci`)"
            )
    return mathjax, font


def _copy_mathjax(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    mathjax, font = _mathjax_sources(app.srcdir)
    target = Path(app.outdir) / "_static" / "mathjax"
    if target.exists():
        shutil.rmtree(target)
    shutil.copytree(mathjax, target)
    fonts = target / "fonts" / MATHJAX_FONT
    shutil.copytree(font / "chtml", fonts / "chtml")
    shutil.copy2(font / "chtml.js", fonts / "chtml.js")


def _drop_thebe(app, pagename, templatename, context, doctree):
    def is_thebe(script):
        return "thebe" in (script.filename or "") or "THEBE_JS_URL" in script.attributes.get("body", "")

    context["script_files"] = [s for s in context.get("script_files", []) if not is_thebe(s)]
    context["css_files"] = [c for c in context.get("css_files", []) if "thebe" not in (c.filename or "")]


RUN_PAGE = Path("book") / "run_yourself.md"


def _copy_run_files(app, exception):
    if exception is not None or app.builder.format != "html":
        return
    repository = Path(app.srcdir)
    target = Path(app.outdir) / "run"
    spec = importlib.util.spec_from_file_location("dynlib_wheel", repository / "tools" / "dynlib_wheel.py")
    builder = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(builder)
    try:
        wheel = builder.build_wheel(target)
    except ValueError as error:
        raise ExtensionError(f"offline_book: {error}") from error
    tool = repository / "tools" / "student_requirements.py"
    written = subprocess.run(
        [sys.executable, str(tool), "--out", str(target / "requirements.txt")], capture_output=True, text=True
    )
    if written.returncode != 0:
        raise ExtensionError(f"offline_book: {written.stderr.strip()}")
    if wheel.name not in (repository / RUN_PAGE).read_text(encoding="utf-8"):
        raise ExtensionError(f"offline_book: {RUN_PAGE} must name the wheel {wheel.name} (its commands install it)")


def setup(app):
    _mathjax_sources(app.srcdir)
    app.connect("build-finished", _copy_mathjax)
    app.connect("build-finished", _copy_run_files)
    app.connect("html-page-context", _drop_thebe)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
