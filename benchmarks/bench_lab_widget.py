"""Time from a slider move to the new figure, in JupyterLab, measured in the browser.

    .venv/bin/python benchmarks/bench_lab_widget.py

JupyterLab (headless Chromium, via tools/lab_session.py) serves a copy of chapters/; each
notebook with a live figure is opened and Run All; then one slider of each figure is moved
one step at a time by the keyboard, alternately right and left. A move's time runs from the
browser's keydown event to the moment the figure's new PNG is decoded and ready to paint, so
it includes the widget message to the kernel, the simulation and drawing there, and the PNG's
way back. Before it prints, it checks each move changed the slider's readout and the picture.
Prints the median per notebook and over all moves. Goal: median under 300 ms.
"""

import shutil
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import lab_session  # noqa: E402

NOTEBOOKS = ("3_1_2_inertia_tensor", "3_2_2_pendulum", "3_2_3_two_link_simulation")
WARM_UP, MOVES = 2, 15
# Resolves, for the next keydown, to the ms until the figure's new src is decoded.
ARM_TIMER = """img => { window.dynlibMove = new Promise(resolve => {
    let start = null;
    document.addEventListener('keydown', () => { start = performance.now(); }, {capture: true, once: true});
    const seen = new MutationObserver(() => {
        seen.disconnect();
        img.decode().then(() => resolve({ms: performance.now() - start, src: img.src}));
    });
    seen.observe(img, {attributes: true, attributeFilter: ['src']});
}); }"""


def time_moves(page, figure):
    image = figure.locator("img.widget-image")
    slider = figure.locator(".widget-slider").first
    readout = slider.locator(".widget-readout")
    figure.scroll_into_view_if_needed()
    times = []
    for move in range(WARM_UP + MOVES):
        before = (readout.inner_text(), image.get_attribute("src"))
        page.evaluate(ARM_TIMER, image.element_handle())
        slider.locator(".noUi-handle").focus()
        page.keyboard.press("ArrowRight" if move % 2 == 0 else "ArrowLeft")
        result = page.evaluate("() => window.dynlibMove")
        if readout.inner_text() == before[0] or result["src"] == before[1]:
            raise SystemExit(f"move {move + 1}: the slider or the picture did not change; no time printed")
        if move >= WARM_UP:
            times.append(result["ms"])
    return times


def main():
    everything = []
    with tempfile.TemporaryDirectory(prefix="bench-lab-") as folder:
        tree = Path(folder) / "tree"
        shutil.copytree(ROOT / "chapters", tree / "chapters", ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
        with lab_session.lab_server(tree) as server, lab_session.lab_browser(server) as context:
            for name in NOTEBOOKS:
                page = lab_session.open_notebook(context, server, f"chapters/{name}.ipynb")
                lab_session.run_all(page)
                if lab_session.stderr_outputs(page):
                    raise SystemExit(f"{name}: a cell shows an error; no time printed")
                figure = page.locator(".jupyter-widgets.widget-hbox:has(> img.widget-image)").first
                times = time_moves(page, figure)
                everything += times
                print(
                    f"{name:28s} median of {MOVES}: {statistics.median(times):6.0f} ms  "
                    f"(min {min(times):.0f}, max {max(times):.0f})",
                    flush=True,
                )
                lab_session.close_notebook(page, server)
    print(
        f"slider move to new figure, median of all {len(everything)} moves: "
        f"{statistics.median(everything):6.0f} ms   (goal < 300 ms)"
    )


if __name__ == "__main__":
    main()
