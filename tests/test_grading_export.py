"""``dynlib-grade export``: a results folder as Canvas's and Moodle's gradebook import files.

The expected files are written out by hand from the layouts the LMSs document (GRADING.md,
"To the LMS"): Canvas's ``Student, ID, SIS User ID, SIS Login ID, Section`` then the assignment,
with a ``Points Possible`` row; Moodle's identifier column and one grade column; UTF-8 without
a byte-order mark, CRLF, quotes only where a field needs them. The class-size case writes 120
result files the way the batch does (fields the export reads), not by grading a class again.
"""

import json
import os

import pytest

from dynlib.grading.cli import main
from dynlib.grading.export import export, parse_roster

CANVAS_ROSTER = (
    "Student,ID,SIS User ID,SIS Login ID,Section,ex_a (4521),Current Score\r\n"
    "    Points Possible,,,,,9.00,\r\n"
    '"Li, Ada",101,s1,ada,Sec 1,,\r\n'
    '"王, 小明",102,s2,xiaoming,Sec 1,,\r\n'
    '"Smith, ""Bo""",103,s3,bo,Sec 2,,\r\n'
    "Test Student,104,,,Sec 1,,\r\n"
    '"Ng, Cy",105,s5,cy,Sec 2,,\r\n'
)
MOODLE_ROSTER = (
    "First name,Last name,ID number,Institution,Department,Email address\r\n"
    "Ada,Li,s1,Uni,ME,ada@uni.edu\r\n"
    "小明,王,s2,Uni,ME,xm@uni.edu\r\n"
    "Bo,Smith,s3,Uni,ME,bo@uni.edu\r\n"
)


def result(student, score, status="graded", review=(), copied=(), max_score=9, exercise="ex_a"):
    """A per-student result as the batch writes it (the fields an export reads)."""
    questions = [
        {
            "question": name,
            "points": 0,
            "max_points": 1,
            "status": "needs review" if name in review else "correct",
            "fits_variant_of": ["s9"] if name in copied else [],
        }
        for name in ("q1", "q2")
    ]
    return {
        "student": student,
        "exercise": exercise,
        "score": score,
        "max_score": max_score,
        "status": status,
        "message": "" if status == "graded" else "the kernel did not start",
        "questions": questions,
    }


def write_results(folder, results):
    os.makedirs(os.path.join(folder, "submissions"), exist_ok=True)
    for r in results:
        with open(os.path.join(folder, "submissions", f"{r['student']}.json"), "w", encoding="utf-8") as handle:
            json.dump(r, handle)


def run_cli(capsys, *argv):
    code = main(list(argv))
    out, err = capsys.readouterr()
    return code, out, err


def export_cli(capsys, folder, to, *extra):
    """``dynlib-grade export FOLDER --to TO --roster FOLDER/roster.csv EXTRA...``: (status, stdout, stderr)."""
    return run_cli(capsys, "export", str(folder), "--to", to, "--roster", str(folder / "roster.csv"), *extra)


def test_canvas_layout_by_hand(tmp_path, capsys):
    """Column names and order, the Points Possible row, the existing assignment's header,
    quoting, UTF-8 without BOM, CRLF; s5 (kernel failed) has no row; s4 (not in the roster),
    s5 and the test student are listed."""
    failed = result("s5", 0, status="kernel failed")
    write_results(tmp_path, [result("s1", 7.5), result("s2", 9), result("s3", 0), failed, result("s4", 3)])
    (tmp_path / "roster.csv").write_text(CANVAS_ROSTER, encoding="utf-8", newline="")
    code, out, err = export_cli(capsys, tmp_path, "canvas")
    assert code == 0, err
    assert (tmp_path / "canvas.csv").read_bytes() == (
        "Student,ID,SIS User ID,SIS Login ID,Section,ex_a (4521)\r\n"
        "    Points Possible,,,,,9\r\n"
        '"Li, Ada",101,s1,ada,Sec 1,7.5\r\n'
        '"王, 小明",102,s2,xiaoming,Sec 1,9\r\n'
        '"Smith, ""Bo""",103,s3,bo,Sec 2,0\r\n'
    ).encode()
    check = (tmp_path / "canvas-check.csv").read_text(encoding="utf-8")
    assert "not in roster,s4," in check and "not graded,s5,status 'kernel failed'" in check
    assert "no id in roster,," in check and "Test Student" in check
    assert "not in roster: s4" in err and "not graded: s5" in err
    assert "wrote " in out and "(3 students)" in out


def test_moodle_layout_by_hand(tmp_path, capsys):
    """Moodle: the identifier column (here Email address, by --match) and one grade column,
    named by --assignment; scaled to 100 points; a roster row without result has no row and is listed."""
    write_results(tmp_path, [result("ada@uni.edu", 7.5), result("xm@uni.edu", 3)])
    (tmp_path / "roster.csv").write_text(MOODLE_ROSTER, encoding="utf-8", newline="")
    code, out, err = run_cli(
        capsys, "export", str(tmp_path), "--to", "moodle", "--roster", str(tmp_path / "roster.csv"),
        "--match", "Email address", "--assignment", "Exercise 3.1", "--points", "100",
        "--out", str(tmp_path / "m.csv"),
    )  # fmt: skip
    assert code == 0, err
    # 7.5/9*100 = 83.333.. -> 83.33; 3/9*100 = 33.33
    assert (tmp_path / "m.csv").read_bytes() == (
        b"Email address,Exercise 3.1\r\nada@uni.edu,83.33\r\nxm@uni.edu,33.33\r\n"
    )
    assert "no submission: bo@uni.edu" in err
    assert "no submission,bo@uni.edu," in (tmp_path / "m-check.csv").read_text(encoding="utf-8")


def test_ungraded_zero_and_review_flags():
    roster = parse_roster(MOODLE_ROSTER, "r.csv")
    made = export(
        [result("s1", 4, review=("q2",), copied=("q1",)), result("s2", 0, status="no notebook")],
        roster,
        "moodle",
        ungraded="zero",
    )
    assert made.text == "ID number,ex_a\r\ns1,4\r\ns2,0\r\ns3,0\r\n"  # s3: no submission
    kinds = {(kind, student) for kind, student, _ in made.problems}
    assert kinds == {
        ("needs review", "s1"),
        ("fits another's variant", "s1"),
        ("not graded", "s2"),
        ("no submission", "s3"),
    }


def test_class_size(tmp_path, capsys):
    """120 results; a roster of 118 of them plus 3 who handed in nothing: every row's grade is the
    result's score, 2 results are listed as not in the roster, 3 roster rows as without submission,
    and the 7 who timed out as not graded (neither of these has a row)."""
    students = [f"u{n:04d}" for n in range(120)]
    results = [
        result(s, n % 10 - (n % 10) / 4, status="graded" if n % 17 else "timeout") for n, s in enumerate(students)
    ]
    write_results(tmp_path, results)
    lines = ["Student,ID,SIS User ID,SIS Login ID,Section"]
    roster_ids = students[:118] + ["late1", "late2", "late3"]
    for n, sid in enumerate(roster_ids):
        lines.append(f'"Name{n}, Given",{5000 + n},{sid},{sid}@x,S{n % 3}')
    (tmp_path / "roster.csv").write_text("\r\n".join(lines) + "\r\n", encoding="utf-8")
    code, out, err = run_cli(
        capsys, "export", str(tmp_path), "--to", "canvas", "--roster", str(tmp_path / "roster.csv")
    )
    assert code == 0, err
    rows = (tmp_path / "canvas.csv").read_bytes().decode("utf-8").split("\r\n")
    assert rows[0] == "Student,ID,SIS User ID,SIS Login ID,Section,ex_a"
    assert rows[1] == "    Points Possible,,,,,9" and rows[-1] == ""
    body = rows[2:-1]
    graded = [n for n in range(118) if n % 17]
    assert len(body) == len(graded) == 118 - 7
    for n, line in zip(graded, body):
        expected = f"{n % 10 * 0.75:g}"  # n%10 - (n%10)/4 = 0.75 (n%10)
        assert line == f'"Name{n}, Given",{5000 + n},u{n:04d},u{n:04d}@x,S{n % 3},{expected}'
    assert err.count("not in roster:") == 2 and "u0118" in err and "u0119" in err
    assert err.count("no submission:") == 3
    assert err.count("not graded:") == len([n for n in range(118) if n % 17 == 0])


@pytest.mark.parametrize(
    ("roster", "message"),
    [
        (
            "Student,ID,Section\r\nAda,1,A\r\n",
            "roster.csv:1: no column 'SIS User ID' (columns: 'Student', 'ID', 'Section')",
        ),
        (
            "Student,ID,SIS User ID\r\nAda,1,s1\r\nBo,2,s2\r\nCy,3,s1\r\n",
            "roster.csv:4: column 'SIS User ID': 's1' is also on line 2",
        ),
        ("Student;ID;SIS User ID\r\nAda;1;s1\r\n", "roster.csv:1: the columns are separated by ';'"),
        ("Student\tID\tSIS User ID\r\nAda\t1\ts1\r\n", "roster.csv:1: the columns are separated by tabs"),
        ("Student,ID,SIS User ID\r\nAda,1,s1\r\nBo,2\r\n", "roster.csv:3: 2 fields, but the header (line 1) has 3"),
        ("Student,ID,ID\r\nAda,1,2\r\n", "roster.csv:1: columns 2 and 3 are both named 'ID'"),
        ('Student,ID,SIS User ID\r\n"Ada,1,s1\r\n', "roster.csv:2: not valid CSV"),
        ("", "roster.csv: is empty"),
        ("<!DOCTYPE html>\n<html><body>Log in</body></html>\n", "roster.csv:1: is an HTML or XML page, not CSV"),
    ],
)
def test_bad_roster(tmp_path, capsys, roster, message):
    write_results(tmp_path, [result("s1", 1)])
    (tmp_path / "roster.csv").write_text(roster, encoding="utf-8", newline="")
    code, out, err = run_cli(
        capsys, "export", str(tmp_path), "--to", "canvas", "--roster", str(tmp_path / "roster.csv")
    )
    assert code == 1 and message in err, err
    assert not (tmp_path / "canvas.csv").exists()


@pytest.mark.parametrize(
    ("data", "message"),
    [
        (b"PK\x03\x04\x14\x00\x06\x00", "roster.csv: is an Excel workbook (.xlsx), not CSV"),
        (b"Student,ID\r\nAda,1\r\n" + "Zoë,2\r\n".encode("latin-1"), "roster.csv:3: not UTF-8 (byte 0xeb)"),
        (b"Student,ID\x00\x00", "roster.csv: holds NUL bytes"),
    ],
)
def test_not_a_csv(tmp_path, capsys, data, message):
    write_results(tmp_path, [result("s1", 1)])
    (tmp_path / "roster.csv").write_bytes(data)
    code, out, err = run_cli(
        capsys, "export", str(tmp_path), "--to", "moodle", "--roster", str(tmp_path / "roster.csv")
    )
    assert code == 1 and message in err, err


def test_bom_roster_is_read(tmp_path, capsys):
    """Excel's "CSV UTF-8" starts with a byte-order mark: the first column is still 'First name'."""
    write_results(tmp_path, [result("Ada", 2)])
    (tmp_path / "roster.csv").write_bytes(b"\xef\xbb\xbf" + MOODLE_ROSTER.encode())
    code, out, err = run_cli(
        capsys,
        "export",
        str(tmp_path),
        "--to",
        "moodle",
        "--roster",
        str(tmp_path / "roster.csv"),
        "--match",
        "First name",
    )
    assert code == 0, err
    assert (tmp_path / "moodle.csv").read_bytes() == b"First name,ex_a\r\nAda,2\r\n"


def test_bad_results_folder(tmp_path, capsys):
    (tmp_path / "roster.csv").write_text(MOODLE_ROSTER, encoding="utf-8")
    code, _, err = export_cli(capsys, tmp_path, "moodle")
    assert code == 1 and "holds no submissions/ folder" in err
    write_results(tmp_path, [result("s1", 1), result("s2", 1, exercise="ex_b")])
    code, _, err = export_cli(capsys, tmp_path, "moodle")
    assert code == 1 and "several exercises (ex_a, ex_b)" in err


def test_results_of_two_keys_are_refused():
    old, new = {**result("s1", 1), "key_sha256": "a" * 64}, {**result("s2", 1), "key_sha256": "b" * 64}
    with pytest.raises(
        ValueError, match=r"2 different keys \(bbbbbbbbbbbb\.\.\.: 2 results, aaaaaaaaaaaa\.\.\.: 1 result\)"
    ):
        export([old, new, {**result("s3", 2), "key_sha256": "b" * 64}], parse_roster(MOODLE_ROSTER, "r.csv"), "moodle")
