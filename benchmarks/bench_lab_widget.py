"""Time from a slider move to the new figure, in JupyterLab, measured in the browser.

    .venv/bin/python benchmarks/bench_lab_widget.py [NOTEBOOK ...]   (default: all three)

JupyterLab (headless Chromium, via tools/lab_session.py) serves a copy of chapters/; each
notebook with a live figure is opened and Run All; then one slider of each figure is moved
one step at a time by the keyboard, alternately right and left. A move's time runs from the
browser's keydown event to the moment the figure's new PNG is decoded and ready to paint, so
it includes the widget message to the kernel, the simulation and drawing there, and the PNG's
way back. Before it prints, it checks each move changed the slider's readout and the picture.
Prints the median per notebook, the slowest of them (goal: under 300 ms) and the median of
all moves, with the load average (the machine may be shared).

First it times a floor: a live figure whose ``draw`` only hands back one of two pictures of
the box explorer rendered beforehand, so its time is the way to the kernel and back, the
browser's decoding and JupyterLab's overhead, which no widget's drawing can remove.
"""

import os
import shutil
import statistics
import sys
import tempfile
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import lab_session  # noqa: E402
import nbformat  # noqa: E402

NOTEBOOKS = ("3_1_2_inertia_tensor", "3_2_2_pendulum", "3_2_3_two_link_simulation")
FLOOR = "round_trip_floor"
FLOOR_CELLS = (
    """import ipywidgets
import dynlib.notebook
from dynlib import draw

dynlib.notebook.setup()
plot = draw.BoxFramePlot()
pictures = []
for x0 in (0.0, 0.01):
    plot.update(0.3, 0.5, 0.2, (x0, 0.0, 0.0))
    pictures.append(plot._repr_png_())


class Drawn:
    def __init__(self, png):
        self.png = png

    def _repr_png_(self):
        return self.png""",
    """slider = ipywidgets.FloatSlider(value=0.0, min=0.0, max=1.0, step=0.01, description="x")
live = dynlib.notebook.live_figure(lambda x: Drawn(pictures[round(100 * x) % 2]), {"x": slider})
dynlib.notebook.show_interactive(live, alt="Two pictures in turn.", alt_zh="两幅图轮流显示。")""",
)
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


def main(names):
    unknown = sorted(set(names) - set(NOTEBOOKS))
    if unknown:
        raise SystemExit(f"unknown notebook {unknown[0]!r}; choose from {', '.join(NOTEBOOKS)}")
    medians, everything = {}, []
    print(f"load average before: {' '.join(f'{v:.2f}' for v in os.getloadavg())} ({os.cpu_count()} CPUs)")
    with tempfile.TemporaryDirectory(prefix="bench-lab-") as folder:
        tree = Path(folder) / "tree"
        shutil.copytree(ROOT / "chapters", tree / "chapters", ignore=shutil.ignore_patterns(".ipynb_checkpoints"))
        floor = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell(cell) for cell in FLOOR_CELLS])
        # the chapters' kernel, so that JupyterLab starts it without asking
        floor.metadata = nbformat.read(tree / "chapters" / f"{NOTEBOOKS[0]}.ipynb", as_version=4).metadata
        nbformat.write(floor, tree / "chapters" / f"{FLOOR}.ipynb")
        with lab_session.lab_server(tree) as server, lab_session.lab_browser(server) as context:
            for name in (FLOOR, *(names or NOTEBOOKS)):
                page = lab_session.open_notebook(context, server, f"chapters/{name}.ipynb")
                lab_session.run_all(page)
                if lab_session.stderr_outputs(page):
                    raise SystemExit(f"{name}: a cell shows an error; no time printed")
                figure = page.locator(".jupyter-widgets.widget-hbox:has(> img.widget-image)").first
                times = time_moves(page, figure)
                lab_session.close_notebook(page, server)
                print(
                    f"{name:28s} median of {MOVES}: {statistics.median(times):6.0f} ms  "
                    f"(min {min(times):.0f}, max {max(times):.0f})",
                    flush=True,
                )
                if name != FLOOR:
                    medians[name] = statistics.median(times)
                    everything += times
    print(f"load average after:  {' '.join(f'{v:.2f}' for v in os.getloadavg())}")
    slowest = max(medians, key=medians.get)
    print(f"slowest widget, {slowest}: median {medians[slowest]:.0f} ms   (goal < 300 ms)")
    print(f"slider move to new figure, median of all {len(everything)} moves: {statistics.median(everything):6.0f} ms")


if __name__ == "__main__":
    main(sys.argv[1:])
