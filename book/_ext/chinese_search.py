"""Offline search in Chinese as well as English: Sphinx's ``zh`` search, taught the book's words.

With ``html_search_language: zh`` Sphinx cuts Chinese text into words with jieba and stems
English words as usual. This extension registers a variant of that language under the same
code, adding what a reader of this book types and jieba alone misses:

- the book's terms as whole words, from ``search_words.txt`` beside this file (a jieba user
  dictionary: jieba's own cuts 拉格朗日 into 拉格 and 朗日, so the query 拉格朗日 found nothing);
- the roots of a compound: a term of the book that begins a longer word (拉格朗日 in
  拉格朗日方程). Sphinx's search page looks a query up as one whole word, and tries parts of
  words only when no page has that word, so the page that writes only 拉格朗日方程 was missed;
- every Chinese character as a word of its own: Sphinx drops one-letter words from the index,
  so the one-character term 摆 (pendulum) found no page;
- the other names of one term (:data:`SYNONYMS`, the glossary's in ``book/notation.md``): the
  chapter writes 哥氏 for Coriolis, where many readers write 科氏 or 科里奥利, so a page that
  names any of them is found by all.

>>> search = BookChineseSearch({})
>>> words = set(search.split("单摆的哥氏加速度"))
>>> {"单摆", "摆", "哥氏", "科氏", "coriolis"} <= words
True
>>> {"拉格朗日", "伪惯性矩阵"} <= set(search.split("拉格朗日方程与伪惯量矩阵"))
True
>>> search.word_filter("摆"), search.word_filter("m")
(True, False)
"""

import logging
import re
from pathlib import Path

from sphinx.search.zh import SearchChinese

WORDS = Path(__file__).with_name("search_words.txt")
# Each group is one term; lower case, as the index stores English words.
SYNONYMS = [
    {"哥氏", "科氏", "科里奥利", "coriolis"},
    {"哥氏力", "科氏力", "科里奥利力"},
    {"伪惯量矩阵", "伪惯性矩阵"},
    {"质量矩阵", "惯性矩阵", "惯量矩阵"},
]
CHINESE = re.compile(r"[\u3400-\u9fff\uf900-\ufaff]")


def book_words(path=WORDS):
    """The terms of a jieba user dictionary (its first column), and every synonym."""
    listed = {line.split()[0] for line in Path(path).read_text(encoding="utf-8").splitlines() if line.strip()}
    return frozenset(listed.union(*SYNONYMS))


def roots(word, terms):
    """The terms that begin ``word`` and are shorter (the head of a Chinese compound is its end).

    >>> sorted(roots("拉格朗日方程", {"拉格朗日", "方程", "拉格朗日方程"}))
    ['拉格朗日']
    """
    return [word[:end] for end in range(2, len(word)) if word[:end] in terms]


class BookChineseSearch(SearchChinese):
    """Sphinx's Chinese search with the book's dictionary, single characters and synonyms."""

    def init(self, options):
        import jieba

        jieba.setLogLevel(logging.WARNING)  # jieba logs its dictionary loading to stderr
        jieba.load_userdict(str(WORDS))
        self.terms = book_words()
        super().init(options)

    def split(self, input):
        words = super().split(input)
        words += [root for word in words for root in roots(word, self.terms)]
        characters = [c for word in words for c in CHINESE.findall(word) if len(word) > 1]
        synonyms = [other for word in words for group in SYNONYMS if word.lower() in group for other in group]
        return words + characters + synonyms

    def word_filter(self, stemmed_word):
        return super().word_filter(stemmed_word) or bool(CHINESE.fullmatch(stemmed_word))


def setup(app):
    app.add_search_language(BookChineseSearch)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
