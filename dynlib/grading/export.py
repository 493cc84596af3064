"""A results folder as a file the LMS's own gradebook import reads: Canvas or Moodle.

Both start from a roster, a CSV the instructor downloads from the LMS (Canvas: *Grades >
Export*; Moodle: *Grades > Export > Plain text file*, or the participants' download), so the
file written names each student exactly as the LMS knows them.

- A result's student id (its file or folder name in the submissions) is matched with the
  roster column ``match`` (Canvas: ``SIS User ID`` by default; Moodle: ``ID number``): equal
  after stripping spaces, letter case kept. Roster rows without a value there (Canvas's
  ``Points Possible`` row, a test student) are skipped and listed.
- The grade is the result's total (points, as in ``gradebook.csv``), or scaled to ``points``
  (``score / max * points``, rounded to 2 decimals).
- A student without a grade, whose status is not ``graded`` (``kernel failed``, ``no notebook``,
  ...) or who has a roster row and no result, is left out of the file, so the import leaves
  their grade in the LMS as it is (``ungraded="skip"``), or gets 0 (``ungraded="zero"``).
- Nothing is dropped silently: results with no roster row, roster rows with no result,
  students not graded or with answers that need review are the :class:`Export`'s ``problems``,
  printed and written beside the export (:func:`write_export`).

Canvas (its gradebook import, *Grades > Import*): the columns ``Student, ID, SIS User ID, SIS
Login ID, Section`` copied from the roster, then one column named as the assignment, and a
``Points Possible`` row under the header. Moodle (*Grades > Import > CSV file*): the roster's
identifier column and one grade column. Both UTF-8 without a byte-order mark, comma-separated,
fields quoted only where they hold a comma, a quote or a line break, lines ending in CRLF.

>>> roster = "First name,Last name,ID number,Email address\\r\\nAda,Li,s1,ada@uni.edu\\r\\n"
>>> result = {"student": "s1", "exercise": "ex", "score": 3, "max_score": 4, "status": "graded", "questions": []}
>>> made = export([result], parse_roster(roster, "roster.csv"), "moodle")
>>> made.text.splitlines()
['ID number,ex', 's1,3']
>>> made.problems
[]
"""

import csv
import io
import os
import re
from collections import Counter
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from decimal import ROUND_HALF_UP, Decimal

from .status import Status

FORMATS = ("canvas", "moodle")
CANVAS_COLUMNS = ("Student", "ID", "SIS User ID", "SIS Login ID", "Section")
DEFAULT_MATCH = {"canvas": "SIS User ID", "moodle": "ID number"}
POINTS_ROW = "    Points Possible"  # as Canvas writes it in its own export, under the header
UNGRADED = ("skip", "zero")
BOM = "\ufeff"


@dataclass(frozen=True)
class Roster:
    """A roster CSV: its header, its rows (each with the line it starts on) and its file name."""

    path: str
    header: tuple[str, ...]
    rows: tuple[tuple[int, dict], ...]

    def column(self, name: str) -> str:
        """The header of column ``name`` (ValueError naming the file and the columns it has)."""
        if name in self.header:
            return name
        raise ValueError(
            f"{self.path}:1: no column {name!r} (columns: {', '.join(map(repr, self.header))}); "
            "choose the column that holds the student ids with --match"
        )


@dataclass
class Export:
    """What :func:`export` made: the file's text and what the instructor must look at."""

    text: str
    problems: list[tuple[str, str, str]] = field(default_factory=list)  # (kind, student, detail)


def parse_roster(text: str, path: str) -> Roster:
    """Read a roster's CSV text; ValueError naming ``path``, the line and the column for a file
    that is not a comma-separated table.

    A leading byte-order mark (Excel's "CSV UTF-8") is dropped.

    >>> parse_roster("Student,ID\\r\\n\\"Li, Ada\\",7\\r\\n", "r.csv").rows
    ((2, {'Student': 'Li, Ada', 'ID': '7'}),)
    >>> parse_roster("Student;ID\\r\\nAda;7\\r\\n", "r.csv")
    Traceback (most recent call last):
    ...
    ValueError: r.csv:1: the columns are separated by ';' ...
    """
    text = text.removeprefix(BOM)
    if "\x00" in text:
        raise ValueError(f"{path}: holds NUL bytes: not a CSV text file (a spreadsheet? save it as CSV UTF-8)")
    if text.lstrip().startswith("<"):
        raise ValueError(
            f"{path}:1: is an HTML or XML page, not CSV (a login page saved by mistake? download it again)"
        )
    reader = csv.reader(io.StringIO(text, newline=""), strict=True)
    rows, header, start = [], None, 1
    try:
        for record in reader:
            line, start = start, reader.line_num + 1
            if not any(cell.strip() for cell in record):
                continue
            if header is None:
                header = tuple(cell.strip() for cell in record)
                _check_header(header, path, line)
                continue
            if len(record) != len(header):
                raise ValueError(
                    f"{path}:{line}: {len(record)} fields, but the header (line 1) has {len(header)} columns"
                )
            rows.append((line, dict(zip(header, (cell.strip() for cell in record)))))
    except csv.Error as err:
        raise ValueError(f"{path}:{reader.line_num}: not valid CSV: {err}") from None
    if header is None:
        raise ValueError(f"{path}: is empty: expected a header row and a row per student")
    return Roster(path, header, tuple(rows))


def _check_header(header: tuple[str, ...], path: str, line: int) -> None:
    if len(header) == 1 and ";" in header[0]:
        raise ValueError(
            f"{path}:{line}: the columns are separated by ';' (Excel's CSV in a language with decimal commas); "
            'save the roster as "CSV UTF-8 (comma delimited)" or export it from the LMS again'
        )
    if len(header) == 1 and "\t" in header[0]:
        raise ValueError(f"{path}:{line}: the columns are separated by tabs; save the roster as CSV (comma delimited)")
    seen = {}
    for number, name in enumerate(header, 1):
        if not name:
            raise ValueError(f"{path}:{line}: column {number} has no name in the header")
        if name in seen:
            raise ValueError(f"{path}:{line}: columns {seen[name]} and {number} are both named {name!r}")
        seen[name] = number


def read_roster(path: str) -> Roster:
    """:func:`parse_roster` of the file ``path``, which must be UTF-8 text (ValueError naming it).

    >>> import tempfile
    >>> with tempfile.NamedTemporaryFile("wb", suffix=".csv", delete=False) as handle:
    ...     _ = handle.write("Student,ID\\r\\nZoë,2\\r\\n".encode("latin-1"))
    >>> read_roster(handle.name)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: ...csv:2: not UTF-8 (byte 0xeb); save the roster as CSV UTF-8
    >>> os.remove(handle.name)
    """
    with open(path, "rb") as handle:
        data = handle.read()
    if data.startswith(b"PK\x03\x04"):
        raise ValueError(f"{path}: is an Excel workbook (.xlsx), not CSV: save it as CSV UTF-8 (comma delimited)")
    try:
        text = data.decode("utf-8")
    except UnicodeDecodeError as err:
        line = data[: err.start].count(b"\n") + 1
        raise ValueError(
            f"{path}:{line}: not UTF-8 (byte {data[err.start]:#04x}); save the roster as CSV UTF-8"
        ) from None
    return parse_roster(text, path)


def grade_text(result: Mapping, points: float | None = None) -> str:
    """A result's total as the gradebook cell: points as graded, or scaled to ``points``.

    >>> grade_text({"score": 7.5, "max_score": 9}), grade_text({"score": 7.5, "max_score": 9}, points=100)
    ('7.5', '83.33')
    """
    score = Decimal(str(result["score"]))
    if points is not None:
        score = (score * Decimal(str(points)) / Decimal(str(result["max_score"]))).quantize(
            Decimal("0.01"), rounding=ROUND_HALF_UP
        )
    text = format(score.normalize(), "f")
    return "0" if text in ("-0", "") else text


def _by_student(results: Sequence[Mapping]) -> dict[str, Mapping]:
    exercises = sorted({str(r.get("exercise")) for r in results})
    if len(exercises) > 1:
        raise ValueError(f"results: the folder holds results of several exercises ({', '.join(exercises)})")
    keys = Counter(str(r.get("key_sha256"))[:12] for r in results)
    if len(keys) > 1:
        counts = ", ".join(f"{key}...: {count} result{'s' * (count != 1)}" for key, count in keys.most_common())
        raise ValueError(
            f"results: the folder holds results graded with {len(keys)} different keys ({counts}); grade the "
            "folder again with one key (a result of a student no longer handed in stays: remove it)"
        )
    return {r["student"]: r for r in results}


def export(
    results: Sequence[Mapping],
    roster: Roster,
    to: str,
    match: str | None = None,
    assignment: str | None = None,
    points: float | None = None,
    ungraded: str = "skip",
) -> Export:
    """The LMS import file for ``results`` (per-student result dicts) and ``roster``.

    ``to`` is ``"canvas"`` or ``"moodle"``; ``match`` the roster column holding the student ids
    (default :data:`DEFAULT_MATCH`); ``assignment`` the grade column's name (default the exercise
    id; for Canvas, a roster column ``<assignment> (<number>)`` is the existing assignment and
    its header is kept); ``points`` scales totals; ``ungraded`` says what a student without a
    grade gets: no row (``"skip"``) or 0 (``"zero"``).
    """
    if to not in FORMATS:
        raise ValueError(f"to: expected one of {', '.join(FORMATS)}, got {to!r}")
    if ungraded not in UNGRADED:
        raise ValueError(f"ungraded: expected one of {', '.join(UNGRADED)}, got {ungraded!r}")
    if points is not None and not points > 0:
        raise ValueError(f"points: expected a number > 0, got {points!r}")
    by_student = _by_student(results)
    key = roster.column(match or DEFAULT_MATCH[to])
    exercise = next(iter(by_student.values()), {}).get("exercise") or "grade"
    column = _assignment_column(roster, assignment or exercise) if to == "canvas" else (assignment or exercise)
    if to == "canvas":
        for name in ("Student", "ID"):
            roster.column(name)
    made = Export("")
    rows, owners = [], {}
    for line, row in roster.rows:
        student = row[key]
        if not student:
            made.problems.append(("no id in roster", "", f"{roster.path}:{line}: no {key!r}: {_who(row)}"))
            continue
        if student in owners:
            raise ValueError(f"{roster.path}:{line}: column {key!r}: {student!r} is also on line {owners[student]}")
        owners[student] = line
        result = by_student.get(student)
        if result is None:
            made.problems.append(("no submission", student, f"{roster.path}:{line}: {_who(row)}"))
            cell = "0" if ungraded == "zero" else None
        else:
            cell = _cell(result, points, ungraded, made.problems)
        if cell is None:
            continue
        if to == "canvas":
            rows.append([row.get(name, "") for name in CANVAS_COLUMNS] + [cell])
        else:
            rows.append([student, cell])
    for student in sorted(set(by_student) - set(owners)):
        made.problems.append(("not in roster", student, f"no row of {roster.path} has {key!r} = {student!r}"))
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer, lineterminator="\r\n")
    if to == "canvas":
        writer.writerow([*CANVAS_COLUMNS, column])
        maximum = points if points is not None else next(iter(by_student.values()), {}).get("max_score", "")
        writer.writerow([POINTS_ROW, "", "", "", "", grade_text({"score": maximum, "max_score": 1}) if maximum else ""])
    else:
        writer.writerow([key, column])
    writer.writerows(rows)
    made.text = buffer.getvalue()
    return made


def _assignment_column(roster: Roster, name: str) -> str:
    """The roster's header of assignment ``name`` (Canvas writes ``Name (12345)``), else ``name``."""
    for header in roster.header:
        if header == name or re.fullmatch(rf"{re.escape(name)} \(\d+\)", header):
            return header
    return name


def _who(row: Mapping) -> str:
    names = [row[k] for k in ("Student", "First name", "Last name", "Email address") if row.get(k)]
    return " ".join(names) or "(no name)"


def _cell(result: Mapping, points: float | None, ungraded: str, problems: list) -> str | None:
    student = result["student"]
    if result.get("status") != Status.GRADED:
        problems.append(("not graded", student, f"status {result.get('status')!r}: {result.get('message') or ''}"))
        return "0" if ungraded == "zero" else None
    review = [q["question"] for q in result.get("questions", []) if q.get("status") == Status.NEEDS_REVIEW]
    if review:
        problems.append(("needs review", student, "0 points until reviewed: " + " ".join(review)))
    copies = [q["question"] for q in result.get("questions", []) if q.get("fits_variant_of")]
    if copies:
        problems.append(("fits another's variant", student, " ".join(copies)))
    return grade_text(result, points)


def problems_csv(problems: Sequence[tuple[str, str, str]]) -> str:
    """The problems as CSV text: ``problem, student, detail``, one row each.

    >>> problems_csv([("no submission", "s3", "roster.csv:4: Smith, Bo")]).splitlines()
    ['problem,student,detail', 'no submission,s3,"roster.csv:4: Smith, Bo"']
    """
    buffer = io.StringIO(newline="")
    writer = csv.writer(buffer, lineterminator="\r\n")
    writer.writerow(["problem", "student", "detail"])
    writer.writerows(problems)
    return buffer.getvalue()


def check_path(out: str) -> str:
    """The file beside the export ``out`` that lists its problems.

    >>> check_path("results/ex/canvas.csv")
    'results/ex/canvas-check.csv'
    """
    stem, ext = os.path.splitext(out)
    return f"{stem}-check{ext or '.csv'}"


def write_export(
    results_dir: str,
    to: str,
    roster_path: str,
    out: str | None = None,
    **options,
) -> tuple[str, str, Export]:
    """Export the results in ``results_dir/submissions/`` for ``to``; write the file ``out``
    (default ``results_dir/<to>.csv``) and its problems beside it (:func:`check_path`).
    ``options`` are :func:`export`'s. Returns the two paths and the :class:`Export`."""
    from .results import load_results, write_atomic

    folder = os.path.join(results_dir, "submissions")
    if not os.path.isdir(folder):
        raise ValueError(f"RESULTS_DIR: {results_dir!r} holds no submissions/ folder (the --out of dynlib-grade grade)")
    results = load_results(folder)
    if not results:
        raise ValueError(f"RESULTS_DIR: {folder!r} holds no result")
    made = export(results, read_roster(roster_path), to, **options)
    out = out or os.path.join(results_dir, f"{to}.csv")
    write_atomic(out, made.text)
    write_atomic(check_path(out), problems_csv(made.problems))
    return out, check_path(out), made
