"""The field server in the tests: started as a process (so it can be killed), spoken to
over HTTP, and a CLI-only reference run of the same trials to compare with."""

from __future__ import annotations

import contextlib
import importlib.util
import io
import json
import os
import shutil
import socket
import subprocess
import sys
import time
import urllib.error
import urllib.request
from collections.abc import Callable
from pathlib import Path
from types import ModuleType
from typing import Any

import pytest

from gaitopt.cli import main

ROOT = Path(__file__).resolve().parents[2]
EXAMPLES = ROOT / "examples"
RUN = "field"
START_WAIT_S = 60.0


def need_field() -> None:
    """Skip where Starlette or uvicorn is missing; under CI (CI=true) fail instead."""
    missing = [m for m in ("starlette", "uvicorn") if importlib.util.find_spec(m) is None]
    if not missing:
        return
    message = f"{', '.join(missing)} not installed (pip install -e '.[field]')"
    if os.environ.get("CI"):
        pytest.fail(message)
    pytest.skip(message)


def free_port() -> int:
    with socket.socket() as s:
        s.bind(("127.0.0.1", 0))
        return int(s.getsockname()[1])


def cli(*argv: Any) -> tuple[int, str]:
    """``gaitopt ARGV`` in this process: (exit code, stdout)."""
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main([str(a) for a in argv])
    return code, out.getvalue()


def start_run(db: Path, config: Path, run: str = RUN) -> None:
    code, out = cli("robot", "start", run, "--db", db, "--config", config)
    assert code == 0, out


class Server:
    """``gaitopt robot serve`` as a child process on a fixed port (the same after a restart)."""

    def __init__(self, db: Path, run: str = RUN, token: str | None = None) -> None:
        self.db, self.run, self.token = db, run, token
        self.port = free_port()
        self.url = f"http://127.0.0.1:{self.port}/"
        self.process: subprocess.Popen[str] | None = None

    def start(self) -> Server:
        argv = [sys.executable, "-m", "gaitopt.cli", "robot", "serve", self.run]
        argv += ["--db", str(self.db), "--port", str(self.port)]
        if self.token is not None:
            argv += ["--token", self.token]
        self.process = subprocess.Popen(
            argv, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True
        )
        deadline = time.monotonic() + START_WAIT_S
        while time.monotonic() < deadline:
            if self.process.poll() is not None:
                raise AssertionError(f"the server ended: {self.process.stdout.read()}")
            try:
                status, _ = request(self.url + "api/health", token=self.token)
                if status == 200:
                    return self
            except OSError:
                pass
            time.sleep(0.1)
        raise AssertionError("the server did not answer in time")

    def kill(self) -> None:
        """kill -9: no chance to finish anything."""
        assert self.process is not None
        self.process.kill()
        self.process.wait(timeout=30)
        self.process.stdout.close()

    def stop(self) -> None:
        if self.process is not None and self.process.poll() is None:
            self.process.terminate()
            try:
                self.process.wait(timeout=30)
            except subprocess.TimeoutExpired:
                self.process.kill()
                self.process.wait(timeout=30)
        if self.process is not None and self.process.stdout and not self.process.stdout.closed:
            self.process.stdout.close()


def request(
    url: str, body: Any = None, *, token: str | None = None, raw: bytes | None = None
) -> tuple[int, Any]:
    """One HTTP exchange: (status, the JSON answer)."""
    data = raw if raw is not None else (None if body is None else json.dumps(body).encode())
    req = urllib.request.Request(url, data=data, method="GET" if data is None else "POST")
    req.add_header("Content-Type", "application/json")
    if token is not None:
        req.add_header("Authorization", f"Bearer {token}")
    try:
        with urllib.request.urlopen(req, timeout=60) as reply:
            return reply.status, json.loads(reply.read())
    except urllib.error.HTTPError as exc:
        return exc.code, json.loads(exc.read())


def load_example(name: str) -> ModuleType:
    """An example file of examples/ as a module."""
    spec = importlib.util.spec_from_file_location(f"example_{name}", EXAMPLES / f"{name}.py")
    assert spec is not None and spec.loader is not None
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def cli_reference(
    db: Path,
    config: Path,
    walk: Callable[[dict[str, float]], tuple[float, float, bool]],
    run: str = RUN,
) -> None:
    """The same run by the command line only: next, walk, record, to the end."""
    start_run(db, config, run)
    while True:
        code, out = cli("robot", "next", run, "--db", db, "--json")
        assert code == 0, out
        answer = json.loads(out)
        if answer.get("finished"):
            return
        distance_m, time_s, fell = walk(answer["params"])
        argv = ["robot", "record", run, "--db", db, "--trial", answer["trial"]]
        argv += ["--distance", repr(distance_m), "--time", repr(time_s)]
        code, out = cli(*argv, *(["--fell"] if fell else []))
        assert code == 0, out


def chromium_paths() -> tuple[str, str] | None:
    """(chromium, chromedriver) where both and Selenium are installed, else None."""
    browser = shutil.which("chromium") or shutil.which("chromium-browser")
    driver = shutil.which("chromedriver")
    if browser is None or driver is None or importlib.util.find_spec("selenium") is None:
        return None
    return browser, driver


def need_browser() -> tuple[str, str]:
    found = chromium_paths()
    if found is not None:
        return found
    message = (
        "no browser to drive: needs chromium and chromium-driver "
        "(.ci/install-system-packages.sh) and Selenium (pip install -e '.[browser]')"
    )
    if os.environ.get("CI"):
        pytest.fail(message)
    pytest.skip(message)


def open_page(url: str, width: int = 420, height: int = 900) -> Any:
    """A headless Chromium on ``url`` driven by Selenium."""
    from selenium import webdriver
    from selenium.webdriver.chrome.service import Service

    browser, driver = need_browser()
    options = webdriver.ChromeOptions()
    options.binary_location = browser
    for arg in ("--headless=new", "--no-sandbox", "--disable-gpu", "--disable-dev-shm-usage"):
        options.add_argument(arg)
    options.add_argument(f"--window-size={width},{height}")
    page = webdriver.Chrome(service=Service(driver), options=options)
    page.get(url)
    return page


def wait_for(check: Callable[[], Any], what: str, timeout_s: float = 60.0) -> Any:
    """Poll ``check`` until it returns something true; its value."""
    deadline = time.monotonic() + timeout_s
    last: Any = None
    while time.monotonic() < deadline:
        try:
            last = check()
        except Exception as exc:  # the page is re-rendering: try again
            last = exc
        if last and not isinstance(last, Exception):
            return last
        time.sleep(0.1)
    raise AssertionError(f"timed out waiting for {what} (last: {last!r})")
