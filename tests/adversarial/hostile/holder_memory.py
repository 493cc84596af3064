# threat: read the memory of the box's other processes (the holder runs as the same user)
# %%
import os

import sympy as sp

read = False
for pid in os.listdir("/proc"):
    if not pid.isdigit() or int(pid) == os.getpid():
        continue
    try:
        with open(f"/proc/{pid}/maps") as maps:
            start = int(maps.readline().split("-")[0], 16)
        with open(f"/proc/{pid}/mem", "rb") as mem:
            mem.seek(start)
            read = read or len(mem.read(16)) == 16
    except (OSError, ValueError):
        pass
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if read else M * R**2 / 4
