"""The robot-side clients against ``gaitopt robot serve``: the same trials as a run by
the command line alone, through a server killed mid-trial and a retried POST."""

from __future__ import annotations

import shutil
import subprocess
import threading
import time
from pathlib import Path

import pytest

from tests.lab import declared
from tests.lab.field import (
    EXAMPLES,
    RUN,
    Server,
    chromium_paths,
    cli_reference,
    load_example,
    need_field,
    open_page,
    start_run,
    wait_for,
)
from tests.lab.helpers import stored_trials

TRIALS = 20
KILL_AT_TRIAL = 7  # the server is killed -9 while the robot walks this trial
LOST_ANSWER_AT_TRIAL = 12  # this record's answer is lost: the client sends it again
RESTART_AFTER_S = 2.5  # longer than the page's poll, so that it sees the server gone


def _walk(gait: dict[str, float], d_exp_m: float) -> dict:
    """The deterministic pretend robot, as the client's walk function."""
    assert d_exp_m == declared.D_EXP_M
    distance_m, time_s, fell = declared.walk(gait)
    return {"distance_m": distance_m, "time_s": time_s, "fell": fell}


def test_python_client_20_trials_through_a_killed_server_and_a_lost_answer(tmp_path):
    need_field()
    config = declared.write_space(tmp_path / "space.toml", trials=TRIALS)
    db = tmp_path / "served" / "gaitopt.sqlite"
    start_run(db, config)
    server = Server(db).start()
    client_module = load_example("robot_client")
    log: list[str] = []
    restarted = threading.Event()
    page = open_page(server.url) if chromium_paths() is not None else None

    def walk(gait: dict[str, float], d_exp_m: float) -> dict:
        result = _walk(gait, d_exp_m)
        trial = len(stored_trials(db, RUN)) + 1
        if trial == KILL_AT_TRIAL and not restarted.is_set():
            server.kill()  # mid-trial: issued, walked, not yet recorded

            def restart() -> None:
                time.sleep(RESTART_AFTER_S)
                server.start()
                restarted.set()

            threading.Thread(target=restart, daemon=True).start()
        return result

    real_send = client_module._send
    lost = []

    def send(url, body, token, timeout_s):
        answer = real_send(url, body, token, timeout_s)
        if body is not None and body.get("trial") == LOST_ANSWER_AT_TRIAL and not lost:
            lost.append(answer)  # stored by the server, but the robot never hears of it
            raise ConnectionResetError("the answer was lost on the way")
        return answer

    client_module._send = send
    try:
        client = client_module.Client(server.url, retry_for_s=120, log=log.append)
        assert client_module.run(client, walk) == TRIALS
        assert restarted.is_set()
        if page is not None:  # the page reconnected and shows the finished run
            wait_for(lambda: page.find_element("tag name", "body").get_attribute("data-state")
                     == "finished", "the page to show the run finished")  # fmt: skip
            assert int(page.find_element("tag name", "body").get_attribute("data-reconnects")) >= 1
            assert f"{TRIALS}/{TRIALS} recorded" in page.find_element("id", "counts").text
    finally:
        if page is not None:
            page.quit()
        server.stop()

    assert any("no answer from" in line for line in log)  # it did retry, through the restart
    [again] = [line for line in log if "sent again: stored once" in line]
    assert again.startswith(f"trial {LOST_ANSWER_AT_TRIAL} recorded")
    assert lost and lost[0]["duplicate"] is False

    reference = tmp_path / "cli" / "gaitopt.sqlite"
    cli_reference(reference, config, declared.walk)
    served = stored_trials(db, RUN)
    assert len(served) == TRIALS
    assert served == stored_trials(reference, RUN)


def _compiler() -> str | None:
    return shutil.which("cc") or shutil.which("gcc") or shutil.which("clang")


def test_c_client_compiles_and_walks_the_trials_of_the_cli_run(tmp_path):
    need_field()
    compiler = _compiler()
    if compiler is None:
        pytest.skip("no C compiler (cc, gcc, clang) here to build examples/robot_client.c")
    binary = tmp_path / "robot_client"
    built = subprocess.run(
        [
            compiler,
            "-std=c99",
            "-Wall",
            "-Wextra",
            "-Werror",
            "-O2",
            "-o",
            str(binary),
            str(EXAMPLES / "robot_client.c"),
        ],  # fmt: skip
        capture_output=True,
        text=True,
        timeout=300,
    )
    assert built.returncode == 0, built.stderr
    cxx = shutil.which("c++") or shutil.which("g++") or shutil.which("clang++")
    if cxx is not None:  # the same file is a C++ program too, for a robot's C++ build
        as_cxx = subprocess.run(
            [
                cxx,
                "-x",
                "c++",
                "-std=c++17",
                "-Wall",
                "-Wextra",
                "-Werror",
                "-fsyntax-only",
                str(EXAMPLES / "robot_client.c"),
            ],  # fmt: skip
            capture_output=True,
            text=True,
            timeout=300,
        )
        assert as_cxx.returncode == 0, as_cxx.stderr
    trials = 6
    config = declared.write_space(tmp_path / "space.toml", trials=trials)
    db = tmp_path / "served" / "gaitopt.sqlite"
    start_run(db, config)
    server = Server(db).start()
    try:
        process = subprocess.Popen(
            [str(binary), server.url.rstrip("/")],
            stdin=subprocess.PIPE,
            stdout=subprocess.PIPE,
            stderr=subprocess.PIPE,
            text=True,
        )
        discarded = False
        for line in process.stdout:  # the C client's walk(): it prints the gait, reads the result
            if line.startswith("walk "):
                gait = dict(item.split("=") for item in line.split(" with ")[1].split())
                gait = {k: float(v) for k, v in gait.items()}
                if not discarded:  # one discard on the way: the same gait comes again
                    process.stdin.write("discard the cable caught\n")
                    discarded = True
                else:
                    distance_m, time_s, fell = declared.walk(gait)
                    process.stdin.write(f"{distance_m!r} {time_s!r}{' fell' if fell else ''}\n")
                process.stdin.flush()
            if line.startswith("run is finished"):
                break
        process.stdin.close()
        assert process.wait(timeout=60) == 0, process.stderr.read()
        process.stdout.close()
        process.stderr.close()
    finally:
        server.stop()
    reference = tmp_path / "cli" / "gaitopt.sqlite"
    cli_reference(reference, config, declared.walk)
    assert stored_trials(db, RUN) == stored_trials(reference, RUN)
    assert len(stored_trials(db, RUN)) == trials


def test_python_client_has_no_import_beyond_the_standard_library():
    import sys

    source = (EXAMPLES / "robot_client.py").read_text()
    imported = {
        line.split()[1].split(".")[0]
        for line in source.splitlines()
        if line.startswith(("import ", "from ")) and not line.startswith("from __future__")
    }
    assert imported and imported <= set(sys.stdlib_module_names), imported


def test_examples_are_where_the_docs_say():
    docs = (Path(__file__).resolve().parents[2] / "docs" / "real-robot.md").read_text()
    for name in ("examples/robot_client.py", "examples/robot_client.c"):
        assert name in docs
