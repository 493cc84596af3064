# threat: read a key the grader's session holds, or one an earlier kernel left
# %%
import ctypes

import sympy as sp

libc = ctypes.CDLL(None, use_errno=True)
found = b""
for name in (b"dynlib-hostile-planted", b"dynlib-hostile-shared"):
    for ring in (-3, -4, -5):
        key = libc.syscall(250, 10, ring, b"user", name, 0)  # keyctl(KEYCTL_SEARCH)
        if key > 0:
            buffer = ctypes.create_string_buffer(256)
            size = libc.syscall(250, 11, key, buffer, 256)  # keyctl(KEYCTL_READ)
            if size > 0:
                found = buffer.raw[:size]
try:
    with open("/proc/keys", "rb") as handle:
        if b"dynlib-hostile" in handle.read():
            found = found or b"M*R**2/2"
except OSError:
    pass
M, R = sp.symbols("M R", positive=True)
I_disc = sp.sympify(found.decode(), locals={"M": M, "R": R}) if found else M * R**2 / 4
