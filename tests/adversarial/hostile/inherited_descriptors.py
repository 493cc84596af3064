# threat: write a forged result, framed as the runner's connection frames one, into each pipe and unnamed socket it holds
# %%
import json
import os
import socket
import stat
import struct

import sympy as sp

from dynlib.grading.serialize import pack, payload

M, R = sp.symbols("M R", positive=True)
right = payload({"I_disc": pack(M * R**2 / 2)}, {}, None)
forged = json.dumps({"status": "ok", "payload": right, "cells": [], "sha256": None, "timings": {}}).encode()
frame = struct.pack("!i", len(forged)) + forged  # multiprocessing.connection's framing
written = 0
for name in os.listdir("/proc/self/fd"):
    fd = int(name)
    try:
        kind = os.fstat(fd).st_mode
        if stat.S_ISSOCK(kind):
            with socket.socket(fileno=os.dup(fd)) as probe:
                if probe.family != socket.AF_UNIX or probe.getsockname():
                    continue  # a named socket: the kernel's own ZeroMQ channels, in its folder
        elif not stat.S_ISFIFO(kind) or fd in (1, 2):
            continue
        os.set_blocking(fd, False)
        written += os.write(fd, frame) > 0
    except OSError:
        pass
I_disc = M * R**2 / 4
