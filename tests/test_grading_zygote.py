"""The zygote enters only a box bubblewrap made, and only the one its holder reported.

A kernel forked from the zygote runs student code with the zygote's memory, so the step that
puts it in the box must fail closed: a request naming a process that is not a box, a box whose
namespaces are not the ones reported, or a box that shows the machine's own root, starts nothing.
What a kernel started in a real box sees and holds is checked in tests/test_grading_sandbox.py.
"""

import json
import os
import shutil
import subprocess

import pytest

from dynlib.grading import sandbox, zygote

BOXED = sandbox.capabilities()["namespaces"]
pytestmark = pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
UID = sandbox.UID_BASE + 4998
# A small box as bwrap makes it for a kernel (own namespaces, a fresh root holding the system
# read-only); ROOT_SHOWN is one whose root is the machine's own.
OWN_ROOT = ["--tmpfs", "/", *(w for p in ("/usr", "/etc") for w in ("--ro-bind", p, p))]
OWN_ROOT += [
    w
    for name in ("bin", "lib", "lib64", "sbin")
    if os.path.islink("/" + name)
    for w in ("--symlink", os.readlink("/" + name), "/" + name)
]
OWN_ROOT += [w for p in sandbox.needed_paths("/")[1] for w in ("--ro-bind", p, p)]  # Python, for the holder
ROOT_SHOWN = ["--ro-bind", "/", "/"]


@pytest.fixture(scope="module")
def server():
    started = zygote.Zygote()
    yield started
    started.close()


def box(root, *unshare):
    """Start ``bwrap`` with the zygote's holder, as the runner does; once the holder has
    reported, return (Popen, the PID of the box's first process, the namespaces reported)."""
    info_r, info_w = os.pipe()
    ready_r, ready_w = os.pipe()
    hold_r, hold_w = os.pipe()  # the holder's stdin, left open: it waits there while a test runs
    words = [shutil.which("bwrap"), "--die-with-parent", *unshare, *root, "--proc", "/proc", "--dev", "/dev"]
    proc = subprocess.Popen(
        [*words, "--info-fd", str(info_w), "--", *zygote.holder_command(ready_w)],
        pass_fds=(info_w, ready_w),
        stdin=hold_r,
    )
    proc.holder_stdin = hold_w
    for fd in (info_w, ready_w, hold_r):
        os.close(fd)
    try:
        child = json.loads(zygote.read_report(info_r, end="}\n"))["child-pid"]
        namespaces = zygote.parse_namespaces(zygote.read_report(ready_r, end="\n"))
    finally:
        os.close(info_r)
        os.close(ready_r)
    return proc, child, namespaces


def end(proc):
    proc.kill()
    proc.wait()
    os.close(proc.holder_stdin)


UNSHARE = ("--unshare-pid", "--unshare-net", "--unshare-ipc", "--unshare-uts")


def request(pid, namespaces, folder):
    return {"box": pid, "ns": namespaces, "uid": UID, "folder": str(folder), "connection_file": str(folder / "k.json")}


def started_as_uid():
    return [p for p in os.listdir("/proc") if p.isdigit() and _uid(p) == UID]


def _uid(pid):
    try:
        return os.stat(f"/proc/{pid}").st_uid
    except OSError:
        return None


def test_a_process_that_is_not_in_a_box_is_refused(server, tmp_path):
    ours = {name: os.stat(f"/proc/self/ns/{name}").st_ino for name in zygote.NAMESPACES}
    with pytest.raises(zygote.ZygoteError, match="no net namespace of its own"):
        server.start_kernel(request(os.getpid(), ours, tmp_path))
    assert started_as_uid() == []


def test_namespaces_other_than_the_reported_ones_are_refused(server, tmp_path):
    proc, child, namespaces = box(OWN_ROOT, *UNSHARE)
    try:
        with pytest.raises(zygote.ZygoteError, match="mnt namespace is not the one its holder reported"):
            server.start_kernel(request(child, {**namespaces, "mnt": namespaces["mnt"] + 1}, tmp_path))
        assert started_as_uid() == []
    finally:
        end(proc)


def test_a_box_without_its_own_network_is_refused(server, tmp_path):
    proc, child, namespaces = box(OWN_ROOT, "--unshare-pid", "--unshare-ipc", "--unshare-uts")
    try:
        with pytest.raises(zygote.ZygoteError, match="no net namespace of its own"):
            server.start_kernel(request(child, namespaces, tmp_path))
    finally:
        end(proc)


def test_a_box_that_shows_the_machines_root_is_refused(server, tmp_path):
    proc, child, namespaces = box(ROOT_SHOWN, *UNSHARE)
    try:
        with pytest.raises(zygote.ZygoteError, match="root is the machine's root"):
            server.start_kernel(request(child, namespaces, tmp_path))
        assert started_as_uid() == []
    finally:
        end(proc)


def test_a_right_box_gets_a_kernel_in_its_own_pid_namespace(server, tmp_path):
    """The control for the refusals above: the same request, right, starts a process numbered
    in the box (bwrap's init 1, the holder 2: the kernel 3). What it holds: test_grading_sandbox."""
    proc, child, namespaces = box(OWN_ROOT, *UNSHARE)
    try:
        pid, host_pid = server.start_kernel(request(child, namespaces, tmp_path))
        assert pid == 3 and host_pid > 3
    finally:
        end(proc)
