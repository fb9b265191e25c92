"""Evaluation backends: run picklable ``fn(task)`` calls in parallel, yield results as they finish.

One small interface (:class:`Backend`): ``run(fn, tasks)`` yields ``(index, result)`` pairs in
completion order; the caller puts them back in task order, and since every random draw happens in
the optimizer, the tuning result does not depend on the backend, the worker count or the order.

* :class:`InlineBackend` - in this process, one after the other (debugging, cheap objectives).
* :class:`LocalBackend` - a :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn``
  start method and ``workers`` processes, kept across calls. A graph evaluation runs one graph in
  the worker (composed graphs with the same node names must not share a process; each graph gets
  its own ROS domain from the launcher). If a worker dies (the pool breaks), the pool is rebuilt and
  the unfinished tasks are resubmitted, up to ``restarts`` times.
* :class:`DaskBackend` - Dask distributed: a scheduler ``address`` (``tcp://host:8786``), or a
  ``LocalCluster`` of ``workers`` single-threaded worker processes bound to ``host`` (default
  127.0.0.1). Needs ``pip install "dask[distributed]"``; imported only when used.
"""

from __future__ import annotations

import concurrent.futures as cf
import logging
import multiprocessing
from collections.abc import Callable, Iterator, Sequence
from typing import Any, Protocol, TypeVar

T = TypeVar("T")
R = TypeVar("R")
BACKENDS = ("inline", "local", "dask")
_logger = logging.getLogger("tuner.search")


class BackendError(RuntimeError):
    """A backend cannot start (missing package, bad address) or lost its workers for good."""


class Backend(Protocol):
    """Runs tasks in parallel (see the module docstring)."""

    workers: int
    """Number of tasks that run at the same time."""

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[int, R]]:
        """Yield ``(index into tasks, fn(task))`` as each call finishes (exceptions propagate)."""
        ...

    def close(self) -> None:
        """Stop the workers (idempotent)."""
        ...


class _ContextManager:
    def __enter__(self) -> Any:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()  # type: ignore[attr-defined]


class InlineBackend(_ContextManager):
    """Runs every task in this process, in order."""

    workers = 1

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[int, R]]:
        """Yield ``(index, fn(task))`` in task order."""
        for i, task in enumerate(tasks):
            yield i, fn(task)

    def close(self) -> None:
        """Nothing to stop."""


class LocalBackend(_ContextManager):
    """A spawn-context process pool of ``workers`` processes.

    Args:
        workers: Worker processes (>= 1).
        restarts: Pool rebuilds allowed per :meth:`run` call after a worker died.
    """

    def __init__(self, workers: int = 1, *, restarts: int = 2) -> None:
        if workers < 1:
            raise BackendError(f"workers = {workers}: expected at least 1")
        self.workers, self.restarts = workers, restarts
        self._pool: cf.ProcessPoolExecutor | None = None

    def _executor(self) -> cf.ProcessPoolExecutor:
        if self._pool is None:
            ctx = multiprocessing.get_context("spawn")
            self._pool = cf.ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx)
        return self._pool

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[int, R]]:
        """Yield ``(index, fn(task))`` as the workers finish."""
        todo, restarts = list(range(len(tasks))), 0
        while todo:
            pool = self._executor()
            futures = {pool.submit(fn, tasks[i]): i for i in todo}
            try:
                for fut in cf.as_completed(futures):
                    i = futures[fut]
                    result = fut.result()
                    todo.remove(i)
                    yield i, result
            except cf.process.BrokenProcessPool as err:
                self._shutdown(cancel=True)
                restarts += 1
                if restarts > self.restarts:
                    raise BackendError(f"worker processes died {restarts} times ({err})") from err
                _logger.warning(
                    "a worker process died; restarting the pool (%d tasks left)", len(todo)
                )
            finally:
                for fut in futures:
                    fut.cancel()

    def _shutdown(self, *, cancel: bool) -> None:
        if self._pool is not None:
            self._pool.shutdown(wait=True, cancel_futures=cancel)
            self._pool = None

    def close(self) -> None:
        """Stop the pool (waits for running tasks)."""
        self._shutdown(cancel=True)


class DaskBackend(_ContextManager):
    """Dask distributed workers: an existing scheduler, or a local cluster started here.

    Args:
        address: Scheduler address; ``None`` starts a ``LocalCluster``.
        workers: Worker processes of the local cluster (one thread each).
        host: Interface the local cluster's scheduler and workers bind to.
        connect_timeout: How long to try to reach ``address`` [s].
    """

    def __init__(
        self,
        address: str | None = None,
        *,
        workers: int = 2,
        host: str = "127.0.0.1",
        connect_timeout: float = 30.0,
    ) -> None:
        try:
            from distributed import Client, LocalCluster
        except ImportError as err:
            raise BackendError(
                'the dask backend needs Dask distributed: pip install "dask[distributed]"'
            ) from err
        self._cluster = None
        try:
            if address is None:
                self._cluster = LocalCluster(
                    n_workers=workers,
                    threads_per_worker=1,
                    processes=True,
                    host=host,
                    dashboard_address=None,
                    silence_logs=logging.ERROR,
                )
                self._client = Client(self._cluster)
            else:
                self._client = Client(address, timeout=connect_timeout)
        except (OSError, TimeoutError) as err:
            self.close()
            raise BackendError(f"cannot reach the Dask scheduler {address or host}: {err}") from err
        n = sum(w.get("nthreads", 1) for w in self._client.scheduler_info()["workers"].values())
        self.workers = max(n, 1)

    @property
    def client(self) -> Any:
        """The ``distributed.Client``."""
        return self._client

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[int, R]]:
        """Yield ``(index, fn(task))`` as the Dask workers finish."""
        from distributed import as_completed

        futures = {self._client.submit(fn, task, pure=False): i for i, task in enumerate(tasks)}
        try:
            for fut in as_completed(list(futures)):
                yield futures[fut], fut.result()
        finally:
            for fut in futures:
                fut.cancel()

    def close(self) -> None:
        """Close the client and the local cluster (idempotent)."""
        client, cluster = getattr(self, "_client", None), self._cluster
        self._client, self._cluster = None, None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def make_backend(
    name: str, *, workers: int = 1, address: str | None = None, host: str = "127.0.0.1"
) -> InlineBackend | LocalBackend | DaskBackend:
    """A backend by name: ``inline`` | ``local`` | ``dask`` (``address`` only for dask).

    Raises:
        BackendError: unknown name, bad worker count, Dask missing or unreachable.
    """
    if name == "inline":
        return InlineBackend()
    if name == "local":
        return LocalBackend(workers)
    if name == "dask":
        return DaskBackend(address, workers=workers, host=host)
    raise BackendError(f"backend {name!r}; expected one of: {', '.join(BACKENDS)}")
