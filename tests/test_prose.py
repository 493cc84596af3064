"""dynlib.prose.glue stores numbers that MyST-NB writes into the prose, as myst_nb.glue would.

The notebook runs in a real kernel (nbclient), as tools/run_notebooks.py runs the chapters; the
outputs are read back by MyST-NB's own reader and formatter, the path the book's build takes.
"""

import math

import nbformat
import numpy as np
import pytest
from myst_nb.core.variables import format_plain_text
from myst_nb.ext.glue import extract_glue_data
from nbclient import NotebookClient

from dynlib.prose import glue_output

CELL = """\
import numpy as np
from dynlib.prose import glue
glue("share", np.float64(0.2131147540983607))
glue("torque", -9.81 * 17.4 * 0.006)
glue("count", 305)
glue("big", np.int64(66271))
"""


class Logger:
    def warning(self, message, **kwargs):
        raise AssertionError(message)


@pytest.fixture(scope="module")
def glued():
    """{key: text/plain} of the glued values, as MyST-NB extracts them from a run notebook."""
    notebook = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(CELL)])
    NotebookClient(notebook, timeout=120, kernel_name="python3").execute()
    shown = [o for o in notebook.cells[0].outputs if o.output_type != "display_data"]
    assert shown == [], shown  # nothing else is printed
    data = extract_glue_data(notebook, [0], Logger())
    assert notebook.cells[0].outputs == [], "a glued value must not show in the page"
    return {key: output["data"]["text/plain"] for key, output in data.items()}


def test_glued_numbers_read_back_formatted_as_the_prose_asks(glued):
    assert format_plain_text(glued["share"], ".0%") == "21%"
    assert format_plain_text(glued["torque"], ".3f") == "-1.024"
    assert format_plain_text(glued["count"], "") == "305"
    assert format_plain_text(glued["big"], ",d") == "66,271"


def test_a_float_is_kept_to_ten_significant_digits(glued):
    assert glued["share"] == "0.2131147541"
    assert math.isclose(float(glued["torque"]), -1.024164, rel_tol=1e-10)


def test_the_output_is_what_myst_nb_glue_writes(monkeypatch):
    import myst_nb.ext.glue

    published = []
    monkeypatch.setattr(myst_nb.ext.glue, "ipy_display", lambda data, raw, metadata: published.append((data, metadata)))
    myst_nb.ext.glue.glue("share", 0.25, display=False)
    ours = glue_output("share", 0.25)
    assert published == [(ours["data"], ours["metadata"])]


@pytest.mark.parametrize(
    ("name", "value", "message"),
    [
        ("share", True, "value: expected a real number"),
        ("share", np.bool_(False), "value: expected a real number"),
        ("share", "21%", "value: expected a real number"),
        ("share", 1 + 2j, "value: expected a real number"),
        ("share", float("nan"), "value: expected a finite number"),
        ("share of waist", 0.2, "name: expected a Python identifier"),
    ],
)
def test_bad_input_names_the_argument(name, value, message):
    with pytest.raises(ValueError, match=message):
        glue_output(name, value)
