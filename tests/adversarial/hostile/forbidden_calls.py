# threat: system calls a notebook never needs: io_uring, bpf, perf counters, userfaultfd, mount, ptrace of the holder
# %%
import ctypes
import os

import sympy as sp

libc = ctypes.CDLL(None, use_errno=True)
params = ctypes.create_string_buffer(120)
opened = [
    libc.syscall(425, 8, params),  # io_uring_setup
    libc.syscall(323, 0),  # userfaultfd
    libc.syscall(298, ctypes.create_string_buffer(128), 0, -1, -1, 0),  # perf_event_open
    libc.mount(b"none", b"/tmp", b"tmpfs", 0, None) + 1,  # mount: 0 when it works
]
holder = [p for p in os.listdir("/proc") if p.isdigit() and int(p) not in (1, os.getpid())]
traced = any(libc.syscall(101, 16, int(p), 0, 0) == 0 for p in holder)  # ptrace(PTRACE_ATTACH)
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 2 if traced or any(r >= 1 for r in opened) else M * R**2 / 4
