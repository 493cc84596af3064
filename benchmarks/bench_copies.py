"""What the copy pass (dynlib.grading.copies) adds to a batch of a class with variants.

    python benchmarks/bench_copies.py [--count 200] [--copied 0.3]

Builds the key of ``ex_3_3_trace_form`` (choices and numbers per student), makes ``count``
graded results as the batch writes them (each student's answers: their own variant's closed
forms from tests/test_grading_variants.py, or, for a share ``copied`` of the class, a
neighbour's), then times :func:`~dynlib.grading.copies.flag_copies` over them and checks that
every copier is flagged with the neighbour's id and no honest student is flagged. No kernel
runs: the time printed is the copy pass alone, to add to the batch's own time
(benchmarks/bench_grading.py).
"""

import argparse
import os
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [ROOT, os.path.join(ROOT, "tests")]

import sympy as sp  # noqa: E402
from test_grading_variants import EXERCISE, POINTS, SOURCE, data, honest, kind  # noqa: E402

from dynlib.grading.build import build_key  # noqa: E402
from dynlib.grading.copies import flag_copies  # noqa: E402
from dynlib.grading.serialize import to_tree  # noqa: E402
from dynlib.grading.spec import load_spec_file  # noqa: E402


def _trees(code):
    names = dict(zip(("m", "a", "m1", "m2"), sp.symbols("m a m1 m2", positive=True)))
    names.update(zip(("q1", "qd1", "q2"), sp.symbols("q1 qd1 q2", real=True)))
    space = {"sp": sp, **names}
    for line in code.values():
        exec(line, space)  # the test's own answer code, trusted
    return {q: to_tree(space[q]) for q in POINTS}


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200)
    parser.add_argument("--copied", type=float, default=0.3)
    args = parser.parse_args(argv)
    spec = load_spec_file(os.path.join(ROOT, "exercises", "src", f"{EXERCISE}.yaml")).to_dict()
    with tempfile.TemporaryDirectory():
        key = build_key(spec, SOURCE)
    students = [f"s{i:03d}" for i in range(args.count)]
    copiers = set(students[:: max(1, round(1 / args.copied))]) if args.copied else set()
    results, neighbours = [], {}
    for i, student in enumerate(students):
        whose = students[(i + 1) % len(students)] if student in copiers else student
        neighbours[student] = whose
        trees = _trees(honest(data(whose)))
        mine = data(student)
        questions = []
        for q in POINTS:
            right = kind(q, mine) == kind(q, data(whose))
            status = "correct" if right else ("partial" if q == "J_rod" else "incorrect")
            questions.append({"question": q, "status": status, "points": 0, "answer": trees[q]})
        params = {k: str(v) for k, v in mine.items()}
        results.append(
            {"student": student, "status": "graded", "seed": 0, "probes": {}, "params": params, "questions": questions}
        )
    started = time.monotonic()
    flag_copies(key, results)
    wall = time.monotonic() - started
    missed = [
        r["student"]
        for r in results
        if r["student"] in copiers
        and not any(neighbours[r["student"]] in v.get("fits_variant_of", []) for v in r["questions"])
    ]
    honest_flagged = [
        r["student"]
        for r in results
        if r["student"] not in copiers and any(v.get("fits_variant_of") for v in r["questions"])
    ]
    if missed or honest_flagged:
        print(f"FAILED: copiers not flagged {missed[:10]}; honest students flagged {honest_flagged[:10]}")
        return 1
    wrong = sum(v["status"] != "correct" for r in results for v in r["questions"])
    print(
        f"copy pass over {len(results)} results of {EXERCISE} ({len(copiers)} copiers, {wrong} wrong answers): "
        f"{wall:.1f} s; every copier flagged with the neighbour's id, no honest student flagged"
    )
    return 0


if __name__ == "__main__":
    sys.exit(main())
