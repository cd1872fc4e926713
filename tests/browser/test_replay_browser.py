"""replay.html in a real browser: Debian's headless Chromium through Selenium
(studies/benchmark/replay_browser.py's chromium()), the page opened from a
file URL as a user opens it.

What is checked: the page loads with no console error; its canvas is not
blank; moving the time slider moves the robot, and the canvas changes where
the robot is drawn and nowhere else; the side panel shows the summary's
status, collisions and paper checks and, at the slider's time, the record's
own numbers. The negative controls: a page whose data is damaged, or has a
single record, fails the same load check (it shows its red error box, never
a blank canvas).

The run is a 20 s `mobman navigate` written here, or the run directory in
MOBMAN_REPLAY_RUN (the README's screenshot is of the default run: with
MOBMAN_REPLAY_SCREENSHOT=PNG the page is saved there at MOBMAN_REPLAY_AT
seconds, after the checks passed on it; scripts/readme-screenshot.sh).
"""
import csv
import io
import json
import os
import subprocess
import sys
import time

import numpy as np
import pytest
from PIL import Image

SOURCE = os.environ["MOBMAN_SOURCE_DIR"]
CLI = os.environ["MOBMAN_CLI"]
sys.path.insert(0, os.path.join(SOURCE, "studies", "benchmark"))
from replay_browser import chromium, page_errors  # noqa: E402

DATA_OPEN = '<script type="application/json" id="data">'


@pytest.fixture(scope="module")
def run(tmp_path_factory):
    given = os.environ.get("MOBMAN_REPLAY_RUN")
    if given:
        return given
    out = str(tmp_path_factory.mktemp("replay") / "run")
    # 20 s of the default scenario: the robot drives 2 m and turns, the arm
    # moves (stopped before the goal: exit status 1, the run's files whole).
    r = subprocess.run([CLI, "navigate", "--t-max", "20", "--no-plots", "--quiet", "--out", out],
                       capture_output=True, text=True)
    assert r.returncode == 1, r.stdout + r.stderr
    r = subprocess.run([CLI, "view", out], capture_output=True, text=True)
    assert r.returncode == 0, r.stdout + r.stderr
    return out


@pytest.fixture(scope="module")
def browser():
    driver = chromium()
    yield driver
    driver.quit()


def page_data(html):
    start = html.index(DATA_OPEN) + len(DATA_OPEN)
    return json.loads(html[start:html.index("</script>", start)])


def next_frames(driver):
    """Waits for two animation frames: the canvas shown is the one last drawn
    (a screenshot taken right after drawing may show the frame before)."""
    driver.execute_async_script(
        "const done = arguments[0];"
        "requestAnimationFrame(function () { requestAnimationFrame(function () { done(); }); });")


def load(driver, page):
    """Opens the page and waits until its canvas is shown; returns (errors
    logged, the page's error box text or None)."""
    page_errors(driver)  # the log of the page before
    driver.get("file://" + os.path.abspath(page))
    ready = driver.execute_script("return window.mobmanReplay ? true : false")
    if ready:
        # What the page draws before the compositor is ready is not shown (a
        # black canvas for 0.5-1.5 s in one start of five); the page draws
        # again in its first 3 s. Shown: two screenshots alike and not of one
        # colour; after 5 s the canvas is what it is (the checks then fail).
        before, waited = None, time.time()
        while time.time() - waited < 5.0:
            next_frames(driver)
            now = canvas_pixels(driver)
            if before is not None and np.array_equal(now, before) and drawn(now) > 0.05:
                break
            before = now
    errors = page_errors(driver)
    box = driver.execute_script(
        "const e = document.getElementById('error'); return e ? e.textContent : null")
    if not ready and not errors:
        errors = ["the page's script did not finish"]
    return errors, box


def drawn(pixels):
    """The fraction of the canvas's pixels unlike its top's middle one (the
    background; a blank or black canvas has only the legend's few %)."""
    return np.any(pixels != pixels[2, pixels.shape[1] // 2], axis=2).mean()


def canvas_pixels(driver):
    """The canvas as drawn, RGB, without the control bar over its bottom."""
    canvas = driver.find_element("css selector", "#view canvas")
    image = np.asarray(Image.open(io.BytesIO(canvas.screenshot_as_png)).convert("RGB")).astype(int)
    bar_top = driver.execute_script(
        "return document.getElementById('bar').getBoundingClientRect().top - "
        "document.querySelector('#view canvas').getBoundingClientRect().top")
    return image[:int(bar_top)]


def slide(driver, fraction):
    """Moves the time slider as a user does (its input event); returns the
    page's time, the robot's box and the moving obstacles' boxes on the canvas."""
    driver.execute_script(
        "const s = document.getElementById('slider'); s.value = arguments[0];"
        "s.dispatchEvent(new Event('input'));", int(round(10000 * fraction)))
    next_frames(driver)
    return driver.execute_script(
        "const r = window.mobmanReplay; return [r.time(), r.robotBox(), r.moverBoxes()]")


def box_mask(shape, boxes, margin):
    mask = np.zeros(shape, dtype=bool)
    for b in boxes:
        x0, y0 = max(0, int(b[0]) - margin), max(0, int(b[1]) - margin)
        x1, y1 = int(b[2]) + 1 + margin, int(b[3]) + 1 + margin
        mask[y0:y1, x0:x1] = True
    return mask


@pytest.fixture(scope="module")
def loaded(browser, run):
    """The run's page, loaded once for the tests that read it."""
    return load(browser, os.path.join(run, "replay.html"))


def test_the_page_loads_without_errors_and_its_canvas_is_not_blank(browser, loaded):
    errors, box = loaded
    assert errors == [] and box is None, (errors, box)
    pixels = canvas_pixels(browser)
    # A blank canvas is one colour but for the legend over it (3 % of the
    # pixels). The floor, the walls, the grid and the robot take a large
    # part of the view: over 5 % of the pixels differ from the background's
    # colour (32 % on this view), and the grey levels spread by more than 5
    # (the walls' shades against the floor's white).
    assert drawn(pixels) > 0.05, drawn(pixels)
    assert pixels.mean(axis=2).std() > 5.0


def test_the_slider_moves_the_robot_and_nothing_else(browser, loaded):
    errors, box = loaded
    assert errors == [] and box is None, (errors, box)
    t_a, robot_a, movers_a = slide(browser, 0.2)
    a = canvas_pixels(browser)
    t_b, robot_b, movers_b = slide(browser, 0.8)
    b = canvas_pixels(browser)
    assert t_b > t_a
    changed = np.any(a != b, axis=2)
    # Where the robot was and where it is now, each: its 3-D bounding box
    # projected (a box holds its silhouette); 1 px of margin for the
    # rasteriser's edge rule. The moving obstacles may move too: their own boxes.
    robot = box_mask(changed.shape, [robot_a, robot_b], 1)
    movers = box_mask(changed.shape, movers_a + movers_b, 1)
    # The robot drawn at 0.2 and at 0.8 of the run: over a hundred pixels
    # change in each of its two boxes (it is 80-120 px tall on this view).
    for where in (robot_a, robot_b):
        inside = changed & box_mask(changed.shape, [where], 0)
        assert inside.sum() > 100, (where, inside.sum())
    # And nowhere else: the scene is static and the camera does not move
    # (follow is off), so the rest of the canvas is identical, pixel for pixel.
    outside = changed & ~robot & ~movers
    assert outside.sum() == 0, np.argwhere(outside)[:10]
    shot = os.environ.get("MOBMAN_REPLAY_SCREENSHOT")
    if shot:
        at = float(os.environ.get("MOBMAN_REPLAY_AT", "40"))
        browser.execute_script("window.mobmanReplay.seek(arguments[0])", at)
        next_frames(browser)
        browser.save_screenshot(shot)


def panel_rows(driver, table):
    return driver.execute_script(
        "return Array.from(document.querySelectorAll(arguments[0] + ' tr')).map("
        "function (r) { return Array.from(r.cells).map(function (c) { return c.innerText; }); })", table)


def test_the_panel_shows_the_summary_and_the_records_own_numbers(browser, run, loaded):
    errors, box = loaded
    assert errors == [] and box is None, (errors, box)
    with open(os.path.join(run, "summary.json")) as f:
        summary = json.load(f)
    rows = panel_rows(browser, "#panel table")
    head = {r[0]: r[1] for r in rows if len(r) == 2}
    assert head["status"] == summary["status"]
    assert head["collisions"] == str(summary["collisions"])
    assert head["goal"] == ("reached at t = %.1f s" % summary["time_to_goal"]
                            if summary["reached_goal"] else "not reached")
    checks = summary["paper_checks"]
    rows = [r for r in rows if len(r) == 2 and r[0] in ("pass", "FAIL")]
    assert len(rows) == len(checks)
    for verdict, name in rows:
        key = name.split("\n")[0].strip()
        assert key in checks, key
        assert verdict == ("pass" if checks[key]["pass"] else "FAIL"), key
    # At the slider's time: the record at or before it, its numbers as
    # trajectory.csv has them (to the 3 decimals shown: 0.0005 is the display's
    # rounding, 1e-9 the records' printing in the page).
    t, _, _ = slide(browser, 0.37)
    with open(os.path.join(run, "trajectory.csv")) as f:
        records = list(csv.DictReader(f))
    record = [r for r in records if float(r["t"]) <= t + 1e-12][-1]
    with open(os.path.join(run, "replay.html")) as f:
        shown = page_data(f.read())["shown"]
    now = {r[0]: r[1] for r in panel_rows(browser, "#now")}
    assert abs(float(now["record t"].split()[0]) - float(record["t"])) <= 0.0005 + 1e-9
    assert len(now) == len(shown) + 1
    for label, column, scale, unit in shown:
        value, got_unit = now[label].split(" ", 1)
        assert got_unit == unit, label
        assert abs(float(value) - float(record[column]) * scale) <= 0.0005 + 1e-9, (label, value)


@pytest.mark.parametrize("damage", ["cut", "one_record"])
def test_a_damaged_page_fails_the_load_check_with_its_error_box(browser, run, tmp_path, damage):
    with open(os.path.join(run, "replay.html")) as f:
        html = f.read()
    start = html.index(DATA_OPEN) + len(DATA_OPEN)
    end = html.index("</script>", start)
    if damage == "cut":  # the file cut in the middle of its records
        broken = html[:start] + html[start:(start + end) // 2] + html[end:]
    else:  # whole, but a single record: nothing to replay
        data = page_data(html)
        data["records"] = data["records"][:1]
        broken = html[:start] + json.dumps(data) + html[end:]
    page = str(tmp_path / "replay.html")
    with open(page, "w") as f:
        f.write(broken)
    errors, box = load(browser, page)
    assert errors != []
    assert box is not None and "cannot show this run" in box, box
    if damage == "one_record":
        assert "fewer than 2 records" in box
    # Not a canvas left blank: none was made, the box says why.
    assert browser.execute_script("return document.querySelector('#view canvas')") is None
