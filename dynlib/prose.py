"""Numbers for the prose of a notebook: a sentence's number from the same run, in both editions.

A chapter's sentences live in markdown cells, where they are translated (the Chinese edition
is built from catalogues of them); a number such a sentence states is computed by a code cell
and stored there by :func:`glue`, and the sentence writes it with MyST-NB's role, formatted by
a Python format spec: ``{glue:text}`share:.0%``` gives "21%", ``{glue:text}`torque:.3f```
"-1.024". The HTML book reads the values from the notebook's stored outputs (the Chinese
edition through ``book/_ext/glue_translated.py``); in Jupyter the role shows as written.

:func:`glue` writes what ``myst_nb.glue(name, value, display=False)`` writes, so that a
student's Python needs no MyST-NB (it is a tool of the book's build, not of the notebooks).
"""

import numbers

import numpy as np

# MyST-NB's names (myst_nb.ext.glue): a hidden glued value's MIME types carry this prefix, and
# the output's "scrapbook" metadata names it.
GLUE_PREFIX = "application/papermill.record/"


def glue_output(name: str, value: numbers.Real) -> dict:
    """The notebook output :func:`glue` displays: ``{"data": ..., "metadata": ...}``.

    One MIME type, ``text/plain`` behind MyST-NB's prefix, holds the number's Python literal:
    an integer as it is, a float to 10 significant digits, so that the last bits of a sum,
    which may differ between machines, do not change the stored output that nbval compares.
    The ``scrapbook`` metadata names it.

    >>> glue_output("share", np.float64(0.2131147540983607))["data"]
    {'application/papermill.record/text/plain': '0.2131147541'}
    >>> glue_output("count", 305)["metadata"]
    {'scrapbook': {'name': 'count', 'mime_prefix': 'application/papermill.record/'}}
    """
    if not isinstance(name, str) or not name.isidentifier():
        raise ValueError(f"name: expected a Python identifier (the key the prose names), got {name!r}")
    if isinstance(value, bool | np.bool_) or not isinstance(value, numbers.Real):
        raise ValueError(f"value: expected a real number (int or float), got {value!r}")
    if isinstance(value, numbers.Integral):
        text = repr(int(value))
    else:
        value = float(value)
        if not np.isfinite(value):
            raise ValueError(f"value: expected a finite number, got {value!r}")
        text = repr(float(f"{value:.10g}"))
    return {
        "data": {GLUE_PREFIX + "text/plain": text},
        "metadata": {"scrapbook": {"name": name, "mime_prefix": GLUE_PREFIX}},
    }


def glue(name: str, value: numbers.Real) -> None:
    """Store the number ``value`` under ``name`` in the running cell's outputs; nothing is shown.

    A markdown cell of the same notebook then writes it with ``{glue:text}`name:format```.
    Bad input raises ``ValueError`` (see :func:`glue_output`).

    >>> glue("share", 0.213)  # outside IPython there is no notebook to store it in
    """
    from IPython.core.interactiveshell import InteractiveShell
    from IPython.display import display

    output = glue_output(name, value)
    if InteractiveShell.initialized():
        display(output["data"], raw=True, metadata=output["metadata"])
