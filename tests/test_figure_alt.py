"""Every picture of the built book has a text alternative that says what it shows, in the page's language.

Run after the book is built (``make test-book`` builds both editions). A screen reader reads an
image's ``alt`` instead of the picture; the HTML writer puts the image file's path there when a
figure has none, which tells a reader nothing. So on every page of both editions each ``<img>``
of the article must have an alt that is a sentence, not a file name; and on a Chinese page it
must be Chinese, and not the English page's text.
"""

import re
from html.parser import HTMLParser
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
CJK = re.compile(r"[\u3400-\u9fff]")
# An English phrase: three words of two letters or more in a row (a symbol such as "R" or a name
# such as "PUMA 560" in Chinese text is not one).
ENGLISH_PHRASE = re.compile(r"[A-Za-z]{2,}(?:[ ,;:'-]+[A-Za-z]{2,}){2,}")


class _Images(HTMLParser):
    """The alt text (None where missing) and ``src`` of each ``<img>`` inside the page's ``<article>``.

    An animation (dynlib.animate) carries both texts on its box, ``data-alt-en`` and
    ``data-alt-zh``, and its script gives its image the one of the page's language (the
    browser check sees that done): for an image in such a box, that text is its alt.
    """

    def __init__(self, language):
        super().__init__()
        self.key = f"data-alt-{language}"
        self.depth, self.images, self.boxes = 0, [], []

    def handle_starttag(self, tag, attrs):
        attributes = dict(attrs)
        if tag == "article":
            self.depth += 1
        elif tag == "div":
            self.boxes.append(attributes.get(self.key))
        elif tag == "img" and self.depth:
            scripted = next((alt for alt in reversed(self.boxes) if alt is not None), None)
            self.images.append((scripted or attributes.get("alt"), attributes.get("src", "")[:60]))

    def handle_endtag(self, tag):
        if tag == "article":
            self.depth -= 1
        elif tag == "div" and self.boxes:
            self.boxes.pop()


def images(page, language="en"):
    parser = _Images(language)
    parser.feed(page.read_text(encoding="utf-8"))
    return parser.images


def _english_pages():
    if not HTML.is_dir():
        return []
    return sorted(p.relative_to(HTML).as_posix() for p in HTML.glob("*/**/*.html") if p.parts[len(HTML.parts)] != "zh")


PAGES = [p for p in _english_pages() if p.split("/")[0] in ("chapters", "exercises", "book")]


def test_the_built_book_is_there():
    if not PAGES:
        pytest.fail("no built book in _build/html: run `make test-book` (or `make book`) first")
    assert any(images(HTML / page) for page in PAGES), "no page has a picture: the check would check nothing"


def is_file_name(alt):
    return bool(re.fullmatch(r"\S*(\.(png|jpe?g|gif|svg)|/\S*)", alt.strip(), re.IGNORECASE))


def test_the_checks_tell_a_path_and_english_from_a_description(tmp_path):
    assert is_file_name("../_images/8f0c1e.png") and is_file_name("_build/jupyter_execute/ab.png")
    assert not is_file_name("A uniform disc seen along its axis z.")
    assert ENGLISH_PHRASE.search("The torque of joint 2") and not ENGLISH_PHRASE.search("PUMA 560 的关节 2 力矩")
    page = tmp_path / "page.html"
    page.write_text(
        '<img src="logo.png" alt="Logo"><article><img src="../_images/a.png">'
        '<div data-alt-en="A pendulum swings." data-alt-zh="单摆摆动。"><img src="data:image/gif;base64,R0" alt="x">'
        '<script type="text/html"><img id="_anim_img1"></script></div><img src="b.png" alt="B"></article>',
        encoding="utf-8",
    )
    assert images(page) == [
        (None, "../_images/a.png"),
        ("A pendulum swings.", "data:image/gif;base64,R0"),
        ("B", "b.png"),
    ]
    assert images(page, "zh")[1][0] == "单摆摆动。"


@pytest.mark.parametrize("page", PAGES)
def test_every_picture_has_an_alt_in_the_language_of_its_edition(page):
    english, chinese = images(HTML / page), images(HTML / "zh" / page, "zh")
    assert len(chinese) == len(english), f"zh/{page}: {len(chinese)} pictures, its English twin {len(english)}"
    english_alts = {alt for alt, _ in english}
    for edition, found in (("", english), ("zh/", chinese)):
        for alt, src in found:
            where = f"{edition}{page}, <img src={src!r}>"
            assert alt and alt.strip(), f"{where}: no alt text"
            assert not is_file_name(alt), f"{where}: its alt is a file name, {alt!r}"
            assert len(alt.split()) >= 3 or len(CJK.findall(alt)) >= 6, f"{where}: alt {alt!r} says too little"
            if edition == "zh/":
                assert CJK.search(alt) and not ENGLISH_PHRASE.search(alt), f"{where}: alt not in Chinese: {alt!r}"
                assert alt not in english_alts, f"{where}: the English page's alt text: {alt!r}"
            else:
                assert not CJK.search(alt), f"{where}: Chinese in the English edition's alt: {alt!r}"
