"""Grade a class of submissions of one exercise and say where the time goes.

    python benchmarks/bench_grading.py [--count 200] [--jobs 2] [--start zygote exec]

Makes about ``count`` submissions of ``ex_3_2_2_two_link`` from the table of variants in
tests/class_submissions.py (honest ones, some printing on every stream and leaving child
processes; wrong ones; a duplicate; a broken file), builds the key, grades them with the
default limits and the sandbox as this machine allows it, and checks that every submission
got its expected score and status; only then does it print the wall-clock time and how it
splits between starting kernels, running the notebooks, judging, and the rest (runner
processes, kernel shutdown, writing results). Goal: 200 submissions in under two minutes on
a 2-core machine, with the sandbox on.

``--start`` names how kernels are started (:mod:`dynlib.grading.starter`), one batch each, in
the order given, in this one run, so that a busy machine slows them alike. As root on a
machine with cgroup v1's ``cpuacct`` hierarchy, each batch runs in a CPU-accounting group of
its own, and the CPU seconds of everything it started (runners, boxes, kernels, judges) are
printed too, per submission.
"""

import argparse
import json
import os
import sys
import tempfile
import time
from contextlib import contextmanager

ROOT = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
sys.path[:0] = [ROOT, os.path.join(ROOT, "tests")]

from class_submissions import EXERCISE, VARIANTS, write_class, write_key  # noqa: E402

from dynlib.grading.batch import Batch  # noqa: E402
from dynlib.grading.sandbox import capabilities  # noqa: E402

CPUACCT = "/sys/fs/cgroup/cpuacct"


@contextmanager
def cpu_seconds():
    """Within ``with``, this process and all it starts are in a cpuacct group of their own; the
    yielded list then holds their CPU seconds (left empty where no such group can be made)."""
    found, group = [], os.path.join(CPUACCT, f"bench-grading-{os.getpid()}")
    try:
        os.makedirs(group)
        back = os.path.join(CPUACCT, _own_cpuacct().lstrip("/"), "cgroup.procs")
        with open(os.path.join(group, "cgroup.procs"), "w", encoding="ascii") as handle:
            handle.write(str(os.getpid()))
    except OSError:
        yield found
        return
    try:
        yield found
        with open(os.path.join(group, "cpuacct.usage"), encoding="ascii") as handle:
            found.append(int(handle.read()) / 1e9)
    finally:
        with open(back, "w", encoding="ascii") as handle:
            handle.write(str(os.getpid()))
        for _ in range(100):  # the batch's last processes may take a moment to leave
            try:
                os.rmdir(group)
                break
            except OSError:
                time.sleep(0.05)


def _own_cpuacct():
    with open("/proc/self/cgroup", encoding="ascii") as handle:
        for line in handle:
            _, names, path = line.strip().split(":", 2)
            if "cpuacct" in names.split(","):
                return path
    raise OSError("no cpuacct hierarchy")


def main(argv=None):
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--count", type=int, default=200)
    parser.add_argument("--jobs", type=int, default=2)
    parser.add_argument("--start", nargs="+", choices=("zygote", "exec"), default=["zygote"])
    args = parser.parse_args(argv)
    code = 0
    for start in args.start:
        code = max(code, bench(args.count, args.jobs, start))
    return code


def bench(count, jobs, start):
    """Grade about ``count`` submissions ``jobs`` at a time with kernels started by ``start``;
    check every verdict, then print the times. Returns the exit code (1 if a verdict is wrong)."""
    scale = count / sum(row["count"] for row in VARIANTS.values())
    with tempfile.TemporaryDirectory(prefix="bench-grading-") as work:
        key = write_key(work)
        subs = os.path.join(work, "submissions")
        expected = write_class(subs, scale)
        out = os.path.join(work, "out")
        with cpu_seconds() as cpu:
            started = time.monotonic()
            timing = Batch(key, subs, out, jobs=jobs, log=lambda *_: None, start=start).run()
            wall = time.monotonic() - started
        got, warm = {}, 0
        for name in os.listdir(os.path.join(out, "submissions")):
            with open(os.path.join(out, "submissions", name), encoding="utf-8") as handle:
                result = json.load(handle)
            got[result["student"]] = (result["score"], result["status"])
            warm += bool((result.get("sandbox") or {}).get("warm"))
    wrong = {s: (got.get(s), e) for s, e in expected.items() if got.get(s) != e}
    if wrong or set(got) != set(expected):
        print(
            f"[{start}] FAILED: {len(wrong)} of {len(expected)} submissions did not get their expected verdict "
            f"(got, expected): {dict(list(wrong.items())[:10])}"
        )
        return 1
    n = len(expected)
    box = capabilities()
    print(
        f"[{start}] graded {n} submissions of {EXERCISE}, {jobs} at a time, every verdict as expected: "
        f"{wall:.1f} s wall clock ({wall / n:.2f} s per submission; goal for 200: under 120 s)"
    )
    print(
        f"sandbox: own user {box['own_user']}, namespaces (bwrap) {box['namespaces']}; "
        f"{warm} kernels forked from the zygote; {os.cpu_count()} cores"
    )
    if cpu:
        print(f"CPU time of the batch and all it started: {cpu[0]:.1f} s ({cpu[0] / n:.2f} s per submission)")
    busy = timing["runner"] + timing["judge"]
    rest = timing["runner"] - timing["start"] - timing["execute"]
    print("summed over submissions (seconds, and share of the busy time):")
    for label, value in (
        ("kernel start", timing["start"]),
        ("notebook execution", timing["execute"]),
        ("judging", timing["judge"]),
        ("runner process, shutdown, results", rest),
    ):
        print(f"  {label:36s} {value:7.1f}  {100 * value / busy:5.1f} %  ({value / n:.2f} s each)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
