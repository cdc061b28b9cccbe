"""Where the runs of a campaign are planned: a pool of local worker processes, or Dask.

An executor takes `(key, task)` pairs and yields `(key, Reply)` pairs as the runs finish,
in the order they finish. It keeps only a small window of tasks in flight (twice the number
of workers), so the next task is always queued when a worker frees up, and a campaign of
84,500 problems never holds more than a few problem texts in memory. Closing the generator
(or a Ctrl-C while iterating it) cancels what is queued and stops what is running; what was
already yielded is the caller's to keep.

The solve function runs in the workers and must be picklable (a module-level function such
as `gisdsl.planners.run_task`). It is wrapped so that an exception in one task becomes an
`Reply` with an error, never the end of the campaign; a worker process that dies is
replaced, and the tasks it may have taken down are retried one at a time to find the guilty
one, which is recorded as crashed.
"""

from __future__ import annotations

import multiprocessing
import os
import signal
import threading
import time
import traceback
from collections import deque
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from typing import Any, Callable, Hashable, Iterable, Iterator

import attrs

Solve = Callable[[Any], Any]
Item = tuple[Hashable, Any]


@attrs.frozen
class Reply:
    """What came back from one task: its result, or why there is none."""

    result: Any = None
    error: str | None = None
    elapsed: float = 0.0  # seconds the worker spent in the solve function


    @property
    def ok(self) -> bool:
        return self.error is None


def attempt(solve: Solve, task: Any) -> Reply:
    """Run one task in a worker; an exception becomes an error message, not a crash."""
    start = time.perf_counter()
    try:
        result = solve(task)
        return Reply(result=result, elapsed=time.perf_counter() - start)
    except SystemExit:
        if _stopping:  # SIGTERM from the main process: the task has cleaned up, now leave
            os._exit(143)
        return Reply(error="the task called sys.exit()")
    except Exception as exc:  # noqa: BLE001 - any failure of one task is that task's result
        tail = traceback.format_exception(exc)[-3:]
        return Reply(error=f"{type(exc).__name__}: {exc}\n{''.join(tail)}".strip(),
                       elapsed=time.perf_counter() - start)


def default_jobs() -> int:
    """The cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:  # pragma: no cover - not Linux
        return max(1, os.cpu_count() or 1)


def _worker_init(main_pid: int | None = None) -> None:
    # Ctrl-C reaches every process of the terminal's group: the main process decides what
    # to stop, so a worker ignores it; SIGTERM unwinds normally, so that the task's own
    # clean-up (killing the planner's process group) runs.
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, _raise_exit)
    if main_pid is not None:
        threading.Thread(target=_watch_main, args=(main_pid,), daemon=True,
                         name="gisdsl-watch-main").start()


def _watch_main(main_pid: int, every: float = 0.5) -> None:  # pragma: no cover - in a worker
    """End this worker when the main process is gone (killed with SIGKILL: nothing told the
    workers, and a worker holds its own end of the task queue, so it would wait forever)."""
    import psutil

    try:
        main = psutil.Process(main_pid)
    except psutil.Error:
        main = None
    while main is not None and main.is_running() and main.status() != psutil.STATUS_ZOMBIE:
        time.sleep(every)
    os.kill(os.getpid(), signal.SIGTERM)  # unwinds the running task: its planner is killed
    time.sleep(5)
    os._exit(143)


_stopping = False


def _raise_exit(signum, frame):  # pragma: no cover - runs in a worker being stopped
    global _stopping
    _stopping = True
    raise SystemExit(128 + signum)


class ExecutorUnavailable(RuntimeError):
    """The executor cannot start (a Dask scheduler that does not answer, ...)."""


class WorkersFailing(RuntimeError):
    """The worker processes die without finishing any task: the campaign cannot run here."""


class LocalExecutor:
    """A pool of `jobs` worker processes on this machine.

    Workers come from a fork server (started once, from a clean process), not from forking
    the main process, whose progress bar and database run threads.
    """

    name = "local"

    def __init__(self, jobs: int | None = None, start_method: str = "forkserver",
                 preload: tuple[str, ...] = ("gisdsl.planners",)):
        self.jobs = jobs or default_jobs()
        self.context = multiprocessing.get_context(start_method)
        if start_method == "forkserver" and preload:
            self.context.set_forkserver_preload(list(preload))

    def describe(self) -> str:
        return f"local, {self.jobs} worker process{'es' * (self.jobs != 1)}"

    def _pool(self) -> ProcessPoolExecutor:
        return ProcessPoolExecutor(self.jobs, mp_context=self.context, initializer=_worker_init,
                                   initargs=(os.getpid(),))

    def map(self, solve: Solve, items: Iterable[Item]) -> Iterator[tuple[Hashable, Reply]]:
        items = iter(items)
        window = 2 * self.jobs
        flight = _Flight(self, solve)
        try:
            while True:
                limit = flight.fill(items, window)
                if not flight.pending:
                    # Runs whose worker died before any task came back are still owed: they
                    # are recorded as crashed, never dropped.
                    yield from flight.held
                    return
                done, _ = wait(flight.pending, return_when=FIRST_COMPLETED)
                broken = yield from flight.collect(done)
                if broken:
                    yield from flight.after_death(broken, alone=limit == 1)
        finally:
            _stop(flight.pool, flight.pending)


class _Flight:
    """The runs in flight on the pool of a `LocalExecutor.map`, and what the deaths of its
    workers left to retry (the suspects) or to report (the held crashes)."""

    def __init__(self, executor: LocalExecutor, solve: Solve):
        self.executor = executor
        self.solve = solve
        self.pool = executor._pool()
        self.pending: dict[Future, Item] = {}
        self.suspects: deque[Item] = deque()  # in flight when a worker died: retried one by one
        self.answered = False  # has any task come back? Until then a dying worker may be no task's fault
        self.held: list[tuple[Hashable, Reply]] = []
        self.idle_deaths = 0  # pools found broken with nothing in flight, in a row

    def fill(self, items: Iterator[Item], window: int) -> int:
        """Submit runs up to the window, or one at a time while there are suspects; the
        limit used."""
        limit = 1 if self.suspects else window
        while len(self.pending) < limit:
            item = self.suspects.popleft() if self.suspects else next(items, None)
            if item is None:
                break
            try:
                future = self.pool.submit(attempt, self.solve, item[1])
            except BrokenProcessPool:
                # A worker died since the last wait: the item was not sent. The futures in
                # flight fail too and are handled by `collect`; with none in flight, a
                # worker died idle and the pool is replaced here.
                self.suspects.appendleft(item)
                if self.pending:
                    break
                self.idle_deaths += 1
                if self.idle_deaths >= 3:
                    raise WorkersFailing("the worker processes keep dying before they "
                                         "are given a task") from None
                self.replace_pool()
                continue
            self.pending[future] = item
            self.idle_deaths = 0
        return limit

    def collect(self, done) -> Iterator[tuple[Hashable, Reply]]:
        """Yield the replies of the finished futures; return the items of a broken pool."""
        broken: list[Item] = []
        for future in done:
            item = self.pending.pop(future)
            try:
                reply = future.result()
            except BrokenProcessPool:
                broken.append(item)
                continue
            except Exception as exc:  # noqa: BLE001 - e.g. a result that cannot be unpickled
                reply = Reply(error=f"{type(exc).__name__}: {exc}")
            self.answered = True
            while self.held:
                yield self.held.pop(0)
            yield item[0], reply
        return broken

    def after_death(self, broken: list[Item], alone: bool) -> Iterator[tuple[Hashable, Reply]]:
        """A new pool; a run that ran alone is the guilty one, else every run that was in
        flight becomes a suspect."""
        # Every future of a broken pool fails; the ones still pending are suspects too.
        broken += [self.pending.pop(f) for f in list(self.pending)]
        self.replace_pool()
        if not (alone and len(broken) == 1):
            self.suspects.extendleft(reversed(broken))
            return
        guilty = (broken[0][0], Reply(
            error="the worker process died while planning this run "
                  "(killed, out of memory, or a crash in the interpreter)"))
        if self.answered:
            yield guilty
            return
        # no task ever came back: maybe no worker can even start
        self.held.append(guilty)
        if len(self.held) >= 3:
            raise WorkersFailing(
                "every worker process died before finishing a single task; "
                "is the main module importable (an `if __name__ == "
                "'__main__':` guard)?")

    def replace_pool(self) -> None:
        _stop(self.pool)
        self.pool = self.executor._pool()


def _stop(pool: ProcessPoolExecutor, pending: dict[Future, Item] | None = None) -> None:
    """Cancel what is queued and end the workers now; a running planner is stopped by the
    worker's SIGTERM clean-up, so that nothing is left behind."""
    for future in pending or ():
        future.cancel()
    processes = list(getattr(pool, "_processes", {}).values())
    pool.shutdown(wait=False, cancel_futures=True)
    if not pending:
        # Every task answered: the idle workers end on the pool's own sentinel. Terminating
        # them while the pool's thread closes their task queue made one now and then print
        # a worker traceback (EOFError) on the user's terminal.
        for process in processes:
            process.join(timeout=5)
    for process in processes:
        if process.is_alive():
            process.terminate()
    for process in processes:
        process.join(timeout=5)
        if process.is_alive():
            process.kill()
            process.join(timeout=1)


class DaskExecutor:
    """dask.distributed: a Client on `address`, or a LocalCluster of `jobs` single-threaded
    worker processes when no address is given. Workers must have gisdsl installed."""

    name = "dask"

    def __init__(self, address: str | None = None, jobs: int | None = None):
        self.address = address
        self.jobs = jobs or default_jobs()
        self._cluster = None

    def describe(self) -> str:
        return f"dask, scheduler {self.address}" if self.address else \
            f"dask, LocalCluster of {self.jobs} worker process{'es' * (self.jobs != 1)}"

    def _client(self):
        from dask.distributed import Client, LocalCluster

        if self.address:
            try:
                return Client(self.address, timeout="10s"), None
            except (OSError, TimeoutError) as exc:
                raise ExecutorUnavailable(f"cannot reach the Dask scheduler at {self.address}: "
                                          f"{exc}") from exc
        cluster = LocalCluster(n_workers=self.jobs, threads_per_worker=1, processes=True,
                               dashboard_address=None)
        return Client(cluster), cluster

    def map(self, solve: Solve, items: Iterable[Item]) -> Iterator[tuple[Hashable, Reply]]:
        from dask.distributed import as_completed

        items = iter(items)
        client, cluster = self._client()
        window = 2 * max(1, sum(client.nthreads().values()) or self.jobs)
        pending: dict[Any, Item] = {}
        queue = as_completed()
        try:
            def fill() -> None:
                while len(pending) < window:
                    item = next(items, None)
                    if item is None:
                        return
                    future = client.submit(attempt, solve, item[1], pure=False)
                    pending[future] = item
                    queue.add(future)

            fill()
            while pending:
                future = next(queue)
                item = pending.pop(future)
                try:
                    reply = future.result()
                except Exception as exc:  # noqa: BLE001 - KilledWorker and the like
                    reply = Reply(error=f"{type(exc).__name__}: {exc}")
                future.release()
                yield item[0], reply
                fill()
        finally:
            if pending:
                client.cancel(list(pending))
            client.close()
            if cluster is not None:
                cluster.close()


def make_executor(kind: str, jobs: int | None = None, scheduler: str | None = None):
    if kind == "local":
        return LocalExecutor(jobs)
    if kind == "dask":
        return DaskExecutor(scheduler, jobs)
    raise ValueError(f"unknown executor {kind!r}: local or dask")
