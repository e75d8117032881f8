#!/usr/bin/env python3
"""robot_client.py: the robot's side of gaitopt's field protocol (Python 3.8+, standard
library only: no gaitopt, no numpy, no MuJoCo on the robot).

It asks the laptop's ``gaitopt robot serve`` for the next gait, hands the parameters
to your walk engine through one function, ``walk`` below, and posts the result; then
the next gait, until the run is finished. Replace ``walk`` (or give ``--engine
MODULE:FUNCTION``, a function of the same form in a module of your own)::

    python3 robot_client.py http://192.168.1.10:8000 --token "$TOKEN" --max-trials 10

Safe to stop and start at any moment, and safe against a server that restarts: a
request that gets no answer is sent again until it does (a result is stored once,
however often it is sent: each names its trial and attempt), and a result the
server no longer wants (the operator discarded or voided the trial on the page)
is dropped with a line saying why. Exit code 0 when the run is finished or
``--max-trials`` are walked, 2 for a refusal that retrying cannot fix.
"""

from __future__ import annotations

import argparse
import http.client
import importlib
import json
import sys
import time
import urllib.error
import urllib.request
from typing import Any, Callable, Dict, Optional

Walk = Callable[[Dict[str, float], float], Dict[str, Any]]


def walk(gait: Dict[str, float], d_exp_m: float) -> Dict[str, Any]:
    """Walk one trial with ``gait`` and say what happened. REPLACE THIS FUNCTION.

    Args:
        gait: every parameter of the run by name, in its unit, inside its range
            (``GET /api/next``'s ``request.params``).
        d_exp_m: walk this far (metres) along the straight line.

    Returns:
        ``{"distance_m": D, "time_s": T, "fell": False}`` (D at most d_exp_m), or
        ``{"discard": "why"}`` for a trial to walk again (not the gait's fault), or
        ``{"track": {"t": [...], "x": [...], "y": [...]}, "fell": False}`` from a tracker.
    """
    print(f"walk {d_exp_m:g} m with {json.dumps(gait)}", flush=True)
    answer = input("distance_m time_s [fell], or 'discard WHY': ").split()
    if answer and answer[0] == "discard":
        return {"discard": " ".join(answer[1:]) or "discarded"}
    return {"distance_m": float(answer[0]), "time_s": float(answer[1]), "fell": "fell" in answer}


class Refused(Exception):
    """The server refused a request for good (HTTP 400, 401, 404, 409)."""

    def __init__(self, status: int, message: str) -> None:
        super().__init__(f"HTTP {status}: {message}")
        self.status = status
        self.message = message


def _send(url: str, body: Optional[Dict[str, Any]], token: Optional[str], timeout_s: float) -> Any:
    """One HTTP exchange; the JSON answer. Raises Refused, or OSError when no answer came."""
    data = None if body is None else json.dumps(body).encode("utf-8")
    request = urllib.request.Request(url, data=data, method="GET" if body is None else "POST")
    request.add_header("Content-Type", "application/json")
    if token:
        request.add_header("Authorization", "Bearer " + token)
    try:
        with urllib.request.urlopen(request, timeout=timeout_s) as reply:
            return json.loads(reply.read().decode("utf-8"))
    except urllib.error.HTTPError as exc:
        try:
            message = json.loads(exc.read().decode("utf-8")).get("error", exc.reason)
        except ValueError:
            message = str(exc.reason)
        if exc.code in (502, 503, 504):  # busy or restarting: try again
            raise ConnectionError(f"HTTP {exc.code}: {message}") from None
        raise Refused(exc.code, message) from None


class Client:
    """The protocol: ``next`` and ``post``, each sent again until answered."""

    def __init__(
        self,
        server: str,
        token: Optional[str] = None,
        retry_for_s: float = 600.0,
        timeout_s: float = 30.0,
        log: Callable[[str], None] = print,
    ) -> None:
        self.server = server.rstrip("/")
        self.token = token
        self.retry_for_s = retry_for_s
        self.timeout_s = timeout_s
        self.log = log

    def _exchange(self, path: str, body: Optional[Dict[str, Any]] = None) -> Any:
        deadline = time.monotonic() + self.retry_for_s
        wait_s = 0.2
        while True:
            try:
                return _send(self.server + path, body, self.token, self.timeout_s)
            except (OSError, http.client.HTTPException, json.JSONDecodeError) as exc:
                # refused, reset, timed out, half an answer: send it again
                if time.monotonic() >= deadline:
                    raise ConnectionError(f"{self.server}{path}: no answer: {exc}") from None
                self.log(f"no answer from {self.server} ({exc}); trying again")
                time.sleep(wait_s)
                wait_s = min(2 * wait_s, 5.0)

    def next(self) -> Dict[str, Any]:
        """The pending trial's request (the same one until it is answered)."""
        return self._exchange("/api/next")

    def post(self, request: Dict[str, Any], result: Dict[str, Any]) -> Dict[str, Any]:
        """Post a result of ``walk`` for ``request``: a record or a discard."""
        key = {"trial": request["trial"], "attempt": request["attempt"], "worker": "robot_client"}
        if "discard" in result:
            return self._exchange("/api/discard", {**key, "why": str(result["discard"])})
        return self._exchange("/api/record", {**key, **result})


def run(client: Client, engine: Walk, max_trials: Optional[int] = None) -> int:
    """Walk trials until the run is finished or ``max_trials`` are recorded; how many were."""
    recorded = 0
    while max_trials is None or recorded < max_trials:
        answer = client.next()
        if answer["finished"]:
            client.log(f"run {answer['run']!r} is finished: {answer['recorded']} trials recorded")
            break
        request = answer["request"]
        result = engine(dict(request["params"]), float(request["d_exp_m"]))
        try:
            reply = client.post(request, result)
        except Refused as exc:
            if exc.status != 409:
                raise
            client.log(f"trial {request['trial']}: result not taken ({exc.message})")
            continue  # the run moved on (discarded or voided on the page): ask again
        if "discarded" in reply:
            client.log(f"trial {request['trial']} discarded: {reply['discarded']['why']}")
            continue
        r = reply["recorded"]
        again = " (sent again: stored once)" if reply["duplicate"] else ""
        client.log(
            f"trial {r['trial']} recorded: {r['distance_m']:.3f} m in {r['time_s']:.2f} s, "
            f"{r['reason']}, fitness {r['fitness']:.3f}{again}"
        )
        recorded += 1
    return recorded


def load_engine(spec: str) -> Walk:
    """``MODULE:FUNCTION`` -> the function (the working directory first on the path)."""
    module, _, name = spec.partition(":")
    if not module or not name:
        raise ValueError(f"--engine expects MODULE:FUNCTION, got {spec!r}")
    sys.path.insert(0, ".")
    return getattr(importlib.import_module(module), name)


def main(argv: Optional[list] = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("server", help="the laptop's address, e.g. http://192.168.1.10:8000")
    parser.add_argument("--token", default=None, help="the token gaitopt robot serve was given")
    parser.add_argument("--engine", default=None, help="MODULE:FUNCTION instead of walk()")
    parser.add_argument("--max-trials", type=int, default=None, help="stop after N trials")
    parser.add_argument(
        "--retry-for", type=float, default=600.0, help="give up after S s without an answer"
    )
    args = parser.parse_args(argv)
    try:
        engine = walk if args.engine is None else load_engine(args.engine)
        client = Client(args.server, args.token, retry_for_s=args.retry_for)
        n = run(client, engine, args.max_trials)
    except (Refused, ConnectionError, ValueError, ImportError, AttributeError) as exc:
        print(f"robot_client: error: {exc}", file=sys.stderr)
        return 2
    except KeyboardInterrupt:
        print("\nrobot_client: stopped; the trial in progress is asked for again", file=sys.stderr)
        return 130
    print(f"{n} trials recorded", flush=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
