"""``dynlib-grade new``: the source notebook and spec of a new exercise, one question of each kind.

The two files build and grade as written: the source's solutions get full marks, the student
notebook built from it gets 0. Every field of the spec carries a comment saying what it does;
the notebook's cells carry the tags :mod:`dynlib.grading.build` reads (``solution``,
``student-id``), so an instructor edits the questions and keeps the shape.

>>> check_id("ex_4_1_spring")
'ex_4_1_spring'
>>> check_id("4 springs")  # doctest: +ELLIPSIS
Traceback (most recent call last):
...
ValueError: EXERCISE_ID: expected lower-case letters, digits and _ starting with a letter ...
"""

import os
import re

import nbformat

ID = re.compile(r"[a-z][a-z0-9_]{0,63}")

SPEC = """\
# The spec of exercise {id}: what each question asks for and how it is judged.
# Fields are checked (dynlib/grading/spec.py): a misspelt one is an error naming its line.
# Numbers in e-notation need a dot in YAML (1.0e-3; YAML reads 1e-3 as text).
id: {id}                    # the exercise id: the file names and Checker.load("{id}") use it
title: "Exercise {id}"      # the notebook's title
params:                     # data drawn per student from a public hash of exercise id + student id
  m_rod: {{min: 1, max: 5, step: "1/10"}}   # a number: min + k*step up to max, exact (a fraction as text is fine)
  pivot: {{choose: [end, quarter]}}   # a choice that changes the work: each student gets one word; the build
                            # runs the solution once per word, so the reference follows the student's
questions:                  # one entry per answer the notebook asks for
  - name: I_rod             # the notebook variable that holds the answer
    kind: expr              # a scalar SymPy expression
    points: 1               # what a full answer earns (default 1)
    units: kg m^2           # shown to the student; not judged
    symbols: {{m_rod: positive, L: positive}}   # every name the answer may use, with its domain
    # m_rod is a parameter: the key holds the answer in the symbol, each student is judged
    # with their own number in its place (the notebook takes it from check.params(STUDENT_ID)),
    # against the reference of their own pivot.
    tolerance: {{rtol: 1.0e-9, atol: 1.0e-12}}   # relative and absolute tolerance of the judge

  - name: R_z               # a second question: every field as above, where it applies
    kind: matrix            # a SymPy matrix
    shape: [3, 3]           # rows, columns
    points: 2               # 2 entries right of 9 earn 2*2/9 with partial: entries
    symbols: {{theta: angle}}  # domains: positive, real, angle, function (of t), or [lo, hi]
    policy:                 # how strict the judge is (defaults in dynlib/grading/spec.py)
      partial: entries      # credit per entry (none, entries, rows; probes for functions)
      floats: deny          # deny: an answer with decimal numbers (0.5 for 1/2) scores 0

  - name: eom               # the answer's variable
    kind: equation          # an sp.Eq (or an expression meaning = 0), any non-zero constant multiple
    points: 2               # full marks
    symbols: {{m: positive, k: positive, f: real, x: function, t: real}}   # x: an undefined x(t)
    mistakes:               # authored wrong answers, each with the feedback a student reads
      - expr: "Eq(f, m*Derivative(x(t), (t, 2)) - k*x(t))"   # SymPy text in the question's symbols
        feedback: >-          # what the student reads when the answer is this mistake
          the spring pulls the mass back: its force is -k x, so k x is added to m x''
        points: 0           # what this mistake earns (default 0)

  - name: F_spring          # the answer's variable
    kind: array             # numbers, compared entry by entry with the tolerance
    shape: [5]              # a vector of 5 numbers
    points: 1               # full marks
    units: N                # shown, not judged
    policy: {{partial: entries}}   # credit per number within the tolerance
    tolerance: {{rtol: 1.0e-6, atol: 1.0e-9}}   # |answer - reference| <= atol + rtol |reference|

  - name: spring_damper     # the function's name in the notebook
    kind: function          # a Python function, called by the grader on inputs the student never sees
    shape: [1]              # the shape of what it returns
    points: 2               # full marks: right on every probe
    units: N                # shown, not judged
    args:                   # each argument: a vector of `shape`, drawn uniformly in [min, max]
      - {{name: x, shape: [1], min: -0.5, max: 0.5}}
      - {{name: v, shape: [1], min: -2.0, max: 2.0}}
    probes: 8               # how many hidden inputs each student's function is called on
    policy: {{partial: probes}}   # credit per probe the function gets right
    tolerance: {{rtol: 1.0e-6, atol: 1.0e-9}}   # per returned number, as for an array
    stub: |                 # what the student notebook shows instead of the solution
      def spring_damper(x, v):
          \"\"\"The force (N) on the mass, shape (1,), at position x and velocity v (each shape (1,)).\"\"\"
          raise NotImplementedError("write your function here")
"""

CELLS = (
    (
        "markdown",
        (),
        "# Exercise {id}\n\n"
        "Five questions, one of each kind the grader judges: an expression, a matrix, an equation, "
        "numbers and a function. Replace them with your own; keep the tags of the cells "
        "(`solution`, `student-id`) and the `check(...)` cell after each answer.",
    ),
    (
        "code",
        (),
        "import numpy as np\n"
        "import sympy as sp\n"
        "from dynlib.grading import Checker\n\n"
        'check = Checker.load("{id}")\n\n'
        't = sp.symbols("t", real=True)\n'
        'm, k, L = sp.symbols("m k L", positive=True)\n'
        'f, theta = sp.symbols("f theta", real=True)\n'
        'x = sp.Function("x")(t)',
    ),
    ("code", ("student-id",), "STUDENT_ID = None  # the instructor's copy: per-student values stay symbolic"),
    ("markdown", (), "Your own numbers (they depend on your `STUDENT_ID`):"),
    ("code", (), "mine = check.params(STUDENT_ID)\nmine"),
    (
        "markdown",
        (),
        "## 1 · A moment of inertia\n\n"
        'A thin uniform rod of your mass `mine["m_rod"]` (kg) and length `L` turns about an axis '
        'perpendicular to the rod, through your `mine["pivot"]`: one end of the rod (`end`), or the '
        "point a quarter of its length from one end (`quarter`). Give its moment of inertia in `I_rod`.",
    ),
    (
        "code",
        ("solution",),
        "# BEGIN SOLUTION\n"
        'd = L / 2 if mine["pivot"] == "end" else L / 4  # the pivot\'s distance from the centre\n'
        'I_rod = mine["m_rod"] * L**2 / 12 + mine["m_rod"] * d**2  # parallel axes (3.5)\n'
        "# END SOLUTION\n"
        "I_rod",
    ),
    ("code", (), 'check("I_rod", I_rod)'),
    (
        "markdown",
        (),
        "## 2 · A rotation\n\nWrite the rotation matrix about the z axis by the angle `theta` in `R_z` (3×3).",
    ),
    (
        "code",
        ("solution",),
        "# BEGIN SOLUTION\n"
        "R_z = sp.Matrix([[sp.cos(theta), -sp.sin(theta), 0], [sp.sin(theta), sp.cos(theta), 0], [0, 0, 1]])\n"
        "# END SOLUTION\n"
        "R_z",
    ),
    ("code", (), 'check("R_z", R_z)'),
    (
        "markdown",
        (),
        "## 3 · An equation of motion\n\n"
        "A mass `m` on a spring of stiffness `k` is pushed by a force `f`; its position is `x` "
        "(a function of `t`). Write its equation of motion as an `sp.Eq` in `eom`.",
    ),
    ("code", ("solution",), "# BEGIN SOLUTION\neom = sp.Eq(f, m * x.diff(t, 2) + k * x)\n# END SOLUTION\neom"),
    ("code", (), 'check("eom", eom)'),
    (
        "markdown",
        (),
        "## 4 · Numbers\n\n"
        "The spring has $k = 50$ N/m. Give the force it exerts on the mass at the positions "
        "`x_grid` (m) below, as a NumPy array of 5 numbers in `F_spring`.",
    ),
    ("code", (), "x_grid = np.linspace(-0.1, 0.1, 5)"),
    ("code", ("solution",), "# BEGIN SOLUTION\nF_spring = -50.0 * x_grid\n# END SOLUTION\nF_spring"),
    ("code", (), 'check("F_spring", F_spring)'),
    (
        "markdown",
        (),
        "## 5 · A function\n\n"
        "A damper of 2 N s/m is added to the spring of question 4. Write `spring_damper(x, v)`, "
        "the force on the mass (N, an array of shape (1,)) at position `x` and velocity `v` "
        "(each an array of shape (1,)).",
    ),
    (
        "code",
        ("solution",),
        "# BEGIN SOLUTION\ndef spring_damper(x, v):\n    return np.array([-50.0 * x[0] - 2.0 * v[0]])\n# END SOLUTION",
    ),
    ("code", (), 'check("spring_damper", spring_damper)'),
)


def check_id(exercise_id: str) -> str:
    """``exercise_id`` if it can name an exercise (its files, its ``Checker.load``); else ValueError."""
    if not isinstance(exercise_id, str) or not ID.fullmatch(exercise_id):
        raise ValueError(
            "EXERCISE_ID: expected lower-case letters, digits and _ starting with a letter "
            f"(e.g. ex_4_1_spring), got {exercise_id!r}"
        )
    return exercise_id


def template_notebook(exercise_id: str) -> nbformat.NotebookNode:
    """The source notebook of a new exercise (solutions in cells tagged ``solution``).

    >>> nb = template_notebook("ex_a")
    >>> [c.metadata.get("tags", []) for c in nb.cells].count(["solution"]), 'Checker.load("ex_a")' in nb.cells[1].source
    (5, True)
    """
    cells = []
    for kind, tags, source in CELLS:
        text = source.replace("{id}", exercise_id)
        cell = nbformat.v4.new_markdown_cell(text) if kind == "markdown" else nbformat.v4.new_code_cell(text)
        if tags:
            cell.metadata["tags"] = list(tags)
        cells.append(cell)
    return nbformat.v4.new_notebook(
        cells=cells,
        metadata={
            "kernelspec": {"display_name": "Python 3 (ipykernel)", "language": "python", "name": "python3"},
            "language_info": {"name": "python"},
        },
    )


def write_template(exercise_id: str, src: str = "exercises/src") -> list[str]:
    """Write ``src/<id>.ipynb`` and ``src/<id>.yaml``; refuse an id already taken (either file,
    or an exercise the package already ships). Returns the two paths.

    >>> import tempfile
    >>> folder = tempfile.mkdtemp()
    >>> [os.path.basename(p) for p in write_template("ex_a", folder)]
    ['ex_a.ipynb', 'ex_a.yaml']
    >>> write_template("ex_a", folder)  # doctest: +ELLIPSIS
    Traceback (most recent call last):
    ...
    ValueError: EXERCISE_ID: .../ex_a.ipynb exists already; choose another id or edit that file
    >>> import shutil; shutil.rmtree(folder)
    """
    from .spec import public_path

    check_id(exercise_id)
    paths = [os.path.join(src, f"{exercise_id}.ipynb"), os.path.join(src, f"{exercise_id}.yaml")]
    for path in paths:
        if os.path.exists(path):
            raise ValueError(f"EXERCISE_ID: {path} exists already; choose another id or edit that file")
    if os.path.exists(public_path(exercise_id)):
        raise ValueError(
            f"EXERCISE_ID: the package already has an exercise {exercise_id!r} ({public_path(exercise_id)}); "
            "choose another id"
        )
    os.makedirs(src, exist_ok=True)
    nbformat.write(template_notebook(exercise_id), paths[0])
    with open(paths[1], "x", encoding="utf-8") as handle:
        handle.write(SPEC.format(id=exercise_id))
    return paths
