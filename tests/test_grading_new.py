"""Writing a new exercise: spec errors that name the line, ``dynlib-grade new``, and GRADING.md's
"Writing an exercise" followed exactly as written (its shell commands, read from the page).
"""

import pytest

from dynlib.grading.spec import load_spec_file

SPEC = """id: ex_x
title: a test
params:
  m1: {min: 1, max: 5, step: "1/10"}
questions:
  - name: I
    kind: expr
    symbols: {M: positive, R: positive}
    mistakes:
      - expr: "M"
        feedback: "not that"
  - name: J
    kind: matrix
    shape: [2, 2]
    tolerance: {rtol: 1.0e-3}
    policy: {partial: entries}
"""


def line_of(text: str, needle: str) -> int:
    """The 1-based line of ``text`` that holds ``needle``, the last one (a duplicate is the second)."""
    return [n for n, line in enumerate(text.splitlines(), 1) if needle in line][-1]


@pytest.mark.parametrize(
    ("old", "new", "message"),
    [
        ("tolerance: {rtol", "tolerence: {rtol", "question 'J': unknown field 'tolerence' (did you mean 'tolerance'?)"),
        ("kind: matrix", "kind: matrx", "question 'J': 'kind' must be one of"),
        ("partial: entries", "partial: all", "question 'J': policy.partial must be one of"),
        ("partial: entries", "parial: entries", "question 'J': unknown field 'parial' in policy"),
        (
            "rtol: 1.0e-3",
            "rtol: 1e-3",
            "question 'J': tolerance.rtol must be a number >= 0, got '1e-3' (YAML reads 1e-3 as text: write 1.0e-3)",
        ),
        ("R: positive", "R: posit", "question 'I': symbol 'R': domain must be one of"),
        ('feedback: "not that"', 'fedback: "not that"', "question 'I': mistakes[0]: unknown field 'fedback'"),
        ('- expr: "M"', "- expr: 3", "question 'I': mistakes[0]: 'expr' must be text, got 3"),
        ('step: "1/10"', 'step: "x"', "params.m1: 'step' must be a number"),
        ("title: a test", "titel: a test", "unknown field 'titel' (did you mean 'title'?)"),
        ("name: J", "name: I", "question 'I': duplicate name"),
    ],
)
def test_a_spec_error_names_the_field_and_its_line(tmp_path, old, new, message):
    text = SPEC.replace(old, new)
    path = tmp_path / "ex_x.yaml"
    path.write_text(text, encoding="utf-8")
    with pytest.raises(ValueError) as error:
        load_spec_file(str(path))
    assert str(error.value).startswith(f"{path}:{line_of(text, new)}: {message}"), str(error.value)


@pytest.mark.parametrize(
    ("old", "new", "line", "message"),
    [
        ("shape: [2, 2]", "shape: [2, 2", 15, "YAML syntax: expected ',' or ']', but got ':' (while parsing a flow"),
        ("    kind: matrix", "\tkind: matrix", 13, "YAML syntax: found character '\\t' that cannot start any token"),
        (
            "    shape: [2, 2]\n",
            "    shape: [2, 2]\n    shape: [3, 3]\n",
            15,
            "field 'shape' is written twice (also line 14)",
        ),
    ],
)
def test_yaml_syntax_and_a_field_written_twice_name_the_line(tmp_path, old, new, line, message):
    path = tmp_path / "ex_x.yaml"
    path.write_text(SPEC.replace(old, new), encoding="utf-8")
    with pytest.raises(ValueError) as error:
        load_spec_file(str(path))
    assert str(error.value).startswith(f"{path}:{line}: {message}"), str(error.value)
