"""Evaluation backends: run picklable ``fn(task)`` calls in parallel, yield results as they finish.

One small interface (:class:`Backend`): ``run(fn, tasks)`` yields ``(index, result)`` pairs in
completion order; the caller puts them back in task order, and since every random draw happens in
the optimizer, the tuning result does not depend on the backend, the worker count or the order.

* :class:`InlineBackend` - in this process, one after the other (debugging, cheap objectives).
* :class:`LocalBackend` - a :class:`concurrent.futures.ProcessPoolExecutor` with the ``spawn``
  start method and ``workers`` processes, kept across calls. A graph evaluation runs one graph in
  the worker (composed graphs with the same node names must not share a process; each graph gets
  its own ROS domain from the launcher). If a worker dies (the pool breaks), the pool is rebuilt and
  the unfinished tasks are resubmitted, up to ``restarts`` times. The workers never outlive the
  process that started them (see below).
* :class:`DaskBackend` - Dask distributed: a scheduler ``address`` (``tls://host:8786``; TLS
  settings from the Dask config, see below), or a ``LocalCluster`` of ``workers`` single-threaded
  worker processes bound to ``host`` (default 127.0.0.1). Needs ``pip install
  "dask[distributed]"``; imported only when used.

The local cluster is private: its scheduler, nannies and workers talk TLS with mutual
authentication (``require_encryption``) under a temporary self-signed certificate made for this
cluster only (:meth:`distributed.security.Security.temporary` with ``cryptography``, else the
same with the ``openssl`` tool) and held in memory, so a process without it - another user's, or
any plain ``tcp://`` client - cannot connect, let alone run code. There is no dashboard; the
HTTP servers every Dask scheduler and worker starts serve no route and listen on ``host`` at a
random port. For ``address``, ``distributed.Client`` reads the client's TLS settings from the
Dask config (``DASK_DISTRIBUTED__COMM__TLS__CA_FILE``, ``..._CLIENT__CERT``, ``..._CLIENT__KEY``,
``DASK_DISTRIBUTED__COMM__REQUIRE_ENCRYPTION=True``): a scheduler without TLS accepts any client
that reaches its port, i.e. anyone there may run code as its workers' user.

Worker lifetime of :class:`LocalBackend` (the tuner can be killed at any moment, SIGKILL included):

* Each worker watches its parent (``os.getppid()`` every ``ORPHAN_POLL`` s, a daemon thread). When
  the parent is gone it sends itself SIGTERM - an idle worker dies of it, a running graph is
  stopped by the launcher's handler (nodes stopped and reaped) - and exits at the latest
  ``ORPHAN_GRACE`` s later, without starting another task. ``PR_SET_PDEATHSIG`` is not used: it
  fires when the parent *thread* that spawned the worker exits, and pools are used from threads.
* A worker ignores SIGINT between tasks (a terminal's Ctrl-C reaches the whole process group: the
  tuner decides), while a graph runs the launcher's handler stops the graph.
* Leaving the ``with`` block on an exception (``KeyboardInterrupt`` included) calls
  :meth:`LocalBackend.terminate`: SIGTERM to the workers (running graphs stop cleanly), SIGKILL
  after ``STOP_GRACE`` s.
* The multiprocessing resource tracker holds the write end of its own pipe in every worker and
  exits when the last one closes, i.e. with the workers. Graph nodes are started with
  ``close_fds`` and their own log files, so nothing else keeps the tuner's stdout/stderr open.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import logging
import multiprocessing
import os
import shutil
import signal
import subprocess
import tempfile
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from pathlib import Path
from typing import Any, Protocol, TypeVar

from tuner.errors import TunerError

T = TypeVar("T")
R = TypeVar("R")
BACKENDS = ("inline", "local", "dask")
_logger = logging.getLogger("tuner.search")
ORPHAN_POLL = 0.1  # wall [s]: how often a worker checks that its parent lives
ORPHAN_GRACE = 2.5  # wall [s]: an orphaned worker's running task gets this long to stop
STOP_GRACE = 2.5  # wall [s]: terminate() waits this long after SIGTERM before SIGKILL


class BackendError(TunerError, RuntimeError):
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

    def __exit__(self, exc_type: type[BaseException] | None, *exc: object) -> None:
        if exc_type is not None and hasattr(self, "terminate"):
            self.terminate()  # an error or an interrupt: do not wait for running tasks
        else:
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


# -- worker side of LocalBackend -------------------------------------------------------------------
_BUSY = threading.Event()
_ORPHANED = threading.Event()


def _worker_init(parent: int) -> None:
    """Pool initializer: ignore SIGINT between tasks, watch the parent (module docstring)."""
    if os.getppid() != parent:  # the parent died while this worker started
        os._exit(1)
    signal.signal(signal.SIGINT, _ignore_signal)  # a handler, not SIG_IGN: children get SIG_DFL
    threading.Thread(target=_watch_parent, args=(parent,), name="orphan-watch", daemon=True).start()


def _ignore_signal(_signum: int, _frame: object) -> None:
    """SIGINT in an idle worker: the tuner process decides what happens."""


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(ORPHAN_POLL)
    _ORPHANED.set()
    os.kill(os.getpid(), signal.SIGTERM)  # idle: dies now; in a graph: the launcher stops it
    deadline = time.monotonic() + ORPHAN_GRACE
    while _BUSY.is_set() and time.monotonic() < deadline:
        time.sleep(0.02)
    os._exit(1)


def _call(fn: Callable[[T], R], task: T) -> R:
    """Run one task in a worker; an orphaned worker starts none and exits after the current one."""
    if _ORPHANED.is_set():
        os._exit(1)
    _BUSY.set()
    try:
        return fn(task)
    finally:
        _BUSY.clear()
        if _ORPHANED.is_set():
            os._exit(1)


class LocalBackend(_ContextManager):
    """A spawn-context process pool of ``workers`` processes that never outlive this process.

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
            self._pool = cf.ProcessPoolExecutor(
                max_workers=self.workers,
                mp_context=ctx,
                initializer=_worker_init,
                initargs=(os.getpid(),),
            )
        return self._pool

    def run(self, fn: Callable[[T], R], tasks: Sequence[T]) -> Iterator[tuple[int, R]]:
        """Yield ``(index, fn(task))`` as the workers finish."""
        todo, restarts = list(range(len(tasks))), 0
        while todo:
            pool = self._executor()
            futures = {pool.submit(_call, fn, tasks[i]): i for i in todo}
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

    def terminate(self) -> None:
        """Stop the pool now: SIGTERM to every worker (a running graph stops cleanly), SIGKILL to
        those still alive ``STOP_GRACE`` s later; idempotent."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        procs = list(getattr(pool, "_processes", {}).values())  # no public API before 3.14
        for proc in procs:
            with contextlib.suppress(OSError, ValueError):
                proc.terminate()
        deadline = time.monotonic() + STOP_GRACE
        for proc in procs:
            proc.join(max(0.0, deadline - time.monotonic()))
        for proc in procs:
            if proc.is_alive():
                proc.kill()
                proc.join(1.0)
        pool.shutdown(wait=True, cancel_futures=True)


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
        connect_timeout: float = 10.0,
    ) -> None:
        try:
            import dask
            from distributed import Client, LocalCluster
        except ImportError as err:
            raise BackendError(
                'the dask backend needs Dask distributed: pip install "dask[distributed]"'
            ) from err
        self._cluster = None
        no_routes = {"distributed.scheduler.http.routes": [], "distributed.worker.http.routes": []}
        try:
            if address is None:
                security = temporary_security()
                with dask.config.set(no_routes):
                    self._cluster = LocalCluster(
                        n_workers=workers,
                        threads_per_worker=1,
                        processes=True,
                        host=host,
                        protocol="tls://",
                        security=security,
                        dashboard_address=None,
                        worker_dashboard_address=None,
                        scheduler_kwargs={"dashboard": False, "dashboard_address": f"{host}:0"},
                        silence_logs=logging.ERROR,
                    )
                self._client = Client(self._cluster, security=security)
            else:
                self._client = Client(address, timeout=connect_timeout)
        except (OSError, TimeoutError, ValueError, TypeError) as err:
            self.close()
            where = address or f"{host} (local cluster)"
            raise BackendError(f"cannot reach the Dask scheduler at {where}: {err}") from err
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

    def terminate(self) -> None:
        """Close the client and the local cluster now (its nannies stop the workers)."""
        self.close()

    def close(self) -> None:
        """Close the client and the local cluster (idempotent)."""
        client, cluster = getattr(self, "_client", None), self._cluster
        self._client, self._cluster = None, None
        if client is not None:
            client.close()
        if cluster is not None:
            cluster.close()


def temporary_security() -> Any:
    """A ``distributed.security.Security`` for one private cluster: a new self-signed key and
    certificate (in memory) for every role, TLS required (see the module docstring).

    Raises:
        BackendError: neither ``cryptography`` nor the ``openssl`` tool is available.
    """
    from distributed.security import Security

    with contextlib.suppress(ImportError):
        return Security.temporary()
    openssl = shutil.which("openssl")
    if openssl is None:
        raise BackendError(
            "the local Dask cluster needs a TLS certificate: pip install cryptography, or install "
            "the openssl tool"
        )
    with tempfile.TemporaryDirectory(prefix="dask-tls-") as tmp:
        key, cert = Path(tmp) / "key.pem", Path(tmp) / "cert.pem"
        argv = [openssl, "req", "-x509", "-newkey", "rsa:2048", "-nodes", "-keyout", str(key),
                "-out", str(cert), "-days", "30", "-subj", "/CN=dask-internal",
                "-addext", "subjectAltName=DNS:dask-internal"]  # fmt: skip
        done = subprocess.run(argv, capture_output=True, text=True, timeout=60, check=False)
        if done.returncode != 0:
            raise BackendError(f"openssl could not make a certificate: {done.stderr.strip()}")
        key_pem, cert_pem = key.read_text(), cert.read_text()
    roles = {f"tls_{r}_{k}": v for r in ("client", "scheduler", "worker")
             for k, v in (("key", key_pem), ("cert", cert_pem))}  # fmt: skip
    return Security(require_encryption=True, tls_ca_file=cert_pem, **roles)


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
