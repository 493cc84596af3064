"""How a kernel starts: one interface (:class:`KernelStarter`), two ways, chosen once per batch.

A batch picks the way once (:func:`choose`) and tells each runner at its start
(``runner --serve FD --start NAME``); the runner makes one starter (:func:`starter`) and asks it
for every kernel: ``start(box)`` returns the :class:`Launch` that the kernel manager runs.
Both ways make the same box with ``bwrap`` (:func:`dynlib.grading.sandbox.box_command`), with
the same control groups, keyring, limits and system call filter, and drop to the sandbox user
by the same routine (:func:`dynlib.grading.privileges.drop_privileges`):

- ``exec`` (:class:`ExecStarter`): the kernel's command line is the box's words, the drop
  (:func:`dynlib.grading.privileges.command`), then ``python -m dynlib.grading.kernel``. Each
  kernel is a new interpreter: new hash seed, new random state.
- ``zygote`` (:class:`ZygoteStarter`): ``bwrap`` runs the zygote's holder in the box (after the
  same drop), and the runner's zygote forks the kernel into it (:mod:`dynlib.grading.zygote`),
  with ipykernel, SymPy, NumPy and dynlib already imported. A kernel forked from one zygote has
  its hash seed (a running interpreter cannot change it). Without a box, or when the zygote
  cannot start, a kernel is started by exec.

Kernels started the zygote's way cost about a third of the CPU (GRADING.md, "How kernels
start"), but the zygote's own start is paid once per runner: :func:`choose` takes it only when
each runner will start several kernels.

>>> choose(submissions=200, runners=2), choose(submissions=1, runners=1)
('zygote', 'exec')
"""

import dataclasses
import os
import subprocess
import sys
from collections.abc import Callable
from typing import Protocol

from . import privileges, sandbox, syscalls

EXEC, ZYGOTE = "exec", "zygote"
STARTERS = (EXEC, ZYGOTE)
# A runner's zygote costs about 0.9 s of CPU to start and saves about 0.86 s of CPU a kernel
# (GRADING.md, "How kernels start"): it pays for itself from a runner's second kernel.
ZYGOTE_FROM = 2


@dataclasses.dataclass(frozen=True)
class Box:
    """Where and as whom one kernel runs: ``uid`` (None: the grader's own user), ``place``
    (:func:`dynlib.grading.sandbox.make_folder`'s pair (F, F/home)), its connection file, the
    folders to hide, the job's limits (overrides of :data:`dynlib.grading.sandbox.DEFAULTS`),
    its control groups (or None), whether it is a ``bwrap`` box, and whether it is filtered."""

    uid: int | None
    place: tuple[str, str]
    connection_file: str
    hide: tuple[str, ...] = ()
    limits: dict = dataclasses.field(default_factory=dict)
    groups: tuple[str, ...] | None = None
    boxed: bool = False
    seccomp: bool = False


@dataclasses.dataclass
class Launch:
    """One kernel's start: the ``command`` to run with ``stdin``, ``pass_fds`` and ``preexec``;
    :meth:`launched` once it runs, :meth:`gone` to ask whether the kernel has ended (None: the
    kernel is the process started, the kernel manager's own test holds), :meth:`close` after.
    ``warm`` says whether the kernel is forked from the zygote."""

    command: list[str]
    pass_fds: tuple[int, ...] = ()
    stdin: int = subprocess.DEVNULL
    preexec: Callable[[], None] | None = None
    warm: bool = False
    after: Callable[[], None] | None = None
    gone: Callable[[], bool] | None = None
    fds: list[int] = dataclasses.field(default_factory=list)  # ours to close once it runs
    closers: list[Callable[[], None]] = dataclasses.field(default_factory=list)

    def launched(self) -> None:
        """Close the parent's copies of what the box was given, then finish the start."""
        self._close_fds()
        if self.after:
            self.after()

    def close(self) -> None:
        """Close whatever of this start is still open (safe to call more than once)."""
        self._close_fds()
        while self.closers:
            self.closers.pop()()

    def _close_fds(self):
        while self.fds:
            os.close(self.fds.pop())


class KernelStarter(Protocol):
    """Starts kernels, one :class:`Box` at a time; made once per runner (:func:`starter`)."""

    name: str

    def start(self, box: Box) -> Launch: ...

    def close(self) -> None: ...


def kernel_command(connection_file: str, boxed: bool) -> list[str]:
    """The kernel's own words (:mod:`dynlib.grading.kernel`). In a box its parent is the box's
    init, never the runner, so ipykernel's watch on its parent (which would end it at once) is
    turned off: ``bwrap --die-with-parent`` does that job."""
    words = [sys.executable, "-m", "dynlib.grading.kernel", "-f", connection_file]
    return [*words, "--IPKernelApp.parent_handle=0"] if boxed else words


def _preexec(box):
    return sandbox.preexec(box.uid, box.limits, box.connection_file, list(box.groups) if box.groups else None)


class ExecStarter:
    """Each kernel a new interpreter, in its box (:func:`dynlib.grading.sandbox.box_command`)
    when ``box.boxed``, else as ``box.uid`` when set, else as the grader's user."""

    name = EXEC

    def start(self, box: Box) -> Launch:
        launch = Launch(command=[], preexec=_preexec(box))
        kernel = kernel_command(box.connection_file, box.boxed)
        if not box.boxed:
            launch.command = [*privileges.command(box.uid), *kernel] if box.uid is not None else kernel
            return launch
        try:
            filter_fd = syscalls.bpf_pipe() if box.seccomp else None
            if filter_fd is not None:
                launch.fds.append(filter_fd)
            words = sandbox.box_command(box.uid, box.place, box.hide, filter_fd)
            words, box_fd = sandbox.options_through_pipe(words)
            launch.fds.append(box_fd)
        except BaseException:
            launch.close()
            raise
        launch.command, launch.pass_fds = [*words, *kernel], tuple(launch.fds)
        return launch

    def close(self) -> None:
        """Nothing to end: an exec'd kernel is all the kernel manager's."""


class ZygoteStarter:
    """Boxed kernels forked from this runner's zygote (started at its first boxed kernel, again
    if it died); any other kernel, or every kernel when the zygote cannot start, by exec."""

    name = ZYGOTE

    def __init__(self) -> None:
        self.zygote = None
        self.fallback = ExecStarter()

    def start(self, box: Box) -> Launch:
        from .zygote import WarmStart, holder_command

        zygote = self._zygote() if box.boxed else None
        if zygote is None:
            return self.fallback.start(box)
        warm = WarmStart()
        launch = Launch(command=[], preexec=_preexec(box), warm=True, stdin=warm.hold_r)
        launch.closers.append(warm.close)
        try:
            filter_fd = syscalls.bpf_pipe() if box.seccomp else None  # the holder's (the kernel loads its own)
            if filter_fd is not None:
                launch.fds.append(filter_fd)
            words = warm.box_words(sandbox.box_command(box.uid, box.place, box.hide, filter_fd))
            words, box_fd = sandbox.options_through_pipe(words)
            launch.fds.append(box_fd)
        except BaseException:
            launch.close()
            raise
        launch.command = [*words, *holder_command(warm.ready_w)]
        launch.pass_fds = (*launch.fds, *warm.pass_fds)
        request = {
            "uid": box.uid,
            "folder": box.place[1],
            "connection_file": box.connection_file,
            "limits": box.limits,
            "groups": list(box.groups) if box.groups else None,
            "seccomp": box.seccomp,
        }
        launch.after = lambda: warm.launched(zygote, request)
        launch.gone = warm.kernel_gone
        return launch

    def _zygote(self):
        from .zygote import Zygote, ZygoteError

        if self.zygote is not None and self.zygote.alive():
            return self.zygote
        self.close()
        try:
            self.zygote = Zygote()
        except (ZygoteError, OSError):
            return None
        return self.zygote

    def close(self) -> None:
        """End the zygote, if one runs (the next boxed kernel starts a new one)."""
        if self.zygote is not None:
            self.zygote.close()
            self.zygote = None


def starter(name: str) -> KernelStarter:
    """The starter called ``name`` (one of :data:`STARTERS`); ValueError for any other.

    >>> starter("exec").name
    'exec'
    """
    if name == EXEC:
        return ExecStarter()
    if name == ZYGOTE:
        return ZygoteStarter()
    raise ValueError(f"start: expected one of {', '.join(STARTERS)}, got {name!r}")


def choose(submissions: int, runners: int) -> str:
    """How a batch of ``submissions`` kernels on ``runners`` runners starts them: the zygote
    when each runner starts at least :data:`ZYGOTE_FROM` kernels, else exec (so a Gradescope
    container, one kernel, never pays for a zygote)."""
    return ZYGOTE if submissions >= ZYGOTE_FROM * max(1, runners) else EXEC
