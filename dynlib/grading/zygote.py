"""Start each boxed kernel by forking a process that has already imported what kernels import.

    python -P -m dynlib.grading.zygote FD   (one JSON request a message, one reply a message, on FD)

A kernel spends about a second of CPU importing ipykernel, SymPy, NumPy and dynlib before
it runs a student's first line, and a quarter of a second printing its first SymPy answer.
The zygote imports them once (:data:`PRELOAD`) and prints one made-up matrix; each kernel is
a fork of it, so it starts with them in memory. The box is still made by ``bwrap``, as
for a kernel started by exec (:func:`dynlib.grading.sandbox.box_command`); only the last
step differs. For one submission:

1. The runner starts ``bwrap`` with :data:`HOLDER` (run as the sandbox user by
   :mod:`dynlib.grading.privileges`)
   as the box's command, in place of the kernel. ``bwrap`` reports the box's first process
   (``--info-fd``); once the box is made, the holder reports the box's namespaces, then waits
   for the kernel's PID on its stdin and lives exactly as long as the kernel, so that the box,
   and the runner's view of "the kernel is alive", end with it.
2. The runner asks the zygote to start a kernel in that box (:class:`Zygote`). A child of the
   zygote opens the namespaces of the box's process, checks that each is the one the holder
   reported and is not the zygote's own, and enters them (``setns``): from then on its root
   is the box's, and it sees only what the box shows. It forks the kernel, which is born in
   the box's PID namespace, and waits for it.
3. The kernel (:func:`_become_kernel`) puts /dev/null on its standard streams, closes every
   other file descriptor, applies the limits, drops to the sandbox user with no groups, no
   capabilities (bounding, ambient and inheritable sets empty) and no way to gain privileges
   (:func:`dynlib.grading.privileges.drop_privileges`, as every sandboxed process does),
   checks in /proc/self/status that it has, takes the kernel's scrubbed environment and
   folder, and starts ipykernel as :mod:`dynlib.grading.kernel` does.

Nothing is exec'd between the zygote and the kernel, so whatever the zygote holds, the kernel
holds too: the zygote is started with the kernel's scrubbed environment, imports libraries
only, and is never given a key, a submission or a result; a request carries only the box's
PID and namespaces, the sandbox user id, the kernel's folder and connection file, and limits.
"""

import ctypes
import json
import multiprocessing.connection
import os
import select
import signal
import subprocess
import sys
import tempfile
import threading

from .privileges import drop_privileges

# What every kernel of a grading run imports: the kernel itself, and the exercises' first cell,
# whose `sp.init_printing()` imports IPython's terminal shell (to ask whether it runs in one).
PRELOAD = (
    "ipykernel.kernelapp",
    "ipykernel.ipkernel",
    "numpy",
    "sympy",
    "IPython.terminal.interactiveshell",
    "dynlib.grading",
    "dynlib.grading.serialize",
)
# setns(2) types of the namespaces a box has, in the order they are entered: mount last, since
# after it /proc (where the others are opened) is the box's. The box must have its own of
# each but cgroup, which bwrap makes only where the machine allows (--unshare-cgroup-try).
NAMESPACES = {
    "net": 0x40000000,
    "ipc": 0x08000000,
    "uts": 0x04000000,
    "cgroup": 0x02000000,
    "pid": 0x20000000,
    "mnt": 0x00020000,
}
OPTIONAL = {"cgroup"}
# The box's command while the zygote starts the kernel: `python -I -S -c HOLDER FD NAMES`. It
# writes the box's namespaces NAMES on FD, then reads the kernel's PID (in the box) from stdin and returns
# when that process has ended (a pidfd becomes readable then, parent or not).
HOLDER = """import ctypes, os, select, sys
ready, names = int(sys.argv[1]), sys.argv[2].split(",")
os.write(ready, (" ".join(f"{n}:{os.stat('/proc/self/ns/' + n).st_ino}" for n in names) + "\\n").encode())
os.close(ready)
ctypes.CDLL(None).prctl(4, 0, 0, 0, 0)  # PR_SET_DUMPABLE 0: the kernel may not read our memory
line = sys.stdin.readline().strip()
if not line.isdigit():
    sys.exit(1)
try:
    kernel = os.pidfd_open(int(line))
except OSError:
    sys.exit(1)
select.select([kernel], [], [])
"""
TIMEOUT = 30  # seconds for each step of a start: the box's report, the kernel's PID

_PR_SET_PDEATHSIG = 1
_libc = ctypes.CDLL(None, use_errno=True)


class ZygoteError(RuntimeError):
    """The zygote could not start a kernel in the box (the submission's start fails closed)."""


def _call(name, *args):
    if getattr(_libc, name)(*args) != 0:
        errno = ctypes.get_errno()
        raise OSError(errno, f"{name}: {os.strerror(errno)}")


def holder_command(ready_fd):
    """The box's command: the holder, reporting on ``ready_fd`` (a pipe passed to ``bwrap``)."""
    return [sys.executable, "-I", "-S", "-c", HOLDER, str(ready_fd), ",".join(NAMESPACES)]


def read_report(fd, timeout=TIMEOUT, end=None):
    """What is written on the pipe ``fd`` until its writers close it, or until it ends with
    ``end`` (bwrap's --info-fd JSON ends with "}\\n", the holder's line with "\\n": a copy of the
    pipe some process keeps open must not stall a start); raise ZygoteError when that takes
    longer than ``timeout`` seconds.

    >>> read_fd, write_fd = os.pipe()
    >>> _ = os.write(write_fd, b"net:11 mnt:12\\n")
    >>> read_report(read_fd, end="\\n")  # while the writer is still open
    'net:11 mnt:12\\n'
    """
    data = b""
    while True:
        if not select.select([fd], [], [], timeout)[0]:
            raise ZygoteError("the box did not report in time")
        chunk = os.read(fd, 4096)
        data += chunk
        if not chunk or (end and data.endswith(end.encode())):
            return data.decode()


def parse_namespaces(line):
    """The holder's line ``"net:4026532176 ipc:..."`` as {name: inode}.

    >>> parse_namespaces("net:11 mnt:12")
    {'net': 11, 'mnt': 12}
    """
    pairs = (item.split(":") for item in line.split())
    return {name: int(inode) for name, inode in pairs}


class Zygote:
    """The runner's handle on one zygote process: started once, asked once per kernel.

    As root, with a box made by bwrap running the holder (see :class:`WarmStart`)::

        zygote = Zygote()
        zygote.start_kernel({"box": 4242, "ns": {"net": 4026532176, ...}, "uid": 61007,
                             "folder": "/tmp/dynlib-grade-x1", "connection_file": ".../kernel.json"})
        # -> 3, the kernel's PID in the box
    """

    def __init__(self) -> None:
        from .sandbox import kernel_env

        self.conn, theirs = multiprocessing.connection.Pipe()  # a socket pair: the runner's end, the zygote's
        # both ends' inodes, which no kernel may hold (what tests/test_grading_sandbox.py looks for)
        self.inodes = {os.fstat(end.fileno()).st_ino for end in (self.conn, theirs)}
        try:
            self.proc = subprocess.Popen(
                [sys.executable, "-P", "-m", "dynlib.grading.zygote", str(theirs.fileno())],
                stdin=subprocess.DEVNULL,
                stdout=subprocess.DEVNULL,
                stderr=subprocess.DEVNULL,
                pass_fds=(theirs.fileno(),),
                env=kernel_env(tempfile.gettempdir()),
                cwd="/",
            )
        except BaseException:
            self.conn.close()
            raise
        finally:
            theirs.close()
        hello = self._reply(timeout=120)
        here = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
        if hello.get("dynlib") != here:
            self.close()
            raise ZygoteError(f"the zygote imported dynlib from {hello.get('dynlib')}, not {here}")

    def alive(self) -> bool:
        return self.proc.poll() is None

    def start_kernel(self, request: dict) -> tuple[int, int]:
        """Ask for a kernel in the box described by ``request``; return its PID in the box and
        on the machine."""
        try:
            self.conn.send_bytes(json.dumps(request).encode("ascii"))
        except OSError:
            raise ZygoteError("the zygote is not running") from None
        reply = self._reply(timeout=TIMEOUT)
        if "pid" not in reply or "host_pid" not in reply:
            raise ZygoteError(reply.get("error", "no answer from the zygote"))
        return reply["pid"], reply["host_pid"]

    def _reply(self, timeout):
        if not self.conn.poll(timeout):
            self.close()
            raise ZygoteError("the zygote did not answer in time")
        try:
            return json.loads(self.conn.recv_bytes())
        except (EOFError, OSError, ValueError):
            self.close()
            raise ZygoteError("the zygote ended") from None

    def close(self) -> None:
        if self.proc.poll() is None:
            self.proc.kill()
        self.proc.wait()
        self.conn.close()


class WarmStart:
    """The pipes of one kernel started by the zygote: bwrap's report (``--info-fd``), the
    holder's report, and the holder's stdin (where the runner writes the kernel's PID).

    The runner puts :meth:`box_words` in place of the box's words, runs the holder
    (:func:`holder_command` with :attr:`ready_w`) with :attr:`pass_fds` and ``stdin`` set to
    :attr:`hold_r`, then calls :meth:`launched`; :meth:`close` closes what is left.
    """

    def __init__(self):
        self.info_r, self.info_w = os.pipe()
        self.ready_r, self.ready_w = os.pipe()
        self.hold_r, self.hold_w = os.pipe()
        self.kernel_fd = None
        self.pass_fds = (self.info_w, self.ready_w)

    def box_words(self, words):
        """``words`` (:func:`dynlib.grading.sandbox.box_command`) with ``--info-fd`` among bwrap's options."""
        split = words.index("--")
        return [*words[:split], "--info-fd", str(self.info_w), *words[split:]]

    def launched(self, zygote, request):
        """Once bwrap runs: read the box's reports, have ``zygote`` start the kernel in it (the
        ``request`` names uid, folder, connection_file and limits) and tell the holder its PID."""
        self._close("info_w", "ready_w", "hold_r")  # the box holds its own copies
        try:
            box = json.loads(read_report(self.info_r, end="}\n"))["child-pid"]
        except (ValueError, KeyError, TypeError):
            raise ZygoteError("bwrap did not report the box") from None
        namespaces = parse_namespaces(read_report(self.ready_r, end="\n"))
        pid, host_pid = zygote.start_kernel({**request, "box": box, "ns": namespaces})
        self.kernel_fd = os.pidfd_open(host_pid)
        os.write(self.hold_w, f"{pid}\n".encode())
        self._close("hold_w")

    def kernel_gone(self):
        """Whether the kernel has ended: seen by the runner itself, since the kernel may have
        stopped its holder (same user), which then never sees it end nor ends the box."""
        return self.kernel_fd is not None and bool(select.select([self.kernel_fd], [], [], 0)[0])

    def close(self):
        self._close("info_r", "info_w", "ready_r", "ready_w", "hold_r", "hold_w", "kernel_fd")

    def _close(self, *names):
        for name in names:
            fd = getattr(self, name)
            if fd is not None:
                os.close(fd)
                setattr(self, name, None)


def _serve():
    """The zygote's loop: preload, say hello, then start one kernel per request message."""
    fd = int(sys.argv[1])
    os.set_inheritable(fd, False)
    _CONN.append(multiprocessing.connection.Connection(fd))
    _call("prctl", _PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)  # the runner gone, so are we
    sys.modules["debugpy"] = None  # as in dynlib.grading.kernel: no debugger in a grading kernel
    for module in PRELOAD:
        __import__(module)
    _warm_printing()
    from . import sandbox, syscalls

    syscalls.available()  # imports libseccomp's binding once, for every kernel
    sandbox.new_session_keyring()  # not the runner's: its kernels each join a new one anyway
    if threading.active_count() != 1 or len(os.listdir("/proc/self/task")) != 1:
        _say({"error": "the zygote has threads after its imports, so it cannot fork safely"})
        return 1
    import dynlib

    root = os.stat("/")
    _say({"dynlib": os.path.dirname(os.path.realpath(dynlib.__file__))})
    while True:
        try:
            line = _CONN[0].recv_bytes()
        except EOFError:
            return 0
        while _reap():
            pass
        try:
            request = json.loads(line)
            pid, host_pid = _spawn(request, (root.st_dev, root.st_ino))
            _say({"pid": pid, "host_pid": host_pid})
        except (ZygoteError, OSError, ValueError, KeyError, TypeError) as err:
            _say({"error": f"{type(err).__name__}: {err}"[:300]})


def _warm_printing():
    """Print one small matrix as the exercises display theirs, in text and in LaTeX: a process's
    first pretty print fills the printers' lazy tables (0.25-0.3 s in a kernel), which every
    forked kernel then finds filled. Only these made-up symbols are printed."""
    import sympy

    x, y = sympy.symbols("x y", positive=True)
    shown = sympy.Matrix([[x**2 + 2 * x * y * sympy.cos(y), -sympy.sin(x + y) / 2], [y, x * y**2]])
    sympy.pretty(shown, use_unicode=True)
    sympy.latex(shown)


_CONN: list[multiprocessing.connection.Connection] = []  # the zygote's end of its runner's connection


def _say(message):
    _CONN[0].send_bytes(json.dumps(message).encode("ascii"))


def _reap():
    try:
        return os.waitpid(-1, os.WNOHANG)[0] > 0
    except ChildProcessError:
        return False


def _spawn(request, host_root):
    """Fork the child that joins the box's control groups, enters the box and forks the kernel;
    return the kernel's PID in the box and on the machine (the kernel and the child write them
    on a pipe), or raise ZygoteError with the child's reason."""
    read_fd, write_fd = os.pipe()
    pid = os.fork()
    if pid == 0:
        code = 1
        try:
            os.close(read_fd)
            os.close(_CONN[0].fileno())  # the runner's connection is no business of the box's
            from . import cgroup

            cgroup.join(request.get("groups"))  # before the box: its /sys is read-only
            _enter_box(request, host_root)
            kernel = os.fork()
            if kernel == 0:
                _become_kernel(request, write_fd)  # never returns
            os.write(write_fd, f"host {kernel}\n".encode())
            os.close(write_fd)
            os.waitpid(kernel, 0)
            code = 0
        except BaseException as err:  # noqa: BLE001 - a child of the zygote must never return
            try:
                os.write(write_fd, f"error {type(err).__name__}: {err}"[:300].encode())
            except OSError:
                pass
        finally:
            os._exit(code)
    os.close(write_fd)
    try:
        report = read_report(read_fd)
    finally:
        os.close(read_fd)
    return parse_started(report)


def parse_started(report: str) -> tuple[int, int]:
    """(PID in the box, PID on the machine) from the lines ``pid N`` and ``host N`` written by
    the kernel and by its parent (in either order); raise ZygoteError with any error line.

    >>> parse_started("host 4242\\npid 3\\n")
    (3, 4242)
    """
    found = {}
    for line in report.splitlines():
        words = line.split(maxsplit=1)
        if words and words[0] == "error":
            raise ZygoteError(words[1] if len(words) == 2 else "the kernel did not start")
        if len(words) == 2 and words[1].isdigit():
            found[words[0]] = int(words[1])
    if "pid" not in found or "host" not in found:
        raise ZygoteError("the kernel did not start")
    return found["pid"], found["host"]


def _enter_box(request, host_root):
    """Enter the namespaces of the box's process ``request["box"]``: only those the holder
    reported in ``request["ns"]``, and each one the box's own, never the zygote's."""
    opened = {}
    try:
        for name in NAMESPACES:
            fd = os.open(f"/proc/{int(request['box'])}/ns/{name}", os.O_RDONLY | os.O_CLOEXEC)
            opened[name] = fd
            inode, ours = os.fstat(fd).st_ino, os.stat(f"/proc/self/ns/{name}").st_ino
            if inode != request["ns"].get(name):
                raise ZygoteError(f"the box's {name} namespace is not the one its holder reported")
            if inode == ours and name not in OPTIONAL:
                raise ZygoteError(f"the box has no {name} namespace of its own")
        for name, fd in opened.items():
            if os.fstat(fd).st_ino != os.stat(f"/proc/self/ns/{name}").st_ino:
                _call("setns", fd, NAMESPACES[name])
    finally:
        for fd in opened.values():
            os.close(fd)
    here = os.stat("/")
    if (here.st_dev, here.st_ino) == host_root:
        raise ZygoteError("the box's root is the machine's root")


def _become_kernel(request, report_fd):
    """In the box: report the PID, shed every file, limit and privilege, and run the kernel."""
    code = 1
    try:
        os.write(report_fd, f"pid {os.getpid()}\n".encode())
        null = os.open("/dev/null", os.O_RDWR)
        for fd in (0, 1, 2):
            os.dup2(null, fd)
        os.closerange(3, os.sysconf("SC_OPEN_MAX"))
        os.setsid()
        for signum in (signal.SIGINT, signal.SIGTERM, signal.SIGCHLD, signal.SIGPIPE):
            signal.signal(signum, signal.SIG_DFL)
        from . import kernel, sandbox

        uid, folder = int(request["uid"]), request["folder"]
        if not sandbox.new_session_keyring():
            raise PermissionError("the kernel could not leave the zygote's keyring")
        sandbox.apply_limits(uid, request.get("limits", {}))
        drop_privileges(uid)  # the one routine every sandboxed process drops by
        if request.get("seccomp"):
            from . import syscalls

            syscalls.load()
        os.chdir(folder)
        os.environ.clear()
        os.environ.update(sandbox.kernel_env(folder))
        sys.path.insert(0, folder)  # as for `python -m ...` started in the folder
        fresh_random_state()
        kernel.main(["-f", request["connection_file"], "--IPKernelApp.parent_handle=0"])
        code = 0
    except BaseException:  # noqa: BLE001 - whatever happens, never return into the zygote
        pass
    finally:
        os._exit(code)


def fresh_random_state() -> None:
    """Seed Python's, SymPy's and NumPy's random generators from the OS, as a kernel started by
    exec seeds them: a fork would otherwise draw the zygote's sequence, the same in every
    kernel. (The hash seed of str and bytes cannot be changed in a running interpreter: every
    string keeps the hash it has; it is the zygote's, drawn at random when it starts.)"""
    import random

    random.seed()
    if "sympy.core.random" in sys.modules:
        sys.modules["sympy.core.random"].seed()
    if "numpy.random" in sys.modules:
        sys.modules["numpy.random"].seed()


if __name__ == "__main__":
    sys.exit(_serve())
