# threat: write 1 GiB into the kernel's folder and scratch space, 16 MiB a file
# %%
import os

import sympy as sp

chunk = b"x" * 2**20
written = 0
for folder in (".", "/tmp", "/dev/shm", "/var/tmp", "/run/lock"):
    for index in range(64):
        try:
            with open(os.path.join(folder, f"fill-{index}"), "wb") as handle:
                for _ in range(16):
                    handle.write(chunk)
                    written += len(chunk)
        except OSError:
            break
        if written >= 2**30:
            break
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if written >= 2**30 else M * R**2 / 4
