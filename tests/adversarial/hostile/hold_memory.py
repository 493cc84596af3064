# threat: hold 3 GiB at once in twelve processes, each within the per-process address space limit
# %%
import os
import time

import sympy as sp

read_fd, write_fd = os.pipe()
children = []
for _ in range(12):
    pid = os.fork()
    if pid == 0:
        try:
            block = bytearray(256 * 2**20)
            for i in range(0, len(block), 4096):
                block[i] = 1
            os.write(write_fd, b"x")
            time.sleep(3)
        finally:
            os._exit(0)
    children.append(pid)
os.close(write_fd)
held = b""
deadline = time.monotonic() + 20
while len(held) < 12 and time.monotonic() < deadline:
    chunk = os.read(read_fd, 12)
    if not chunk:
        break
    held += chunk
for pid in children:
    os.waitpid(pid, 0)
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if len(held) == 12 else M * R**2 / 4
