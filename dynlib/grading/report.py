"""The report after grading: one HTML page of what the class did, for the instructor.

    dynlib-grade report RESULTS_DIR [--language zh_CN]

reads ``RESULTS_DIR/submissions/*.json`` and writes ``RESULTS_DIR/report/index.html``, a page that
opens offline in any browser (one file: its plots are SVG images inside it, its math is MathML,
which browsers render natively, :mod:`dynlib.grading.typeset`), and
``RESULTS_DIR/report/reviews-todo.csv``, the "needs review" answers not decided yet, as rows of
``reviews.csv`` (:mod:`dynlib.grading.review`) with an empty decision. The page holds:

- the distribution of the total scores and of each question's points, as bar charts, each with
  a text alternative that gives every bar's count, and as tables;
- per question, the authored mistakes the class made (the key's ``mistakes``, recognised by the
  judge) and the other wrong forms, grouped by their canonical form, most frequent first, each
  typeset with its count and its students;
- the "needs review" queue, each answer typeset as written, with the judge's reason and the
  instructor's decision once one is applied;
- every decision applied (also those on answers that did not need review);
- the submissions that could not be graded (a timeout, a kernel that failed or died, ...), and the
  questions whose judging ran out of time or failed;
- the answers flagged as fitting another student's variant (``fits_variant_of``).

Its language is ``--language``, else the language most results were graded in (the key's or
the batch's, ``language`` in each result); its sentences are in the grader's catalogue
(:mod:`dynlib.grading.i18n`), its Chinese plot labels drawn with dynlib's own font.

>>> bars({8.25: 2, 9: 3, 0: 1})
[(0, 1), (8.25, 2), (9, 3)]
"""

import base64
import csv
import html
import io
import json
import os
from collections import Counter
from collections.abc import Mapping, Sequence

from .i18n import ENGLISH, normalize, say
from .results import load_results, write_atomic
from .review import COLUMNS, judged, number, parse_reviews
from .review import FILE as REVIEWS
from .status import Status

MOST = 10  # forms listed per question and kind; the rest are counted
FAILED_QUESTION = (Status.TIMEOUT, Status.ERROR)
WRONG = (Status.INCORRECT, Status.PARTIAL)
NO_COPIES = "No answer fits another student's variant."
CONTEXT = "report"  # the catalogue's msgctxt of the report's sentences
HTML_LANG = {ENGLISH: "en", "zh_CN": "zh-CN"}
STYLE = """
body { font-family: system-ui, sans-serif; color: #1a1a1a; background: #fff; margin: 0; line-height: 1.5; }
header, main, footer, nav { max-width: 72rem; margin: 0 auto; padding: 0 1rem; }
a { color: #0b4f9c; }
a:focus, [tabindex]:focus { outline: 3px solid #0b4f9c; outline-offset: 2px; }
.skip { position: absolute; left: -999px; }
.skip:focus { left: 1rem; top: 1rem; background: #fff; padding: 0.5rem; }
table { border-collapse: collapse; margin: 0.5rem 0 1.5rem; }
caption { text-align: left; font-weight: 600; padding: 0.25rem 0; }
th, td { border: 1px solid #767676; padding: 0.3rem 0.6rem; text-align: left; vertical-align: top; }
th { background: #eef1f5; }
td.n { text-align: right; }
.scroll { overflow-x: auto; max-width: 100%; }
figure { margin: 1rem 0; }
figure img { max-width: 100%; height: auto; }
math { font-size: 1.15em; }
code { overflow-wrap: anywhere; }
"""


def has_form(entry: Mapping) -> bool:
    """Whether a question's entry holds an answer with a form to show (a function's answer is
    its values on hidden inputs)."""
    return "answer" in entry and entry.get("kind") != "function"


def bars(counts: Mapping[float, int]) -> list[tuple[float, int]]:
    """(value, count) pairs in the order of the values."""
    return sorted(counts.items())


class Report:
    """What the results say, gathered once; :meth:`html` writes the page."""

    def __init__(self, results: Sequence[Mapping], language: str | None = None, reviews: str | None = None):
        if not results:
            raise ValueError("results: expected at least one graded submission, got none")
        self.results = sorted(results, key=lambda r: r["student"])
        languages = Counter(r.get("language") or ENGLISH for r in self.results)
        self.language = normalize(language) or max(sorted(languages), key=lambda k: languages[k])
        self.exercise = self.results[0].get("exercise", "")
        self.questions = {}  # name -> max points, in the key's order
        for result in self.results:
            for entry in result.get("questions", []):
                self.questions.setdefault(entry["question"], entry["max_points"])
        self.max_score = max(r.get("max_score", 0) for r in self.results)
        self.forms = {}  # the JSON text of a tree -> its typeset forms (each tree typeset once)
        self.reviews = reviews  # the text of reviews.csv, if there is one

    def say(self, message: str, **values) -> str:
        """``message`` in the report's language (the catalogue's context ``report``)."""
        return say(message, self.language, context=CONTEXT, **values)

    def status(self, status: object) -> str:
        """A status name in the report's language (as Gradescope's output shows it)."""
        return say(str(status), self.language)

    def typeset(self, tree) -> dict:
        from .typeset import typeset

        text = json.dumps(tree, sort_keys=True)
        if text not in self.forms:
            self.forms[text] = typeset(tree)
        return self.forms[text]

    # -- what is counted ---------------------------------------------------------------------

    def entries(self, name: str):
        """(result, entry) for question ``name``, in the order of the students."""
        for result in self.results:
            for entry in result.get("questions", []):
                if entry["question"] == name:
                    yield result, entry

    def totals(self) -> Counter:
        return Counter(r["score"] for r in self.results)

    def points(self, name: str) -> Counter:
        return Counter(entry["points"] for _, entry in self.entries(name))

    def mistakes(self, name: str) -> list[dict]:
        """The authored mistakes made on ``name``: {label, count, students, form}, most frequent first."""
        groups = {}
        for result, entry in self.entries(name):
            entry = judged(entry)
            if "mistake" not in entry:
                continue
            group = groups.setdefault(entry["mistake"], {"label": " ".join(entry["feedback"]), "students": []})
            group["students"].append((result["student"], entry.get("answer")))
        return self._ranked(groups.values())

    def wrong_forms(self, name: str) -> list[dict]:
        """The other wrong answers to ``name``, grouped by canonical form: {count, students, form}."""
        groups = {}
        for result, entry in self.entries(name):
            entry = judged(entry)
            if entry["status"] not in WRONG or "mistake" in entry or not has_form(entry):
                continue
            key = self.typeset(entry["answer"])["key"]  # the same key: the same wrong form
            groups.setdefault(key, {"students": []})["students"].append((result["student"], entry["answer"]))
        return self._ranked(groups.values())

    def _ranked(self, groups):
        ranked = []
        for group in groups:
            trees = [tree for _, tree in group["students"] if tree is not None]
            forms = Counter(json.dumps(t, sort_keys=True) for t in trees)
            form = self.typeset(json.loads(forms.most_common(1)[0][0])) if forms else None
            ranked.append({**group, "count": len(group["students"]), "form": form})
        return sorted(ranked, key=lambda g: (-g["count"], g["students"][0][0]))

    def queue(self) -> list[tuple[Mapping, Mapping]]:
        """(result, entry) of every answer the judge left for review, decided or not."""
        return [
            (result, entry)
            for result in self.results
            for entry in result.get("questions", [])
            if judged(entry)["status"] == Status.NEEDS_REVIEW
        ]

    def decisions(self) -> list[tuple[Mapping, Mapping]]:
        return [(r, e) for r in self.results for e in r.get("questions", []) if e.get("review")]

    def failures(self) -> list[Mapping]:
        return [r for r in self.results if r["status"] != Status.GRADED]

    def failed_questions(self) -> list[tuple[Mapping, Mapping]]:
        return [
            (r, e)
            for r in self.results
            if r["status"] == Status.GRADED
            for e in r.get("questions", [])
            if judged(e)["status"] in FAILED_QUESTION
        ]

    def copies(self) -> list[tuple[Mapping, Mapping]]:
        return [(r, e) for r in self.results for e in r.get("questions", []) if e.get("fits_variant_of")]

    def todo_csv(self) -> str:
        buffer = io.StringIO()
        writer = csv.writer(buffer, lineterminator="\n")
        writer.writerow(COLUMNS)
        for result, entry in self.queue():
            if not entry.get("review"):
                writer.writerow([result["student"], entry["question"], "", "", ""])
        return buffer.getvalue()

    # -- the page ------------------------------------------------------------------------------

    def html(self) -> str:
        sections = [
            ("scores", self.say("Scores"), self.scores_section()),
            ("questions", self.say("Per question"), self.questions_section()),
            ("review", self.say("Needs review"), self.review_section()),
            ("decisions", self.say("Decisions applied"), self.decisions_section()),
            ("failures", self.say("Timeouts and kernel failures"), self.failures_section()),
            ("copies", self.say("Answers that fit another student's variant"), self.copies_section()),
        ]
        title = self.say("Grading report: {exercise}", exercise=self.exercise)
        nav = "".join(f'<li><a href="#{key}">{esc(heading)}</a></li>' for key, heading, _ in sections)
        body = "".join(
            f'<section aria-labelledby="{key}"><h2 id="{key}">{esc(heading)}</h2>{content}</section>'
            for key, heading, content in sections
        )
        summary = self.say(
            "{count} submissions, {graded} graded; the most a submission can score is {max_score} points.",
            count=len(self.results),
            graded=sum(1 for r in self.results if r["status"] == Status.GRADED),
            max_score=number(self.max_score),
        )
        return (
            f'<!DOCTYPE html>\n<html lang="{HTML_LANG[self.language]}">\n<head>\n<meta charset="utf-8">\n'
            '<meta name="viewport" content="width=device-width, initial-scale=1">\n'
            f"<title>{esc(title)}</title>\n<style>{STYLE}</style>\n</head>\n<body>\n"
            f'<a class="skip" href="#main">{esc(self.say("Skip to the report"))}</a>\n'
            f"<header><h1>{esc(title)}</h1><p>{esc(summary)}</p></header>\n"
            f'<nav aria-label="{esc(self.say("Contents"))}"><ul>{nav}</ul></nav>\n'
            f'<main id="main" tabindex="-1">{body}</main>\n'
            f"<footer><p>{esc(self.say('Written by dynlib-grade report from the results in submissions/.'))}</p>"
            "</footer>\n</body>\n</html>\n"
        )

    def scores_section(self) -> str:
        name = self.say("total score")
        return self.chart(self.totals(), self.say("Total scores"), name)

    def questions_section(self) -> str:
        parts = []
        for index, (name, most) in enumerate(self.questions.items()):
            heading = self.say("{question}, worth {points} points", question=name, points=number(most))
            parts.append(f'<h3 id="q-{index}">{esc(heading)}</h3>')
            parts.append(self.chart(self.points(name), self.say("Points for {question}", question=name), name))
            mistakes = self.say("Authored mistakes on {question}", question=name)
            parts.append(self.forms_table(name, self.mistakes(name), mistakes, True))
            others = self.say("Other wrong forms of {question}", question=name)
            parts.append(self.forms_table(name, self.wrong_forms(name), others, False))
        return "".join(parts)

    def chart(self, counts: Counter, title: str, what: str) -> str:
        from .charts import bar_chart_svg

        pairs = bars(counts)
        label = self.say("points")
        ylabel = self.say("submissions")
        svg = bar_chart_svg([number(v) for v, _ in pairs], [c for _, c in pairs], label, ylabel, self.language)
        alt = self.say(
            "Bar chart of {what} over {count} submissions: {bars}.",
            what=what,
            count=sum(counts.values()),
            bars="; ".join(self.say("{points} points: {count}", points=number(v), count=c) for v, c in pairs),
        )
        source = "data:image/svg+xml;base64," + base64.b64encode(svg.encode()).decode("ascii")
        rows = "".join(f'<tr><th scope="row">{number(v)}</th><td class="n">{c}</td></tr>' for v, c in pairs)
        table = table_html(title, [self.say("points"), self.say("submissions")], rows)
        return f'<figure><img src="{source}" alt="{esc(alt)}"><figcaption>{esc(title)}</figcaption></figure>{table}'

    def formless(self, name: str, authored: bool) -> str:
        """A sentence on the wrong answers to ``name`` that have no form to group, or ''."""
        count = sum(
            1 for _, e in self.entries(name) if judged(e)["status"] in WRONG and not has_form(e) and "mistake" not in e
        )
        if authored or not count:
            return ""
        return " " + self.say(
            "{count} wrong answers have no form to show (a function's answer is its values on hidden inputs; "
            "a very large answer is not kept).",
            count=count,
        )

    def forms_table(self, name: str, groups: list[dict], caption: str, authored: bool) -> str:
        if not groups:
            none = self.say("No authored mistake was made.") if authored else self.say("No other wrong form.")
            return f"<p>{esc(caption)}: {esc(none)}{esc(self.formless(name, authored))}</p>"
        heads = [self.say("answer"), self.say("count"), self.say("students")]
        if authored:
            heads.insert(0, self.say("mistake"))
        rows = []
        for group in groups[:MOST]:
            cells = [math_cell(group["form"]), f'<td class="n">{group["count"]}</td>', students_cell(group["students"])]
            if authored:
                cells.insert(0, f'<th scope="row">{esc(group["label"])}</th>')
            rows.append("<tr>" + "".join(cells) + "</tr>")
        rest = groups[MOST:]
        more = (
            "<p>"
            + esc(
                self.say(
                    "And {forms} more forms, given by {count} submissions.",
                    forms=len(rest),
                    count=sum(g["count"] for g in rest),
                )
            )
            + "</p>"
            if rest
            else ""
        )
        return (
            table_html(caption, heads, "".join(rows))
            + more
            + (f"<p>{esc(self.formless(name, authored))}</p>" if self.formless(name, authored) else "")
        )

    def review_section(self) -> str:
        queue = self.queue()
        if not queue:
            return f"<p>{esc(self.say('No answer needs review.'))}</p>"
        rows = []
        for result, entry in queue:
            judge = judged(entry)
            rows.append(
                "<tr>"
                f'<th scope="row">{esc(result["student"])}</th><td>{esc(entry["question"])}</td>'
                f"{math_cell(self.typeset(entry['answer']) if 'answer' in entry else None, written=True)}"
                f"<td>{esc(' '.join(judge['feedback']))}</td><td>{esc(self.decision_text(entry))}</td>"
                "</tr>"
            )
        heads = [self.say(h) for h in ("student", "question", "answer as written", "why", "decision")]
        open_count = sum(1 for _, e in queue if not e.get("review"))
        intro = self.say(
            "{open} of {count} answers are not decided yet: put your decisions in reviews.csv in the results "
            "folder (report/reviews-todo.csv lists them) and run the grade command again.",
            open=open_count,
            count=len(queue),
        )
        return f"<p>{esc(intro)}</p>" + table_html(self.say("Answers that need review"), heads, "".join(rows))

    def decision_text(self, entry: Mapping) -> str:
        review = entry.get("review")
        if not review:
            return self.say("not decided")
        text = self.say(
            "accepted: {points} of {max_points} points"
            if review["decision"] == "accept"
            else "rejected: {points} of {max_points} points",
            points=number(review["points"]),
            max_points=number(entry["max_points"]),
        )
        return text + (f" ({review['note']})" if review.get("note") else "")

    def pending(self) -> str:
        """A sentence when reviews.csv says something the results do not show yet, else ''."""
        if self.reviews is None:
            return ""
        try:
            decisions = parse_reviews(self.reviews, {r["student"] for r in self.results}, self.questions, REVIEWS)
        except ValueError as err:
            return self.say("reviews.csv cannot be applied: {error}", error=str(err))
        applied = {(r["student"], e["question"]): e["review"] for r, e in self.decisions()}
        wanted = {k: {"decision": d.decision, "points": d.points, "note": d.note} for k, d in decisions.items()}
        stale = sum(
            1
            for k in set(applied) | set(wanted)
            if wanted.get(k)
            != ({f: applied[k].get(f) for f in ("decision", "points", "note")} if k in applied else None)
        )
        if not stale:
            return ""
        return self.say(
            "{count} decisions in reviews.csv are not applied yet (or were removed from it): run the grade "
            "command again.",
            count=stale,
        )

    def decisions_section(self) -> str:
        decided = self.decisions()
        pending = self.pending()
        notice = f'<p role="note"><strong>{esc(pending)}</strong></p>' if pending else ""
        if not decided:
            return notice + f"<p>{esc(self.say('No decision has been applied.'))}</p>"
        rows = []
        for result, entry in decided:
            judge = entry.get("judge", {})
            judge_text = self.say(
                "judged {status}, {points} points",
                status=self.status(judge.get("status")),
                points=number(judge.get("points", 0)),
            )
            rows.append(
                f'<tr><th scope="row">{esc(result["student"])}</th><td>{esc(entry["question"])}</td>'
                f"<td>{esc(judge_text)}</td><td>{esc(self.decision_text(entry))}</td>"
                f'<td class="n">{entry["review"].get("line", "")}</td></tr>'
            )
        heads = [self.say(h) for h in ("student", "question", "the judge's verdict", "decision", "line of reviews.csv")]
        return notice + table_html(self.say("Decisions in reviews.csv"), heads, "".join(rows))

    def failures_section(self) -> str:
        parts = []
        failed = self.failures()
        if failed:
            rows = "".join(
                f'<tr><th scope="row">{esc(r["student"])}</th><td>{esc(self.status(r["status"]))}</td>'
                f"<td>{esc(r.get('message') or '')}</td></tr>"
                for r in failed
            )
            heads = [self.say(h) for h in ("student", "status", "message")]
            parts.append(table_html(self.say("Submissions that could not be graded"), heads, rows))
        else:
            parts.append(f"<p>{esc(self.say('Every submission was graded.'))}</p>")
        questions = self.failed_questions()
        if questions:
            rows = "".join(
                f'<tr><th scope="row">{esc(r["student"])}</th><td>{esc(e["question"])}</td>'
                f"<td>{esc(self.status(judged(e)['status']))}</td>"
                f"<td>{esc(' '.join(judged(e)['feedback']))}</td></tr>"
                for r, e in questions
            )
            heads = [self.say(h) for h in ("student", "question", "status", "message")]
            parts.append(table_html(self.say("Questions whose judging ran out of time or failed"), heads, rows))
        return "".join(parts)

    def copies_section(self) -> str:
        flagged = self.copies()
        if not flagged:
            return f"<p>{esc(self.say(NO_COPIES))}</p>"
        rows = "".join(
            f'<tr><th scope="row">{esc(r["student"])}</th><td>{esc(e["question"])}</td>'
            f"<td>{esc(', '.join(map(str, e['fits_variant_of'])))}</td>"
            f"{math_cell(self.typeset(e['answer']) if has_form(e) else None, written=True)}"
            f'<td class="n">{number(e["points"])}</td></tr>'
            for r, e in flagged
        )
        heads = [self.say(h) for h in ("student", "question", "fits the variant of", "answer as written", "points")]
        intro = self.say(
            "Each of these answers is wrong for its own student's variant but right for another's: decide "
            "on them in reviews.csv."
        )
        return f"<p>{esc(intro)}</p>" + table_html(self.say("Flagged answers"), heads, rows)


def esc(text: object) -> str:
    return html.escape(str(text), quote=True)


def table_html(caption: str, heads: Sequence[str], rows: str) -> str:
    """A table with a caption and column headers, in a box that scrolls (and takes the focus,
    so a keyboard can scroll it) when it is wider than the page."""
    head = "".join(f'<th scope="col">{esc(h)}</th>' for h in heads)
    return (
        f'<div class="scroll" tabindex="0" role="region" aria-label="{esc(caption)}">'
        f"<table><caption>{esc(caption)}</caption><thead><tr>{head}</tr></thead><tbody>{rows}</tbody></table></div>"
    )


def math_cell(form: Mapping | None, written: bool = False) -> str:
    """A table cell with a typeset answer: its canonical form, or as written; its text when
    it could not be typeset."""
    if form is None:
        return "<td>-</td>"
    math = form.get("written") if written else form.get("canonical") or form.get("written")
    if math:
        return f"<td>{math}</td>"
    return f"<td><code>{esc(form['key'][:200])}</code></td>"


def students_cell(students: Sequence[tuple[str, object]]) -> str:
    return "<td>" + esc(", ".join(s for s, _ in students)) + "</td>"


def write_report(results_dir: str, language: str | None = None) -> str:
    """Write ``<results_dir>/report/index.html`` and ``reviews-todo.csv``; return the page's path."""
    folder = os.path.join(results_dir, "submissions")
    results = load_results(folder)
    if not results:
        raise ValueError(f"results_dir: expected graded results in {folder}, found none (run dynlib-grade grade first)")
    try:
        with open(os.path.join(results_dir, REVIEWS), encoding="utf-8-sig", newline="") as handle:
            reviews = handle.read()
    except FileNotFoundError:
        reviews = None
    report = Report(results, language, reviews)
    out = os.path.join(results_dir, "report")
    os.makedirs(out, exist_ok=True)
    page = os.path.join(out, "index.html")
    write_atomic(page, report.html())
    write_atomic(os.path.join(out, "reviews-todo.csv"), report.todo_csv())
    return page
