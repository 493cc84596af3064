"""The system calls a grading kernel may not make, as a seccomp filter built by libseccomp.

A notebook computes; it never needs the kernel's keyrings, io_uring, BPF, mounts, new
namespaces (above all a user namespace, which would hand it a full set of capabilities in
it), other processes' memory, performance counters, kernel modules or ``userfaultfd``.
:data:`DENIED` fail with ``EPERM`` (Python raises ``PermissionError``); ``clone`` fails with
``EPERM`` when asked for a new namespace, and ``clone3`` (whose flags a filter cannot read)
with ``ENOSYS``, so that the C library falls back to ``clone``. Everything else is allowed.

The filter is built by libseccomp's ``pyseccomp`` binding (not by BPF code of ours), and
reaches the kernel in one of two ways: :func:`bpf` is the compiled program that ``bwrap
--seccomp FD`` installs in the box before it runs the kernel, and :func:`load` installs it
in the calling process (a kernel forked from the zygote, after it dropped its privileges).

>>> "keyctl" in DENIED and "unshare" in DENIED
True
"""

import errno
import functools
import os
import tempfile

DENIED = (
    "keyctl",
    "add_key",
    "request_key",
    "io_uring_setup",
    "io_uring_enter",
    "io_uring_register",
    "bpf",
    "mount",
    "umount2",
    "mount_setattr",
    "move_mount",
    "open_tree",
    "fsopen",
    "fsconfig",
    "fsmount",
    "fspick",
    "pivot_root",
    "chroot",
    "unshare",
    "setns",
    "ptrace",
    "process_vm_readv",
    "process_vm_writev",
    "pidfd_getfd",
    "perf_event_open",
    "kexec_load",
    "kexec_file_load",
    "init_module",
    "finit_module",
    "delete_module",
    "userfaultfd",
    "name_to_handle_at",
    "open_by_handle_at",
    "swapon",
    "swapoff",
    "reboot",
    "acct",
    "quotactl",
    "lookup_dcookie",
)
# clone(2) flags that make a namespace: a kernel of ours never makes one.
NAMESPACE_FLAGS = (
    0x10000000,  # CLONE_NEWUSER
    0x00020000,  # CLONE_NEWNS
    0x20000000,  # CLONE_NEWPID
    0x40000000,  # CLONE_NEWNET
    0x08000000,  # CLONE_NEWIPC
    0x04000000,  # CLONE_NEWUTS
    0x02000000,  # CLONE_NEWCGROUP
    0x00000080,  # CLONE_NEWTIME
)


def available() -> bool:
    """Whether libseccomp and its Python binding are installed (the filter can be built)."""
    try:
        import pyseccomp  # noqa: F401
    except (ImportError, OSError, RuntimeError):  # RuntimeError: the binding found no libseccomp
        return False
    return True


def _build():
    import pyseccomp as sc

    rules = sc.SyscallFilter(defaction=sc.ALLOW)
    for name in DENIED:
        try:
            rules.add_rule(sc.ERRNO(errno.EPERM), name)
        except (OSError, RuntimeError, ValueError):
            continue  # a call this architecture does not have cannot be made either
    for flag in NAMESPACE_FLAGS:
        rules.add_rule(sc.ERRNO(errno.EPERM), "clone", sc.Arg(0, sc.MASKED_EQ, flag, flag))
    rules.add_rule(sc.ERRNO(errno.ENOSYS), "clone3")
    return rules


@functools.cache
def bpf() -> bytes:
    """The compiled filter (classic BPF, as ``bwrap --seccomp`` reads it), built once."""
    with tempfile.TemporaryFile() as handle:
        _build().export_bpf(handle)
        handle.seek(0)
        return handle.read()


def bpf_pipe() -> int:
    """A pipe's read end holding :func:`bpf`, for ``bwrap --seccomp FD`` (the caller closes it)."""
    program = bpf()
    read_fd, write_fd = os.pipe()
    try:
        os.write(write_fd, program)  # a few kB: far below a pipe's buffer
    finally:
        os.close(write_fd)
    return read_fd


def load() -> None:
    """Install the filter in the calling process (needs ``no_new_privs`` or root); for good."""
    _build().load()
