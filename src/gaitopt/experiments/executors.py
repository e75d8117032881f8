"""Where trials run: in this process, in a local process pool, or on a Dask cluster.

Each executor takes tasks ``(key, objective, x, seed)`` and hands back
``(key, TaskResult)`` as trials finish, in whatever order they finish. The
engine never depends on that order (seeds are fixed in advance and results are
told in request order), so every executor gives the same numbers.
"""

from __future__ import annotations

import concurrent.futures as cf
import multiprocessing
import os
import signal
import socket
import threading
import time
import traceback
import uuid
from collections.abc import Hashable, Sequence
from dataclasses import dataclass
from typing import Any, Protocol

DASK_CONNECT_TIMEOUT_S = 5.0
"""How long ``--scheduler`` waits for the scheduler to answer."""


class ExecutorError(RuntimeError):
    """An executor cannot be started (e.g. the scheduler does not answer)."""


@dataclass(frozen=True)
class TaskResult:
    """A finished trial: its outcome dict, wall time and where it ran.

    ``error`` is set (and ``outcome`` empty) when the trial function raised: the
    exception's type, message and traceback as text, so that it crosses any
    process boundary.
    """

    outcome: dict[str, Any]
    duration_s: float
    worker: str
    error: str | None = None


def run_task(objective: Any, x: Sequence[float], seed: int) -> TaskResult:
    """Run one trial (on a worker): ``objective(x, seed)`` timed, never raising."""
    start = time.perf_counter()
    worker = f"{socket.gethostname()}:{os.getpid()}"
    try:
        outcome = objective(list(x), int(seed))
        if not isinstance(outcome, dict) or "fitness" not in outcome:
            raise TypeError(f"a trial function must return a dict with 'fitness', got {outcome!r}")
    except Exception as exc:  # reported by the driver with the trial's position
        detail = "".join(traceback.format_exception(exc))
        return TaskResult({}, time.perf_counter() - start, worker, f"{exc!r}\n{detail}")
    return TaskResult(outcome, time.perf_counter() - start, worker)


class _NamingContext(multiprocessing.context.ForkServerContext):
    """The forkserver context, noting the name of every semaphore it creates.

    A forkserver pool's queues hold named POSIX semaphores (five for a
    ``ProcessPoolExecutor``: workers forked by the server open them by name), and the
    driver's resource tracker unlinks them when the pool shuts down. A driver killed
    with ``kill -9`` never does: its tracker unlinks them when the last process
    holding its pipe ends and reports "There appear to be 5 leaked semaphore
    objects" on the terminal, where the next command has started by then. With the
    names, the workers unlink them themselves when the driver is gone
    (:func:`_release_semaphores`), so the tracker has nothing left to report.
    """

    def __init__(self) -> None:
        super().__init__()
        self.semaphore_names: list[str] = []

    def _noted(self, lock: Any) -> Any:
        name = getattr(getattr(lock, "_semlock", None), "name", None)
        if name:
            self.semaphore_names.append(name)
        return lock

    def Lock(self) -> Any:  # noqa: N802 - multiprocessing's names
        return self._noted(super().Lock())

    def RLock(self) -> Any:  # noqa: N802
        return self._noted(super().RLock())

    def Semaphore(self, value: int = 1) -> Any:  # noqa: N802
        return self._noted(super().Semaphore(value))

    def BoundedSemaphore(self, value: int = 1) -> Any:  # noqa: N802
        return self._noted(super().BoundedSemaphore(value))


def _release_semaphores(names: Sequence[str]) -> None:
    """In a worker whose driver is gone: unlink the pool's semaphores, tell the tracker.

    ``sem_unlink`` succeeds in exactly one process per name, so of several workers
    only one unregisters each name (a second UNREGISTER would be an error in the
    tracker); a name already unlinked (the driver's own shutdown) is skipped.
    """
    from multiprocessing import resource_tracker
    from multiprocessing.synchronize import sem_unlink  # type: ignore[attr-defined]

    for name in names:
        try:
            sem_unlink(name)
        except OSError:
            continue
        resource_tracker.unregister(name, "semaphore")


def _watch_driver(driver_pid: int, semaphores: Sequence[str] = (), period_s: float = 0.5) -> None:
    """Worker initializer: ignore Ctrl-C (the driver handles it), exit when the driver dies.

    A driver killed with ``kill -9`` cannot shut its pool down; without this, its
    workers would wait for work forever. Before exiting they release the pool's
    ``semaphores`` (their names), which the dead driver cannot.
    """
    signal.signal(signal.SIGINT, signal.SIG_IGN)

    def watch() -> None:
        while True:
            time.sleep(period_s)
            try:
                os.kill(driver_pid, 0)
            except ProcessLookupError:
                _release_semaphores(semaphores)
                os._exit(1)
            except PermissionError:
                pass

    threading.Thread(target=watch, name="watch-driver", daemon=True).start()


class Executor(Protocol):
    """What the engine needs from an executor."""

    workers: int

    def submit(self, key: Hashable, objective: Any, x: Sequence[float], seed: int) -> None: ...

    def wait(self) -> list[tuple[Hashable, TaskResult]]:
        """Block until at least one task is done; return all done ones (none if idle)."""
        ...

    def pending(self) -> int: ...

    def close(self) -> None: ...


class SerialExecutor:
    """Runs each trial in this process when :meth:`wait` is called (``--workers 1``)."""

    workers = 1

    def __init__(self) -> None:
        self._queue: list[tuple[Hashable, Any, Sequence[float], int]] = []

    def submit(self, key: Hashable, objective: Any, x: Sequence[float], seed: int) -> None:
        self._queue.append((key, objective, x, seed))

    def wait(self) -> list[tuple[Hashable, TaskResult]]:
        if not self._queue:
            return []
        key, objective, x, seed = self._queue.pop(0)
        return [(key, run_task(objective, x, seed))]

    def pending(self) -> int:
        return len(self._queue)

    def close(self) -> None:
        self._queue.clear()


class ProcessExecutor:
    """A local pool of ``workers`` processes (default: every core)."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1
        context = _NamingContext()
        semaphores: list[str] = []  # filled below, before a worker starts (at the first submit)
        self._pool = cf.ProcessPoolExecutor(
            max_workers=self.workers,
            mp_context=context,
            initializer=_watch_driver,
            initargs=(os.getpid(), semaphores),
        )
        semaphores.extend(context.semaphore_names)
        self._futures: dict[cf.Future[TaskResult], Hashable] = {}

    def submit(self, key: Hashable, objective: Any, x: Sequence[float], seed: int) -> None:
        future = self._pool.submit(run_task, objective, tuple(x), seed)
        self._futures[future] = key

    def wait(self) -> list[tuple[Hashable, TaskResult]]:
        if not self._futures:
            return []
        done, _ = cf.wait(self._futures, return_when=cf.FIRST_COMPLETED)
        return [(self._futures.pop(f), f.result()) for f in done]

    def pending(self) -> int:
        return len(self._futures)

    def close(self) -> None:
        for future in self._futures:
            future.cancel()
        self._futures.clear()
        self._pool.shutdown(wait=True, cancel_futures=True)  # a second call does nothing


class DaskExecutor:
    """Trials on a Dask distributed cluster; the driver keeps the database.

    Args:
        address: the scheduler, e.g. ``tcp://10.0.0.5:8786``; or an existing
            ``distributed.Client`` (tests pass one for a ``LocalCluster``).
    """

    def __init__(self, address: Any, *, timeout_s: float = DASK_CONNECT_TIMEOUT_S) -> None:
        try:
            import distributed
        except ImportError:
            raise ExecutorError("--scheduler needs Dask: pip install 'gaitopt[dask]'") from None
        self._distributed = distributed
        if isinstance(address, distributed.Client):
            self._client, self._owns_client = address, False
        else:
            try:
                self._client = distributed.Client(address, timeout=f"{timeout_s}s")
            except ValueError as exc:
                raise ExecutorError(f"bad scheduler address {address!r}: {exc}") from None
            except (OSError, TimeoutError) as exc:
                raise ExecutorError(
                    f"cannot reach the Dask scheduler at {address!r} within {timeout_s:g} s "
                    f"({type(exc).__name__}: {exc})"
                ) from None
            self._owns_client = True
        self.workers = max(1, sum(self._client.nthreads().values()))
        self._as_completed = distributed.as_completed([], with_results=False)
        self._futures: dict[Any, Hashable] = {}
        self._counter = 0
        self._prefix = f"gaitopt-trial-{uuid.uuid4().hex[:12]}"

    def submit(self, key: Hashable, objective: Any, x: Sequence[float], seed: int) -> None:
        self._counter += 1
        # pure=False with an explicit key: re-submitted trials are never deduplicated away
        future = self._client.submit(
            run_task,
            objective,
            tuple(x),
            seed,
            pure=False,
            key=f"{self._prefix}-{self._counter}",
        )
        self._futures[future] = key
        self._as_completed.add(future)

    def wait(self) -> list[tuple[Hashable, TaskResult]]:
        if not self._futures:
            return []
        first = next(self._as_completed)
        done = [first, *self._as_completed.next_batch(block=False)]
        return [(self._futures.pop(f), f.result()) for f in done]

    def pending(self) -> int:
        return len(self._futures)

    def close(self) -> None:
        for future in self._futures:
            future.cancel()
        self._futures.clear()
        if self._owns_client and self._client.status != "closed":
            self._client.close()


def make_executor(*, workers: int | None = None, scheduler: str | None = None) -> Executor:
    """``--scheduler`` gives a DaskExecutor, ``--workers 1`` a serial one, else a pool."""
    if scheduler is not None:
        return DaskExecutor(scheduler)
    if workers is not None and workers < 1:
        raise ExecutorError(f"--workers must be >= 1, got {workers}")
    if workers == 1:
        return SerialExecutor()
    return ProcessExecutor(workers)
