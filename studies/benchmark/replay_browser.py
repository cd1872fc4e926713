#!/usr/bin/python3
"""Opens a replay.html in headless Chromium (Selenium) and measures what the
page promises: how long it takes to load (navigation start to the end of its
script, the page's window.mobmanReplay.loadedMs) and how many frames per
second it draws while playing; fails on any error the page's script logs.

Usage: /usr/bin/python3 studies/benchmark/replay_browser.py RUN_DIR/replay.html [--seconds S]
                       [--screenshot PNG [--at T]]
Needs Debian's chromium, chromium-driver and python3-selenium (installed by
install-deps; tests/browser drives the page with the same browser through
chromium() and page_errors() here). Prints one line per measure and exits 1
if the page logged an error.
"""
import argparse
import os
import sys
import time

from selenium import webdriver
from selenium.webdriver.chrome.options import Options
from selenium.webdriver.chrome.service import Service


def chromium():
    """Headless Chromium through Debian's chromedriver: software GL
    (SwiftShader: no GPU needed), a 1600 x 900 window, no sandbox (CI runs as
    root), shared memory in /tmp (a container's /dev/shm may be 64 MiB), the
    page's console kept for page_errors()."""
    o = Options()
    for flag in ("--headless=new", "--no-sandbox", "--disable-gpu-sandbox",
                 "--window-size=1600,900", "--use-gl=swiftshader", "--enable-unsafe-swiftshader",
                 "--force-device-scale-factor=1", "--disable-dev-shm-usage"):
        o.add_argument(flag)
    o.set_capability("goog:loggingPrefs", {"browser": "ALL"})
    return webdriver.Chrome(service=Service("/usr/bin/chromedriver"), options=o)


def page_errors(driver):
    """The errors the page logged since the last call (console and uncaught)."""
    return [e["message"] for e in driver.get_log("browser") if e["level"] in ("SEVERE", "ERROR")]


def main():
    p = argparse.ArgumentParser()
    p.add_argument("page")
    p.add_argument("--seconds", type=float, default=5.0)
    p.add_argument("--screenshot", help="a PNG of the page after playing")
    p.add_argument("--at", type=float, help="the time [s] of the screenshot (default: where playing ended)")
    a = p.parse_args()
    d = chromium()
    try:
        start = time.time()
        d.get("file://" + os.path.abspath(a.page))
        loaded = d.execute_script("return window.mobmanReplay ? window.mobmanReplay.loadedMs : null")
        wall = time.time() - start
        if loaded is None:
            print("replay: the page's script did not finish", file=sys.stderr)
        else:
            print(f"load: {loaded:.0f} ms to the end of the page's script ({wall:.2f} s wall with the driver)")
        errors = page_errors(d)
        if loaded is not None:
            d.execute_script("window.mobmanReplay.play()")
            f0 = d.execute_script("return window.mobmanReplay.frames()")
            time.sleep(a.seconds)
            f1 = d.execute_script("return window.mobmanReplay.frames()")
            print(f"play: {(f1 - f0) / a.seconds:.1f} frames per second over {a.seconds:.0f} s")
            if a.screenshot:
                if a.at is not None:
                    d.execute_script("window.mobmanReplay.play(); window.mobmanReplay.seek(arguments[0])", a.at)
                    d.execute_script("document.getElementById('play').click()")
                d.save_screenshot(a.screenshot)
        errors += page_errors(d)
        for e in errors:
            print("page error:", e, file=sys.stderr)
        return 1 if errors or loaded is None else 0
    finally:
        d.quit()


if __name__ == "__main__":
    sys.exit(main())
