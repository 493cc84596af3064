"""Execute one submitted notebook in a sandboxed kernel and collect its answers as data.

    python -m dynlib.grading.runner --serve FD [--start exec|zygote]

The batch sends a job on the connection FD (a :mod:`multiprocessing.connection` over a socket
pair, one JSON message a job); the runner answers each with one result message (``status``,
untrusted ``payload``, per-cell statuses, timings), and ends when the batch closes its end. The
job names the notebook, the public spec to place beside it, the answer names, the probe calls
for function questions, the limits, and the state file that lets a later batch sweep after the
runner if it is killed (:func:`sweep_state`). ``--start`` names how its kernels start
(:mod:`dynlib.grading.starter`), chosen once per batch. It runs as a separate process (the batch
keeps one per kernel slot and replaces it if it dies) so that nothing a submission does, not
even a flood that exhausts the runner's memory, can stop a batch.

Only the code cells' source is taken from the submission: outputs, metadata and
attachments are dropped, so a malformed or doctored file cannot smuggle anything in.
The notebook runs in :mod:`dynlib.grading.sandbox`; a watchdog ends the kernel when the
submission's total wall-clock time is spent; outputs beyond a cap are dropped.
"""

import asyncio
import hashlib
import json
import multiprocessing.connection
import os
import re
import resource
import signal
import subprocess
import sys
import tempfile
import threading
import time

# nbclient imports nbformat, which imports jsonschema, which imports rfc3987_syntax when it
# is installed: that alone takes over two seconds (it builds a URI grammar) and only checks
# URI formats we never validate. Marking it absent makes jsonschema skip it.
sys.modules.setdefault("rfc3987_syntax", None)

from .budget import RUN, Limits  # noqa: E402
from .results import printable, read_json  # noqa: E402
from .starter import ZYGOTE, Box, KernelStarter, starter  # noqa: E402
from .status import Status  # noqa: E402

DEFAULTS = Limits().part(RUN)


class NotebookError(ValueError):
    """The submission is not a notebook we can read."""


def read_code_cells(path, limits):
    """(sha256 of the file, list of code cell sources); raise NotebookError."""
    with open(path, "rb") as handle:
        data = handle.read(limits["notebook_kb"] * 1024 + 1)
    digest = hashlib.sha256(data).hexdigest()
    if len(data) > limits["notebook_kb"] * 1024:
        raise NotebookError(f"the notebook is larger than {limits['notebook_kb']} kB")
    try:
        raw = json.loads(data.decode("utf-8"))
    except (UnicodeDecodeError, ValueError, RecursionError) as err:
        raise NotebookError(f"the file is not valid notebook JSON ({type(err).__name__})") from None
    cells = raw.get("cells") if isinstance(raw, dict) else None
    if not isinstance(cells, list):
        raise NotebookError("the file has no list of cells")
    sources = []
    for cell in cells:
        if not isinstance(cell, dict) or cell.get("cell_type") != "code":
            continue
        source = cell.get("source", "")
        if isinstance(source, list) and all(isinstance(s, str) for s in source):
            source = "".join(source)
        if not isinstance(source, str):
            raise NotebookError("a code cell's source is not text")
        # a lone surrogate (JSON's "\\udcff") cannot be sent to a kernel as UTF-8: its escape can,
        # and means the same in a string literal (and nothing valid elsewhere, as before)
        sources.append(printable(source))
    if len(sources) > limits["max_cells"]:
        raise NotebookError(f"the notebook has more than {limits['max_cells']} code cells")
    return digest, sources


def harvest_source(names, calls):
    """The cell the runner appends: pack the answers, call functions on the hidden inputs."""
    return (
        "from dynlib.grading.serialize import harvest as _dynlib_harvest\n"
        f"_dynlib_harvest(globals(), {json.dumps(names)}, {json.dumps(calls)})\n"
    )


def _capped_client_class(limits):
    from nbclient import NotebookClient

    class CappedClient(NotebookClient):
        """A client that keeps at most ``output_kb`` of student output (then drops it)."""

        budget = limits["output_kb"] * 1024

        def output(self, outs, msg, display_id, cell_index):
            size = len(json.dumps(msg.get("content", {}), default=str))
            self.budget -= size
            if self.budget < 0:
                if not getattr(self, "_told", False):
                    self._told = True
                    outs.append(_stream("[dynlib-grade: output limit reached, further output dropped]\n"))
                return None
            return super().output(outs, msg, display_id, cell_index)

    return CappedClient


def _stream(text):
    from nbformat.v4 import new_output

    return new_output("stream", name="stderr", text=text)


def run(job):
    """Run the job; return the result dict (never raises for anything a submission does)."""
    limits = {**DEFAULTS, **job.get("limits", {})}
    result = {"status": Status.OK, "payload": None, "cells": [], "sha256": None, "timings": {}}
    try:
        result["sha256"], sources = read_code_cells(job["notebook"], limits)
    except NotebookError as err:
        return {**result, "status": Status.MALFORMED, "message": str(err)}
    except OSError as err:
        return {**result, "status": Status.UNREADABLE, "message": f"cannot read the file ({err.strerror})"}
    return _execute(job, limits, sources, result)


def _execute(job, limits, sources, result):
    import nbformat
    import zmq.asyncio
    from nbclient.exceptions import CellTimeoutError, DeadKernelError

    from . import cgroup, sandbox, syscalls
    from .wire import ANSWER_MIME

    sandbox.precompile_dynlib()
    uid = sandbox.pick_uid()
    boxed = uid is not None and sandbox.capabilities()["namespaces"]
    box_limits = {**sandbox.DEFAULTS, **job.get("limits", {})}
    # bwrap, its init and the holder are in the group too: a few processes more than the kernel's
    groups = cgroup.create(uid, box_limits["memory_mb"], box_limits["processes"] + 4) if boxed else None
    _ACTIVE.update(uid=uid, folder=None, pgid=None, groups=groups)
    folder, home = sandbox.make_folder(uid, boxed, job.get("limits"))
    _ACTIVE["folder"] = folder
    box = Box(
        uid=uid,
        place=(folder, home),
        connection_file=os.path.join(home, "kernel.json"),
        hide=tuple(job.get("hide", [])),
        limits=dict(job.get("limits", {})),
        groups=tuple(groups) if groups else None,
        boxed=boxed,
        seccomp=boxed and syscalls.available(),
    )
    _write_state(job.get("state"))
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell(s) for s in sources]
    nb.cells.append(nbformat.v4.new_code_cell(harvest_source(job["names"], job.get("calls", {}))))
    for name, text in job.get("files", {}).items():
        path = os.path.join(home, os.path.basename(name))
        with open(path, "w", encoding="utf-8") as handle:
            handle.write(text)
        sandbox.give(path, uid)
    # A context of our own, destroyed after the kernel: each context holds a dozen file
    # descriptors (its I/O threads' event fds) that the default shared one never gives back.
    context = zmq.asyncio.Context()
    km = _box_manager_class()(kernel_name="python3", context=context)
    km.connection_file = box.connection_file
    launch = km.launch = current_starter().start(box)
    result["sandbox"] = {
        **sandbox.capabilities(),
        "own_user": uid is not None,
        "namespaces": boxed,
        "warm": launch.warm,
        "groups": groups is not None,
        "seccomp": box.seccomp,
        "folder_mb": box_limits["folder_mb"] if os.path.ismount(folder) else None,
        "uid": uid,  # whose processes and keys were this kernel's (an instructor's audit, the tests)
    }
    if boxed:  # no network in the box: talk over Unix sockets in its folder
        km.transport = "ipc"
        km.ip = os.path.join(home, "ipc")
        km.socket_owner = uid
        # Interrupt a cell by a message the kernel turns into SIGINT to itself: a SIGINT to the
        # process group would reach bwrap too, and end the whole box.
        km.kernel_spec.interrupt_mode = "message"
    client = _capped_client_class(limits)(
        nb,
        km=km,
        timeout=limits["cell_seconds"],
        allow_errors=True,
        interrupt_on_timeout=True,
        shutdown_kernel="immediate",
        record_timing=False,
        store_widget_state=False,
        startup_timeout=60,
        iopub_timeout=10,
    )
    answer_names = [*job["names"], *job.get("calls", {})]
    started = time.monotonic()
    stop = threading.Event()

    def watchdog():
        if not stop.wait(limits["total_seconds"]):
            result["status"] = Status.TIMEOUT
            sandbox.end_all(uid, _ACTIVE.get("pgid"))

    guard = threading.Thread(target=watchdog, daemon=True)
    client.reset_execution_trackers()
    try:
        # The kernel's own stdin, stdout and stderr are /dev/null: whatever it writes to
        # fd 1 or 2 (os.write, os.system, sys.__stdout__) reaches no one.
        with client.setup_kernel(
            cwd=home,
            env=sandbox.kernel_env(home),
            cleanup_kc=True,
            stdin=launch.stdin,
            stdout=subprocess.DEVNULL,
            stderr=subprocess.DEVNULL,
            pass_fds=launch.pass_fds,
            preexec_fn=launch.preexec,
        ):
            _ACTIVE["pgid"] = km.provisioner.pgid if km.provisioner else None
            _write_state(job.get("state"))
            guard.start()
            result["timings"]["start"] = round(time.monotonic() - started, 3)
            for index, cell in enumerate(nb.cells):
                harvest = index == len(nb.cells) - 1
                if harvest:
                    client.timeout = limits["harvest_seconds"]
                    client.budget = limits["harvest_kb"] * 1024
                try:
                    client.execute_cell(cell, index)
                except CellTimeoutError:
                    result["cells"].append(
                        {
                            "cell": index,
                            "status": Status.TIMEOUT,
                            "line": first_line(cell.source),
                            "sets": assigned_names(cell.source, answer_names),
                        }
                    )
                    continue
                if not harvest:
                    result["cells"].append(cell_record(index, cell, answer_names))
            result["timings"]["execute"] = round(time.monotonic() - started - result["timings"]["start"], 3)
    except DeadKernelError:
        if result["status"] == Status.OK:
            result["status"] = Status.KERNEL_DIED
    except Exception as err:  # the kernel failed to start or the protocol broke: fail closed
        if result["status"] == Status.OK:
            result["status"] = Status.KERNEL_FAILED
            result["message"] = f"{type(err).__name__}: {str(err)[:200]}"
    finally:
        km.unpin_sockets()
        launch.close()
        stop.set()
        _end_active()
        context.destroy(linger=0)
        _write_state(None, remove=job.get("state"))
    if result["status"] == Status.OK:
        result["payload"], problem = _read_payload(nb.cells[-1], ANSWER_MIME, limits)
        if problem:
            result["status"], result["message"] = Status.NO_ANSWERS, problem
    result["timings"]["total"] = round(time.monotonic() - started, 3)
    return result


def first_line(source):
    """The cell's first line of code (else its first line), shortened: how a student finds the
    cell in JupyterLab, which shows no cell numbers (and most cells start ``# your code here``).

    >>> first_line("# your code here\\nM_arm = sp.eye(2)\\nM_arm")
    'M_arm = sp.eye(2)'
    """
    lines = [line.strip() for line in source.splitlines() if line.strip()]
    code = [line for line in lines if not line.startswith("#")] or lines
    return (code[0][:77] + "...") if code and len(code[0]) > 80 else (code[0] if code else "")


def assigned_names(source, names):
    """Which of ``names`` the cell's source sets (``name = ...`` or ``def name(``), by its text.

    >>> assigned_names("x = 1\\ndef f(q):\\n    return q", ["x", "f", "y"])
    ['x', 'f']
    """
    return [
        n
        for n in names
        if re.search(rf"^\s*(def\s+{re.escape(n)}\s*\(|{re.escape(n)}\s*(:[^=]*)?=[^=])", source, re.MULTILINE)
    ]


def cell_record(index, cell, names=()):
    """Status of one executed cell: ok, or error with the exception's type and message, the
    cell's first line and the answer names it sets."""
    errors = [o for o in cell.outputs if o.get("output_type") == "error"]
    if not errors:
        return {"cell": index, "status": Status.OK}
    return {
        "cell": index,
        "status": Status.ERROR,
        "error": str(errors[0].get("ename", ""))[:80],
        "message": str(errors[0].get("evalue", ""))[:200],
        "line": first_line(cell.source),
        "sets": assigned_names(cell.source, names),
    }


def _box_manager_class():
    from jupyter_client.manager import AsyncKernelManager

    class BoxManager(AsyncKernelManager):
        """A kernel manager that runs its :class:`dynlib.grading.starter.Launch`: the command,
        then the starter's step once it runs (the zygote's fork into the box), and whose test
        of "alive" asks the starter too (a forked kernel is not the process it started)."""

        launch = None
        socket_owner = None  # boxed: the sandbox uid that must own the kernel's ipc sockets
        socket_fds = None

        def format_kernel_cmd(self, extra_arguments=None):
            return list(self.launch.command)

        async def _async_launch_kernel(self, kernel_cmd, **kw):
            await super()._async_launch_kernel(kernel_cmd, **kw)
            self.launch.launched()
            if self.socket_owner is not None:
                await self._pin_sockets()

        async def _pin_sockets(self):
            """Hold each ipc socket the kernel bound by a descriptor, checked to be a socket of
            the sandbox user and reached by ``open`` that follows no symbolic link, and connect
            through ``/proc/self/fd/N`` only. The kernel can write its folder: it may replace a
            socket's name by a link to any socket of the machine (and ZeroMQ reconnects to the
            name after a kernel dies); a descriptor keeps meaning the socket it was opened on."""
            from .sandbox import open_socket

            ports = {c: getattr(self, f"{c}_port") for c in ("shell", "iopub", "stdin", "control", "hb")}
            folder = os.path.dirname(self.ip)
            started = time.monotonic()
            fds = {}
            while len(fds) < len(ports):
                for channel, port in ports.items():
                    if channel not in fds:
                        fd = open_socket(folder, f"{os.path.basename(self.ip)}-{port}", self.socket_owner)
                        if fd is not None:
                            fds[channel] = fd
                if len(fds) == len(ports):
                    break
                if time.monotonic() - started > 60 or not await self._async_is_alive():
                    for fd in fds.values():
                        os.close(fd)
                    raise RuntimeError("the kernel did not open its sockets")
                await asyncio.sleep(0.01)
            self.socket_fds = fds

        def unpin_sockets(self):
            for fd in (self.socket_fds or {}).values():
                os.close(fd)
            self.socket_fds = None

        def _make_url(self, channel):
            if self.socket_fds is not None:
                return f"ipc:///proc/self/fd/{self.socket_fds[channel]}"
            return super()._make_url(channel)

        def client(self, **kwargs):
            kc = super().client(**kwargs)
            kc._make_url = self._make_url
            return kc

        async def _async_is_alive(self):
            if self.launch.gone is not None and self.launch.gone():
                return False
            return await super()._async_is_alive()

        is_alive = _async_is_alive

    return BoxManager


_STARTER: list[KernelStarter] = []


def use_starter(name: str) -> None:
    """Start this runner's kernels the way ``name`` says (:mod:`dynlib.grading.starter`), from
    now on; the starter used so far is closed."""
    close_starter()
    _STARTER.append(starter(name))


def current_starter() -> KernelStarter:
    """This runner's starter (the zygote's way unless :func:`use_starter` said otherwise)."""
    if not _STARTER:
        _STARTER.append(starter(ZYGOTE))
    return _STARTER[0]


def close_starter() -> None:
    """End what this runner's starter keeps (its zygote); the next kernel starts a new one."""
    while _STARTER:
        _STARTER.pop().close()


# The kernel being run now ({"uid", "folder", "pgid"}), so that a SIGTERM to the runner, or a
# later batch reading the state file after the runner was killed, can end and remove it.
_ACTIVE = {}


def _end_active():
    from . import cgroup, sandbox

    box = dict(_ACTIVE)
    _ACTIVE.clear()
    sandbox.end_all(box.get("uid"), box.get("pgid"))
    cgroup.remove(box.get("groups"))
    if box.get("folder"):
        sandbox.remove_folder(box["folder"])
    sandbox.release_uid(box.get("uid"))


def _write_state(path, remove=None):
    if remove:
        try:
            os.remove(remove)
        except OSError:
            pass
    if path:
        tmp = path + ".tmp"
        with open(tmp, "w", encoding="utf-8") as handle:
            json.dump({"pid": os.getpid(), **_ACTIVE}, handle)
        os.replace(tmp, path)


def sweep_state(path):
    """End and remove what a runner that is no longer alive left (read from its state file).

    Safe to call on any state file: a runner that is still alive is left alone, and only
    the sandbox user id, the kernel folder and the control groups it recorded are touched.
    Never raises: what cannot be removed now is tried again by the next sweep.
    """
    from . import cgroup, sandbox

    state = read_json(path)
    if not isinstance(state, dict):
        return _remove_quietly(path)
    try:
        os.kill(int(state.get("pid")), 0)
        return None  # still running: not ours to sweep
    except (ProcessLookupError, TypeError, ValueError, OverflowError):
        pass
    except PermissionError:
        return None
    gone = True
    uid = state.get("uid")
    if isinstance(uid, int) and sandbox.UID_BASE <= uid < sandbox.UID_BASE + sandbox.UID_COUNT:
        sandbox.end_all(uid, None)
    groups = [g for g in state.get("groups") or () if isinstance(g, str) and cgroup.is_ours(g)]
    gone = cgroup.remove(groups) and gone
    folder = state.get("folder")
    if (
        isinstance(folder, str)
        and os.path.basename(folder).startswith(sandbox.FOLDER_PREFIX)
        and os.path.dirname(folder) == tempfile.gettempdir()
    ):
        gone = sandbox.remove_folder(folder) and gone
    return _remove_quietly(path) if gone else None


def _remove_quietly(path):
    try:
        os.remove(path)
    except OSError:
        pass


def _read_payload(cell, mime, limits):
    texts = [o.get("data", {}).get(mime) for o in cell.outputs if o.get("output_type") == "display_data"]
    texts = [t for t in texts if isinstance(t, str)]
    if len(texts) != 1:
        errors = [o for o in cell.outputs if o.get("output_type") == "error"]
        reason = f" ({str(errors[0].get('ename', ''))[:60]})" if errors else ""
        return None, "the grader could not collect the answers from the notebook" + reason
    if len(texts[0]) > limits["harvest_kb"] * 1024:
        return None, "the answers are too large"
    try:
        return json.loads(texts[0]), None
    except (ValueError, RecursionError):
        return None, "the answers could not be read"


_JOBS = [0]


def run_job(job: dict) -> dict:
    """:func:`run`, and which runner ran it, its how-manieth job that was, and how many file
    descriptors the runner holds after it (a number that must not grow from job to job)."""
    result = run(job)
    _JOBS[0] += 1
    result["runner"] = {"pid": os.getpid(), "job": _JOBS[0], "open_files": len(os.listdir("/proc/self/fd"))}
    return result


def serve(connection: multiprocessing.connection.Connection) -> None:
    """Answer each job message on ``connection`` with its result message, until the other end
    closes. The connection never shares a stream with anything a kernel can write to, and no
    kernel holds it (Popen closes every descriptor it is not given)."""
    while True:
        try:
            job = json.loads(connection.recv_bytes())
        except (EOFError, OSError):
            return
        # ensure_ascii: a lone surrogate a kernel sent travels as its escape
        connection.send_bytes(json.dumps(run_job(job)).encode("ascii"))


def _on_sigterm(signum, frame):
    _end_active()
    os._exit(128 + signum)


def main(argv: list[str] | None = None) -> int:
    """``runner --serve FD [--start NAME]``: serve jobs on the connection FD (:func:`serve`).
    SIGTERM ends the kernel being run, removes its folder, and exits."""
    argv = sys.argv[1:] if argv is None else argv
    if len(argv) not in (2, 4) or argv[0] != "--serve" or not argv[1].isdigit() or argv[2:3] not in ([], ["--start"]):
        raise ValueError(f"argv: expected --serve FD [--start exec|zygote], got {argv}")
    cap = DEFAULTS["runner_memory_mb"] * 2**20
    resource.setrlimit(resource.RLIMIT_AS, (cap, cap))
    if os.geteuid() == 0:
        from . import sandbox

        sandbox.private_mounts()  # the kernels' tmpfs folders then end with this runner, even killed
    signal.signal(signal.SIGTERM, _on_sigterm)
    use_starter(argv[3] if len(argv) == 4 else ZYGOTE)
    fd = int(argv[1])
    os.set_inheritable(fd, False)
    try:
        serve(multiprocessing.connection.Connection(fd))
    finally:
        close_starter()
    return 0


if __name__ == "__main__":
    sys.exit(main())
