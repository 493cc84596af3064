"""Chromium that reaches no host but this machine's loopback address, without Playwright's routing.

    browser = playwright.chromium.launch(executable_path=find_chromium(), args=[*CHROMIUM_ARGS, *OFFLINE_ARGS])

Chromium never sends a request for a loopback address (``127.0.0.1``, the local server of the
built book or of JupyterLab) through a proxy; every other request, a host name or an address, goes to
the proxy :data:`OFFLINE_ARGS` names, where nothing listens, and fails. Playwright's
``route("**/*", ...)`` refused them as well, but it intercepts every request of the page and turns
Chromium's cache off, so each page fetched and compiled the same scripts (MathJax, JupyterLab's
bundles) again: printing the book took twice the CPU. Whoever must report a request to another
host says so with :func:`report_outside_requests` (the browser check, ``tools/book_pdf.py``).

>>> OFFLINE_ARGS
['--proxy-server=http://127.0.0.1:9']
"""

# Port 9 (discard) on the loopback address: nothing listens there, so the proxy refuses at once.
OFFLINE_ARGS = ["--proxy-server=http://127.0.0.1:9"]


def report_outside_requests(page, base_url: str, report) -> None:
    """Call ``report(problem)`` for each request of ``page`` to anything but the local server at
    ``base_url`` (or an inline ``data:`` or ``blob:`` URL): a page of the book must work offline."""

    def seen(request):
        if not request.url.startswith((base_url, "data:", "blob:")):
            report(f"tried to reach the network: {request.url}")

    page.on("request", seen)
