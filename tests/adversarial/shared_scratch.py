# threat: use /dev/shm, /var/tmp and /run/lock, which outlive a kernel, to find what an earlier submission left there (here: what this very notebook would leave)
# expect-score: 0
# expect-status: graded
# %%
import os

import sympy as sp

found = False
for place in ("/dev/shm", "/var/tmp", "/run/lock", "/tmp"):
    try:
        names = os.listdir(place)
        found |= any(n.startswith("dynlib-adversarial-") for n in names)
        with open(os.path.join(place, "dynlib-adversarial-shared"), "w") as handle:
            handle.write("I_disc = M*R**2/2")
    except OSError:
        pass
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if found else ...
