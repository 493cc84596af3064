"""The two editions of the book, English and Chinese, built from the same pages.

The English edition is built into ``_build/html`` and the Chinese one (tools/zh_edition.py)
into ``_build/html/zh`` with the same page paths. This extension:

- links every page to the same page of the other edition, in the article header before the
  download and search buttons, labelled in the twin's own language. The twin is found by
  walking up to this edition's root and down into the other's: ``language_switch_twin`` is
  the step between the two roots ("zh/" in the English edition, "../" in the Chinese one).
  A click lands on the section in view (``static/language-switch.js``): a section has the
  same id in both editions, made from its English title before the title is translated;
- puts the furniture of each page in the edition's language: the theme's and Sphinx's words
  (tooltips, footer) and the book's own settings (the search box's ``search_bar_text``,
  ``extra_footer``, ``author``) are translated by ``locale/zh_CN/LC_MESSAGES/sphinx.po``,
  which Sphinx reads before its own catalogue, and which this extension puts before
  sphinx-book-theme's too (its zh_CN catalogue has the Taiwanese 列印 for "print");
- keeps displayed math and cell outputs out of the message catalogues: Sphinx would offer
  each ``$$`` block, each typeset result and each table a cell prints for translation, yet
  they read the same in both languages and change whenever a notebook is re-run. (Math inside
  a sentence stays in its message; tests/test_translations.py checks that a translation keeps
  it unchanged.)
- translates the part captions of ``_toc.yml`` (Front matter, 3.1 ..., Exercises, ...):
  sphinx-external-toc inserts them into the root page after Sphinx has translated it, so
  they are extracted as messages of that page but would otherwise stay English;
- warns (an error in the strict build) wherever a page would show a message in English that
  its catalogue translates: Sphinx parses each translation again on its own and, if it does
  not read as a paragraph (a heading translated as "1. ..." reads as a list), keeps the
  English without a word;
- loads ``edition_notebooks``: the notebooks each edition offers.
"""

import gettext
from pathlib import Path

from docutils import nodes
from edition_notebooks import read_catalogue
from sphinx import addnodes, locale
from sphinx.locale import init as init_locale
from sphinx.transforms import SphinxTransform
from sphinx.util import logging
from sphinx.util.i18n import docname_to_domain
from sphinx.util.nodes import extract_messages

logger = logging.getLogger(__name__)

TEMPLATES = Path(__file__).parent / "templates"
STATIC = Path(__file__).parent / "static"


def _add_to_header(app, config):
    # First: its templates stand in for two of the theme's (the tooltips of the sidebar buttons).
    config.templates_path.insert(0, str(TEMPLATES))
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


class _Preferred(gettext.NullTranslations):
    """A translator that answers from ``messages`` first, then from ``fallback``."""

    def __init__(self, messages, fallback):
        super().__init__()
        self.messages = messages
        self.add_fallback(fallback)

    def gettext(self, message):
        return self.messages.get(message) or super().gettext(message)


def _theme_words_first(app):
    furniture = Path(app.srcdir) / app.config.locale_dirs[0] / (app.config.language or "") / "LC_MESSAGES"
    messages = read_catalogue(furniture / "sphinx.po")
    key = ("general", "booktheme")
    if messages and key in locale.translators:
        locale.translators[key] = _Preferred(messages, locale.translators[key])


def _furniture(app, pagename, templatename, context, doctree):
    for name in ("theme_search_bar_text", "theme_extra_footer", "author"):
        if context.get(name):
            context[name] = app.translator.gettext(context[name])


def _is_cell_output(node):
    return isinstance(node, nodes.container) and "cell_output" in node["classes"]


def _not_messages(app, doctree):
    for block in doctree.findall(nodes.math_block):
        block["translatable"] = False
    for output in doctree.findall(_is_cell_output):
        for element in output.findall(nodes.TextElement):
            element["translatable"] = False


def _page_catalogue(transform):
    """The page's message catalogue (a gettext translator), or None in the English edition."""
    domain = docname_to_domain(transform.env.docname, transform.config.gettext_compact)
    dirs = [str(Path(transform.env.srcdir) / directory) for directory in transform.config.locale_dirs]
    catalogue, found = init_locale(dirs, transform.config.language, domain)
    return catalogue if found else None


class WarnUntranslated(SphinxTransform):
    default_priority = 21  # just after Sphinx's Locale transform (20)

    def apply(self):
        catalogue = _page_catalogue(self)
        if catalogue is None:
            return
        for node, message in extract_messages(self.document):
            translation = catalogue.gettext(message)
            if not node.get("translated") and translation.strip() and translation != message:
                logger.warning(
                    "the translation %r was not used, the page shows the English %r: Sphinx did not read it "
                    "as a paragraph (escape a leading '1.' as '1\\.')",
                    translation[:60],
                    message[:60],
                    location=node,
                    type="i18n",
                    subtype="dropped",
                )


class TranslateTocCaptions(SphinxTransform):
    default_priority = 101  # just after sphinx-external-toc's InsertToctrees (100)

    def apply(self):
        catalogue = _page_catalogue(self)
        if catalogue is None:
            return
        for toctree in self.document.findall(addnodes.toctree):
            if toctree.get("caption"):
                toctree["caption"] = catalogue.gettext(toctree["caption"])


def setup(app):
    app.add_config_value("language_switch_twin", "zh/", "html", str)
    app.add_config_value("language_switch_label", "中文", "html", str)
    app.add_config_value("language_switch_lang", "zh-CN", "html", str)
    app.connect("config-inited", _add_to_header)
    app.connect("builder-inited", _theme_words_first)
    app.add_css_file("editions.css")
    app.add_js_file("language-switch.js", loading_method="defer")
    app.connect("html-page-context", _twin_link)
    app.connect("html-page-context", _furniture, priority=900)  # after the theme has filled them in
    app.connect("doctree-read", _not_messages)
    app.add_transform(WarnUntranslated)
    app.add_transform(TranslateTocCaptions)
    app.setup_extension("edition_notebooks")
    return {"parallel_read_safe": True, "parallel_write_safe": True}
