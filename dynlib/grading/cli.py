"""The ``dynlib-grade`` command.

    dynlib-grade build [--src exercises/src] [--student exercises] [--key exercises/_key]
    dynlib-grade grade KEY SUBMISSIONS --out RESULTS [--jobs 2] [--seed N] [--gradescope FILE] [--language zh_CN]
        [--kernels auto|exec|zygote]
    dynlib-grade validate NOTEBOOK [--spec PUBLIC.json] [--language zh_CN]
    dynlib-grade gradescope KEY --out autograder.zip [--language zh_CN]
    dynlib-grade report RESULTS [--language zh_CN]

``--language`` (``en``, ``zh_CN``) is the language of what a student reads: for ``validate``
by default the notebook's (its marker, :mod:`dynlib.grading.i18n`); for ``grade`` and
``gradescope`` the language of the feedback on a notebook that carries no marker (a marked
notebook's feedback is in its own language).
    dynlib-grade export RESULTS --to canvas|moodle --roster ROSTER.csv [--match COLUMN] [--assignment NAME]
        [--points N] [--ungraded skip|zero] [--out FILE]
    dynlib-grade new EXERCISE_ID [--src exercises/src]

Exit status: 0 on success; 1 when something could not be done (a message says what);
``validate`` exits 1 when the notebook has a cell that fails, an answer of the wrong form or
the placeholder ``STUDENT_ID``; ``grade`` exits 130 when stopped by SIGINT or SIGTERM (the
results so far are kept: run it again to resume).
"""

import argparse
import json
import os
import sys
from collections.abc import Mapping

from .i18n import normalize, resolve, translate
from .starter import STARTERS
from .status import Status


def _limits(args):
    limits = {}
    for name in ("cell_seconds", "total_seconds", "memory_mb", "output_kb"):
        value = getattr(args, name, None)
        if value is not None:
            limits[name] = value
    return limits


def cmd_build(args: argparse.Namespace) -> int:
    from .build import build
    from .sandbox import check_kernel_dynlib

    if not args.no_key:
        check_kernel_dynlib()
    only = set(args.only) if args.only else None
    built = build(args.src, args.student, args.key, only=only, with_key=not args.no_key)
    print(f"built {len(built)} exercises")
    return 0 if built else 1


def cmd_grade(args: argparse.Namespace) -> int:
    from .batch import Batch
    from .results import gradescope

    if not os.path.isfile(args.key):
        print(f"dynlib-grade: no key file {args.key!r} (run dynlib-grade build first)", file=sys.stderr)
        return 1
    if not os.path.isdir(args.submissions):
        print(f"dynlib-grade: no submissions folder {args.submissions!r}", file=sys.stderr)
        return 1
    from .batch import Interrupted
    from .sandbox import capabilities

    sandbox = capabilities()
    if not sandbox["own_user"] or not sandbox["namespaces"]:
        missing = (
            " (bubblewrap is not installed: apt-get install bubblewrap)"
            if os.geteuid() == 0 and not sandbox.get("bwrap")
            else ""
        )
        print(
            "dynlib-grade: warning: submissions will run with "
            + (
                "your own rights"
                if not sandbox["own_user"]
                else "their own user id but no private mounts, process namespace or network isolation" + missing
            )
            + "; see the security section of exercises/GRADING.md",
            file=sys.stderr,
        )
    batch = Batch(
        args.key,
        args.submissions,
        args.out,
        jobs=args.jobs,
        limits=_limits(args),
        seed=args.seed,
        language=args.language,
        start=None if args.kernels == "auto" else args.kernels,
    )
    try:
        timing = batch.run()
    except Interrupted as err:
        print(
            f"dynlib-grade: {err}: every kernel was ended; the results so far are in {args.out}; "
            "run the same command again to resume",
            file=sys.stderr,
        )
        return 130
    print(f"results in {args.out}: gradebook.csv, submissions/, gradescope/")
    print("time spent (seconds, summed over submissions): " + ", ".join(f"{k} {v:.1f}" for k, v in timing.items()))
    if args.gradescope:
        from .results import load_results, write_json

        results = load_results(os.path.join(args.out, "submissions"))
        if len(results) != 1:
            print("dynlib-grade: --gradescope needs exactly one submission", file=sys.stderr)
            return 1
        write_json(args.gradescope, gradescope(results[0]))
    return 0


def cmd_validate(args: argparse.Namespace) -> int:
    from .checker import PLACEHOLDER_ID, public_checks, public_sample
    from .runner import run
    from .sandbox import check_kernel_dynlib

    language = resolve(args.language, args.notebook)

    def say(mark, text):
        print(f"{mark}{translate(text, language)}")

    spec_path = args.spec or _find_public_spec(args.notebook)
    if spec_path is None:
        print("dynlib-grade: cannot tell which exercise this notebook is; pass --spec", file=sys.stderr)
        return 1
    with open(spec_path, encoding="utf-8") as handle:
        public = json.load(handle)
    questions = public["questions"]
    calls = {q["name"]: [public_sample(q["args"])] for q in questions if q["kind"] == "function"}
    job = {
        "notebook": args.notebook,
        "names": [q["name"] for q in questions if q["kind"] != "function"],
        "calls": calls,
        "files": {os.path.basename(spec_path): json.dumps(public)},
        "limits": _limits(args),
    }
    check_kernel_dynlib()
    say("", f"running {args.notebook} from top to bottom in a fresh kernel ...")
    result = run(job)
    if result["status"] != Status.OK:
        say("✗ ", f"the notebook could not be run: {result['status']} {result.get('message') or ''}")
        return 1
    failed = [c for c in result["cells"] if c["status"] != Status.OK]
    for cell in failed:
        say("✗ ", f"the cell starting {cell.get('line', '')!r} {describe_failure(cell)}")
    bad = bool(failed)
    payload = result["payload"]
    if payload.get("student_id") == PLACEHOLDER_ID:
        bad = True
        say(
            "✗ ",
            f"STUDENT_ID is still {PLACEHOLDER_ID!r}: set it to your student id (your parameters "
            "and the grading of your notebook depend on it)",
        )
    for q in questions:
        tree = (
            (payload["calls"].get(q["name"]) or [["Unanswered"]])[0]
            if q["kind"] == "function"
            else payload["answers"].get(q["name"], ["Unanswered"])
        )
        broke = [c for c in failed if q["name"] in c.get("sets", ())]
        if tree == ["Unanswered"] and broke:
            bad = True
            say(f"{q['name']}: ✗ ", f"not set, because the cell starting {broke[0].get('line', '')!r} failed")
            continue
        for good, text in public_checks(q, tree):
            bad |= not good
            say(f"{q['name']}: {'✓' if good else '✗'} ", text)
    say("", "form checks only: correctness is decided when your notebook is graded")
    return 1 if bad else 0


def describe_failure(cell: Mapping) -> str:
    """``raised NameError: name 'x' is not defined`` or ``ran out of time``, for one cell record."""
    if cell["status"] == Status.TIMEOUT:
        return "ran out of time"
    return f"raised {cell.get('error', 'an error')}: {cell.get('message', '')}".rstrip(": ")


def cmd_gradescope(args: argparse.Namespace) -> int:
    from .gradescope import build_autograder

    if not os.path.isfile(args.key):
        print(f"dynlib-grade: no key file {args.key!r} (run dynlib-grade build first)", file=sys.stderr)
        return 1
    names = build_autograder(args.key, args.out, language=normalize(args.language))
    print(
        f"wrote {args.out} ({', '.join(names)}); it holds the key: keep it private. "
        "Upload it on Gradescope (exercises/GRADING.md, section Gradescope)"
    )
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from .report import write_report

    page = write_report(args.results, language=args.language)
    print(f"wrote {page} (open it in a browser; it needs no network) and {os.path.dirname(page)}/reviews-todo.csv")
    return 0


def _find_public_spec(notebook):
    """The public spec of the exercise whose ``Checker.load("<id>")`` the notebook calls."""
    from .spec import public_path

    with open(notebook, encoding="utf-8", errors="replace") as handle:
        text = handle.read()
    folder = os.path.dirname(public_path("x"))
    for name in sorted(os.listdir(folder)):
        exercise = name[: -len(".public.json")]
        if name.endswith(".public.json") and exercise in text:
            return os.path.join(folder, name)
    return None


def cmd_export(args: argparse.Namespace) -> int:
    from .export import write_export

    out, check, made = write_export(
        args.results,
        args.to,
        args.roster,
        args.out,
        match=args.match,
        assignment=args.assignment,
        points=args.points,
        ungraded=args.ungraded,
    )
    for kind, student, detail in made.problems:
        print(f"dynlib-grade: {kind}: {student or '-'}: {detail}", file=sys.stderr)
    rows = made.text.count("\r\n") - (2 if args.to == "canvas" else 1)
    print(f"wrote {out} ({rows} students) and {check} ({len(made.problems)} to look at)")
    return 0


def cmd_new(args: argparse.Namespace) -> int:
    from .template import write_template

    for path in write_template(args.exercise_id, args.src):
        print(f"wrote {path}")
    print("edit them, then: dynlib-grade build (exercises/GRADING.md, section Writing an exercise)")
    return 0


def parser() -> argparse.ArgumentParser:
    p = argparse.ArgumentParser(prog="dynlib-grade", description="Build, grade and validate exercise notebooks.")
    sub = p.add_subparsers(dest="command", required=True)

    b = sub.add_parser("build", help="sources with solutions -> student notebooks + grading keys")
    b.add_argument("--src", default="exercises/src")
    b.add_argument("--student", default="exercises")
    b.add_argument("--key", default="exercises/_key")
    b.add_argument("--only", nargs="*", help="exercise ids to build (default: all)")
    b.add_argument("--no-key", action="store_true", help="student notebooks only (no kernel needed)")
    b.set_defaults(func=cmd_build)

    g = sub.add_parser("grade", help="grade a folder of submitted notebooks")
    g.add_argument("key", help="the exercise's key, e.g. exercises/_key/ex_3_1_inertia.key.json")
    g.add_argument("submissions", help="folder of <student>.ipynb (or <student>/<notebook>.ipynb)")
    g.add_argument("--out", required=True, help="results folder (kept between runs: grading resumes)")
    g.add_argument("--jobs", type=int, default=2, help="kernels run at once")
    g.add_argument("--seed", type=int, help="sampling seed (default: derived from the key)")
    g.add_argument("--gradescope", help="also write this single submission's Gradescope results.json here")
    g.add_argument("--language", help="the feedback's language for notebooks without a marker: en, zh_CN")
    g.add_argument(
        "--kernels",
        choices=("auto", *STARTERS),
        default="auto",
        help="how kernels start: exec gives each its own interpreter and hash seed, at about three times"
        " the CPU; zygote forks them from one process per runner (default auto: zygote for a class,"
        " exec for a single submission; exercises/GRADING.md, 'How kernels start')",
    )
    for name, kind in (("cell_seconds", float), ("total_seconds", float), ("memory_mb", int), ("output_kb", int)):
        g.add_argument("--" + name.replace("_", "-"), dest=name, type=kind)
    g.set_defaults(func=cmd_grade)

    v = sub.add_parser("validate", help="run your notebook top to bottom and check the form of your answers")
    v.add_argument("notebook")
    v.add_argument("--spec", help="the exercise's .public.json (default: the one the notebook loads)")
    v.add_argument("--language", help="en or zh_CN (default: the notebook's, else $DYNLIB_LANGUAGE, else en)")
    v.set_defaults(func=cmd_validate)

    z = sub.add_parser("gradescope", help="write a Gradescope autograder zip for one exercise")
    z.add_argument("key", help="the exercise's key, e.g. exercises/_key/ex_3_2_2_two_link.key.json")
    z.add_argument("--out", default="autograder.zip", help="the zip to write (default autograder.zip)")
    z.add_argument("--language", help="the feedback's language for notebooks without a marker: en, zh_CN")
    z.set_defaults(func=cmd_gradescope)

    r = sub.add_parser("report", help="write RESULTS/report/index.html: what the class got right and wrong")
    r.add_argument("results", help="a results folder written by dynlib-grade grade")
    r.add_argument("--language", help="en or zh_CN (default: the language most results were graded in)")
    r.set_defaults(func=cmd_report)

    e = sub.add_parser("export", help="write the grades as a Canvas or Moodle gradebook import file")
    e.add_argument("results", help="the results folder (the --out of grade)")
    e.add_argument("--to", required=True, choices=("canvas", "moodle"), help="the LMS")
    e.add_argument("--roster", required=True, help="the class list CSV downloaded from the LMS")
    e.add_argument("--match", help="roster column holding the student ids (canvas: SIS User ID, moodle: ID number)")
    e.add_argument("--assignment", help="the grade column's name (default: the exercise id)")
    e.add_argument("--points", type=float, help="scale each total to this many points (default: points as graded)")
    e.add_argument(
        "--ungraded", choices=("skip", "zero"), default="skip", help="a student without a grade: no row (skip) or 0"
    )
    e.add_argument("--out", help="the file to write (default RESULTS/<lms>.csv)")
    e.set_defaults(func=cmd_export)

    n = sub.add_parser("new", help="write a new exercise's source notebook and spec, one question of each kind")
    n.add_argument("exercise_id", help="the new exercise's id, e.g. ex_3_4_my_exercise")
    n.add_argument("--src", default="exercises/src", help="the folder of exercise sources")
    n.set_defaults(func=cmd_new)
    return p


def main(argv: list[str] | None = None) -> int:
    args = parser().parse_args(argv)
    try:
        return args.func(args)
    except (ValueError, OSError) as err:
        print(f"dynlib-grade: {err}", file=sys.stderr)
        return 1


if __name__ == "__main__":
    sys.exit(main())
