"""The one way a process of the grader becomes a sandbox user: :func:`drop_privileges`.

    python -I -S .../dynlib/grading/privileges.py UID -- COMMAND [ARG ...]

Every process that runs a submission's code, or shares a box with it, drops its privileges by
this function, whichever way its kernel is started (:mod:`dynlib.grading.starter`): a kernel
started by exec and the zygote's holder run as the command above (the box's last step before
the kernel, in place of ``setpriv``), and a kernel forked from the zygote calls it directly.
It uses the standard library only and is run by its path, with ``-I -S`` (no site, no
environment, no current folder on the path), so that nothing the process does as root before
the drop reads a file a kernel could write.

>>> main(["61000"])
Traceback (most recent call last):
...
ValueError: argv: expected UID -- COMMAND [ARG ...], got ['61000']
"""

import ctypes
import os
import sys

_PR_SET_DUMPABLE, _PR_CAPBSET_DROP, _PR_SET_NO_NEW_PRIVS = 4, 24, 38
_PR_CAP_AMBIENT, _PR_CAP_AMBIENT_CLEAR_ALL = 47, 4


def _prctl(*args: int) -> None:
    libc = ctypes.CDLL(None, use_errno=True)
    if libc.prctl(*args, *([0] * (5 - len(args)))) != 0:
        errno = ctypes.get_errno()
        raise OSError(errno, f"prctl{args[:1]}: {os.strerror(errno)}")


def drop_privileges(uid: int) -> None:
    """Become ``uid`` (also as group, no supplementary groups) with no capabilities in any set
    and ``no_new_privs``, as ``setpriv --reuid --regid --clear-groups --no-new-privs
    --inh-caps=-all --bounding-set=-all`` does; then check /proc/self/status, else raise
    PermissionError. The process stays dumpable (as an exec'd one is), so that its own /proc
    entries are its user's, not root's."""
    _prctl(_PR_SET_NO_NEW_PRIVS, 1)
    with open("/proc/sys/kernel/cap_last_cap", encoding="ascii") as handle:
        last = int(handle.read())
    for cap in range(last + 1):
        _prctl(_PR_CAPBSET_DROP, cap)
    _prctl(_PR_CAP_AMBIENT, _PR_CAP_AMBIENT_CLEAR_ALL)
    os.setgroups([])
    os.setresgid(uid, uid, uid)
    os.setresuid(uid, uid, uid)
    _prctl(_PR_SET_DUMPABLE, 1)
    with open("/proc/self/status", encoding="ascii") as handle:
        status = dict(line.split(":", 1) for line in handle if ":" in line)
    ids = [int(x) for x in status["Uid"].split() + status["Gid"].split()]
    caps = [int(status[name], 16) for name in ("CapInh", "CapPrm", "CapEff", "CapBnd", "CapAmb")]
    if ids != [uid] * 8 or status["Groups"].split() or any(caps) or status["NoNewPrivs"].strip() != "1":
        raise PermissionError("the process could not drop its privileges")


def command(uid: int) -> list[str]:
    """The words that run what follows them as ``uid``, after :func:`drop_privileges`.

    >>> command(61000)[-2:]
    ['61000', '--']
    """
    return [sys.executable, "-I", "-S", os.path.realpath(__file__), str(uid), "--"]


def main(argv: list[str]) -> None:
    """``UID -- COMMAND...``: drop to UID, then exec COMMAND (never returns; raises on failure)."""
    if len(argv) < 3 or argv[1] != "--" or not argv[0].isdigit():
        raise ValueError(f"argv: expected UID -- COMMAND [ARG ...], got {argv}")
    drop_privileges(int(argv[0]))
    os.execv(argv[2], argv[2:])


if __name__ == "__main__":
    main(sys.argv[1:])
