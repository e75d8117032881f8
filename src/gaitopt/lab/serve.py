"""``gaitopt robot serve``: the robot run over HTTP and JSON, and the operator page.

Built on Starlette (the application) and uvicorn (the HTTP server), the ``[field]``
extra, imported here only. The routes (bodies and answers: :mod:`gaitopt.lab.bridge`):

============================  ======================================================
``GET /``                     the operator page (``static/operator.html``)
``GET /api/health``           ``{"ok": true, "run": ..., "protocol": ...}``
``GET /api/next``             the pending request (handed out, the same until answered)
``POST /api/record``          a trial's result: distance and time, or a track
``POST /api/discard``         drop the pending attempt with a reason
``POST /api/void``            take back a recorded trial with a reason
``GET /api/status``           progress, the running best, the recommendation
============================  ======================================================

One writer at a time: every step runs on one worker thread, which owns the database
connection, and holds the database's run lock (``Store.exclusive``) while it writes,
so a ``gaitopt robot`` command on the same file waits or is refused rather than
interleaving. A step's answer is sent after its transaction is committed. A busy
lock (another gaitopt process writing) is HTTP 503 with ``Retry-After``; the client
sends the same body again. The status answer is kept until the database changes
(SQLite's ``data_version`` and the connection's own changes), since the page asks
for it every second and it replays the whole run.

With ``token`` set, every ``/api/`` route needs ``Authorization: Bearer TOKEN``; the
page reads the token from its address's fragment (``http://host:port/#token=TOKEN``),
which a browser never sends to the server.
"""

from __future__ import annotations

import asyncio
import hmac
import ipaddress
import json
import socket
import sqlite3
from collections.abc import Callable
from concurrent.futures import ThreadPoolExecutor
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Any

from gaitopt.experiments.engine import ReplayError
from gaitopt.experiments.opening import open_store
from gaitopt.experiments.store import Store, StoreError
from gaitopt.lab import bridge, journal
from gaitopt.lab.measurement import RecordError
from gaitopt.lab.request import retire_request_file
from gaitopt.lab.session import Session, SessionError
from gaitopt.lab.track import TrackError

MAX_BODY_BYTES = 8 * 1024 * 1024
"""The largest body accepted (a track of 100 000 rows as JSON fits)."""
RETRY_AFTER_S = 1
PAGE = "operator.html"


class ServeError(ValueError):
    """The server cannot start as asked (one line, exit code 2)."""


class FieldUnavailable(ImportError):
    """Starlette or uvicorn is missing (``pip install 'gaitopt[field]'``)."""


@dataclass(frozen=True)
class ServeSettings:
    """Where the server listens and what it serves.

    Attributes:
        db: the database file (it must exist and hold ``run``).
        run: the robot run's name.
        host, port: the address to listen on (port 0: any free port).
        token: the bearer token every API call must carry; None for none.
        request_file: the request file ``gaitopt robot next`` writes beside the
            database; removed once the trial it holds is answered.
    """

    db: Path
    run: str
    host: str = "127.0.0.1"
    port: int = 8000
    token: str | None = None
    request_file: Path | None = None


def check_settings(settings: ServeSettings) -> None:
    """Refuse an address open to the network without a token, and bad tokens."""
    if settings.token is not None:
        token = settings.token
        if len(token) < 8 or not token.isprintable() or any(c.isspace() for c in token):
            raise ServeError("--token: use at least 8 printable characters without spaces")
    elif not _is_loopback(settings.host):
        raise ServeError(
            f"--host {settings.host}: this opens the run to the network; give --token T "
            "too, so that only who knows it can record trials"
        )
    if not 0 <= settings.port <= 65535:
        raise ServeError(f"--port must be in [0, 65535], got {settings.port}")


def _is_loopback(host: str) -> bool:
    if host == "localhost":
        return True
    try:
        return ipaddress.ip_address(host).is_loopback
    except ValueError:
        return False


class RunWorker:
    """The one thread that reads and writes the run (the connection is bound to it)."""

    def __init__(self, settings: ServeSettings) -> None:
        self.settings = settings
        self._executor = ThreadPoolExecutor(max_workers=1, thread_name_prefix="gaitopt-run")
        self._store: Store | None = None
        self._cached: tuple[tuple[int, int], dict[str, Any]] | None = None

    def open(self) -> None:
        """Open the database and the run on the worker thread. Raises StoreError,
        SessionError."""
        self._executor.submit(self._open).result()

    def _open(self) -> None:
        # the lab's tables checked too: a damaged journal is found before the first walk
        self._store = open_store(self.settings.db, create=False, tables=journal.SCHEMA)
        Session.open(self._store, self.settings.run)

    def close(self) -> None:
        def shut() -> None:
            if self._store is not None:
                self._store.close()
                self._store = None

        self._executor.submit(shut).result()
        self._executor.shutdown()

    async def call(
        self, step: Callable[[Session], dict[str, Any]], *, writes: bool, cached: bool = False
    ) -> Any:
        """Run ``step`` on the worker thread. ``cached``: a read whose answer is kept
        until the database changes (the page asks for the status every second)."""
        loop = asyncio.get_running_loop()
        return await loop.run_in_executor(self._executor, self._run, step, writes, cached)

    def _version(self) -> tuple[int, int]:
        """Changes by other connections (``data_version``) and by this one."""
        assert self._store is not None
        conn = self._store.connection
        (other,) = conn.execute("PRAGMA data_version").fetchone()
        return int(other), conn.total_changes

    def _run(
        self, step: Callable[[Session], dict[str, Any]], writes: bool, cached: bool
    ) -> dict[str, Any]:
        assert self._store is not None
        store = self._store
        if not writes:
            if not cached:
                return step(Session.open(store, self.settings.run))
            version = self._version()
            if self._cached is not None and self._cached[0] == version:
                return self._cached[1]
            answer = step(Session.open(store, self.settings.run))
            self._cached = (version, answer)
            return answer
        with store.exclusive():
            session = Session.open(store, self.settings.run)
            answer = step(session)
            if self.settings.request_file is not None:
                pending = session.pending()
                retire_request_file(
                    self.settings.request_file,
                    self.settings.run,
                    None if pending is None else (pending.trial, pending.attempt),
                )
            return answer


def make_app(settings: ServeSettings, worker: RunWorker) -> Any:
    """The Starlette application over an opened :class:`RunWorker`."""
    from starlette.applications import Starlette
    from starlette.requests import Request
    from starlette.responses import HTMLResponse, JSONResponse, Response
    from starlette.routing import Route

    page = resources.files("gaitopt.lab").joinpath("static", PAGE).read_text(encoding="utf-8")
    expected = None if settings.token is None else f"Bearer {settings.token}".encode()

    def refusal(status: int, message: str, **headers: str) -> Response:
        return JSONResponse({"error": message, "status": status}, status, headers=headers)

    def authorised(request: Request) -> bool:
        if expected is None:
            return True
        given = request.headers.get("authorization", "").encode()
        return hmac.compare_digest(given, expected)

    async def body_of(request: Request) -> Any:
        length = request.headers.get("content-length")
        if length is not None and (not length.isdigit() or int(length) > MAX_BODY_BYTES):
            raise bridge.BadInput(f"the body is larger than {MAX_BODY_BYTES} bytes")
        raw = await request.body()
        if len(raw) > MAX_BODY_BYTES:
            raise bridge.BadInput(f"the body is larger than {MAX_BODY_BYTES} bytes")
        try:
            return json.loads(raw.decode("utf-8"), parse_constant=_no_constant)
        except (UnicodeDecodeError, ValueError) as exc:
            raise bridge.BadInput(f"the body is not JSON: {exc}") from None

    async def answer(
        request: Request,
        step: Callable[[Session, Any], dict[str, Any]] | None,
        *,
        writes: bool,
        cached: bool = False,
    ) -> Response:
        if not authorised(request):
            return refusal(401, "a valid token is needed: Authorization: Bearer TOKEN")
        try:
            body = await body_of(request) if request.method == "POST" else None
            if step is None:
                return JSONResponse({"ok": True, "run": settings.run, "protocol": bridge.PROTOCOL})
            result = await worker.call(
                lambda session: step(session, body), writes=writes, cached=cached
            )
        except (bridge.BadInput, RecordError, TrackError) as exc:
            return refusal(400, str(exc))
        except (bridge.Conflict, SessionError) as exc:
            return refusal(409, str(exc))
        except StoreError as exc:  # another gaitopt process holds the run lock
            return refusal(503, str(exc), **{"Retry-After": str(RETRY_AFTER_S)})
        except (ReplayError, sqlite3.DatabaseError) as exc:
            return refusal(500, f"{settings.db}: {exc}")
        return JSONResponse(result, headers={"Cache-Control": "no-store"})

    def worker_name(body: Any) -> str:
        name = body.get("worker") if isinstance(body, dict) else None
        if isinstance(name, str) and 0 < len(name) <= 64 and name.isprintable():
            return f"field:{name}"
        return "field"

    async def index(request: Request) -> Response:
        return HTMLResponse(page, headers={"Cache-Control": "no-store"})

    async def health(request: Request) -> Response:
        return await answer(request, None, writes=False)

    async def next_(request: Request) -> Response:
        return await answer(request, lambda s, _: bridge.next_gait(s), writes=True)

    async def status(request: Request) -> Response:
        return await answer(request, lambda s, _: bridge.status(s), writes=False, cached=True)

    async def record(request: Request) -> Response:
        return await answer(
            request, lambda s, b: bridge.record(s, b, worker=worker_name(b)), writes=True
        )

    async def discard(request: Request) -> Response:
        return await answer(request, bridge.discard, writes=True)

    async def void(request: Request) -> Response:
        return await answer(request, bridge.void, writes=True)

    return Starlette(
        routes=[
            Route("/", index),
            Route("/api/health", health),
            Route("/api/next", next_),
            Route("/api/status", status),
            Route("/api/record", record, methods=["POST"]),
            Route("/api/discard", discard, methods=["POST"]),
            Route("/api/void", void, methods=["POST"]),
        ]
    )


def _no_constant(name: str) -> Any:
    raise ValueError(f"{name} is not a number JSON allows")


def bind(host: str, port: int) -> socket.socket:
    """A listening socket on ``host``:``port`` (port 0: a free one). Raises ServeError."""
    try:
        family = socket.getaddrinfo(host, port, type=socket.SOCK_STREAM)[0][0]
        return socket.create_server((host, port), family=family, reuse_port=False)
    except OSError as exc:
        raise ServeError(f"cannot listen on {host}:{port}: {exc.strerror or exc}") from None


def load_field() -> None:
    """Raise :class:`FieldUnavailable` unless Starlette and uvicorn are installed."""
    try:
        import starlette  # noqa: F401
        import uvicorn  # noqa: F401
    except ImportError as exc:
        raise FieldUnavailable(
            f"gaitopt robot serve needs Starlette and uvicorn ({exc}); pip install 'gaitopt[field]'"
        ) from None


def serve(settings: ServeSettings, on_ready: Callable[[str], None] = print) -> None:
    """Serve the run until interrupted (Ctrl-C, SIGTERM).

    ``on_ready`` gets the page's address once the server listens.

    Raises:
        ServeError, FieldUnavailable, StoreError, SessionError: before it listens.
    """
    check_settings(settings)
    load_field()
    import uvicorn

    worker = RunWorker(settings)
    worker.open()
    try:
        sock = bind(settings.host, settings.port)
        host, port = sock.getsockname()[:2]
        shown = f"[{host}]" if ":" in host else host
        config = uvicorn.Config(
            make_app(settings, worker), log_level="warning", access_log=False, lifespan="off"
        )
        server = uvicorn.Server(config)
        on_ready(f"http://{shown}:{port}/")
        server.run(sockets=[sock])
    finally:
        worker.close()
