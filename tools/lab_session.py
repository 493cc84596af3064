"""Drive JupyterLab in headless Chromium as a student would: the harness of the lab test and
the widget benchmark.

    with lab_server(tree) as lab, lab_browser(lab) as context:
        page = open_notebook(context, lab, "chapters/3_2_2_pendulum.ipynb")
        run_all(page)

:func:`lab_server` starts JupyterLab on 127.0.0.1 (a free port of 8890-8899) serving
``tree``, with its own configuration, data and runtime folders, so that no notebook is
trusted (a student's fresh clone) and nothing outside ``tree`` is written; as root it passes
``--allow-root``. On leaving it stops the server's whole process group (kernels included).
The browser may reach the server and nothing else.
"""

import contextlib
import json
import os
import secrets
import signal
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from dataclasses import dataclass
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from browser_check import CHROMIUM_ARGS, find_chromium  # noqa: E402
from offline_chromium import OFFLINE_ARGS  # noqa: E402

PORTS = range(8890, 8900)
# How often a long wait looks at the page again. Playwright's default looks at every animation
# frame (60 a second), which kept the renderer busy for the minutes a Run All takes.
POLL_MS = 200
# The JavaScript of a rendered notebook: how many code cells are still queued or running.
CELLS_BUSY = """() => Array.from(document.querySelectorAll('.jp-CodeCell .jp-InputPrompt'))
    .filter(prompt => prompt.textContent.includes('*')).length"""
CELLS_NOT_RUN = """() => Array.from(document.querySelectorAll('.jp-CodeCell .jp-InputPrompt'))
    .filter(prompt => !/\\[\\d+\\]/.test(prompt.textContent)).length"""
# Errors (and warnings) are rendered as stderr; Run All stops at the first error.
STDERR = """() => Array.from(document.querySelectorAll(
    '.jp-NotebookPanel .jp-OutputArea-output[data-mime-type="application/vnd.jupyter.stderr"]'))
    .map(output => output.textContent.slice(-600))"""


@dataclass
class Lab:
    url: str
    token: str
    root: Path


def _free_port():
    for port in PORTS:
        with socket.socket() as probe:
            try:
                probe.bind(("127.0.0.1", port))
            except OSError:
                continue
            return port
    raise RuntimeError(f"no free port in {PORTS.start}-{PORTS.stop - 1} for JupyterLab")


def _wait_until_up(url, token, process, timeout=90):
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        if process.poll() is not None:
            raise RuntimeError(f"JupyterLab exited with status {process.returncode}")
        try:
            with urllib.request.urlopen(f"{url}/api/status?token={token}", timeout=2):
                return
        except OSError:
            time.sleep(0.5)
    raise RuntimeError(f"JupyterLab did not answer at {url} within {timeout} s")


@contextlib.contextmanager
def lab_server(root, log=None):
    """Run JupyterLab on the folder ``root``; yield a :class:`Lab`; stop it and its kernels."""
    root = Path(root).resolve()
    token = secrets.token_hex(16)
    port = _free_port()
    with tempfile.TemporaryDirectory(prefix="lab-home-") as home:
        env = dict(os.environ)
        # No "would you like news?" notification over the notebook.
        notification = (
            Path(home) / "settings" / "@jupyterlab" / "apputils-extension" / "notification.jupyterlab-settings"
        )
        notification.parent.mkdir(parents=True)
        notification.write_text('{"fetchNews": "false", "checkForUpdates": false}')
        for variable, folder in [
            ("JUPYTER_CONFIG_DIR", "config"),
            ("JUPYTER_DATA_DIR", "data"),
            ("JUPYTER_RUNTIME_DIR", "runtime"),
            ("JUPYTERLAB_SETTINGS_DIR", "settings"),
            ("JUPYTERLAB_WORKSPACES_DIR", "workspaces"),
            ("IPYTHONDIR", "ipython"),
        ]:
            env[variable] = str(Path(home) / folder)
        command = [
            str(Path(sys.executable).parent / "jupyter-lab"),
            "--no-browser",
            "--ServerApp.ip=127.0.0.1",
            f"--ServerApp.port={port}",
            "--ServerApp.port_retries=0",
            f"--IdentityProvider.token={token}",
            f"--ServerApp.root_dir={root}",
            "--LabApp.news_url=",
            "--LabApp.check_for_updates_class=jupyterlab.NeverCheckForUpdate",
        ]
        if os.getuid() == 0:
            command.append("--allow-root")
        output = open(log, "w") if log else subprocess.DEVNULL
        process = subprocess.Popen(
            command, env=env, cwd=root, stdout=output, stderr=subprocess.STDOUT, start_new_session=True
        )
        try:
            url = f"http://127.0.0.1:{port}"
            _wait_until_up(url, token, process)
            yield Lab(url, token, root)
        finally:
            _stop(process)
            if log:
                output.close()


def _stop(process):
    """Stop the server and everything it started (kernels): its own process group."""
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGTERM)
    try:
        process.wait(timeout=20)
    except subprocess.TimeoutExpired:
        pass
    with contextlib.suppress(ProcessLookupError):
        os.killpg(process.pid, signal.SIGKILL)
    process.wait(timeout=10)


@contextlib.contextmanager
def lab_browser(lab, viewport=(1400, 1000)):
    """A Chromium context that may reach ``lab`` (on the loopback address) and nothing else
    (``tools/offline_chromium.py``; not Playwright's routing, which would turn the cache off and
    have each notebook's page fetch and compile JupyterLab's scripts again)."""
    from playwright.sync_api import sync_playwright

    with sync_playwright() as playwright:
        browser = playwright.chromium.launch(executable_path=find_chromium(), args=[*CHROMIUM_ARGS, *OFFLINE_ARGS])
        context = browser.new_context(viewport={"width": viewport[0], "height": viewport[1]})
        try:
            yield context
        finally:
            browser.close()


def open_notebook(context, lab, path, timeout=90_000):
    """Open the notebook ``path`` (relative to the served folder) and wait for its kernel."""
    page = context.new_page()
    # reset: a fresh workspace, not the tabs a previous page left open
    page.goto(f"{lab.url}/lab/tree/{path}?reset&token={lab.token}")
    page.wait_for_selector(".jp-NotebookPanel .jp-Cell", timeout=timeout)
    wait_for_idle_kernel(page, timeout)
    return page


def close_notebook(page, lab):
    """Close the page and shut down every kernel the server runs (a student closing up)."""
    page.close()
    with urllib.request.urlopen(f"{lab.url}/api/sessions?token={lab.token}", timeout=10) as answer:
        sessions = json.load(answer)
    for session in sessions:
        request = urllib.request.Request(f"{lab.url}/api/sessions/{session['id']}?token={lab.token}", method="DELETE")
        urllib.request.urlopen(request, timeout=30).close()


def wait_for_idle_kernel(page, timeout=90_000):
    """Wait until the status bar says the notebook's kernel is up and idle."""
    page.wait_for_function(
        "() => /\\| Idle/.test(document.querySelector('.jp-StatusBar-Widget, #jp-main-statusbar').textContent)",
        timeout=timeout,
        polling=POLL_MS,
    )


def run_all(page, timeout=900_000):
    """Run All Cells from the Run menu, as a student would, and wait until every cell has run."""
    page.locator(".lm-MenuBar-itemLabel", has_text="Run").first.click()
    page.locator(".lm-Menu-itemLabel", has_text="Run All Cells").first.click()
    page.wait_for_timeout(500)
    page.wait_for_function(
        f"() => ({CELLS_BUSY})() === 0 && (({CELLS_NOT_RUN})() === 0 || ({STDERR})().length > 0)",
        timeout=timeout,
        polling=POLL_MS,
    )


def stderr_outputs(page):
    """The text (its end) of every output the notebook shows on stderr: errors and warnings."""
    return page.evaluate(STDERR)
