"""Make the Chinese font that dynlib ships, so that figures show Chinese wherever dynlib is installed.

    python tools/cjk_font.py [--source TTC]

Matplotlib's own font, DejaVu Sans, has no Chinese characters: a label in Chinese comes out as
empty boxes ("tofu") on a student's machine that has no CJK font, whatever the book's build
machine has. So the dynlib wheel carries one, and :func:`dynlib.notebook.setup` adds it to
Matplotlib (``font_manager.addfont``), after DejaVu Sans: Latin text keeps its font and every
character DejaVu Sans lacks is drawn from this one.

The font is Noto Sans CJK SC Regular (SIL Open Font License 1.1, which allows bundling it with
software and modifying it; its only reserved font name is "Source"), cut down to what a
Simplified Chinese text uses: every character of GB 2312 (its 6,763 hanzi, the Chinese
punctuation and full-width forms) and printable ASCII. The whole font is 16 MB; this subset is
about 3 MB. As a modified version it is renamed, ``Noto Sans CJK SC dynlib``, so that Matplotlib
can never confuse it with a full Noto Sans CJK SC installed on the machine. Its copyright and
licence notices are kept, and the licence travels beside it (``dynlib/fonts/OFL.txt``).

The source is Debian's ``fonts-noto-cjk`` (the SC face of ``NotoSansCJK-Regular.ttc``). The
result is committed, so that every machine draws the book's figures with the same glyphs; run
this again only to change the character set or the font's version.
"""

import argparse
from pathlib import Path

from fontTools import subset
from fontTools.ttLib import TTCollection

ROOT = Path(__file__).resolve().parents[1]
SOURCE = Path("/usr/share/fonts/opentype/noto/NotoSansCJK-Regular.ttc")
TARGET = ROOT / "dynlib" / "fonts" / "NotoSansCJKsc-dynlib.otf"
FAMILY = "Noto Sans CJK SC dynlib"
POSTSCRIPT = "NotoSansCJKscdynlib-Regular"


def characters() -> list[str]:
    """The characters kept: every two-byte code of GB 2312 that decodes, and printable ASCII.

    GB 2312 has 6,763 hanzi and 682 other characters (punctuation, full-width forms, kana,
    Greek, Cyrillic, box drawing); ASCII adds 95:

    >>> chars = characters()
    >>> len(chars), "惯" in chars, "θ" in chars, "A" in chars
    (7540, True, True, True)
    """
    chars = {chr(code) for code in range(0x20, 0x7F)}
    for high in range(0xA1, 0xF8):
        for low in range(0xA1, 0xFF):
            try:
                chars.add(bytes([high, low]).decode("gb2312"))
            except UnicodeDecodeError:
                continue
    return sorted(chars)


def _rename(font):
    """Give the subset its own family name in the name table and the CFF table."""
    names = font["name"]
    for record in list(names.names):
        if record.nameID in (1, 16):
            record.string = FAMILY
        elif record.nameID in (4,):
            record.string = f"{FAMILY} Regular"
        elif record.nameID == 6:
            record.string = POSTSCRIPT
        elif record.nameID == 3:
            record.string = f"{POSTSCRIPT};subset of {record.toUnicode()}"
    cff = font["CFF "].cff
    top = cff[cff.fontNames[0]]
    top.FamilyName, top.FullName = FAMILY, f"{FAMILY} Regular"
    cff.fontNames[0] = POSTSCRIPT


def make(source=SOURCE, target=TARGET):
    """Write the subset of the SC face of ``source`` to ``target``; return its size in bytes."""
    collection = TTCollection(str(source))
    (font,) = [f for f in collection.fonts if f["name"].getDebugName(1) == "Noto Sans CJK SC"]
    options = subset.Options()
    options.hinting = False  # Matplotlib's Agg renderer ignores CFF hints; they are a third of the size
    options.notdef_outline = True
    options.name_languages = ["*"]
    subsetter = subset.Subsetter(options)
    subsetter.populate(unicodes=[ord(c) for c in characters()])
    subsetter.subset(font)
    _rename(font)
    target.parent.mkdir(parents=True, exist_ok=True)
    font.save(str(target))
    return target.stat().st_size


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--source", type=Path, default=SOURCE, help="Noto Sans CJK collection (.ttc)")
    args = parser.parse_args(argv)
    size = make(args.source)
    print(f"{TARGET.relative_to(ROOT)}: {size / 1e6:.1f} MB, {len(characters())} characters")


if __name__ == "__main__":
    main()
