"""The report in headless Chromium, in both languages, with every section filled: the small class
of tests/test_grading_report.py (wrong forms, an authored mistake, a "needs review" answer with a
decision applied, failures, a flagged copy), checked as the book's pages are
(tools/browser_check.py: offline, axe-core's WCAG 2.2 AA rules at two widths, images loaded, no
console error), and by keyboard: the first Tab stop is the link to the report itself, and every
table's scroll box is a Tab stop. The class-size report is checked in tests/test_grading_class.py.
"""

import os
import sys

import pytest
from test_grading_report import class_results, write_results

from dynlib.grading import cli
from dynlib.grading.review import apply_reviews, parse_reviews

sys.path.insert(0, os.path.join(os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "tools"))
import browser_check  # noqa: E402

pytestmark = pytest.mark.skipif(
    browser_check.find_chromium() is None, reason="Chromium is not installed (Debian package 'chromium')"
)
IN_SCROLL_BOX = """() => document.activeElement.closest('div.scroll')
    ? document.activeElement.getAttribute('aria-label') : null"""
SCROLL_BOXES = """() => Array.from(document.querySelectorAll('div.scroll')).map(d => d.getAttribute('aria-label'))"""


APPLIED = 'student,question,decision,points,note\ne1,I_disc,accept,1.5,"|M| is M, but say so"\n'


def reviewed_class(language):
    results, _ = class_results(language)
    decisions = parse_reviews(APPLIED, {r["student"] for r in results}, {"I_disc": 2, "G": 2, "tau": 4})
    return [apply_reviews(r, decisions) for r in results]


@pytest.mark.parametrize("language", ["en", "zh_CN"])
def test_the_report_passes_the_browser_check(tmp_path, language):
    write_results(tmp_path, reviewed_class(language))
    (tmp_path / "reviews.csv").write_text(APPLIED + "b1,I_disc,accept,1,\n", encoding="utf-8")  # b1's: not applied
    assert cli.main(["report", str(tmp_path)]) == 0
    (checked,) = browser_check.check_book(tmp_path / "report", pages=["index.html"])
    assert checked.problems == []

    with browser_check.offline_context() as context:
        page = context.new_page()
        page.goto((tmp_path / "report" / "index.html").as_uri(), wait_until="load")
        lang = page.evaluate("document.documentElement.lang")
        page.keyboard.press("Tab")
        first = page.evaluate("document.activeElement.getAttribute('href')")
        page.keyboard.press("Enter")
        landed = page.evaluate("document.activeElement.id")
        boxes = page.evaluate("document.querySelectorAll('div.scroll').length")
        reached = set()
        for _ in range(200):
            page.keyboard.press("Tab")
            reached.add(page.evaluate(IN_SCROLL_BOX))
        labels = set(page.evaluate(SCROLL_BOXES))
        decided = page.evaluate("document.querySelector('section[aria-labelledby=decisions] tbody').innerText")
        notice = page.evaluate("document.querySelector('section[aria-labelledby=decisions] [role=note]').innerText")
    assert lang == {"en": "en", "zh_CN": "zh-CN"}[language]
    assert (first, landed) == ("#main", "main")
    assert boxes == len(labels) >= 10 and labels <= reached
    assert "e1" in decided and "1.5" in decided and "|M| is M, but say so" in decided
    assert notice.startswith("1 decisions in reviews.csv") if language == "en" else "1 项决定尚未应用" in notice
