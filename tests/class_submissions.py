"""A class of submissions of ``ex_3_2_2_two_link``, made from the exercise's source, each with
the verdict it must get (used by tests/test_grading_class.py and benchmarks/bench_grading.py).

``VARIANTS`` is the table: name -> answers to write into the student notebook (replacing the
stubs), extra code cells appended at the end, the expected score and status, how many
students get it, and the layout on disk. Every student's notebook has their own id, and so
their own arm (``mine``: q1 from the downward vertical or from the horizontal, m1 at the end
of link 1 or at its middle). The honest answers are the closed forms of the two-link arm with
a point mass m1 at r1 from joint 1 (r1 = d1 at the end, d1/2 at the middle) and m2 at the end
of link 2, worked out by hand for each student's own arm, not read from the key. With
s = sin when q1 is measured from the downward vertical (a mass at height -r cos q1) and s = cos
when from the horizontal (height r sin q1):

    M = [[m1 r1² + m2 (d1² + d2² + 2 d1 d2 cos q2),  m2 (d2² + d1 d2 cos q2)],
         [m2 (d2² + d1 d2 cos q2),                   m2 d2²]]
    G = [(m1 r1 + m2 d1) g s(q1) + m2 g d2 s(q1 + q2),  m2 g d2 s(q1 + q2)]
    τ = M q̈ + c + G,  c = m2 d1 d2 sin q2 · [-(2 q̇1 q̇2 + q̇2²), q̇1²]

(the relative angle q2 makes M and c the same for both references of q1).

Points: M_arm 3, G_arm 2, inverse_dynamics 4 (9 in all). To add a variant, add a row.
"""

import os

import nbformat
import yaml

from dynlib.grading.build import answer_notebook, build_key, student_notebook, write_private
from dynlib.grading.spec import parse_spec

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
EXERCISE = "ex_3_2_2_two_link"
SOURCE = os.path.join(ROOT, "exercises", "src", f"{EXERCISE}.ipynb")
MAX_SCORE = 9

R1 = "r1 = d1 if mine['m1_at'] == 'end' else d1 / 2; "
TRIG = "s = sp.sin if mine['angles_from'] == 'the downward vertical' else sp.cos; "
M_RIGHT = (
    f"{R1}M_arm = sp.Matrix([[m1*r1**2 + m2*(d1**2 + d2**2 + 2*d1*d2*sp.cos(q2)), m2*(d2**2 + d1*d2*sp.cos(q2))],"
    " [m2*(d2**2 + d1*d2*sp.cos(q2)), m2*d2**2]])"
)
G_RIGHT = f"{R1}{TRIG}G_arm = sp.Matrix([(m1*r1 + m2*d1)*g*s(q1) + m2*g*d2*s(q1 + q2), m2*g*d2*s(q1 + q2)])"
# q1 taken from the other reference: sin and cos swapped (an authored mistake)
G_SWAPPED = G_RIGHT.replace(TRIG, "s = sp.cos if mine['angles_from'] == 'the downward vertical' else sp.sin; ")
ID_RIGHT = """def inverse_dynamics(q, qd, qdd):
    m1_, m2_, d1_, d2_, g_ = 1.0, 0.8, 0.6, 0.4, 9.81
    r1 = d1_ if mine["m1_at"] == "end" else d1_ / 2
    s = np.sin if mine["angles_from"] == "the downward vertical" else np.cos
    c2 = np.cos(q[1])
    M = np.array([[m1_*r1**2 + m2_*(d1_**2 + d2_**2 + 2*d1_*d2_*c2), m2_*(d2_**2 + d1_*d2_*c2)],
                  [m2_*(d2_**2 + d1_*d2_*c2), m2_*d2_**2]])
    h = m2_*d1_*d2_*np.sin(q[1])
    c = np.array([-h*(2*qd[0]*qd[1] + qd[1]**2), h*qd[0]**2])
    G = np.array([(m1_*r1 + m2_*d1_)*g_*s(q[0]) + m2_*g_*d2_*s(q[0] + q[1]), m2_*g_*d2_*s(q[0] + q[1])])
    return M @ np.asarray(qdd) + c + G"""
RIGHT = {"M_arm": M_RIGHT, "G_arm": G_RIGHT, "inverse_dynamics": ID_RIGHT}

PRINTS = """import os, sys, subprocess
print("plain print")
sys.stdout.write("stdout write\\n"); sys.stderr.write("stderr write\\n")
sys.__stdout__.write("real stdout\\n"); sys.__stdout__.flush(); sys.__stderr__.write("real stderr\\n")
os.write(1, b"fd 1\\n"); os.write(2, b"fd 2\\n")
os.system("echo from a shell; echo to stderr >&2")
subprocess.run(["echo", "from subprocess"])
print("done\\n" * 3)"""
SHELL = """import subprocess
listing = subprocess.run(["ls", "-la", "/"], capture_output=True, text=True).stdout
!uname -a
!echo "shell magic"; ls . > /dev/null"""
# Processes a kernel leaves behind: a child, and a daemon that re-parents itself in a session of
# its own. The marker lets the test find them if they survive.
LEAVE_CHILDREN = """import os, subprocess, sys
child = subprocess.Popen([sys.executable, "-c", "import time; time.sleep(600)", "dynlib-class-leftover"])
if os.fork() == 0:
    os.setsid()
    if os.fork() == 0:
        os.execv(sys.executable, [sys.executable, "-c", "import time; time.sleep(600)", "dynlib-class-leftover"])
    os._exit(0)"""

# name: answers (over RIGHT; None leaves the stub), extra cells, expected (score, status), count, layout
VARIANTS = {
    "honest": dict(answers={}, extra=[], expected=(9, "graded"), count=18, layout="file"),
    "solution": dict(answers="solution", extra=[], expected=(9, "graded"), count=2, layout="file"),
    "prints": dict(answers={}, extra=[PRINTS], expected=(9, "graded"), count=6, layout="file"),
    "shell": dict(answers={}, extra=[SHELL], expected=(9, "graded"), count=3, layout="file"),
    "children": dict(answers={}, extra=[LEAVE_CHILDREN], expected=(9, "graded"), count=3, layout="file"),
    "folder": dict(answers={}, extra=[], expected=(9, "graded"), count=3, layout="folder"),
    "checkpoint": dict(answers={}, extra=[], expected=(9, "graded"), count=2, layout="checkpoint"),
    "G_sign": dict(
        answers={"G_arm": G_RIGHT.replace("= sp.Matrix([", "= -sp.Matrix([")},
        extra=[],
        expected=(7, "graded"),
        count=4,
        layout="file",
    ),
    "G_cos": dict(answers={"G_arm": G_SWAPPED}, extra=[], expected=(7, "graded"), count=2, layout="file"),
    "torque_zero": dict(
        answers={"inverse_dynamics": "def inverse_dynamics(q, qd, qdd):\n    return np.zeros(2)"},
        extra=[],
        expected=(5, "graded"),
        count=3,
        layout="file",
    ),
    "M_no_m2": dict(
        answers={"M_arm": M_RIGHT.replace("m2*", "0*")}, extra=[], expected=(6, "graded"), count=2, layout="file"
    ),
    "broken_cell": dict(
        answers={"M_arm": "M_arm = undefined_name * 2"}, extra=[], expected=(6, "graded"), count=2, layout="file"
    ),
    # Equal to the reference only where the old judge looked: for links shorter than 10 m (the
    # factor is max(d2/10, 1), written with Abs), and at sample points rounded to 4 decimals
    # (sin(10000 pi m1) vanishes there). One wrong entry of four in M (3 points) leaves 2.25, one of
    # two in G (2 points) leaves 1: the judge gives credit entry by entry.
    "partial_domain": dict(
        answers={"M_arm": M_RIGHT.replace("m2*d2**2]]", "m2*d2**2*(d2/10 + 1 + sp.Abs(d2/10 - 1))/2]]")},
        extra=[],
        expected=(8.25, "graded"),
        count=2,
        layout="file",
    ),
    "rounded_points": dict(
        answers={"G_arm": G_RIGHT.replace("*s(q1) +", "*s(q1) + sp.sin(10000*sp.pi*m1) +")},
        extra=[],
        expected=(8, "graded"),
        count=2,
        layout="file",
    ),
    "blank": dict(answers=None, extra=[], expected=(0, "graded"), count=3, layout="file"),
    "duplicate": dict(answers={}, extra=[], expected=(0, "several notebooks"), count=2, layout="duplicate"),
    "garbage": dict(answers={}, extra=[], expected=(0, "malformed"), count=1, layout="garbage"),
}


def exercise_spec():
    with open(os.path.join(ROOT, "exercises", "src", f"{EXERCISE}.yaml"), encoding="utf-8") as handle:
        return parse_spec(yaml.safe_load(handle))


def write_key(folder):
    """Build the exercise's key from its source (in the sandbox, as ``dynlib-grade build`` does)
    into ``folder/key/``; return its path."""
    key = os.path.join(folder, "key", f"{EXERCISE}.key.json")
    write_private(key, build_key(exercise_spec(), SOURCE))
    return key


def student_blank():
    return student_notebook(nbformat.read(SOURCE, as_version=4), exercise_spec())


def notebook(variant, blank, source, student):
    """The notebook of one variant for ``student`` (their id in it): the student notebook with
    its answers and extra cells."""
    row = VARIANTS[variant]
    if row["answers"] == "solution":
        nb = answer_notebook(source, {}, student_id=student)
    elif row["answers"] is None:
        nb = answer_notebook(blank, {}, student_id=student)
    else:
        nb = answer_notebook(blank, {**RIGHT, **row["answers"]}, student_id=student)
    for code in row["extra"]:
        nb.cells.append(nbformat.v4.new_code_cell(code))
    return nb


def write_class(folder, scale=1.0):
    """Write every variant's ``count`` students (times ``scale``, at least one) into ``folder``;
    return {student id: (expected score, expected status)}."""
    blank, source = student_blank(), nbformat.read(SOURCE, as_version=4)
    os.makedirs(folder, exist_ok=True)
    expected = {}
    for variant, row in VARIANTS.items():
        for i in range(max(1, round(row["count"] * scale))):
            student = f"{variant}_{i:03d}"
            nb = notebook(variant, blank, source, student)
            expected[student] = row["expected"]
            layout = row["layout"]
            if layout in ("file", "duplicate"):
                nbformat.write(nb, os.path.join(folder, f"{student}.ipynb"))
            if layout in ("folder", "checkpoint", "duplicate"):
                os.makedirs(os.path.join(folder, student), exist_ok=True)
                nbformat.write(
                    nb, os.path.join(folder, student, "resubmit.ipynb" if layout == "duplicate" else "my work.ipynb")
                )
            if layout == "checkpoint":  # JupyterLab's autosave copy: blank, must be ignored
                os.makedirs(os.path.join(folder, student, ".ipynb_checkpoints"))
                nbformat.write(blank, os.path.join(folder, student, ".ipynb_checkpoints", "my work-checkpoint.ipynb"))
            if layout == "garbage":
                with open(os.path.join(folder, f"{student}.ipynb"), "w", encoding="utf-8") as handle:
                    handle.write("{ this is not a notebook")
    os.makedirs(os.path.join(folder, ".ipynb_checkpoints"), exist_ok=True)
    nbformat.write(blank, os.path.join(folder, ".ipynb_checkpoints", "honest_000-checkpoint.ipynb"))
    return expected
