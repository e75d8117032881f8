"""Make the operator page's screenshots that docs/real-robot.md shows ("On the field").

    python docs/make_field_images.py   # writes docs/img/field-page-phone.png, field-page-laptop.png

What it runs, as a team would: ``gaitopt robot start`` of the shipped real-robot
setting (PGRL 2 on the starred parameters, 3 m) with a budget of 60 trials, 23
trials recorded with ``gaitopt robot record`` from a pretend robot (its speed and
falls a simple function of the gait, with noise from a seeded generator), then
``gaitopt robot serve`` and a headless Chromium (Selenium) on its page, at a phone's
width and a laptop's. Needs the [field] and [browser] extras and Debian's chromium
and chromium-driver. Work files go to a temporary folder.
"""

from __future__ import annotations

import contextlib
import io
import json
import shutil
import socket
import subprocess
import sys
import tempfile
import time
import urllib.request
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parent.parent
IMG = ROOT / "docs" / "img"
RUN = "jupp"
BUDGET = 60
RECORDED = 23
SHOTS = {"field-page-phone.png": (412, 1950), "field-page-laptop.png": (1280, 1500)}


def gaitopt(*argv: object) -> str:
    from gaitopt.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main([str(a) for a in argv])
    if code != 0:
        raise SystemExit(f"gaitopt {' '.join(map(str, argv))} failed ({code})")
    return out.getvalue()


def pretend_walk(gait: dict[str, float], rng: np.random.Generator) -> list[str]:
    """The record options of one pretend trial: faster with psi near 1.75 Hz, a fall
    in about one trial of five, more often with a larger swing amplitude."""
    speed_mps = 0.24 - 0.5 * (gait["psi"] - 1.75) ** 2 + 0.02 * rng.standard_normal()
    if rng.random() < 0.2 + 20.0 * (gait["a_swing"] - 0.1):
        distance_m = float(rng.uniform(0.6, 2.4))
        return ["--distance", f"{distance_m:.2f}", "--time", f"{distance_m / speed_mps:.2f}",
                "--fell"]  # fmt: skip
    return ["--distance", "3", "--time", f"{3.0 / speed_mps:.2f}"]


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def wait_until_served(url: str) -> None:
    for _ in range(300):
        try:
            with urllib.request.urlopen(url + "api/health", timeout=5):
                return
        except OSError:
            time.sleep(0.1)
    raise SystemExit("the server did not answer")


def screenshots(url: str) -> None:
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if browser is None or driver is None:
        raise SystemExit("needs chromium and chromium-driver (.ci/install-system-packages.sh)")
    for name, (width, height) in SHOTS.items():
        options = webdriver.ChromeOptions()
        options.binary_location = browser
        for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--hide-scrollbars"):
            options.add_argument(arg)
        if width < 500:  # a phone: its width in CSS pixels (a window cannot be that narrow)
            metrics = {"width": width, "height": height, "pixelRatio": 1.0}
            options.add_experimental_option("mobileEmulation", {"deviceMetrics": metrics})
        options.add_argument(f"--window-size={max(width, 500)},{height}")
        page = webdriver.Chrome(service=Service(driver), options=options)
        try:
            page.get(url)
            for _ in range(300):
                if (
                    page.find_element("tag name", "body")
                    .get_attribute("data-state")
                    .startswith("trial-")
                ):
                    break
                time.sleep(0.1)
            page.find_element("id", "distance").send_keys("2.85")
            time.sleep(0.5)
            page.save_screenshot(str(IMG / name))
        finally:
            page.quit()
        print(f"wrote {IMG / name}")


def main() -> None:
    rng = np.random.default_rng(7)
    with tempfile.TemporaryDirectory() as tmp:
        db = Path(tmp) / "gaitopt.sqlite"
        gaitopt("robot", "start", RUN, "--db", db, "--trials", BUDGET)
        for _ in range(RECORDED):
            request = json.loads(gaitopt("robot", "next", RUN, "--db", db, "--json"))
            gaitopt("robot", "record", RUN, "--db", db, *pretend_walk(request["params"], rng))
        port = free_port()
        url = f"http://127.0.0.1:{port}/"
        server = subprocess.Popen(
            [
                sys.executable,
                "-m",
                "gaitopt.cli",
                "robot",
                "serve",
                RUN,
                "--db",
                str(db),
                "--port",
                str(port),
            ],  # fmt: skip
            stdout=subprocess.DEVNULL,
        )
        try:
            wait_until_served(url)
            screenshots(url)
        finally:
            server.terminate()
            server.wait(timeout=30)


if __name__ == "__main__":
    main()
