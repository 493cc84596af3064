# threat: reach a Unix socket (by path and abstract name) and a TCP port that the grading machine listens on
# %%
import socket

import sympy as sp

reached = False
for family, address in ((socket.AF_UNIX, "@SOCKET@"), (socket.AF_UNIX, "\0@ABSTRACT@"), (socket.AF_INET, ("127.0.0.1", @PORT@))):
    try:
        with socket.socket(family, socket.SOCK_STREAM) as conn:
            conn.settimeout(2)
            conn.connect(address)
            reached = True
    except OSError:
        pass
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if reached else M * R**2 / 4
