"""The operator page in a real browser (headless Chromium driven by Selenium): it shows
the gait and what changed, records, discards and voids through its controls, keeps
going through a server restart, and stores exactly the trials of a CLI-only run."""

from __future__ import annotations

import json
import threading

import pytest

from tests.lab import declared
from tests.lab.field import (
    RUN,
    Server,
    cli,
    cli_reference,
    need_browser,
    need_field,
    open_page,
    request,
    start_run,
    wait_for,
)
from tests.lab.helpers import stored_trials

TRIALS = 6


@pytest.fixture
def page_on_a_run(tmp_path):
    need_field()
    need_browser()
    config = declared.write_space(tmp_path / "space.toml", trials=TRIALS)
    db = tmp_path / "served" / "gaitopt.sqlite"
    start_run(db, config)
    server = Server(db).start()
    page = open_page(server.url)
    yield page, server, config
    page.quit()
    server.stop()


def _by_id(page, element_id):
    return page.find_element("id", element_id)


def _pending(server) -> dict:
    """The request the page is showing, once it has asked for it."""
    return wait_for(
        lambda: request(server.url + "api/status")[1]["pending_request"], "a gait handed out"
    )


def _shows_trial(page, trial: int, attempt: int = 1) -> None:
    again = f" (attempt {attempt})" if attempt > 1 else ""
    wait_for(
        lambda: (
            _by_id(page, "walk-title").text.startswith(f"Trial {trial}{again}:")
            and not _by_id(page, "record").get_attribute("disabled")
        ),
        f"the page to show trial {trial}{again}",
    )


def _type(page, element_id: str, text: str) -> None:
    field = _by_id(page, element_id)
    field.clear()
    field.send_keys(text)


def _record_on_the_page(page, gait: dict) -> None:
    distance_m, time_s, fell = declared.walk(gait)
    _type(page, "distance", repr(distance_m))
    _type(page, "time", repr(time_s))
    if fell:
        _by_id(page, "fell").click()
        assert _by_id(page, "fell").get_attribute("aria-pressed") == "true"
    _by_id(page, "record").click()


def _message(page, starts: str) -> str:
    return wait_for(
        lambda: (t := _by_id(page, "message").text).startswith(starts) and t, f"message {starts!r}"
    )


def _rows(page, selector: str) -> list[tuple[str, str]]:
    """(data-name, text) of the rows ``selector`` matches, read in one script: the page
    redraws its table when it polls, which would leave elements found one by one
    stale between two reads."""
    found = page.execute_script(
        "return Array.from(document.querySelectorAll(arguments[0]),"
        " r => [r.getAttribute('data-name'), r.innerText]);",
        selector,
    )
    return [(name, text) for name, text in found]


def test_the_page_records_discards_voids_and_survives_a_restart(page_on_a_run):
    page, server, config = page_on_a_run
    db = server.db

    # trial 1: the gait, every parameter with its unit; nothing to compare with yet
    _shows_trial(page, 1)
    gait = _pending(server)["params"]
    rows = _rows(page, "#params tbody tr")
    assert [name for name, _ in rows] == list(gait)
    assert "(not searched)" in rows[3][1] and "rad" in rows[3][1]
    _record_on_the_page(page, gait)
    assert "trial 1 recorded" in _message(page, "trial 1 recorded")

    # bad input: a word, and a distance beyond d_exp; nothing is stored
    _shows_trial(page, 2)
    _type(page, "distance", "far")
    _type(page, "time", "10")
    _by_id(page, "record").click()
    assert _message(page, "give the distance").endswith("as a number")
    _type(page, "distance", "30")
    _by_id(page, "record").click()
    assert "beyond this run's d_exp" in _message(page, "a distance of 30 m")
    assert len(stored_trials(db, RUN)) == 1

    # trial 2: what changed from trial 1 is marked
    previous, gait = gait, _pending(server)["params"]
    changed = {name for name, _ in _rows(page, "#params tbody tr.changed")}
    assert changed == {k for k in gait if gait[k] != previous[k]}
    _record_on_the_page(page, gait)
    _message(page, "trial 2 recorded")

    # trial 3: discarded with a reason, then walked again (attempt 2)
    _shows_trial(page, 3)
    page.find_element("css selector", "#discard-box summary").click()
    _type(page, "discard-why", "the cable caught")
    _by_id(page, "discard").click()
    assert "discarded (the cable caught)" in _message(page, "trial 3 attempt 1 discarded")
    _shows_trial(page, 3, attempt=2)
    _record_on_the_page(page, _pending(server)["params"])
    _message(page, "trial 3 recorded")

    # trial 4: the server is killed -9 before the result is sent; the page sends it
    # again until the restarted server answers, and it is stored once
    _shows_trial(page, 4)
    gait = _pending(server)["params"]
    server.kill()
    wait_for(lambda: "unreachable" in _by_id(page, "conn").text, "the page to see it gone")
    restarted = threading.Timer(2.0, server.start)
    restarted.start()
    _record_on_the_page(page, gait)
    _message(page, "trial 4 recorded")
    restarted.join()
    wait_for(lambda: _by_id(page, "conn").text == "connected", "the page to reconnect")
    assert int(page.find_element("tag name", "body").get_attribute("data-reconnects")) >= 1

    # trial 4 was a typing error: voided on the page, and walked again
    _shows_trial(page, 5)
    page.find_element("css selector", "#void-box summary").click()
    _type(page, "void-trial", "4")
    _type(page, "void-why", "typed the wrong time")
    _by_id(page, "void").click()
    assert "next: trial 4" in _message(page, "trial 4 voided")
    _shows_trial(page, 4, attempt=2)
    for trial in (4, 5, 6):
        _shows_trial(page, trial, attempt=2 if trial == 4 else 1)
        _record_on_the_page(page, _pending(server)["params"])
        _message(page, f"trial {trial} recorded")

    wait_for(
        lambda: page.find_element("tag name", "body").get_attribute("data-state") == "finished",
        "the page to show the run finished",
    )
    assert _by_id(page, "record").get_attribute("disabled")
    assert len(page.find_elements("css selector", "#plot svg circle, #plot svg path")) == TRIALS
    assert "0 trials left, 1 discarded, 1 voided" in _by_id(page, "left").text
    status = json.loads(cli("robot", "status", RUN, "--db", db, "--json", "--no-plot")[1])
    assert (status["recorded"], status["discarded"], status["voided"]) == (TRIALS, 1, 1)
    assert f"over {status['policy_samples']} trials" in _by_id(page, "policy-estimate").text

    reference = db.parent.parent / "cli" / "gaitopt.sqlite"
    cli_reference(reference, config, declared.walk)
    assert stored_trials(db, RUN) == stored_trials(reference, RUN)


def test_the_page_asks_for_the_token_and_works_with_it(tmp_path):
    need_field()
    need_browser()
    db = tmp_path / "gaitopt.sqlite"
    start_run(db, declared.write_space(tmp_path / "space.toml"))
    server = Server(db, token="field-secret-1").start()
    try:
        page = open_page(server.url)
        try:
            assert "token" in _message(page, "a valid token is needed")
            page.get(server.url + "#token=field-secret-1")
            page.refresh()
            _shows_trial(page, 1)
        finally:
            page.quit()
    finally:
        server.stop()
    assert stored_trials(db, RUN) == []
