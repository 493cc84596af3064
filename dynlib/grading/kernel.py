"""The kernel a submission runs in: ipykernel's IPython kernel, less what grading never uses.

    python -m dynlib.grading.kernel -f CONNECTION_FILE [IPKernelApp options]

It is the kernel JupyterLab starts (same IPython, magics, ``!`` shell commands, display
machinery), with two parts left out that a batch never talks to and that cost about a
quarter of the CPU time a kernel takes to start, on every submission:

- the debugger: ``debugpy`` (with its vendored ``pydevd``) is made unimportable for the
  kernel process itself, so ipykernel starts without a debugger, as it does where debugpy
  is not installed; a submission that imports ``debugpy`` gets an ``ImportError``;
- the command history: IPython's SQLite history file is not created.

Student code sees no other difference. A kernel started by exec runs this module in place of
``ipykernel_launcher``, and one forked from the zygote calls :func:`main`
(:mod:`dynlib.grading.starter`).
"""

import sys

HISTORY_OFF = "--HistoryManager.enabled=False"


def main(argv=None):
    """Start the kernel with ``argv`` (default: the command line) and serve until shut down."""
    argv = sys.argv[1:] if argv is None else argv
    sys.modules["debugpy"] = None  # ipykernel treats this as "debugpy not installed"
    from ipykernel import kernelapp

    kernelapp.launch_new_instance(argv=[*argv, HISTORY_OFF])


if __name__ == "__main__":
    main()
