"""Tests of dynlib.notebook's live figures: drawn at once, redrawn on every move, displayed
with a still picture for the book, and with model ids that do not churn between runs."""

import base64
import io
import subprocess
import sys

import ipywidgets
import matplotlib

matplotlib.use("Agg")

import numpy as np  # noqa: E402
import pytest  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402
from PIL import Image  # noqa: E402

from dynlib import notebook  # noqa: E402

WIDGET = "application/vnd.jupyter.widget-view+json"


def bar(height, colour="C0"):
    figure = Figure(figsize=(2, 2), dpi=50)
    axes = figure.add_subplot()
    axes.bar([0], [height], color=colour)
    axes.set_ylim(0, 10)
    return figure


def bar_height_in_pixels(png):
    """Rows of the picture holding the bar's colour C0 (#1f77b4): grows with the bar."""
    image = Image.open(io.BytesIO(bytes(png))).convert("RGB")
    width, height = image.size
    pixels = image.load()
    return sum(any(pixels[x, y] == (31, 119, 180) for x in range(width)) for y in range(height))


def test_live_figure_draws_at_once_and_redraws_on_every_move():
    calls = []

    def draw(height, colour):
        calls.append((height, colour))
        return bar(height, colour)

    controls = {
        "height": ipywidgets.FloatSlider(value=2.0, min=0, max=10),
        "colour": ipywidgets.Dropdown(options=["C0", "C1"], value="C0"),
    }
    live = notebook.live_figure(draw, controls)
    assert calls == [(2.0, "C0")]
    low = bar_height_in_pixels(live.image.value)
    controls["height"].value = 6.0
    assert calls[-1] == (6.0, "C0")
    assert bar_height_in_pixels(live.image.value) > 2 * low  # the picture follows the slider
    controls["colour"].value = "C1"
    assert calls[-1] == (6.0, "C1") and bar_height_in_pixels(live.image.value) == 0
    assert live.children == (live.children[0], live.image)
    assert list(live.children[0].children) == list(controls.values())


def test_live_figure_takes_objects_that_draw_their_own_png():
    class Picture:
        def __init__(self, value):
            self.value = value

        def _repr_png_(self):
            buffer = io.BytesIO()
            bar(self.value).savefig(buffer, format="png")
            return buffer.getvalue()

    slider = ipywidgets.IntSlider(value=3, max=10)
    live = notebook.live_figure(Picture, {"value": slider})
    assert bytes(live.image.value) == Picture(3)._repr_png_()
    slider.value = 4
    assert bytes(live.image.value) == Picture(4)._repr_png_()


ALT = {"alt": "A bar five units high.", "alt_zh": "一根高五个单位的柱。"}


def test_show_interactive_carries_the_widget_view_its_current_picture_and_its_alt(monkeypatch):
    shown = []
    monkeypatch.setattr("IPython.display.display", lambda bundle, metadata, raw: shown.append((bundle, metadata, raw)))
    live = notebook.live_figure(bar, {"height": ipywidgets.FloatSlider(value=5.0, max=10)})
    notebook.show_interactive(live, **ALT)
    ((bundle, metadata, raw),) = shown
    assert raw is True
    assert bundle[WIDGET]["model_id"] == live.model_id
    assert base64.b64decode(bundle["image/png"]) == bytes(live.image.value)
    assert metadata == {"image/png": {"alt": ALT["alt"], "alt_zh_CN": ALT["alt_zh"]}}


def test_show_interactive_refuses_what_is_not_a_live_figure():
    with pytest.raises(ValueError, match="made by dynlib.notebook.live_figure, got interactive"):
        notebook.show_interactive(ipywidgets.interactive(lambda x=1: None), **ALT)


@pytest.mark.parametrize(
    "alt, alt_zh, message",
    [
        ("", "一根柱。", "alt: expected a sentence"),
        ("../_images/3f2a.png", "一根柱。", "alt: .* a file name"),
        ("A bar.", "_build/jupyter_execute/3f2a.png", "alt_zh: .* a file name"),
        ("A bar, 一根柱.", "一根柱。", "alt: expected English"),
        ("A bar.", "A bar five units high.", "alt_zh: expected Chinese"),
        ("A bar.", "柱: a bar five units high", "alt_zh: expected Chinese"),
        ("A bar.", None, "alt_zh: expected a sentence"),
    ],
)
def test_alt_texts_that_say_nothing_or_are_in_the_wrong_language_are_refused(alt, alt_zh, message):
    with pytest.raises(ValueError, match=message):
        notebook.alt_metadata(alt, alt_zh)
    with pytest.raises(ValueError, match=message):
        notebook.show_figure(bar(5.0), alt=alt, alt_zh=alt_zh)


def test_show_figure_in_a_kernel_shows_the_picture_once_with_both_alt_texts():
    """In a real kernel with the inline backend, as in a chapter: one PNG output, the figure's own
    picture, carrying both texts, and no second copy from pyplot at the end of the cell."""
    import nbformat
    from nbclient import NotebookClient

    source = (
        "import matplotlib.pyplot as plt\n"
        "import dynlib.notebook\n"
        "dynlib.notebook.setup()\n"
        "fig, ax = plt.subplots(figsize=(2, 1))\n"
        "ax.set_title('角度 · angle')\n"
        f"dynlib.notebook.show_figure(fig, alt={ALT['alt']!r}, alt_zh={ALT['alt_zh']!r})"
    )
    book = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(source)])
    NotebookClient(book, timeout=120, kernel_name="python3").execute()
    outputs = book.cells[0].outputs
    pictures = [o for o in outputs if "image/png" in o.get("data", {})]
    assert len(pictures) == 1, [o.get("output_type") for o in outputs]
    assert pictures[0].metadata["image/png"] == {"alt": ALT["alt"], "alt_zh_CN": ALT["alt_zh"]}
    image = Image.open(io.BytesIO(base64.b64decode(pictures[0].data["image/png"])))
    assert 150 < image.size[0] < 260 and 100 < image.size[1] < 200  # 2 x 1 in at 100 dpi, with the ticks and title
    assert not [o for o in outputs if o.output_type == "stream" and o.name == "stderr"]  # no missing glyph


@pytest.mark.parametrize(
    "draw, controls, message",
    [
        ("not callable", {"x": ipywidgets.FloatSlider()}, "draw: expected a function"),
        (bar, {}, "controls: expected a non-empty dict"),
        (bar, [ipywidgets.FloatSlider()], "controls: expected a non-empty dict"),
        (bar, {"height": 3.0}, r"controls\['height'\]: expected an ipywidgets control"),
        (
            lambda height: "a picture",
            {"height": ipywidgets.FloatSlider()},
            "draw: expected it to return a Matplotlib figure",
        ),
    ],
)
def test_bad_arguments_raise_value_error(draw, controls, message):
    with pytest.raises(ValueError, match=message):
        notebook.live_figure(draw, controls)


def test_model_ids_are_the_same_in_every_fresh_kernel_and_never_repeat_within_one():
    script = (
        "import ipywidgets; from matplotlib.figure import Figure; from dynlib import notebook\n"
        "draw = lambda x: Figure(figsize=(1, 1))\n"
        "print(*[notebook.live_figure(draw, {'x': ipywidgets.FloatSlider()}).model_id for _ in range(3)])"
    )
    runs = [
        subprocess.run([sys.executable, "-c", script], capture_output=True, text=True, check=True).stdout.split()
        for _ in range(2)
    ]
    assert runs[0] == runs[1]
    assert len(set(runs[0])) == 3


def test_live_figure_keeps_what_draw_returned_last():
    slider = ipywidgets.FloatSlider(value=2.0, max=10)
    live = notebook.live_figure(bar, {"height": slider})
    slider.value = 7.0
    assert live.drawn.axes[0].patches[0].get_height() == 7.0


def dot_picture():
    figure = Figure(figsize=(2, 2), dpi=50)
    axes = figure.add_subplot(xlim=(0, 1), ylim=(0, 1))
    (dot,) = axes.plot([0.2], [0.2], "o", markersize=12)
    label = figure.text(0.05, 0.9, "")
    return figure, dot, label


def test_blitted_figure_after_moves_is_a_full_drawing_of_the_last_state():
    figure, dot, label = dot_picture()
    picture = notebook.BlittedFigure(figure, [dot, label])
    for x, text in [(0.2, "first"), (0.7, "second"), (0.4, "third")]:
        dot.set_data([x], [x])
        label.set_text(text)
        shown = picture._repr_png_()
    figure.canvas.draw()
    full = np.asarray(figure.canvas.buffer_rgba())[:, :, :3]
    assert np.array_equal(np.asarray(Image.open(io.BytesIO(shown)).convert("RGB")), full)
    assert picture._repr_png_() == shown  # same state, same bytes


def test_blitted_figure_does_not_redraw_what_is_not_moving():
    figure, dot, label = dot_picture()
    picture = notebook.BlittedFigure(figure, [dot])
    label.set_text("a title set before the first render")
    first = picture._repr_png_()
    label.set_text("changed later: not redrawn, by design")
    assert picture._repr_png_() == first


@pytest.mark.parametrize(
    "make, message",
    [
        (lambda figure, dot: notebook.BlittedFigure("figure", [dot]), "figure: expected a Matplotlib Figure"),
        (lambda figure, dot: notebook.BlittedFigure(Figure(facecolor="none"), []), "its background must be opaque"),
        (lambda figure, dot: notebook.BlittedFigure(Figure(), [dot]), "moving: expected artists of this figure"),
    ],
)
def test_blitted_figure_bad_arguments_raise_value_error(make, message):
    figure, dot, _ = dot_picture()
    with pytest.raises(ValueError, match=message):
        make(figure, dot)
