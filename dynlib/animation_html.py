"""An animation as self-contained HTML: an animated GIF that plays anywhere, and Matplotlib's player where scripts run.

It plays with no kernel and no network, and is byte-for-byte the same on every run so that
nbval can compare it. It plays in two ways, because JupyterLab sanitizes the HTML of an
untrusted notebook (every freshly cloned or downloaded one): scripts, inline event handlers and
``<script>`` contents are dropped, ``<img>`` with a ``data:`` source is kept. So the HTML is an
animated GIF, followed by a script that, where scripts run (the HTML book, a trusted notebook),
replaces it with Matplotlib's player (play, pause, step, speed, a frame slider), whose markup
waits in an inert ``<script type="text/html">``. Frames are 32-colour images.

Where the player's script runs it takes the language of the page (the nearest ``lang``
attribute: ``zh-CN`` in the Chinese edition) for the image's ``alt`` and for its controls'
labels. Where no script runs, the GIF's ``alt`` is the English one and the Chinese one waits in
its ``data-alt-zh`` attribute. :mod:`dynlib.animate` makes the animations.
"""

import base64
import hashlib
import html as markup
import io
import json
import re
import tempfile
from pathlib import Path

from matplotlib.animation import HTMLWriter
from PIL import Image


class AnimationHTML:
    """Self-contained HTML of an animation; Jupyter and the HTML book display it.

    Attributes
    ----------
    html : str
        The markup: an animated GIF and the player that replaces it where scripts run.
    frames : int
        Number of frames.
    """

    def __init__(self, html, frames):
        self.html = html
        self.frames = frames

    def _repr_html_(self):
        return self.html

    def __repr__(self):
        return f"<AnimationHTML: {self.frames} frames>"


# The player's buttons use Font Awesome icons loaded from a CDN; a page with no network
# would show blank buttons, so each icon is replaced by a plain Unicode symbol, hidden from
# screen readers (each button's aria-label names it).
_ICONS = {
    "fa fa-minus": "&minus;",
    "fa fa-fast-backward": "|&#x25C0;",
    "fa fa-step-backward": "&#x25C1;",
    "fa fa-play fa-flip-horizontal": "&#x25C0;",
    "fa fa-pause": "| |",
    "fa fa-play": "&#x25B6;",
    "fa fa-step-forward": "&#x25B7;",
    "fa fa-fast-forward": "&#x25B6;|",
    "fa fa-plus": "+",
}


def _palette_png(match):
    """Re-encode one embedded RGBA frame as a 32-colour palette PNG (about 4 times smaller)."""
    frame = Image.open(io.BytesIO(base64.b64decode(match.group(1).replace("\\\n", ""))))
    buffer = io.BytesIO()
    frame.convert("RGB").quantize(colors=32, method=Image.Quantize.MEDIANCUT).save(buffer, "png", optimize=True)
    return "data:image/png;base64," + base64.b64encode(buffer.getvalue()).decode("ascii") + '"'


def _finish_html(html):
    """Shrink the frames, drop the CDN stylesheet, inline the icons, fix the element id.

    Matplotlib names the player's elements with a fresh uuid4 on every call; a hash of
    the rest of the markup is as unique for different animations and stable across runs.
    """
    html = re.sub(r'data:image/png;base64,([A-Za-z0-9+/=\\\n]*)"', _palette_png, html)
    html = re.sub(r'<link rel="stylesheet"\s+href="https?://[^"]*">', "", html)
    for css, symbol in _ICONS.items():
        html = html.replace(f'<i class="{css}"></i>', f'<span aria-hidden="true">{symbol}</span>')
    # The frame slider has no label of its own; Matplotlib's radio group is a plain form.
    html = html.replace('class="anim-slider"', 'class="anim-slider" aria-label="Frame"')
    html = html.replace('class="anim-state"', 'class="anim-state" role="radiogroup"')
    uuids = set(re.findall(r"_anim_img([0-9a-f]{32})", html))
    if len(uuids) != 1:
        raise RuntimeError("unexpected HTMLWriter output: cannot find the player's element id")
    (uuid,) = uuids
    digest = hashlib.sha256(html.replace(uuid, "").encode()).hexdigest()[:16]
    return html.replace(uuid, "dynlib" + digest)


# The player's labels in the Chinese edition (Matplotlib writes them in English).
_CHINESE_LABELS = {
    "Decrease speed": "减慢",
    "First frame": "第一帧",
    "Previous frame": "上一帧",
    "Play backwards": "倒放",
    "Pause": "暂停",
    "Play": "播放",
    "Next frame": "下一帧",
    "Last frame": "最后一帧",
    "Increase speed": "加快",
    "Repetition mode": "重复方式",
    "Frame": "帧",
    "Once": "播放一次",
    "Loop": "循环",
    "Reflect": "往返",
}

# Where scripts run, swap the GIF for the player: its markup is parsed, then its scripts are
# re-created, since scripts inserted as markup never run. The player's image takes the text
# alternative, and its controls their labels, in the language of the page.
_UPGRADE = r"""<script>
(function (box) {
  var markup = box.querySelector('script[type="text/html"]').textContent.replace(/<\\\/script>/g, "<\/script>");
  var language = (box.closest("[lang]") || document.documentElement).lang || "en";
  var chinese = language.toLowerCase().indexOf("zh") === 0;
  var labels = chinese ? CHINESE_LABELS : {};
  var player = document.createElement("div");
  player.innerHTML = markup;
  var image = player.querySelector('img[id^="_anim_img"]');
  image.alt = chinese ? box.dataset.altZh : box.dataset.altEn;
  image.lang = chinese ? "zh-CN" : "en";
  player.querySelectorAll("[aria-label]").forEach(function (control) {
    var label = labels[control.getAttribute("aria-label")];
    if (label) control.setAttribute("aria-label", label);
    if (label && control.title) control.title = label;
  });
  player.querySelectorAll("label").forEach(function (text) {
    if (labels[text.textContent]) text.textContent = labels[text.textContent];
  });
  box.replaceChildren(player);
  player.querySelectorAll("script").forEach(function (inert) {
    var script = document.createElement("script");
    script.textContent = inert.textContent;
    inert.replaceWith(script);
  });
})(document.currentScript.parentElement);
</script>""".replace("CHINESE_LABELS", json.dumps(_CHINESE_LABELS, ensure_ascii=False))


def _gif_or_player(player, interval_ms, alt):
    """The player's markup behind an animated GIF of the same frames (see the module docstring);
    ``alt`` holds the text alternative in English and Chinese (keys ``"en"`` and ``"zh"``)."""
    frames = [
        Image.open(io.BytesIO(base64.b64decode(data)))
        for data in re.findall(r'data:image/png;base64,([A-Za-z0-9+/=]*)"', player)
    ]
    buffer = io.BytesIO()
    frames[0].save(buffer, "gif", save_all=True, append_images=frames[1:], duration=round(interval_ms), loop=0)
    gif = base64.b64encode(buffer.getvalue()).decode("ascii")
    key = re.search(r'id="_anim_img(\w+)"', player).group(1)
    inert = player.replace("</script>", "<\\/script>")
    english, chinese = markup.escape(alt["en"]), markup.escape(alt["zh"])
    return (
        f'<div class="dynlib-animation" id="dynlib-animation-{key}" data-alt-en="{english}" data-alt-zh="{chinese}">\n'
        f'<img src="data:image/gif;base64,{gif}" alt="{english}" lang="en">\n'
        f'<script type="text/html">{inert}</script>\n{_UPGRADE}\n</div>\n'
    )


class _OneDrawWriter(HTMLWriter):
    """Matplotlib's ``HTMLWriter``, with each frame drawn once.

    ``Animation.save`` draws every frame on the canvas (``draw_idle``, which on an image canvas
    draws at once) and then again to grab it (``savefig``, which draws from scratch); the first
    picture is never read. While saving, the canvas's ``draw_idle`` does nothing.
    """

    def setup(self, fig, outfile, dpi=None, frame_dir=None):
        super().setup(fig, outfile, dpi, frame_dir)
        self._canvas = fig.canvas
        self._canvas.draw_idle = lambda *args, **kwargs: None

    def finish(self):
        del self._canvas.draw_idle  # the class's own again
        super().finish()


def encode_animation(animation: object, fps: float, alt: dict) -> str:
    """A Matplotlib ``FuncAnimation`` as the self-contained HTML of the module docstring.

    ``fps`` frames per second; ``alt`` the text alternative, keys ``"en"`` and ``"zh"``. The
    PNG frames carry no metadata, the player's element id is a hash of the markup: the same
    animation gives the same bytes on every run.

    >>> import matplotlib.pyplot as plt
    >>> from matplotlib.animation import FuncAnimation
    >>> fig, ax = plt.subplots(figsize=(1, 1), dpi=20)
    >>> animation = FuncAnimation(fig, lambda k: None, frames=2)
    >>> html = encode_animation(animation, 10.0, {"en": "A blank square.", "zh": "空白方块。"})
    >>> plt.close(fig)
    >>> html.startswith('<div class="dynlib-animation"'), 'alt="A blank square."' in html
    (True, True)
    """
    writer = _OneDrawWriter(fps=fps, embed_frames=True, default_mode="loop")
    with tempfile.TemporaryDirectory() as folder:
        path = Path(folder) / "animation.html"
        # No "Software" entry: the PNG frames then carry no version string or URL.
        animation.save(str(path), writer=writer, savefig_kwargs={"metadata": {"Software": None}})
        return _gif_or_player(_finish_html(path.read_text()), 1000.0 / fps, alt)
