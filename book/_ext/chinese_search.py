"""Offline search in Chinese as well as English: Sphinx's ``zh`` search, taught the book's words.

With ``html_search_language: zh`` Sphinx cuts Chinese text into words with jieba and stems
English words as usual. This extension registers a variant of that language under the same
code, adding what a reader of this book types and jieba alone misses:

- the book's terms as whole words, from ``search_words.txt`` beside this file (a jieba user
  dictionary: jieba's own cuts 拉格朗日 into 拉格 and 朗日, so the query 拉格朗日 found nothing);
- every Chinese character as a word of its own: Sphinx drops one-letter words from the index,
  so the one-character term 摆 (pendulum) found no page;
- the other names of one term (:data:`SYNONYMS`): the chapter writes 哥氏 for Coriolis, where
  most readers write 科氏 or 科里奥利, so a page that names any of them is found by all.

>>> search = BookChineseSearch({})
>>> words = set(search.split("单摆的哥氏加速度"))
>>> {"单摆", "摆", "哥氏", "科氏", "coriolis"} <= words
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
]
CHINESE = re.compile(r"[\u3400-\u9fff\uf900-\ufaff]")


class BookChineseSearch(SearchChinese):
    """Sphinx's Chinese search with the book's dictionary, single characters and synonyms."""

    def init(self, options):
        import jieba

        jieba.setLogLevel(logging.WARNING)  # jieba logs its dictionary loading to stderr
        jieba.load_userdict(str(WORDS))
        super().init(options)

    def split(self, input):
        words = super().split(input)
        characters = [c for word in words for c in CHINESE.findall(word) if len(word) > 1]
        synonyms = [other for word in words for group in SYNONYMS if word.lower() in group for other in group]
        return words + characters + synonyms

    def word_filter(self, stemmed_word):
        return super().word_filter(stemmed_word) or bool(CHINESE.fullmatch(stemmed_word))


def setup(app):
    app.add_search_language(BookChineseSearch)
    return {"parallel_read_safe": True, "parallel_write_safe": True}
