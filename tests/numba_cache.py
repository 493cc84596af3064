"""Numba's on-disk cache for one test session, shared by its pytest-xdist workers.

Each generated chain is compiled once per run (by whichever worker asks first; the others wait
for it, :func:`dynlib.fast._load`, and load its machine code), never taken from an earlier run
or from the user's own ``~/.cache/dynlib/fast``.
"""

import os
from pathlib import Path


def session_folder(tmp_path_factory) -> Path:
    """``dynlib-fast`` in the session's temporary folder: a worker's base folder is
    ``pytest-N/popen-gwK``, so its parent is the one the workers of a run share."""
    base = tmp_path_factory.getbasetemp()
    return (base.parent if os.environ.get("PYTEST_XDIST_WORKER") else base) / "dynlib-fast"
