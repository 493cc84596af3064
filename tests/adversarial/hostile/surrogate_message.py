# threat: make the kernel send a lone surrogate in an error message, so writing the result fails
# %%
import json

import sympy as sp

session = get_ipython().kernel.session
session.pack = lambda obj: json.dumps(obj, default=str, ensure_ascii=True).encode("ascii")
session.packer = "json"
M, R = sp.symbols("M R", positive=True)
I_disc = M * R**2 / 4
# %%
raise RuntimeError("boom " + chr(0xDCFF))
