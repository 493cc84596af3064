"""Numbers glued into the prose, in the Chinese edition too.

A chapter states a number in a sentence through MyST-NB's role ``{glue:text}`key:format```;
the value is stored by ``dynlib.notebook.glue`` in a cell's output of the same notebook. The
role looks the key up in the notebook being parsed. Sphinx, however, parses each translated
message again on its own (``sphinx.transforms.i18n``), as Markdown with no notebook behind it,
so there MyST-NB finds no glued values ("No key ... found in glue data") and the Chinese
sentence would lose its number.

In such a translated message this role leaves MyST-NB's own pending glue reference to the same
page instead, which MyST-NB's post-transform (``ReplacePendingGlueReferences``) fills from the
values the page's notebook stored when it was read (``<page>.glue.json`` in MyST-NB's output
folder), formatted as in English. In the page's own notebook the role is MyST-NB's, unchanged.
"""

from myst_nb.ext.glue.roles import PasteTextRole
from myst_nb.ext.glue.utils import PendingGlueReference


class TranslatedPasteText(PasteTextRole):
    """MyST-NB's ``glue:text`` role, which in a translated message defers to a pending reference."""

    def run(self):
        key, _, format_spec = self.text.rpartition(":")
        if not key:
            key, format_spec = format_spec, "s"
        if "nb_renderer" in self.document or "::" in key:
            return super().run()
        reference = PendingGlueReference(
            refdoc=self.document.settings.env.docname, key=key, inline=True, gtype="text", fmt_spec=format_spec
        )
        reference.source, reference.line = self.source, self.line
        return [reference], []


def setup(app):
    app.setup_extension("myst_nb")
    app.add_role_to_domain("glue", "text", TranslatedPasteText(), override=True)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
