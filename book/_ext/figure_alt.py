"""The text alternative of each figure a notebook draws, in the edition's language.

A chapter shows a figure with ``dynlib.notebook.show_figure(fig, alt=..., alt_zh=...)``, which
stores both texts in the output's metadata: ``{"image/png": {"alt": English, "alt_zh_CN":
Chinese}}``. MyST-NB reads only ``width`` and ``height`` from there, so without this extension
an image would get no alt and the HTML writer would fall back to the image file's path.

When a notebook page has been read, each image of its cell outputs is matched to its output by
the image's file name, which MyST-NB makes from the SHA-256 of the PNG's bytes, and gets
``alt_<language>`` (``alt_zh_CN`` in the Chinese edition) or, in the English one, ``alt``.
Nothing is done for the gettext builder: the texts live beside the code that draws the figure,
in both languages, not in the message catalogues.
"""

import base64
import hashlib
import json
from pathlib import Path

from docutils import nodes


def _alt_texts(notebook):
    """``{sha256 of a PNG: its output's "image/png" metadata}`` for every output carrying an alt."""
    texts = {}
    for cell in notebook.get("cells", []):
        for output in cell.get("outputs", []):
            png, meta = output.get("data", {}).get("image/png"), output.get("metadata", {}).get("image/png", {})
            if png and meta.get("alt"):
                source = "".join(png) if isinstance(png, list) else png
                texts[hashlib.sha256(base64.b64decode(source)).hexdigest()] = meta
    return texts


def set_alt_texts(app, doctree):
    if app.builder.name == "gettext":
        return
    source = Path(app.env.doc2path(app.env.docname))
    if source.suffix != ".ipynb":
        return
    texts = _alt_texts(json.loads(source.read_text(encoding="utf-8")))
    key = "alt" if app.config.language in (None, "en") else f"alt_{app.config.language}"
    for image in doctree.findall(nodes.image):
        meta = texts.get(Path(image["uri"]).stem)
        if meta and meta.get(key):
            image["alt"] = meta[key]


def setup(app):
    app.connect("doctree-read", set_alt_texts)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
