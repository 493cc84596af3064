"""The student's language: which one, and the grader's sentences in it.

Messages are English in the code and translated through one gettext catalogue,
``dynlib/locale/<language>/LC_MESSAGES/dynlib.po``, shipped in the wheel. The ``.po`` is
compiled when first needed (:mod:`polib` writes the ``.mo`` bytes in memory, the standard
:mod:`gettext` reads them): no build step, so an editable install, a wheel and a Gradescope
image all read the very file that ``tests/test_translations.py`` holds complete.

Which language (:func:`resolve`), first found wins:

1. an explicit choice: ``Checker.load(..., language="zh_CN")``, ``--language zh_CN``, or the
   grading key's ``language`` option;
2. the environment variable ``DYNLIB_LANGUAGE``;
3. the notebook's own marker: its metadata ``{"dynlib": {"language": "zh_CN"}}``, which the
   Chinese edition's notebooks carry (:func:`notebook_language`); in a kernel the notebook is
   found through ``JPY_SESSION_NAME`` (set by Jupyter Server for the kernels it starts) or
   VS Code's ``__vsc_ipynb_file__``;
4. English.

Messages with values are Python format strings (``"expected {guess}"``), translated as a
whole and formatted after. Sentences the judge composes in English are translated back by
:func:`translate`, which reads each catalogue message as a pattern, its ``{fields}`` as
wildcards, and translates the fields' values in turn.

>>> say("not answered yet", "zh_CN")
'尚未作答'
>>> translate("off by a factor of 2", "zh_CN")
'相差因子 2'
>>> translate("off by a factor of 2", "en"), normalize("zh-cn")
('off by a factor of 2', 'zh_CN')
"""

import functools
import gettext
import io
import json
import os
import re
from collections.abc import Mapping
from pathlib import Path

ENGLISH = "en"
LANGUAGES = (ENGLISH, "zh_CN")
DOMAIN = "dynlib"
LOCALE = Path(__file__).resolve().parent.parent / "locale"
ENV = "DYNLIB_LANGUAGE"
FIELD = re.compile(r"\{(\w+)\}")
MAX_NOTEBOOK = 64 * 2**20


def normalize(language: str | None) -> str | None:
    """``zh_CN`` for ``zh``, ``zh-CN``, ``zh_CN.UTF-8``; ``en`` for ``en_US``; None for None or ''."""
    if language is None or not str(language).strip():
        return None
    text = str(language).strip().split(".")[0].replace("-", "_").lower()
    if text.startswith("zh"):
        return "zh_CN"
    if text.startswith("en"):
        return ENGLISH
    raise ValueError(f"language: expected one of {', '.join(LANGUAGES)}, got {language!r}")


def notebook_language(notebook: Mapping | str | os.PathLike | None) -> str | None:
    """The language a notebook is marked with (its ``metadata.dynlib.language``), or None.

    ``notebook`` is the notebook as a dict or its path; a file that cannot be read has no marker.
    The batch reads submissions with it, outside the sandbox: a file over MAX_NOTEBOOK bytes or
    nested too deep for :mod:`json` has no marker either.
    """
    if notebook is None:
        return None
    if not isinstance(notebook, Mapping):
        try:
            if os.path.getsize(notebook) > MAX_NOTEBOOK:
                return None
            with open(notebook, encoding="utf-8") as handle:
                notebook = json.load(handle)
        except (OSError, ValueError, RecursionError):
            return None
    meta = notebook.get("metadata") if isinstance(notebook, Mapping) else None
    marker = meta.get("dynlib") if isinstance(meta, Mapping) else None
    value = marker.get("language") if isinstance(marker, Mapping) else None
    try:
        return normalize(value) if isinstance(value, str) else None
    except ValueError:
        return None


def running_notebook() -> str | None:
    """The path of the notebook this kernel runs, when the front end says (else None)."""
    path = os.environ.get("JPY_SESSION_NAME")
    if not path:
        try:
            from IPython import get_ipython

            shell = get_ipython()
        except ImportError:
            shell = None
        path = shell.user_ns.get("__vsc_ipynb_file__") if shell is not None else None
    if not path:
        return None
    # Jupyter Server may give the path from its root; the kernel runs in the notebook's folder
    for candidate in (path, os.path.basename(path)):
        if os.path.isfile(candidate):
            return candidate
    return None


def resolve(explicit: str | None = None, notebook: Mapping | str | None = None) -> str:
    """The language to speak: ``explicit``, else ``$DYNLIB_LANGUAGE``, else ``notebook``'s marker, else English."""
    return normalize(explicit) or normalize(os.environ.get(ENV)) or notebook_language(notebook) or ENGLISH


def catalogue_path(language: str) -> Path:
    return LOCALE / language / "LC_MESSAGES" / f"{DOMAIN}.po"


@functools.cache
def catalogue(language: str) -> gettext.NullTranslations:
    """The compiled catalogue of ``language`` (English: the identity)."""
    if language == ENGLISH:
        return gettext.NullTranslations()
    import polib

    po = polib.pofile(str(catalogue_path(language)))
    return gettext.GNUTranslations(io.BytesIO(po.to_binary()))


def say(message: str, language: str | None = ENGLISH, /, *, context: str | None = None, **values: object) -> str:
    """``message`` in ``language``, its ``{fields}`` filled with ``values``. A ``context`` (the
    catalogue's ``msgctxt``, such as the report's) keeps its messages out of :func:`translate`."""
    table = catalogue(normalize(language) or ENGLISH)
    text = table.pgettext(context, message) if context else table.gettext(message)
    return text.format(**values) if values else text


@functools.cache
def _patterns(language: str) -> tuple[tuple[re.Pattern, str], ...]:
    """(regular expression of an English message, its translation), longest messages first."""
    found = []
    for message in catalogue(language)._catalog:  # the compiled msgids; no public accessor
        if not isinstance(message, str) or not message:
            continue
        regex, seen = "", set()
        for i, part in enumerate(FIELD.split(message)):
            if i % 2 == 0:
                regex += re.escape(part)
            else:  # a field named twice holds the same text twice
                regex += f"(?P={part})" if part in seen else f"(?P<{part}>.+?)"
                seen.add(part)
        found.append((len(message), re.compile(regex + r"\Z", re.S), message))
    found.sort(key=lambda item: -item[0])
    return tuple((regex, message) for _, regex, message in found)


def translate(text: str, language: str | None) -> str:
    """An English sentence of the grader, in ``language``; unchanged when no message matches."""
    language = normalize(language) or ENGLISH
    if language == ENGLISH or not isinstance(text, str):
        return text
    table = catalogue(language)
    for regex, message in _patterns(language):
        match = regex.match(text)
        if match:
            values = {name: translate(value, language) for name, value in match.groupdict().items()}
            return table.gettext(message).format(**values)
    return text
