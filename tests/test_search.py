"""Offline search works in both editions: a term of the book finds the page about it.

The built book (``make book``) is served from 127.0.0.1 and its search page is opened in
headless Chromium with a query, as a reader would type it. Chinese has no spaces, so the
Chinese edition's index is cut into words by jieba (``book/_ext/chinese_search.py``); a whole
term such as 惯性张量 must be found, not only its parts; the root of a compound (拉格朗日 in
拉格朗日方程) must find the page that writes only the compound; and each name of a term must
find the page that uses another of its names (the glossary's synonyms, ``book/notation.md``).
"""

import functools
import http.server
import sys
import threading
from pathlib import Path
from urllib.parse import quote

import pytest

ROOT = Path(__file__).resolve().parents[1]
HTML = ROOT / "_build" / "html"
sys.path.insert(0, str(ROOT / "tools"))

import browser_check  # noqa: E402

SEARCHES = [  # (edition, query, a page it must find)
    ("", "inertia tensor", "chapters/3_1_2_inertia_tensor.html"),
    ("zh/", "惯性张量", "chapters/3_1_2_inertia_tensor.html"),
    ("zh/", "伪惯量矩阵", "chapters/3_3_1_trace_form.html"),
    ("zh/", "科里奥利力", "chapters/3_2_2_two_link_arm.html"),
    # The book writes 伪惯量矩阵, 哥氏力 and 质量矩阵; students also type these.
    ("zh/", "伪惯性矩阵", "chapters/3_3_1_trace_form.html"),
    ("zh/", "哥氏力", "chapters/3_2_2_two_link_arm.html"),
    ("zh/", "科氏力", "chapters/3_2_2_two_link_arm.html"),
    ("zh/", "质量矩阵", "chapters/3_2_2_two_link_arm.html"),
    ("zh/", "惯性矩阵", "chapters/3_2_2_two_link_arm.html"),
    # The page of (3.9)-(3.10) writes only 拉格朗日函数 and 拉格朗日方程.
    ("zh/", "拉格朗日", "chapters/3_2_1_energy_spring_mass.html"),
]


class _Quiet(http.server.SimpleHTTPRequestHandler):
    def log_message(self, *args):
        pass


@pytest.fixture(scope="module")
def search():
    if not (HTML / "zh" / "search.html").is_file():
        pytest.fail("the book is not built: run `make book` first")
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium')")
    from playwright.sync_api import sync_playwright

    server = http.server.ThreadingHTTPServer(("127.0.0.1", 0), functools.partial(_Quiet, directory=str(HTML)))
    threading.Thread(target=server.serve_forever, daemon=True).start()
    base = f"http://127.0.0.1:{server.server_address[1]}"
    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(
            executable_path=browser_check.find_chromium(), args=browser_check.CHROMIUM_ARGS
        )

        def results(edition, query):
            page = browser.new_page()
            page.goto(f"{base}/{edition}search.html?q={quote(query)}")
            page.wait_for_selector("#search-results .search-summary", timeout=30_000)
            links = page.eval_on_selector_all("#search-results ul.search li a", "els => els.map(a => a.href)")
            page.close()
            return [link.removeprefix(f"{base}/{edition}").split("?")[0].split("#")[0] for link in links]

        yield results
        browser.close()
    server.shutdown()


@pytest.mark.parametrize(("edition", "query", "expected"), SEARCHES)
def test_search_finds_the_page(search, edition, query, expected):
    found = search(edition, query)
    assert expected in found, f"searching {query!r} in {edition or 'the English edition'} found {found}"


def test_search_can_find_nothing(search):
    assert search("zh/", "不存在的词语") == []
