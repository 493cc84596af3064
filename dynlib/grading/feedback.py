"""Sentences a student can act on: factors, symbol names, sample points.

The judge decides; this module only phrases. Nothing here ever formats a reference
answer, only the student's own values, sample points and named differences.

>>> describe_factor(2.0000000001)
'off by a factor of 2'
>>> describe_factor(-1.0)
'a sign error: your answer is the negative of the expected one'
>>> suggest_symbol("m", ["M", "R"])
'M'
>>> format_point({"M": 1.25, "theta''": 0.5})
"M = 1.25, theta'' = 0.5"
>>> symbol_feedback({"\u039c"}, {"M", "R"}, {"\u039c", "R"})
['your answer uses Μ, the Greek capital letter Mu, which looks like M but is another character; type the Latin letter M']
>>> symbol_feedback({"W\u200b"}, {"W"}, {"W\u200b"})
['your answer uses a name that looks like W but contains an invisible character (U+200B ZERO WIDTH SPACE); delete the name and type W again']
"""

import difflib
import unicodedata
from collections.abc import Collection, Iterable, Mapping
from fractions import Fraction

MAX_MESSAGES = 5
MAX_MESSAGE = 300
MAX_TOTAL = 900
MAX_NAMES = 3
INVISIBLE = ("Cf", "Cc", "Co", "Cn", "Zs", "Zl", "Zp", "Mn", "Me")


def nice_number(x: float, max_denominator: int = 48) -> str:
    """A short text for a real number: a small fraction when it is one, else 4 significant digits."""
    frac = Fraction(x).limit_denominator(max_denominator)
    if abs(float(frac) - x) <= 1e-7 * max(1.0, abs(x)):
        return str(frac)
    return f"{x:.4g}"


def is_simple(x: float, limit: int = 12) -> bool:
    """True for a fraction p/q with small p and q (a typical slip: 2, 1/2, -1, 3/4)."""
    frac = Fraction(x).limit_denominator(limit)
    return abs(float(frac) - x) <= 1e-7 * max(1.0, abs(x)) and abs(frac.numerator) <= limit


def describe_factor(c: float) -> str:
    """Phrase 'answer = c * expected' for a real constant c."""
    if abs(c + 1) < 1e-6:
        return "a sign error: your answer is the negative of the expected one"
    if abs(c) < 1e-12:
        return "your answer is zero where it should not be"
    return f"off by a factor of {nice_number(c)}"


def suggest_symbol(name: str, expected: Iterable[str]) -> str | None:
    """The expected symbol a student probably meant by ``name`` (None if no good guess)."""
    for candidate in expected:
        if candidate.lower() == name.lower():
            return candidate
    close = difflib.get_close_matches(name, list(expected), n=1, cutoff=0.6)
    return close[0] if close else None


def symbol_feedback(unknown: Iterable[str], expected: Collection[str], used: Collection[str]) -> list[str]:
    """Messages for symbols the question does not define (at most MAX_NAMES of them named)."""
    messages = []
    missing = [s for s in expected if s not in used]
    names = sorted(unknown)
    for raw in names[:MAX_NAMES]:
        lookalike = character_problem(raw, expected)
        if lookalike:
            messages.append(lookalike)
            continue
        name = clean_text(raw, 40)
        guess = suggest_symbol(name, missing) or suggest_symbol(name, expected)
        if guess:
            messages.append(f"your answer uses {name}, expected {guess}")
        else:
            allowed = ", ".join(sorted(expected)[:12]) or "no symbols (a number)"
            messages.append(f"your answer uses {name}, which this question does not define (use {allowed})")
    if len(names) > MAX_NAMES:
        messages.append(f"(and {len(names) - MAX_NAMES} more names this question does not define)")
    return messages


def character_problem(name: str, expected: Collection[str]) -> str | None:
    """A message when ``name`` is an expected name spelt with invisible or look-alike characters.

    Invisible characters (zero-width spaces, joiners, control and combining characters) are
    named by their code point; a look-alike letter (Greek capital Mu for M, Cyrillic a for a,
    fullwidth or mathematical letters) is named and the Latin letter it imitates is given.
    """
    hidden = [ch for ch in name if unicodedata.category(ch) in INVISIBLE]
    if hidden:
        visible = "".join(ch for ch in name if ch not in hidden)
        codes = ", ".join(dict.fromkeys(_code_point(ch) for ch in hidden))
        looks = f"looks like {clean_text(visible, 40)}" if visible else "is invisible"
        fix = f"delete the name and type {visible} again" if visible in expected else "retype it"
        return f"your answer uses a name that {looks} but contains an invisible character ({codes}); {fix}"
    latin = "".join(_latin(ch) for ch in name)
    if latin != name and latin in expected:
        odd = [ch for ch in name if _latin(ch) != ch]
        what = ", ".join(f"{ch}, the {_letter_name(ch)}," for ch in dict.fromkeys(odd))
        return (
            f"your answer uses {clean_text(name, 40)}{'' if len(name) == 1 else ' (with ' + what[:-1] + ')'}"
            + (f", the {_letter_name(name)}," if len(name) == 1 else "")
            + f" which looks like {latin} but is another character; type the Latin letter"
            + ("" if len(latin) == 1 else "s")
            + f" {latin}"
        )
    spelled = _letter_name(name).split(" ")[-1].lower() if len(name) == 1 and not name.isascii() else None
    if spelled and spelled in expected:
        return f"your answer uses the character {name}; this question spells it out: {spelled}"
    return None


def _latin(ch):
    """The ASCII letter or digit a character imitates (itself if none)."""
    if ch.isascii():
        return ch
    folded = unicodedata.normalize("NFKC", ch)
    if folded.isascii() and len(folded) == 1:
        return folded
    from confusable_homoglyphs import confusables

    found = confusables.is_confusable(ch, preferred_aliases=["latin"], greedy=True) or []
    for item in found:
        for glyph in item["homoglyphs"]:
            if len(glyph["c"]) == 1 and glyph["c"].isascii() and glyph["c"].isalnum():
                return glyph["c"]
    return ch


def _letter_name(ch):
    """'Greek capital letter Mu' for U+039C: the Unicode name, in a sentence's case."""
    words = unicodedata.name(ch, _code_point(ch)).split(" ")
    scripts = {"GREEK", "LATIN", "CYRILLIC", "ARMENIAN", "COPTIC"}
    return " ".join([*(w.capitalize() if w in scripts else w.lower() for w in words[:-1]), words[-1].capitalize()])


def _code_point(ch):
    return f"U+{ord(ch):04X} {unicodedata.name(ch, 'unnamed')}"


def cap(messages: list[str]) -> list[str]:
    """At most MAX_MESSAGES messages, each at most MAX_MESSAGE characters, MAX_TOTAL in all."""
    out, total = [], 0
    for message in messages[:MAX_MESSAGES]:
        text = message if len(message) <= MAX_MESSAGE else message[: MAX_MESSAGE - 3] + "..."
        if total + len(text) > MAX_TOTAL:
            out.append("(more feedback left out)")
            break
        out.append(text)
        total += len(text)
    return out


def describe_name(name: str) -> str:
    """How to say a sampling variable: theta'' is 'the second derivative of theta'."""
    order = len(name) - len(name.rstrip("'"))
    base = name.rstrip("'")
    if order == 0:
        return name
    return f"the {['', 'first', 'second', 'third'][min(order, 3)]} derivative of {base}"


def format_point(env: Mapping[str, float]) -> str:
    return ", ".join(f"{k} = {v:.4g}" if isinstance(v, float) else f"{k} = {v}" for k, v in env.items())


def format_value(z: complex) -> str:
    if abs(z.imag) <= 1e-12 * max(1.0, abs(z.real)):
        return f"{z.real:.6g}"
    return f"{z.real:.6g}{z.imag:+.6g}i"


def clean_text(text: object, limit: int = 200) -> str:
    """A student-controlled message, made safe to echo: printable, one line, short."""
    return "".join(ch if ch.isprintable() else " " for ch in str(text))[:limit]
