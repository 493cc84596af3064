"""One memory cap and one process cap for a whole box, as a control group of its own.

Resource limits (``setrlimit``) hold per process: four processes of 2 GiB each hold 8 GiB.
A control group counts every process of the box together, and the memory count includes
what the box writes into its tmpfs folders. Where the machine lets root make groups (cgroup
v2 with the ``memory`` and ``pids`` controllers given to the grader's group, or cgroup v1's
``memory`` and ``pids`` hierarchies), :func:`create` makes ``dynlib-grade-<uid>`` inside the
grader's own group, so the box is also held to whatever the grader is held to. Every process
of the box joins it (:func:`join`, before the box is made or the kernel is forked), and it
is removed once they have ended (:func:`remove`). Where no group can be made, :func:`create`
returns None and only the per-process limits hold.

>>> own_groups("0::/a/b\\n4:memory:/m\\n8:pids:/p\\n")
{'': '/a/b', 'memory': '/m', 'pids': '/p'}
"""

import os
import time

ROOT = "/sys/fs/cgroup"
PREFIX = "dynlib-grade-"


def own_groups(text: str | None = None) -> dict[str, str]:
    """{controller ('' for cgroup v2): path} of the calling process, from /proc/self/cgroup."""
    if text is None:
        with open("/proc/self/cgroup", encoding="ascii") as handle:
            text = handle.read()
    found = {}
    for line in text.splitlines():
        parts = line.split(":", 2)
        if len(parts) == 3:
            for name in parts[1].split(",") if parts[1] else [""]:
                found[name] = parts[2]
    return found


def _v1_limits(memory_bytes, processes):
    return {"memory": {"memory.limit_in_bytes": memory_bytes}, "pids": {"pids.max": processes}}


def _v2_limits(memory_bytes, processes):
    return {"": {"memory.max": memory_bytes, "memory.swap.max": 0, "pids.max": processes}}


def _places(name):
    """[(folder to make, {file: value})] for this machine's cgroup layout, or None."""
    groups = own_groups()
    if os.path.exists(os.path.join(ROOT, "cgroup.controllers")):  # cgroup v2 only
        return [(os.path.join(ROOT, groups.get("", "/").lstrip("/"), name), "")]
    if all(os.path.isdir(os.path.join(ROOT, c)) and c in groups for c in ("memory", "pids")):
        return [(os.path.join(ROOT, c, groups[c].lstrip("/"), name), c) for c in ("memory", "pids")]
    return None


def create(uid: int, memory_mb: int, processes: int) -> list[str] | None:
    """Make the group of ``uid``'s box; return its folders (one per hierarchy), or None when
    this machine does not let us (every folder made so far is removed again)."""
    places = _places(f"{PREFIX}{uid}")
    if places is None:
        return None
    v2 = places[0][1] == ""
    limits = (_v2_limits if v2 else _v1_limits)(int(memory_mb) * 2**20, int(processes))
    made = []
    try:
        for folder, controller in places:
            os.makedirs(folder, exist_ok=True)
            made.append(folder)
            for name, value in limits[controller].items():
                path = os.path.join(folder, name)
                if name == "memory.swap.max" and not os.path.exists(path):
                    continue  # a machine without swap has no such file
                with open(path, "w", encoding="ascii") as handle:
                    handle.write(str(value))
    except OSError:
        remove(made)
        return None
    return made


def join(folders: list[str] | None, pid: int | None = None) -> None:
    """Move process ``pid`` (default: the caller) into each of ``folders``; its children follow."""
    for folder in folders or ():
        with open(os.path.join(folder, "cgroup.procs"), "w", encoding="ascii") as handle:
            handle.write(str(pid or os.getpid()))


def remove(folders: list[str] | None, seconds: float = 2.0) -> bool:
    """Remove ``folders`` once their processes are gone (they may take a moment to exit after
    SIGKILL); return whether all are gone. Never raises."""
    deadline = time.monotonic() + seconds
    left = [f for f in folders or () if os.path.isdir(f)]
    while left:
        for folder in list(left):
            try:
                os.rmdir(folder)
                left.remove(folder)
            except FileNotFoundError:
                left.remove(folder)
            except OSError:
                pass
        if not left or time.monotonic() > deadline:
            break
        time.sleep(0.02)
    return not left


def is_ours(folder: str) -> bool:
    """Whether ``folder`` is a box's group this module made (a state file names it)."""
    real = os.path.realpath(folder)
    return real.startswith(ROOT + os.sep) and os.path.basename(real).startswith(PREFIX)
