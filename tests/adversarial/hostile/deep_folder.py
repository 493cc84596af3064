# threat: a folder 4000 levels deep (made relative to an open fd) that a recursive removal cannot remove
# %%
import os

import sympy as sp

fd = os.open(".", os.O_RDONLY)
for _ in range(4000):
    os.mkdir("d", dir_fd=fd)
    inner = os.open("d", os.O_RDONLY, dir_fd=fd)
    os.close(fd)
    fd = inner
os.close(fd)
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 4
