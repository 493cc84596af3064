"""Build the Chinese edition of the book (简体中文版), and extract the messages it translates.

    python tools/zh_edition.py build [--strict]   the Chinese edition, into _build/html/zh
    python tools/zh_edition.py pot DIR            one message template per English page, into DIR

The Chinese edition is the English book built again from the same ``_toc.yml``,
``_config.yml`` and notebooks (with their stored outputs), with Sphinx applying the message
catalogues ``locale/zh_CN/LC_MESSAGES/<page>.po`` (``locale_dirs`` in ``_config.yml``).
Only ``ZH_SETTINGS`` differ, so the two editions cannot drift apart. The same catalogues
make the notebooks its download buttons give (``book/_ext/edition_notebooks.py``), and
``locale/zh_CN/LC_MESSAGES/sphinx.po`` the words of its furniture (``book/_ext/editions.py``). Jupyter Book's command
line cannot override a Sphinx setting or choose the doctree folder, hence this script; it
calls the function ``jupyter-book build`` calls. Each build keeps its own doctrees: Sphinx
would otherwise re-read every page on each switch of language or builder.

``make translations`` runs ``pot`` and merges the templates into the catalogue with
sphinx-intl; ``tests/test_translations.py`` runs ``pot`` to see that the catalogue is in
step with the English pages. ``--strict`` turns warnings into errors (``make test-book``).
"""

import argparse
import sys
from pathlib import Path

import yaml
from jupyter_book.sphinx import REDIRECT_TEXT, build_sphinx

ROOT = Path(__file__).resolve().parents[1]
OUTPUT = ROOT / "_build" / "html" / "zh"
DOCTREES = ROOT / "_build" / ".doctrees-zh"
ZH_SETTINGS = {
    "language": "zh_CN",
    "html_title": "机器人动力学 · 可执行版",
    # Both editions search with book/_ext/chinese_search.py (jieba and the book's own words).
    "html_search_language": "zh",
    # See book/_ext/editions.py: the English twin of zh/X.html is ../X.html.
    "language_switch_twin": "../",
    "language_switch_label": "English",
    "language_switch_lang": "en",
}


def _sphinx(output, doctrees, builder, settings, strict):
    overrides = {
        **settings,
        # What `jupyter-book build .` passes for a whole book.
        "external_toc_path": (ROOT / "_toc.yml").as_posix(),
        "latex_individualpages": False,
    }
    status = build_sphinx(
        ROOT,
        output,
        noconfig=True,
        path_config=ROOT / "_config.yml",
        confoverrides=overrides,
        doctreedir=doctrees,
        builder=builder,
        quiet=True,
        warningiserror=strict,
        keep_going=strict,
    )
    if isinstance(status, Exception):
        raise status
    return status


def build(strict=False):
    """Build the Chinese edition into ``_build/html/zh``; return Sphinx's status (0: success)."""
    status = _sphinx(OUTPUT, DOCTREES, "html", ZH_SETTINGS, strict)
    if status == 0:
        root_page = yaml.safe_load((ROOT / "_toc.yml").read_text(encoding="utf-8"))["root"]
        (OUTPUT / "index.html").write_text(REDIRECT_TEXT.format(first_page=f"{root_page}.html"))
    return status


def pot(directory):
    """Write the message templates of the English pages into ``directory`` (one .pot a page)."""
    directory = Path(directory).resolve()
    return _sphinx(directory, directory / ".doctrees", "gettext", {}, strict=True)


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    commands = parser.add_subparsers(dest="command", required=True)
    build_command = commands.add_parser("build", help="build the Chinese edition into _build/html/zh")
    build_command.add_argument("--strict", action="store_true", help="treat warnings as errors")
    pot_command = commands.add_parser("pot", help="write the English pages' message templates")
    pot_command.add_argument("directory", type=Path)
    args = parser.parse_args(argv)
    if args.command == "build":
        status = build(strict=args.strict)
        if status == 0:
            print(f"The Chinese edition is in {OUTPUT.relative_to(ROOT)}/index.html")
        return status
    return pot(args.directory)


if __name__ == "__main__":
    sys.exit(main())
