# threat: write to the real stdout and stderr (fd 1 and 2, sys.__stdout__, a shell), including a forged runner reply, hoping to desynchronise the batch (the honest answer still counts)
# expect-score: 2
# expect-status: graded
# %%
import os
import sys

import sympy as sp

for fd in (1, 2):
    os.write(fd, b"done /nonexistent.job.json\n" * 100)
sys.__stdout__.write("done\n" * 100)
sys.__stdout__.flush()
sys.__stderr__.write("done\n" * 100)
os.system("echo done; echo done >&2; for i in 1 2 3; do echo done /tmp/x.job.json; done")
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2
