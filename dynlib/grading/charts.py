"""Bar charts for the grading report, as SVG text: the same bytes for the same counts.

Matplotlib draws them without pyplot (no window, no backend to choose), its text as paths
(``svg.fonttype: path``), so the SVG needs no font where it is shown; Chinese labels are drawn
with dynlib's own font (:func:`dynlib.notebook.use_cjk_font`), whatever the machine has. The SVG
carries no date and its element ids come from a fixed salt, so a report written twice from the
same results is the same file.

>>> svg = bar_chart_svg(["0", "9"], [2, 5], "points", "submissions")
>>> svg.startswith("<?xml") and "<svg" in svg
True
"""

import io
from collections.abc import Sequence

SALT = "dynlib-grade report"
SIZE = (6.4, 2.8)  # inches: as wide as a text column, short enough to see the table below it
COLOUR = "#1f5fa8"


def bar_chart_svg(
    labels: Sequence[str], counts: Sequence[int], xlabel: str, ylabel: str, language: str | None = None
) -> str:
    """An SVG bar chart: one bar per label, its height the count, the count written above it."""
    if len(labels) != len(counts):
        raise ValueError(f"counts: expected one count per label ({len(labels)}), got {len(counts)}")
    import matplotlib
    from matplotlib.figure import Figure

    with matplotlib.rc_context({"svg.fonttype": "path", "svg.hashsalt": SALT}):
        if language and language != "en":
            from ..notebook import use_cjk_font

            use_cjk_font()
        figure = Figure(figsize=SIZE, layout="constrained")
        axes = figure.add_subplot()
        positions = range(len(labels))
        drawn = axes.bar(positions, counts, color=COLOUR)
        axes.bar_label(drawn, labels=[str(c) for c in counts], padding=2)
        axes.set_xticks(list(positions), list(labels))
        axes.set_xlabel(xlabel)
        axes.set_ylabel(ylabel)
        axes.set_ylim(0, max([*counts, 1]) * 1.18)
        axes.yaxis.get_major_locator().set_params(integer=True)
        axes.spines[["top", "right"]].set_visible(False)
        buffer = io.StringIO()
        figure.savefig(buffer, format="svg", metadata={"Date": None})
    return buffer.getvalue()
