"""The kernel's box, seen from inside: scrubbed environment, a folder of its own holding only
the public spec, limits; and the fallback when the machine allows no user switch or namespaces."""

import fcntl
import os
import sys

import nbformat
import pytest

from dynlib.grading import runner, sandbox

PROBE = """
import os, resource
leak = int("DYNLIB_TEST_SECRET" in os.environ or "VIRTUAL_ENV" in os.environ)
home_is_cwd = int(os.environ.get("HOME") == os.getcwd())
has_spec = int(os.path.exists("spec.public.json"))
has_notebook = int(any(name.endswith(".ipynb") for name in os.listdir(".")))
limits = [resource.getrlimit(resource.RLIMIT_AS)[0], resource.getrlimit(resource.RLIMIT_FSIZE)[0]]
import sys, dynlib.grading.checker
light_kernel = int(sys.modules.get("debugpy", 0) is None and not get_ipython().history_manager.enabled)
dynlib_compiled = int(os.path.exists(dynlib.grading.checker.__cached__))
"""
NAMES = ["leak", "home_is_cwd", "has_spec", "has_notebook", "limits", "light_kernel", "dynlib_compiled"]
# In the box: scratch folders are private and empty (a file written there stays there), and
# the PID namespace shows the kernel only its own few processes (no runner, no other kernel).
TOKEN = "dynlib-sandbox-probe-token"
SOLUTIONS = os.path.join(
    os.path.dirname(os.path.dirname(os.path.abspath(__file__))), "exercises", "src", "ex_3_1_inertia.ipynb"
)  # beside the dynlib package the kernel does see
BOX_PROBE = f"""
import sys as _sys
import dynlib as _dynlib
scratch_private = 1
# /tmp holds the way down to what the box mounts back (the kernel's own folder, and dynlib and
# Python when they live under /tmp, as in a clone there), and nothing else
_mounted = {{path.split("/")[2] for path in (os.getcwd(), _dynlib.__file__, _sys.prefix, _sys.base_prefix)
            if path.startswith("/tmp/")}}
for place in ("/dev/shm", "/var/tmp", "/run/lock", "/tmp"):
    scratch_private *= int(set(os.listdir(place)) == (_mounted if place == "/tmp" else set()))
    with open(os.path.join(place, {TOKEN!r}), "w") as handle:
        handle.write("x")
processes = len([p for p in os.listdir("/proc") if p.isdigit()])
sees_solutions = int(os.path.exists({SOLUTIONS!r}))
# Forked from the zygote, not exec'd: no capability in any set, no new privileges, no groups, one
# user id of the sandbox's, and an environment at start (what /proc shows) as scrubbed as os.environ
_status = dict(line.split(":", 1) for line in open("/proc/self/status") if ":" in line)
_ids = set(_status["Uid"].split() + _status["Gid"].split())
unprivileged = int(
    all(int(_status[k], 16) == 0 for k in ("CapInh", "CapPrm", "CapEff", "CapBnd", "CapAmb"))
    and _status["NoNewPrivs"].strip() == "1" and not _status["Groups"].split()
    and len(_ids) == 1 and {sandbox.UID_BASE} <= int(_ids.pop()) < {sandbox.UID_BASE} + 5000
)
environ_clean = int(b"DYNLIB_TEST_SECRET" not in open("/proc/self/environ", "rb").read())
_links = []
for _fd in os.listdir("/proc/self/fd"):
    try:
        _links.append(os.readlink("/proc/self/fd/" + _fd))
    except OSError:  # the listing's own descriptor, closed by now
        pass
# (ipykernel puts pipes of its own on 1 and 2, to capture what is written there; its sockets are its own)
stdin_null = int(os.readlink("/proc/self/fd/0") == "/dev/null")
import sympy as _sp
_held = [link.split("[")[1][:-1] for link in _links if link.startswith(("pipe:", "socket:"))]
pipes = _sp.Symbol(" ".join(_held) or "none")
"""
BOX_NAMES = ["scratch_private", "processes", "sees_solutions", "unprivileged", "environ_clean", "stdin_null"]


def run_probe(folder, box=False, keep_starter=False):
    path = folder / "probe.ipynb"
    cells = [nbformat.v4.new_code_cell(PROBE + (BOX_PROBE if box else ""))]
    nbformat.write(nbformat.v4.new_notebook(cells=cells), str(path))
    names = NAMES + (BOX_NAMES + ["pipes"] if box else [])
    job = {
        "notebook": str(path),
        "names": names,
        "files": {"spec.public.json": "{}"},
        "limits": {"memory_mb": 1536, "file_mb": 8},
    }
    os.environ["DYNLIB_TEST_SECRET"] = "do-not-leak"
    if not keep_starter:
        runner.close_starter()  # so that the zygote, too, starts while the grader holds the secret
    try:
        result = runner.run(job)
        zygote = getattr(runner.current_starter(), "zygote", None)
        zygote_pipes = {str(inode) for inode in zygote.inodes} if zygote else set()
    finally:
        del os.environ["DYNLIB_TEST_SECRET"]
    assert result["status"] == "ok", result
    answers = result["payload"]["answers"]
    flat = {name: int(answers[name][1]) for name in names if name not in ("limits", "pipes")}
    flat["limits"] = [int(item[1]) for item in answers["limits"][1:]]
    if box:
        flat["pipes_to_zygote"] = set(answers["pipes"][1].split()) & zygote_pipes
    return result, flat


BOXED = sandbox.capabilities()["namespaces"]


@pytest.fixture(scope="module")
def probe(tmp_path_factory):
    return run_probe(tmp_path_factory.mktemp("probe"), box=BOXED)


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_scratch_folders_are_private_and_empty(probe):
    result, seen = probe
    assert result["sandbox"]["namespaces"] is True
    assert seen["scratch_private"] == 1
    for place in ("/dev/shm", "/var/tmp", "/run/lock", "/tmp"):
        assert not os.path.exists(os.path.join(place, TOKEN))  # what the kernel wrote went with its box


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_kernel_sees_only_its_own_processes_and_not_the_solutions(probe):
    _, seen = probe
    assert 1 <= seen["processes"] <= 4  # the box's init and the kernel (the host has hundreds)
    assert os.path.exists(SOLUTIONS) and seen["sees_solutions"] == 0


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_kernel_forked_from_the_zygote_holds_no_privilege_nor_any_of_its_files(probe):
    result, seen = probe
    assert result["sandbox"]["warm"] is True
    assert seen["unprivileged"] == 1 and seen["environ_clean"] == 1
    assert seen["stdin_null"] == 1 and seen["pipes_to_zygote"] == set()


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_a_kernel_started_by_exec_is_boxed_all_the_same(tmp_path):
    runner.use_starter("exec")
    try:
        result, seen = run_probe(tmp_path, box=True, keep_starter=True)
    finally:
        runner.close_starter()
    assert result["sandbox"]["warm"] is False and result["sandbox"]["namespaces"] is True
    assert seen["scratch_private"] == 1 and seen["sees_solutions"] == 0 and seen["unprivileged"] == 1


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_box_command_hides_the_named_folders_and_shows_its_own(tmp_path):
    folder, secret = tmp_path / "box", tmp_path / "secret"
    (folder / "home").mkdir(parents=True)
    secret.mkdir()
    shown_secret = os.path.join(sys.prefix, "lib")  # a hidden folder inside something the box shows
    home = str(folder / "home")
    words = sandbox.box_command(sandbox.UID_BASE + 4999, (str(folder), home), [str(secret), shown_secret])
    assert words[words.index(home) - 1 : words.index(home) + 2] == ["--bind", home, home]
    assert words[words.index(shown_secret) - 1] == "--tmpfs"  # an empty tmpfs over the hidden folder
    assert str(secret) not in words  # not in the box at all: not even its name is shown
    assert words[words.index("/tmp") - 2 : words.index("/tmp") + 1] == ["--bind", str(folder / "scratch-tmp"), "/tmp"]
    assert "--unshare-pid" in words and "--die-with-parent" in words and "--unshare-net" in words


def test_environment_is_scrubbed(probe):
    _, seen = probe
    assert seen["leak"] == 0 and seen["home_is_cwd"] == 1


def test_folder_holds_the_public_spec_but_not_the_submission_file(probe):
    _, seen = probe
    assert seen["has_spec"] == 1 and seen["has_notebook"] == 0


def test_limits_are_applied(probe):
    _, seen = probe
    assert seen["limits"] == [1536 * 2**20, 8 * 2**20]


def test_kernel_runs_without_debugger_and_history_and_imports_compiled_dynlib(probe):
    _, seen = probe
    assert seen["light_kernel"] == 1 and seen["dynlib_compiled"] == 1


def test_fallback_without_own_user_still_grades(tmp_path, monkeypatch):
    monkeypatch.setattr(sandbox, "_support", {"own_user": False, "namespaces": False})
    result, seen = run_probe(tmp_path)
    assert result["sandbox"]["own_user"] is False
    assert seen["leak"] == 0 and seen["limits"] == [1536 * 2**20, 8 * 2**20]


DRAW = """
import random, numpy, sympy, sympy.core.random
draws = sympy.Symbol(f"{random.random()} {sympy.core.random.rng.random()} {numpy.random.random()}")
"""


@pytest.mark.skipif(not BOXED, reason="needs root and bubblewrap (bwrap)")
def test_each_kernel_forked_from_one_zygote_draws_its_own_random_numbers(tmp_path):
    path = tmp_path / "draw.ipynb"
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(DRAW)]), str(path))
    seen = []
    for _ in range(2):
        result = runner.run({"notebook": str(path), "names": ["draws"]})
        assert result["status"] == "ok" and result["sandbox"]["warm"] is True, result
        seen.append(result["payload"]["answers"]["draws"][1].split())
    assert all(first != second for first, second in zip(*seen)), seen  # Python's, SymPy's, NumPy's


OWN_USER = sandbox.capabilities()["own_user"]


@pytest.mark.skipif(not OWN_USER, reason="sandbox user ids are claimed as root only")
def test_a_released_uid_leaves_no_claim_file():
    uid = sandbox.pick_uid()
    path = os.path.join(sandbox._claims_folder(), str(uid))
    assert os.path.exists(path)  # claimed: its file is locked
    sandbox.release_uid(uid)
    assert not os.path.exists(path)


def test_a_lock_on_a_claim_file_its_holder_removed_is_no_claim(tmp_path, monkeypatch):
    """A runner opens a uid's claim file just before its holder releases it (removes the file,
    then unlocks) and a third runner claims the uid by a new file of that name; the late
    runner's lock then works, on a file no one else sees: it must not count as a claim."""
    folder, uid = str(tmp_path), 61234
    held = sandbox.claim(folder, uid)
    third = []
    real = fcntl.flock

    def flock_after_a_release(fd, operation):
        if not third:  # between the late runner's open and its lock
            third.append(None)
            sandbox._unclaim(folder, uid, held)
            third[0] = sandbox.claim(folder, uid)
        return real(fd, operation)

    monkeypatch.setattr(sandbox.fcntl, "flock", flock_after_a_release)
    assert sandbox.claim(folder, uid) is None  # the third runner holds the id
    assert third[0] is not None and os.listdir(folder) == [str(uid)]
    sandbox._unclaim(folder, uid, third[0])


@pytest.mark.skipif(not OWN_USER, reason="sandbox user ids are claimed as root only")
def test_a_sweep_removes_the_claim_files_no_one_holds(tmp_path, monkeypatch):
    monkeypatch.setattr(sandbox, "_claims_folder", lambda: str(tmp_path))
    (tmp_path / "61300").write_text("")  # what a runner killed by SIGKILL leaves
    held = sandbox.claim(str(tmp_path), 61301)  # another runner's, in use
    assert sandbox.sweep_claims() == 1
    assert sorted(os.listdir(tmp_path)) == ["61301"]
    sandbox._unclaim(str(tmp_path), 61301, held)
