"""The two editions of the book, English and Chinese, built from the same pages.

The English edition is built into ``_build/html`` and the Chinese one (tools/zh_edition.py)
into ``_build/html/zh`` with the same page paths. This extension:

- links every page to the same page of the other edition, in the article header before the
  download and search buttons, labelled in the twin's own language. The twin is found by
  walking up to this edition's root and down into the other's: ``language_switch_twin`` is
  the step between the two roots ("zh/" in the English edition, "../" in the Chinese one);
- keeps displayed math and cell outputs out of the message catalogues: Sphinx would offer
  each ``$$`` block, each typeset result and each table a cell prints for translation, yet
  they read the same in both languages and change whenever a notebook is re-run. (Math inside
  a sentence stays in its message; tests/test_translations.py checks that a translation keeps
  it unchanged.)
- translates the part captions of ``_toc.yml`` (Front matter, 3.1 ..., Exercises, ...):
  sphinx-external-toc inserts them into the root page after Sphinx has translated it, so
  they are extracted as messages of that page but would otherwise stay English.
"""

from pathlib import Path

from docutils import nodes
from sphinx import addnodes
from sphinx.locale import init as init_locale
from sphinx.transforms import SphinxTransform
from sphinx.util.i18n import docname_to_domain

TEMPLATES = Path(__file__).parent / "templates"
STATIC = Path(__file__).parent / "static"


def _add_to_header(app, config):
    config.templates_path.append(str(TEMPLATES))
    config.html_static_path.append(str(STATIC))
    items = config.html_theme_options.get("article_header_end", ["article-header-buttons.html"])
    if isinstance(items, str):
        items = [item.strip() for item in items.split(",")]
    config.html_theme_options["article_header_end"] = ["language-switch.html", *items]


def _twin_link(app, pagename, templatename, context, doctree):
    to_root = "../" * pagename.count("/")
    context["language_switch_url"] = f"{to_root}{app.config.language_switch_twin}{pagename}.html"
    context["language_switch_label"] = app.config.language_switch_label
    context["language_switch_lang"] = app.config.language_switch_lang


def _is_cell_output(node):
    return isinstance(node, nodes.container) and "cell_output" in node["classes"]


def _not_messages(app, doctree):
    for block in doctree.findall(nodes.math_block):
        block["translatable"] = False
    for output in doctree.findall(_is_cell_output):
        for element in output.findall(nodes.TextElement):
            element["translatable"] = False


class TranslateTocCaptions(SphinxTransform):
    default_priority = 101  # just after sphinx-external-toc's InsertToctrees (100)

    def apply(self):
        domain = docname_to_domain(self.env.docname, self.config.gettext_compact)
        dirs = [str(Path(self.env.srcdir) / directory) for directory in self.config.locale_dirs]
        catalogue, found = init_locale(dirs, self.config.language, domain)
        if not found:
            return
        for toctree in self.document.findall(addnodes.toctree):
            if toctree.get("caption"):
                toctree["caption"] = catalogue.gettext(toctree["caption"])


def setup(app):
    app.add_config_value("language_switch_twin", "zh/", "html", str)
    app.add_config_value("language_switch_label", "中文", "html", str)
    app.add_config_value("language_switch_lang", "zh-CN", "html", str)
    app.connect("config-inited", _add_to_header)
    app.add_css_file("editions.css")
    app.connect("html-page-context", _twin_link)
    app.connect("doctree-read", _not_messages)
    app.add_transform(TranslateTocCaptions)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
