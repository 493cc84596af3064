"""Set-up shared by every chapter and exercise notebook.

Stored notebook outputs are compared with a fresh run by nbval, so everything that
could make two runs print differently is fixed here, once: SymPy prints LaTeX in a
stable order, NumPy prints a fixed number of digits, Matplotlib draws PNGs at a fixed
size and resolution with no timestamp. It also gives Matplotlib a Chinese font (shipped with
dynlib, see :data:`CJK_FONT`), so that the figures' Chinese labels show on any machine.

A still figure is shown with :func:`show_figure`, which stores beside its picture a text
alternative in English and in Chinese (what a screen reader says instead of the picture): the
English book shows the first, the Chinese edition the second (book/_ext/figure_alt.py).

Interactive figures have one pattern, :func:`live_figure` shown by :func:`show_interactive`:
the figure is an image the controls redraw through an observer, so it shows as soon as the
cell runs in Jupyter and after every move, and the HTML book shows its still default state.
A figure that must follow a slider quickly is built once and updated in place, and drawn
through :class:`BlittedFigure`, which redraws only what moves.
"""

import base64
import io
import itertools
import re
import uuid
from pathlib import Path

import ipywidgets
import matplotlib
import numpy as np
import sympy as sp

#: dynlib's Chinese font: Noto Sans CJK SC cut down to GB 2312 (SIL Open Font License 1.1,
#: ``fonts/OFL.txt`` beside it; made by tools/cjk_font.py). It travels in the wheel, so a
#: student's own environment has it without any system font.
CJK_FONT = Path(__file__).resolve().parent / "fonts" / "NotoSansCJKsc-dynlib.otf"
CJK_FAMILY = "Noto Sans CJK SC dynlib"


def use_cjk_font():
    """Let Matplotlib draw Chinese: add :data:`CJK_FONT`, and its family after those of ``font.family``.

    Matplotlib looks a character up in each family of ``font.family`` in turn, so Latin text
    keeps its font (DejaVu Sans by default) and a Chinese character comes from this one.
    Mathtext has no such fallback: keep Chinese on a line of a label without ``$...$`` (a line
    of its own is fine: Matplotlib typesets each line of a text separately). Calling it again
    changes nothing; :mod:`dynlib.draw` and :mod:`dynlib.plots` call it when imported.

    >>> use_cjk_font()
    >>> matplotlib.rcParams["font.family"]
    ['sans-serif', 'Noto Sans CJK SC dynlib']
    """
    from matplotlib import font_manager

    if CJK_FAMILY not in {entry.name for entry in font_manager.fontManager.ttflist}:
        font_manager.fontManager.addfont(str(CJK_FONT))
    families = matplotlib.rcParams["font.family"]
    families = [families] if isinstance(families, str) else list(families)
    if CJK_FAMILY not in families:
        matplotlib.rcParams["font.family"] = [*families, CJK_FAMILY]


def setup():
    """Configure SymPy, NumPy and Matplotlib for stable, readable notebook output.

    Call it once, in a notebook's import cell. Matplotlib gets dynlib's Chinese font
    (:func:`use_cjk_font`).

    >>> setup()
    >>> np.get_printoptions()["precision"]
    6
    """
    sp.init_printing(use_latex="mathjax")
    np.set_printoptions(precision=6, suppress=True, linewidth=100)
    use_cjk_font()
    matplotlib.rcParams.update(
        {
            "figure.figsize": (6.4, 4.0),
            "figure.dpi": 100,
            "savefig.dpi": 100,
            "font.size": 10,
            "axes.grid": True,
            "grid.alpha": 0.3,
            "svg.hashsalt": "dynlib",
            "animation.embed_limit": 40.0,
        }
    )
    try:
        from IPython import get_ipython
    except ImportError:
        return
    shell = get_ipython()
    if shell is not None:
        shell.run_line_magic("config", "InlineBackend.figure_formats = ['png']")
        shell.run_line_magic(
            "config", "InlineBackend.print_figure_kwargs = {'bbox_inches': 'tight', 'metadata': {'Software': None}}"
        )


def show(name, expr):
    """Display ``name = expr`` as one typeset equation.

    ``name`` is LaTeX (a raw string, e.g. ``r"\\frac{\\partial L}{\\partial \\dot\\theta}"``);
    ``expr`` is any SymPy object. Time derivatives of functions of ``t`` are printed with
    dots, as in the chapter (SymPy's mechanics printer).

    >>> import sympy as sp
    >>> show("I", sp.Rational(1, 2) * sp.Symbol("M") * sp.Symbol("R") ** 2)
    <IPython.core.display.Math object>
    """
    from IPython.display import Math, display
    from sympy.physics.vector import vlatex

    display(Math(f"{name} = {vlatex(expr)}"))


_CJK = re.compile(r"[\u3400-\u9fff]")
# Three English words in a row: an English sentence, not a symbol or a name (DH, PUMA 560) in Chinese text.
_ENGLISH_WORDS = re.compile(r"[A-Za-z]{2,}(?:[ ,;:'-]+[A-Za-z]{2,}){2,}")
_FILE_NAME = re.compile(r"^\S*(\.(png|jpe?g|gif|svg)|/\S*)$", re.IGNORECASE)


def alt_metadata(alt: str, alt_zh: str) -> dict:
    """The output metadata that carries a picture's text alternative in both languages.

    ``alt`` is English, ``alt_zh`` Chinese; each says what the picture shows, in a sentence or
    two, for a reader who cannot see it. They are stored as ``{"image/png": {"alt": ...,
    "alt_zh_CN": ...}}``: ``alt`` is where nbconvert and others look for a PNG's alt text;
    the book's extension book/_ext/figure_alt.py puts ``alt`` on the English page and
    ``alt_zh_CN`` (``alt_`` and Sphinx's language) on the Chinese one.

    Raises ``ValueError`` naming the argument for a text that is empty, a file name, English
    with Chinese in it, or Chinese that is not Chinese.

    >>> alt_metadata("A disc and its radius R.", "圆盘及其半径 R。")
    {'image/png': {'alt': 'A disc and its radius R.', 'alt_zh_CN': '圆盘及其半径 R。'}}
    >>> alt_metadata("disc.png", "圆盘")
    Traceback (most recent call last):
    ValueError: alt: expected a sentence saying what the picture shows, got a file name 'disc.png'
    """
    alt, alt_zh = check_alt_texts(alt, alt_zh)
    return {"image/png": {"alt": alt, "alt_zh_CN": alt_zh}}


def check_alt_texts(alt: str, alt_zh: str, names: tuple[str, str] = ("alt", "alt_zh")) -> tuple[str, str]:
    """A picture's text alternative in English and Chinese, stripped; ``ValueError`` naming the
    argument (``names``) for a text that is empty, a file name, English with Chinese in it, or
    Chinese that is not Chinese. The one check of every figure's and animation's alt text.

    >>> check_alt_texts(" A disc. ", "圆盘。")
    ('A disc.', '圆盘。')
    """
    for name, text in zip(names, (alt, alt_zh)):
        if not isinstance(text, str) or not text.strip():
            raise ValueError(f"{name}: expected a sentence saying what the picture shows, got {text!r}")
        if _FILE_NAME.match(text.strip()):
            raise ValueError(f"{name}: expected a sentence saying what the picture shows, got a file name {text!r}")
    if _CJK.search(alt):
        raise ValueError(f"{names[0]}: expected English (the Chinese text goes in {names[1]}), got {alt!r}")
    if not _CJK.search(alt_zh) or _ENGLISH_WORDS.search(alt_zh):
        raise ValueError(f"{names[1]}: expected Chinese (symbols and names may stay Latin), got {alt_zh!r}")
    return alt.strip(), alt_zh.strip()


def show_figure(figure, *, alt: str, alt_zh: str) -> None:
    """Display a still figure as a PNG with its text alternative in English and Chinese.

    Use it instead of ``plt.show()`` or leaving the figure as a cell's last value: the picture
    is the same (the notebook's PNG, tight bounding box, no metadata), and the output carries
    :func:`alt_metadata` ``(alt, alt_zh)``, which the book shows as the image's alt text. A
    pyplot figure is closed afterwards, so that Jupyter does not show it a second time.

    Parameters
    ----------
    figure : matplotlib.figure.Figure, or an object with ``_repr_png_``
    alt, alt_zh : str
        What the figure shows, in English and in Chinese (see :func:`alt_metadata`).

    >>> from matplotlib.figure import Figure
    >>> show_figure(Figure(), alt="An empty figure.", alt_zh="Figure")
    Traceback (most recent call last):
    ValueError: alt_zh: expected Chinese (symbols and names may stay Latin), got 'Figure'
    """
    from IPython.display import display

    metadata = alt_metadata(alt, alt_zh)
    text = repr(figure)
    png = _png(figure, argument="figure")
    display({"image/png": base64.b64encode(png).decode("ascii"), "text/plain": text}, metadata=metadata, raw=True)


def live_figure(draw, controls):
    """A live figure: ``controls`` beside the picture ``draw`` makes of their values.

    The picture is an ``ipywidgets.Image`` holding a PNG. It is drawn once now and again,
    in the kernel, whenever a control's value changes (an observer, not
    ``ipywidgets.interactive``, whose output only shows what the callback displays). So
    the widget shows a figure as soon as its cell runs, and it is what
    :func:`show_interactive` displays.

    Parameters
    ----------
    draw : callable
        Called as ``draw(**values)`` with one keyword per control; returns a Matplotlib
        figure (rendered to PNG, then closed: simple, but a new figure per move is slow)
        or any object with a ``_repr_png_`` method, such as a :class:`BlittedFigure` that
        ``draw`` updates in place (quick: see :func:`dynlib.draw.box_explorer`).
    controls : dict of str to ipywidgets.ValueWidget
        The sliders (or other value widgets), by the keyword ``draw`` takes.

    Returns
    -------
    LiveFigure
        An ``ipywidgets.HBox`` of the controls and the picture, with ``controls`` (the
        dict), ``image`` (the ``ipywidgets.Image``) and ``drawn`` (what ``draw`` last
        returned, e.g. to read a figure's texts) as attributes. Its model id is the same on
        every fresh run of a notebook, so that stored outputs do not churn.

    Examples
    --------
    >>> import ipywidgets
    >>> from matplotlib.figure import Figure
    >>> def square(side):
    ...     figure = Figure(figsize=(1, 1))
    ...     figure.add_subplot().fill([0, side, side, 0], [0, 0, side, side])
    ...     return figure
    >>> live = live_figure(square, {"side": ipywidgets.FloatSlider(value=1.0)})
    >>> first = bytes(live.image.value)
    >>> first[:4]
    b'\\x89PNG'
    >>> live.controls["side"].value = 0.5
    >>> bytes(live.image.value) != first
    True
    """
    if not callable(draw):
        raise ValueError(f"draw: expected a function of the controls' values, got {draw!r}")
    if not isinstance(controls, dict) or not controls:
        raise ValueError("controls: expected a non-empty dict of keyword name to ipywidgets control")
    for name, control in controls.items():
        if not isinstance(control, ipywidgets.ValueWidget):
            raise ValueError(f"controls[{name!r}]: expected an ipywidgets control with a value, got {control!r}")
    return LiveFigure(draw, controls)


def _png(picture, argument="draw"):
    """PNG bytes of a Matplotlib figure (closed afterwards) or of an object with ``_repr_png_``."""
    import matplotlib.pyplot as plt
    from matplotlib.figure import Figure

    if isinstance(picture, Figure):
        buffer = io.BytesIO()
        picture.savefig(buffer, format="png", bbox_inches="tight", metadata={"Software": None})
        plt.close(picture)
        return buffer.getvalue()
    if hasattr(picture, "_repr_png_"):
        return picture._repr_png_()
    expected = "it to return a Matplotlib figure" if argument == "draw" else "a Matplotlib figure"
    raise ValueError(f"{argument}: expected {expected} or an object with _repr_png_, got {picture!r}")


class BlittedFigure:
    """A Matplotlib figure rendered to PNG by redrawing only its moving artists (blitting).

    The first render draws the figure without the ``moving`` artists and keeps its pixels;
    every render pastes those back and draws the moving artists over them, in the order
    given. This is what keeps a :func:`live_figure` quick: build the figure once, on each move
    only change the moving artists (``set_data``, ``set_data_3d``, ``set_text``,
    ``set_position``), and return this object from ``draw``. Whatever is not redrawn must
    stay as it was at the first render: axes limits, ticks, a 3-D axes' view. The moving
    artists must draw themselves without their axes' full draw: lines and texts, 2-D or 3-D
    (a 3-D collection such as a ``scatter`` is projected only by that full draw).

    The PNG is the whole figure at its size and dpi (no tight bounding box: lay the figure
    out to fill it), in RGB, without metadata, so the same state always gives the same bytes.

    Parameters
    ----------
    figure : matplotlib.figure.Figure
        Made without pyplot (``Figure(...)``), so that a notebook does not show it as well;
        its background must be opaque (as Matplotlib's default white is).
    moving : sequence of matplotlib.artist.Artist
        The artists that change between renders, each in one of ``figure``'s axes or in
        ``figure`` itself.

    Examples
    --------
    >>> from matplotlib.figure import Figure
    >>> figure = Figure(figsize=(2, 2))
    >>> axes = figure.add_subplot(xlim=(0, 1), ylim=(0, 1))
    >>> (dot,) = axes.plot([0.2], [0.2], "o")
    >>> picture = BlittedFigure(figure, [dot])
    >>> first = picture._repr_png_()
    >>> dot.set_data([0.8], [0.8])
    >>> first[:4], picture._repr_png_() != first
    (b'\\x89PNG', True)
    """

    def __init__(self, figure, moving):
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.colors import to_rgba
        from matplotlib.figure import Figure

        if not isinstance(figure, Figure):
            raise ValueError(f"figure: expected a Matplotlib Figure, got {figure!r}")
        if to_rgba(figure.get_facecolor())[3] < 1:
            raise ValueError("figure: its background must be opaque, since the PNG carries no transparency")
        self.moving = list(moving)
        strangers = [artist for artist in self.moving if artist.get_figure(root=True) is not figure]
        if strangers:
            raise ValueError(f"moving: expected artists of this figure, got {strangers[0]!r}")
        self.figure = figure
        self._canvas = FigureCanvasAgg(figure)
        self._background = None

    def __repr__(self):
        return f"<BlittedFigure with {len(self.moving)} moving artists>"

    def _repr_png_(self):
        from PIL import Image

        if self._background is None:
            for artist in self.moving:
                artist.set_visible(False)
            self._canvas.draw()
            self._background = self._canvas.copy_from_bbox(self.figure.bbox)
            for artist in self.moving:
                artist.set_visible(True)
        self._canvas.restore_region(self._background)
        for artist in self.moving:
            (artist.axes or self.figure).draw_artist(artist)
        pixels = np.asarray(self._canvas.buffer_rgba())[:, :, :3]
        buffer = io.BytesIO()
        # zlib's fastest level: every move encodes a new picture, and it is only ~10 % larger
        Image.fromarray(pixels).save(buffer, format="png", compress_level=1)
        return buffer.getvalue()


_model_ids = itertools.count(1)


def _next_model_id():
    """A model id that is the same for the k-th live figure of every fresh kernel."""
    return uuid.uuid5(uuid.NAMESPACE_URL, f"dynlib:live-figure:{next(_model_ids)}").hex


class LiveFigure(ipywidgets.HBox):
    """Controls and the PNG picture they drive; made by :func:`live_figure`."""

    def __init__(self, draw, controls):
        self.controls = dict(controls)
        self.image = ipywidgets.Image(format="png")
        self._draw = draw
        self.redraw()
        for control in self.controls.values():
            control.observe(self.redraw, names="value")
        super().__init__(
            [ipywidgets.VBox(list(self.controls.values())), self.image],
            layout=ipywidgets.Layout(flex_flow="row wrap", align_items="flex-start"),
            model_id=_next_model_id(),
        )

    def redraw(self, change=None):
        """Draw the controls' current values into the picture."""
        self.drawn = self._draw(**{name: c.value for name, c in self.controls.items()})
        self.image.value = _png(self.drawn)


def show_interactive(live, *, alt: str, alt_zh: str):
    """Display a :func:`live_figure`: live in Jupyter, a still picture in the HTML book.

    The output carries two representations: the widget view, which Jupyter renders and
    keeps live, and the PNG the widget shows now (its default state), which the HTML book
    shows instead, since a static page has no kernel to drive the controls; and the PNG's
    text alternative in both languages (:func:`alt_metadata`), which says what that default
    state shows.

    Parameters
    ----------
    live : LiveFigure
        Made by :func:`live_figure` (an ``ipywidgets.interactive`` is refused: built with
        its defaults it draws nothing live when its callback returns a figure).
    alt, alt_zh : str
        What the still picture shows, in English and in Chinese.
    """
    from IPython.display import display

    if not isinstance(live, LiveFigure):
        raise ValueError(f"live: expected a widget made by dynlib.notebook.live_figure, got {type(live).__name__}")
    metadata = alt_metadata(alt, alt_zh)
    bundle = dict(live._repr_mimebundle_())
    bundle["image/png"] = base64.b64encode(live.image.value).decode("ascii")
    display(bundle, metadata=metadata, raw=True)
