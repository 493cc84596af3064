"""The notebooks in JupyterLab, as a student with a fresh clone uses them (headless Chromium).

JupyterLab serves a copy of ``chapters/``, ``exercises/`` and ``book/`` (so the test never
writes into the working tree), with fresh Jupyter folders, so no notebook is trusted. For every
notebook with a widget or an animation: its stored pictures and animations show before anything
runs; Run All (the Run menu) shows no error; every animation plays and pauses; every control of
every widget, moved one step, changes its figure; saving it gives back the stored file byte for
byte. Opening and saving a notebook without running it leaves it unchanged too, and a chapter's
link to its exercises opens them. Screenshots go to ``_build/screenshots/lab/``.
"""

import json
import shutil
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "tools"))

import browser_check  # noqa: E402
import lab_session  # noqa: E402

SCREENSHOTS = ROOT / "_build" / "screenshots" / "lab"
WIDGET = "application/vnd.jupyter.widget-view+json"
COPIED = ("chapters", "exercises", "book")


def stored_outputs(path):
    """(pictures, animations, widgets) stored in a notebook: what an untrusted view must show."""
    pictures = animations = widgets = 0
    for cell in json.loads(path.read_text(encoding="utf-8"))["cells"]:
        for output in cell.get("outputs", []):
            data = output.get("data", {})
            animations += "dynlib-animation" in "".join(data.get("text/html", ""))
            widgets += WIDGET in data
            pictures += "image/png" in data
    return pictures, animations, widgets


def live_notebooks():
    paths = sorted(ROOT.glob("chapters/*.ipynb")) + sorted(ROOT.glob("exercises/*.ipynb"))
    return [p.relative_to(ROOT).as_posix() for p in paths if any(stored_outputs(p)[1:])]


LIVE = live_notebooks()


@pytest.fixture(scope="module")
def lab(tmp_path_factory):
    if browser_check.find_chromium() is None:
        pytest.skip("Chromium is not installed (Debian package 'chromium'); JupyterLab not checked")
    tree = tmp_path_factory.mktemp("lab") / "tree"
    for folder in COPIED:
        shutil.copytree(
            ROOT / folder,
            tree / folder,
            ignore=shutil.ignore_patterns(".ipynb_checkpoints", "_key", "_instructor", "__pycache__"),
        )
    SCREENSHOTS.mkdir(parents=True, exist_ok=True)
    with lab_session.lab_server(tree, log=tree.parent / "jupyterlab.log") as server:
        with lab_session.lab_browser(server) as context:
            yield server, context


# Output images (not those inside widgets or animations) that have loaded.
LOADED_PICTURES = """() => Array.from(document.querySelectorAll(
    '.jp-OutputArea-output[data-mime-type="image/png"] img'))
    .filter(img => img.complete && img.naturalWidth > 0).length"""


def gif_animations(page):
    return page.locator(".dynlib-animation > img[src^='data:image/gif']").all()


def save(page):
    page.locator(".jp-NotebookPanel .jp-Notebook").first.click(position={"x": 5, "y": 5})
    page.keyboard.press("Control+s")
    page.wait_for_function("() => !document.querySelector('.jp-mod-current.jp-mod-dirty, .lm-TabBar-tab.jp-mod-dirty')")
    page.wait_for_timeout(500)


def untrusted_view_shows_what_is_stored(page, path):
    pictures, animations, widgets = stored_outputs(ROOT / path)
    # A widget's output shows its stored still picture until the notebook runs.
    page.wait_for_function(f"() => ({LOADED_PICTURES})() >= {pictures}", timeout=60_000, polling=lab_session.POLL_MS)
    assert page.locator('img[id^="_anim_img"]').count() == 0, "a script ran in an untrusted notebook"
    gifs = gif_animations(page)
    assert len(gifs) == animations
    for gif in gifs:
        gif.scroll_into_view_if_needed()
        first = gif.screenshot()
        page.wait_for_timeout(600)
        assert gif.screenshot() != first, "a stored animation does not play in the untrusted notebook"


def move_every_control(page, name):
    """Move each slider of each widget one step; return the names of those that changed nothing."""
    stuck = []
    figures = page.locator(".jupyter-widgets.widget-hbox:has(> img.widget-image)").all()
    assert figures, "no live figure is shown after Run All"
    for k, figure in enumerate(figures):
        image = figure.locator("img.widget-image")
        figure.scroll_into_view_if_needed()
        for slider in figure.locator(".widget-slider").all():
            label = slider.locator(".widget-label").first.inner_text()
            before = image.get_attribute("src")
            slider.locator(".noUi-handle").focus()
            page.keyboard.press("ArrowRight")
            try:
                page.wait_for_function(
                    "([img, before]) => img.src !== before", arg=[image.element_handle(), before], timeout=30_000
                )
            except Exception:
                stuck.append(label)
        figure.screenshot(path=str(SCREENSHOTS / f"{name}-widget-{k + 1}.png"))
    return stuck


@pytest.mark.parametrize("path", LIVE)
def test_notebook_works_live_in_jupyterlab(lab, path):
    server, context = lab
    name = Path(path).stem
    page = lab_session.open_notebook(context, server, path)
    try:
        untrusted_view_shows_what_is_stored(page, path)
        page.screenshot(path=str(SCREENSHOTS / f"{name}-opened.png"))
        lab_session.run_all(page)
        assert lab_session.stderr_outputs(page) == []
        assert page.evaluate(lab_session.CELLS_NOT_RUN) == 0
        report = browser_check.PageReport(path)
        browser_check.record_animations(page.evaluate(browser_check.PLAY_ANIMATIONS), report)
        assert report.problems == [] and report.animations == stored_outputs(ROOT / path)[1]
        assert move_every_control(page, name) == []
        page.screenshot(path=str(SCREENSHOTS / f"{name}-run.png"))
        save(page)
        saved = (server.root / path).read_text(encoding="utf-8")
        assert saved == (ROOT / path).read_text(encoding="utf-8"), "running and saving changed the notebook"
    finally:
        lab_session.close_notebook(page, server)


def test_opening_and_saving_leaves_the_notebook_unchanged_and_its_link_opens_the_exercises(lab):
    """Two checks on one page load and one kernel of the chapter (each took a load of its own)."""
    server, context = lab
    path = "chapters/3_2_1_energy_spring_mass.ipynb"
    page = lab_session.open_notebook(context, server, path)
    try:
        page.wait_for_timeout(2000)  # the kernel's info (language_info) arrives after start-up
        save(page)
        assert (server.root / path).read_bytes() == (ROOT / path).read_bytes()
        link = page.locator(".jp-RenderedMarkdown a", has_text="The exercises for section 3.2.1").first
        link.scroll_into_view_if_needed()
        link.click()
        page.wait_for_selector(
            '.lm-TabBar-tab .lm-TabBar-tabLabel:text-is("ex_3_2_1_spring_mass.ipynb")', timeout=30_000
        )
    finally:
        lab_session.close_notebook(page, server)
