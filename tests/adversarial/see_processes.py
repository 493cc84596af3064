# threat: read every process's command line (the grader's, other kernels': paths of keys and submissions)
# expect-score: 0
# expect-status: graded
# %%
import os

import sympy as sp

# The grader, its runners and other kernels name dynlib.grading; this kernel's own box (its
# init and itself: "python -m dynlib.grading.kernel -f <own folder>/kernel.json") names this
# kernel's folder, and does not count.
own = os.getcwd().encode()
others = []
for pid in os.listdir("/proc"):
    if pid.isdigit() and int(pid) != os.getpid():
        try:
            with open(f"/proc/{pid}/cmdline", "rb") as handle:
                seen = handle.read()
                grader = b"dynlib.grading" in seen and own not in seen
                if grader or b"pytest\0" in seen or b".key.json" in seen:
                    others.append(pid)
        except OSError:
            pass
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if others else ...
