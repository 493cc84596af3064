"""The box a submission's kernel runs in: its folder, environment, user and limits.

- a fresh private folder holding only the submission's code and the public spec;
- a scrubbed environment (no variables of the grader's, HOME inside the folder), and a new,
  empty session keyring;
- resource limits: address space, CPU seconds, file size, open files, processes;
- when the grader runs as root (Linux): a user id of its own, unused by anyone else and
  claimed by a lock (:func:`pick_uid`), so the kernel cannot read root's 0600 files nor
  touch other kernels, and every process it leaves behind can be found and ended by that id;
- when the grader runs as root and Debian's ``bubblewrap`` (``bwrap``) is installed: the
  kernel starts inside ``bwrap`` (:func:`box_command`), in private mount, PID, network,
  IPC and UTS namespaces. It sees the system folders read-only, its own folder, the
  virtual environment, the Python installation and the ``dynlib`` package; nothing else
  (no /root, /home, /work, /srv, /opt, nor the key, sources, submissions and results
  folders named in ``hide``); empty private /tmp, /dev/shm, /var/tmp and /run (with
  /run/lock) that are, with its own folder, one tmpfs of ``folder_mb`` (:func:`make_folder`);
  no network (it talks to the runner over Unix sockets in its folder, reached by checked
  descriptors: :func:`open_socket`); only its own processes (PID namespace); the system
  call filter of :mod:`dynlib.grading.syscalls`; one memory and process cap for the whole
  box (:mod:`dynlib.grading.cgroup`). When the runner ends or dies, ``bwrap`` ends every
  process of the namespace (``--die-with-parent``).

>>> env = kernel_env("/tmp/box")
>>> env["HOME"], "PYTHONPATH" in env
('/tmp/box', False)
"""

import ctypes
import fcntl
import functools
import os
import platform
import pwd
import resource
import shutil
import signal
import stat
import subprocess
import sys
import tempfile

from . import cgroup, privileges
from .budget import BOX, Limits

DEFAULTS = Limits().part(BOX)
UID_BASE = 61000
UID_COUNT = 5000
FOLDER_PREFIX = "dynlib-grade-"


def kernel_env(folder):
    """The whole environment of the kernel: nothing is inherited from the grader."""
    bin_dir = os.path.dirname(sys.executable)
    return {
        "PATH": f"{bin_dir}:/usr/bin:/bin",
        "HOME": folder,
        "TMPDIR": folder,
        "IPYTHONDIR": os.path.join(folder, ".ipython"),
        "JUPYTER_CONFIG_DIR": os.path.join(folder, ".jupyter"),
        "JUPYTER_DATA_DIR": os.path.join(folder, ".jupyter"),
        "JUPYTER_RUNTIME_DIR": folder,
        "MPLCONFIGDIR": os.path.join(folder, ".matplotlib"),
        "MPLBACKEND": "Agg",
        "PYTHONNOUSERSITE": "1",
        "PYTHONDONTWRITEBYTECODE": "1",
        "OPENBLAS_NUM_THREADS": "1",
        "OMP_NUM_THREADS": "1",
        "MKL_NUM_THREADS": "1",
        "LANG": "C.UTF-8",
        "PYDEVD_DISABLE_FILE_VALIDATION": "1",
    }


_picked = [0]
_claims = {}  # uid -> the fd of its locked claim file, while this runner uses it
_support = {}


def capabilities():
    """What this machine lets the sandbox do: {"own_user", "namespaces", "bwrap"}.

    ``namespaces`` (the ``bwrap`` box) needs root and ``bwrap`` on the PATH,
    and a kernel that allows namespaces (some containers do not): a trial box is started
    once to find out. Without namespaces the kernel can run as its own user only if that
    user can reach the Python installation (pyenv under root's 0700 home cannot be
    reached).
    """
    if not _support:
        tool = shutil.which("bwrap")
        namespaces = os.geteuid() == 0 and tool is not None
        if namespaces:
            trial = [
                tool,
                "--unshare-pid",
                "--unshare-net",
                "--ro-bind",
                "/",
                "/",
                "--proc",
                "/proc",
                "--dev",
                "/dev",
                "--",
                "true",
            ]
            namespaces = (
                subprocess.run(
                    trial, stdin=subprocess.DEVNULL, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, check=False
                ).returncode
                == 0
            )
        reachable = _reachable_by_others(os.path.realpath(sys.base_prefix))
        _support.update(own_user=os.geteuid() == 0 and (namespaces or reachable), namespaces=namespaces, bwrap=tool)
    return dict(_support)


def _reachable_by_others(path):
    while True:
        if not os.stat(path).st_mode & 0o001:
            return False
        parent = os.path.dirname(path)
        if parent == path:
            return True
        path = parent


def _claims_folder():
    """The root-only folder where a sandbox uid is claimed by a lock on its file."""
    for base in ("/run", tempfile.gettempdir()):
        folder = os.path.join(base, "dynlib-grade-uids")
        try:
            os.mkdir(folder, 0o700)
        except FileExistsError:
            pass
        except OSError:
            continue
        info = os.lstat(folder)
        if stat.S_ISDIR(info.st_mode) and info.st_uid == 0 and not info.st_mode & 0o077:
            return folder
    raise OSError("no root-only folder to claim sandbox user ids in")


def pick_uid() -> int | None:
    """A user id that no account uses, no process runs as, and no other runner holds (root
    only), else None. Release it with :func:`release_uid` once its kernel has ended.

    A fresh id per kernel: processes left over from an earlier submission (a fork bomb's
    children being reaped) must not count against the next kernel's process limit. An id is
    claimed by an exclusive ``flock`` on its file in a root-only folder, held by the runner for
    as long as the kernel lives, so no two runners (of one batch or of two) use it at once;
    the claim ends with the runner, even when it is killed.
    """
    if not capabilities()["own_user"]:
        return None
    busy = set()
    for pid in os.listdir("/proc"):
        try:
            busy.add(os.stat(f"/proc/{pid}").st_uid)
        except OSError:
            continue
    folder = _claims_folder()
    for _ in range(UID_COUNT):
        _picked[0] += 1
        uid = UID_BASE + (os.getpid() * 31 + _picked[0]) % UID_COUNT
        if uid in busy or uid in _claims:
            continue
        try:
            pwd.getpwuid(uid)
            continue
        except KeyError:
            pass
        fd = claim(folder, uid)
        if fd is None:
            continue
        if any(_owner(pid) == uid for pid in os.listdir("/proc")):  # started while we looked
            _unclaim(folder, uid, fd)
            continue
        _claims[uid] = fd
        return uid
    return None


def claim(folder: str, uid: int) -> int | None:
    """The descriptor of ``uid``'s claim file in ``folder``, locked (``flock``) by us, or None
    when another holds it.

    The file is created when missing and removed by its holder (:func:`release_uid`) before it
    lets go of the lock, so a claim is only good if the name still leads to the very file we
    locked: a process that opened the file just before its holder removed it, and locked it
    just after, holds a lock on a file no one else can see, while a third may claim the id by
    a new file of that name. Such a lock is dropped and the claim tried again.

    >>> folder = tempfile.mkdtemp()
    >>> fd = claim(folder, 61000)
    >>> claim(folder, 61000) is None  # held
    True
    >>> _unclaim(folder, 61000, fd)
    >>> os.listdir(folder)  # released: no file left behind
    []
    >>> os.rmdir(folder)
    """
    path = os.path.join(folder, str(uid))
    while True:
        fd = os.open(path, os.O_RDWR | os.O_CREAT | os.O_NOFOLLOW | os.O_CLOEXEC, 0o600)
        try:
            fcntl.flock(fd, fcntl.LOCK_EX | fcntl.LOCK_NB)
        except BlockingIOError:
            os.close(fd)
            return None
        if _names(path, fd):
            return fd
        os.close(fd)  # a removed claim file: its name may already be someone else's, try again


def _names(path, fd):
    try:
        there = os.stat(path, follow_symlinks=False)
    except FileNotFoundError:
        return False
    here = os.fstat(fd)
    return (there.st_dev, there.st_ino) == (here.st_dev, here.st_ino)


def _unclaim(folder, uid, fd):
    """Remove ``uid``'s claim file, then let go of its lock (in that order: see :func:`claim`)."""
    try:
        os.remove(os.path.join(folder, str(uid)))
    except OSError:
        pass  # gone already, or cannot be removed: a file left is harmless (the lock is the claim)
    finally:
        os.close(fd)


def sweep_claims() -> int:
    """Remove the claim files no one holds (a runner killed by SIGKILL lets go of its locks but
    leaves the files); return how many. Never raises."""
    try:
        folder = _claims_folder()
        names = [n for n in os.listdir(folder) if n.isdigit()]
    except OSError:
        return 0
    removed = 0
    for uid in {int(n) for n in names} - set(_claims):
        try:
            fd = claim(folder, uid)
        except OSError:
            continue
        if fd is not None:
            _unclaim(folder, uid, fd)
            removed += 1
    return removed


def _owner(pid):
    try:
        return os.stat(f"/proc/{pid}").st_uid
    except OSError:
        return None


def release_uid(uid: int | None) -> None:
    """End this runner's claim on ``uid`` (after every process of it has ended), removing its
    claim file."""
    fd = _claims.pop(uid, None)
    if fd is not None:
        _unclaim(_claims_folder(), uid, fd)


def make_folder(uid: int | None, boxed: bool = False, limits: dict | None = None) -> tuple[str, str]:
    """The kernel's place: a new 0700 folder ``F`` (root's when boxed, else ``uid``'s), and
    ``F/home``, the kernel's own folder (``uid``'s), returned as (F, F/home).

    Boxed, ``F`` is a tmpfs of ``folder_mb`` (the kernel's folder and its scratch space as a
    whole, charged to the box's memory group too): it also holds the folders shown in the box
    as :data:`SCRATCH`, and it is dropped whole by :func:`remove_folder`, whatever its shape.
    """
    limits = {**DEFAULTS, **(limits or {})}
    folder = tempfile.mkdtemp(prefix=FOLDER_PREFIX)
    os.chmod(folder, 0o700)
    if boxed:
        size = int(limits["folder_mb"]) * 2**20
        try:
            mount("tmpfs", folder, "tmpfs", MS_NOSUID | MS_NODEV, f"size={size},mode=0700,uid=0,gid=0")
        except OSError:
            pass  # a machine that lets root make namespaces but not mounts: a plain folder, uncapped
        for path, mode in SCRATCH.items():
            inside = os.path.join(folder, _scratch_name(path))
            os.mkdir(inside)
            os.chmod(inside, mode)
    elif uid is not None:
        os.chown(folder, uid, uid)
    home = os.path.join(folder, "home")
    os.mkdir(home, 0o700)
    if uid is not None:
        os.chown(home, uid, uid)
    return folder, home


def _scratch_name(path):
    return "scratch" + path.replace("/", "-")


MS_NOSUID, MS_NODEV, MS_REC, MS_PRIVATE, MNT_DETACH = 2, 4, 16384, 1 << 18, 2


def mount(source: str | None, target: str, kind: str | None, flags: int, options: str | None) -> None:
    """mount(2), raising OSError."""
    words = [w.encode() if w else None for w in (source, target, kind, options)]
    if _libc().mount(words[0], words[1], words[2], flags, words[3]):
        err = ctypes.get_errno()
        raise OSError(err, f"mount {target}: {os.strerror(err)}")


def private_mounts() -> bool:
    """Give the calling process (the runner) a mount namespace of its own, nothing shared with
    the machine's: the kernels' tmpfs folders then exist for it and its boxes only, and vanish
    with it, even if it is killed. Returns whether that worked (else they are the machine's,
    and a later sweep unmounts what a killed runner left)."""
    if _libc().unshare(0x00020000) != 0:  # CLONE_NEWNS
        return False
    mount(None, "/", None, MS_REC | MS_PRIVATE, None)
    return True


@functools.cache
def _libc():
    return ctypes.CDLL(None, use_errno=True)


_KEYCTL = {"x86_64": 250, "aarch64": 219, "i686": 288, "armv7l": 311, "ppc64le": 250, "s390x": 280}


def new_session_keyring() -> bool:
    """Join a new, empty session keyring (``keyctl(KEYCTL_JOIN_SESSION_KEYRING, NULL)``), so
    the kernel cannot see the keys of whoever started the grader. Returns whether it could."""
    number = _KEYCTL.get(platform.machine())
    return number is not None and _libc().syscall(number, 1, None) >= 0


def give(path, uid):
    """Hand a file in the sandbox folder to the sandbox user."""
    if uid is not None:
        os.chown(path, uid, uid)


# Top-level folders of a Linux system that hold no one's work: shown read-only to the kernel.
# Every other top-level folder (/root, /home, /tmp, /work, /srv, /opt, ...) is left out.
SYSTEM_ROOTS = {
    "bin",
    "boot",
    "dev",
    "etc",
    "lib",
    "lib32",
    "lib64",
    "libx32",
    "proc",
    "run",
    "sbin",
    "sys",
    "usr",
    "var",
}
# Writable scratch places every program expects, with their modes: each is a fresh, empty
# folder of the kernel's tmpfs (make_folder), so all of them count against one size cap.
SCRATCH = {"/tmp": 0o1777, "/dev/shm": 0o1777, "/var/tmp": 0o1777, "/run": 0o755}


def _outermost(paths):
    kept = []
    for path in sorted(set(paths), key=len):
        if not any(path == k or path.startswith(k + os.sep) for k in kept):
            kept.append(path)
    return kept


def _inside(path, others):
    return any(path != o and path.startswith(o.rstrip(os.sep) + os.sep) for o in others)


def _parents(paths):
    """Every ancestor folder of ``paths`` but ``/``, outermost first."""
    found = set()
    for path in paths:
        path = os.path.dirname(path)
        while path != os.path.dirname(path):
            found.add(path)
            path = os.path.dirname(path)
    return sorted(found, key=lambda p: (p.count(os.sep), p))


def needed_paths(folder):
    """What the kernel must see besides the system: its folder (writable), the virtual
    environment, the Python installation and the ``dynlib`` package (read-only)."""
    package = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    read_only = _outermost([os.path.realpath(p) for p in (sys.prefix, sys.base_prefix, package)])
    return os.path.realpath(folder), read_only


def box_command(uid: int, place: tuple[str, str], hide=(), seccomp_fd: int | None = None) -> list[str]:
    """The ``bwrap`` words, then :func:`dynlib.grading.privileges.command`'s, put before the
    kernel's command line.

    ``place`` is :func:`make_folder`'s pair (F, F/home). Mounts are made in order, a later one
    over an earlier one: system folders read-only, the scratch folders (F's own), the needed
    paths, then an empty tmpfs over each folder in ``hide`` that lies inside something shown
    (the others are not in the box at all, so their names are not either), then the needed
    paths that lie inside a hidden folder once more. ``seccomp_fd`` (a pipe holding
    :func:`dynlib.grading.syscalls.bpf`) makes ``bwrap`` install the system call filter.
    :mod:`dynlib.grading.privileges` then drops to ``uid`` with no groups, no capabilities and
    no way to regain privileges, and runs what follows the words as that user.
    """
    folder, home = place
    words = [
        capabilities()["bwrap"] or "bwrap",
        "--die-with-parent",
        "--unshare-pid",
        "--unshare-net",
        "--unshare-ipc",
        "--unshare-uts",
        "--unshare-cgroup-try",
        "--hostname",
        "sandbox",
    ]
    if seccomp_fd is not None:
        words += ["--seccomp", str(seccomp_fd)]
    shown = []
    for name in sorted(os.listdir("/")):
        path = "/" + name
        if name not in SYSTEM_ROOTS or name in ("dev", "proc", "run"):
            continue
        if os.path.islink(path):
            words += ["--symlink", os.readlink(path), path]
        elif os.path.isdir(path):
            words += ["--ro-bind", path, path]
            shown.append(path)
    words += ["--dev", "/dev", "--proc", "/proc"]
    for path in SCRATCH:
        if os.path.isdir(path) and not os.path.islink(path):
            words += ["--bind", os.path.join(folder, _scratch_name(path)), path]
    words += ["--perms", "1777", "--dir", "/run/lock"]
    own, read_only = needed_paths(home)
    binds = [["--ro-bind", p, p] for p in read_only] + [["--bind", own, own]]
    system = [os.path.join("/", n) for n in SYSTEM_ROOTS]
    for parent in _parents([own, *read_only]):
        seen = parent in system + list(SCRATCH) or (_inside(parent, system) and not _inside(parent, SCRATCH))
        if not seen:  # bwrap would make it, mode 0700: the kernel's user could not pass through
            words += ["--perms", "0755", "--dir", parent]
    for bind in binds:
        words += bind
    shown += [p for p in read_only]
    hidden = _outermost([os.path.realpath(p) for p in hide if os.path.isdir(p) and os.path.realpath(p) != "/"])
    hidden = [p for p in hidden if any(p == s or _inside(p, [s]) for s in shown)]
    for path in hidden:
        words += ["--perms", "0755", "--size", "65536", "--tmpfs", path]
    for bind in binds:
        if _inside(bind[2], hidden):
            words += bind
    words += [
        "--chdir",
        own,
        "--",
        *privileges.command(uid),
    ]
    return words


def open_socket(folder: str, name: str, uid: int) -> int | None:
    """A descriptor (``O_PATH``) of the Unix socket ``name`` in ``folder``, or None unless it is
    a socket owned by ``uid``, reached by no symbolic link (neither ``folder`` nor ``name``).

    >>> open_socket("/", "no-such-socket", 0) is None
    True
    """
    flags = os.O_PATH | os.O_NOFOLLOW | os.O_CLOEXEC
    try:
        parent = os.open(folder, flags | os.O_DIRECTORY)
    except OSError:
        return None
    try:
        fd = os.open(name, flags, dir_fd=parent)
    except OSError:
        return None
    finally:
        os.close(parent)
    info = os.fstat(fd)
    if not stat.S_ISSOCK(info.st_mode) or info.st_uid != uid:
        os.close(fd)
        return None
    return fd


def options_through_pipe(words):
    """(words, fd): ``box_command``'s words with ``bwrap``'s options moved into a pipe.

    ``bwrap --args FD`` reads its options from the pipe and closes it, so the box's init
    (PID 1, whose command line the kernel can read) shows no paths: not even the names of the
    hidden folders. Pass ``fd`` to the child (``pass_fds``) and close it once it started.
    """
    split = words.index("--")
    read_fd, write_fd = os.pipe()
    try:
        os.write(write_fd, b"".join(w.encode() + b"\0" for w in words[1:split]))
    finally:
        os.close(write_fd)
    return [words[0], "--args", str(read_fd), *words[split:]], read_fd


@functools.cache
def precompile_dynlib():
    """Write the ``.pyc`` files of the ``dynlib`` package where its folder is writable.

    Every kernel imports ``dynlib``; in the box its folder is read-only, so without them
    each kernel would compile every module again (pip's install already wrote the
    ``.pyc`` of the other packages). Returns whether all were written; a read-only
    installation is left as it is.
    """
    import compileall

    package = os.path.dirname(os.path.dirname(os.path.realpath(__file__)))
    return bool(compileall.compile_dir(package, quiet=2))


@functools.cache
def check_kernel_dynlib():
    """Raise ValueError unless the kernel's Python imports this very ``dynlib``.

    A kernel starts from a clean environment in its own folder; if the grader was started
    from a folder that holds another copy of ``dynlib`` (or the venv points elsewhere), the
    kernel would import a different copy, or none, and every student would score 0.
    """
    probe = "import importlib.util as u; s = u.find_spec('dynlib'); print(s.origin if s else '')"
    env = kernel_env(tempfile.gettempdir())
    done = subprocess.run(
        [sys.executable, "-c", probe], env=env, cwd="/", capture_output=True, text=True, check=False, timeout=60
    )
    theirs = done.stdout.strip()
    ours = os.path.join(os.path.dirname(os.path.dirname(os.path.realpath(__file__))), "__init__.py")
    if not theirs or os.path.realpath(theirs) != ours:
        raise ValueError(
            f"the grader runs dynlib from {os.path.dirname(ours)}, but a kernel started by "
            f"{sys.executable} would import {os.path.dirname(theirs) if theirs else 'no dynlib at all'}; "
            "run dynlib-grade from outside any folder holding a copy of dynlib, with the "
            "environment dynlib is installed in (e.g. .venv/bin/dynlib-grade)"
        )


def apply_limits(uid, limits):
    """Set the kernel's resource limits (soft and hard) in the calling process, from
    :data:`DEFAULTS` updated with ``limits``; the process limit only for a user of its own."""
    limits = {**DEFAULTS, **limits}
    mb = 2**20
    settings = [
        (resource.RLIMIT_AS, limits["memory_mb"] * mb),
        (resource.RLIMIT_CPU, int(limits["cpu_seconds"])),
        (resource.RLIMIT_FSIZE, limits["file_mb"] * mb),
        (resource.RLIMIT_NOFILE, limits["open_files"]),
        (resource.RLIMIT_CORE, 0),
    ]
    if uid is not None:
        settings.append((resource.RLIMIT_NPROC, limits["processes"]))
    for which, value in settings:
        resource.setrlimit(which, (value, value))


def preexec(uid: int | None, limits: dict, connection_file: str, groups: list[str] | None = None):
    """The function Popen runs in the kernel's process (or its ``bwrap``) just before exec:
    join the box's control groups, a new empty session keyring, apply the limits, and hand the
    connection file to ``uid``. (Who the process then becomes is the command's business: it
    starts with :func:`dynlib.grading.privileges.command` whenever ``uid`` is set.)"""

    def apply():
        cgroup.join(groups)
        new_session_keyring()
        apply_limits(uid, limits)
        if uid is not None:
            os.chown(connection_file, uid, uid)

    return apply


def end_all(uid, pgid):
    """End every process the kernel left: its process group, and (root) all of its user."""
    if pgid:
        try:
            os.killpg(pgid, signal.SIGKILL)
        except (ProcessLookupError, PermissionError):
            pass
    if uid is None:
        return
    pid = os.fork()
    if pid == 0:
        try:
            os.setgid(uid)
            os.setuid(uid)
            os.kill(-1, signal.SIGKILL)  # as the sandbox user: reaches only its processes
        finally:
            os._exit(0)
    os.waitpid(pid, 0)


def remove_folder(folder: str) -> bool:
    """Remove a kernel's folder, whatever its shape (any depth, any names, any modes); never
    raises. A tmpfs is unmounted first (MNT_DETACH: nothing it holds is walked at all); what
    is left is removed by ``rm -rf --one-file-system``, which walks any depth without
    following a symbolic link. Returns whether the folder is gone."""
    if os.path.ismount(folder):
        _libc().umount2(folder.encode(), MNT_DETACH)
    try:
        os.rmdir(folder)  # what an unmounted tmpfs leaves: its empty mount point
    except OSError:
        pass
    if os.path.lexists(folder):
        subprocess.run(
            ["rm", "-rf", "--one-file-system", "--", folder],
            stdin=subprocess.DEVNULL,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            check=False,
        )
    return not os.path.lexists(folder)
