"""Where a sweep's tasks run: in this process, on a local process pool, or on a Dask cluster.

Every executor runs the same function (:func:`pmp_pin.sweeps.worker.run_batch`) on the same tasks,
so the rows are the same floats whichever runs them; only the order in which batches complete
differs, and the table is sorted by task. An executor takes batches and reports which are done:

* :class:`SerialExecutor`: one batch after the other in this process (``executor="serial"``);
* :class:`PoolExecutor`: a local process pool (``executor="local"``, the default), N = all cores;
  each worker loads the robot and warms the kernels once, when it starts;
* :class:`DaskExecutor`: a Dask distributed cluster, at an address (``tcp://host:8786``) or a
  ``LocalCluster`` started for the sweep (``"dask"``, the CLI's ``--scheduler local``). A worker
  that dies is retried elsewhere by Dask's scheduler.
"""

from __future__ import annotations

import concurrent.futures as cf
import contextlib
import multiprocessing
import os
import threading
from typing import Any

from . import worker
from .spec import Task
from .worker import Job


def can_fork() -> bool:
    """Whether new worker processes can be forked from this one (Linux, no other thread running).

    A forked worker starts with everything this process imported and compiled (the kernels, the
    robot's model files read): no second start-up. With other threads running (a notebook's, a
    Dask client's) a fork could copy a lock one of them holds, so workers are spawned instead.
    """
    return "fork" in multiprocessing.get_all_start_methods() and threading.active_count() == 1


CONNECT_SECONDS = 10.0
"""[s] how long to try to reach a Dask scheduler before giving up."""


class WorkerLost(Exception):
    """A batch's worker process died before returning its rows."""


def available_cores() -> int:
    """Cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # pragma: no cover - not Linux
        return os.cpu_count() or 1


class Executor:
    """Runs batches of tasks (the base class: subclasses say where).

    Attributes:
        name: How the executor is named in messages and ``summary.md``.
        workers: Tasks it runs at the same time.
    """

    name = "executor"
    workers = 1

    def start(self, job: Job, first: Task) -> None:
        """Start the workers (``first`` is the task each one warms up with)."""

    def submit(self, job: Job, tasks: list[Task]) -> Any:
        """Queue a batch; returns a handle."""
        raise NotImplementedError

    def wait(self, handles: list[Any], timeout: float) -> list[Any]:
        """The handles that are done, waiting up to ``timeout`` [s] for one."""
        raise NotImplementedError

    def result(self, handle: Any) -> list[dict]:
        """The rows of a finished batch.

        Raises:
            WorkerLost: when its worker died.
        """
        raise NotImplementedError

    def restart(self) -> None:
        """Start again after a worker died (the handles in flight are lost)."""

    def close(self, abort: bool = False) -> None:
        """Stop the workers (``abort``: now, dropping batches in flight)."""


class SerialExecutor(Executor):
    """Every batch in this process, when it is submitted (the reference of the others)."""

    name = "serial (this process)"

    def submit(self, job: Job, tasks: list[Task]) -> cf.Future:
        """Queue a batch; returns a handle."""
        future: cf.Future = cf.Future()
        future.set_result(worker.run_batch(job, tasks))
        return future

    def wait(self, handles: list[Any], timeout: float) -> list[Any]:
        """The handles that are done, waiting up to ``timeout`` [s] for one."""
        return list(handles)

    def result(self, handle: cf.Future) -> list[dict]:
        """The rows of a finished batch (raises :class:`WorkerLost` when its worker died)."""
        return handle.result()


def _pool_init(job: Job, first: Task) -> None:
    worker.init_worker()
    worker.warm(job, first)


class PoolExecutor(Executor):
    """A local pool of ``workers`` processes (default: all cores).

    The workers are forked when this process runs a single thread (they start at once, with
    everything it imported); otherwise (a notebook's or a Dask client's threads are running) they
    are spawned, which needs the calling script's code under ``if __name__ == "__main__":``.
    """

    def __init__(self, workers: int | None = None):
        self.workers = workers or available_cores()
        self.name = f"local process pool, {self.workers} workers"
        self._pool: cf.ProcessPoolExecutor | None = None
        self._init: tuple[Job, Task] | None = None

    def start(self, job: Job, first: Task) -> None:
        """Start the workers (``first`` is the task each one warms up with)."""
        self._init = (job, first)
        fork = can_fork()
        self._pool = cf.ProcessPoolExecutor(
            self.workers,
            mp_context=multiprocessing.get_context("fork" if fork else "spawn"),
            initializer=_pool_init,
            initargs=self._init,
        )

    def submit(self, job: Job, tasks: list[Task]) -> cf.Future:
        """Queue a batch; returns a handle."""
        assert self._pool is not None, "start() first"
        return self._pool.submit(worker.run_batch, job, tasks)

    def wait(self, handles: list[Any], timeout: float) -> list[Any]:
        """The handles that are done, waiting up to ``timeout`` [s] for one."""
        done, _ = cf.wait(handles, timeout=timeout, return_when=cf.FIRST_COMPLETED)
        return list(done)

    def result(self, handle: cf.Future) -> list[dict]:
        """The rows of a finished batch (raises :class:`WorkerLost` when its worker died)."""
        try:
            return handle.result()
        except cf.process.BrokenProcessPool as exc:
            raise WorkerLost(str(exc) or "a worker process died") from exc

    def restart(self) -> None:
        """Start again after a worker died (the handles in flight are lost)."""
        self.close(abort=True)
        assert self._init is not None
        self.start(*self._init)

    def close(self, abort: bool = False) -> None:
        """Stop the workers (``abort``: now, dropping batches in flight)."""
        pool, self._pool = self._pool, None
        if pool is None:
            return
        if abort:
            processes = list((getattr(pool, "_processes", None) or {}).values())
            pool.shutdown(wait=False, cancel_futures=True)
            for p in processes:  # do not wait for batches nobody will read
                if p.is_alive():
                    p.terminate()
            for p in processes:
                p.join(timeout=5)
        else:
            pool.shutdown(wait=True)


class DaskExecutor(Executor):
    """A Dask distributed cluster: an existing scheduler's address, or a new ``LocalCluster``.

    Args:
        address: ``tcp://host:port`` of a running scheduler, or None for a ``LocalCluster`` of
            ``workers`` single-threaded worker processes.
        workers: Workers of the ``LocalCluster`` (default: all cores); ignored with an address.
        client: An existing ``distributed.Client`` to use instead (not closed at the end).
    """

    def __init__(self, address: str | None = None, workers: int | None = None, client=None):
        self.address = address
        self._n = workers or available_cores()
        self._client = client
        self._own_client = client is None
        self._cluster: Any = None  # a LocalCluster this executor started
        self.workers = self._n
        self.name = "Dask"

    def start(self, job: Job, first: Task) -> None:
        """Start the workers (``first`` is the task each one warms up with)."""
        import logging

        from distributed import Client, LocalCluster

        if self._client is None:
            if self.address is None:
                import dask

                # Fork the nannies' workers from this process when it runs no thread of its own
                # (checked before the cluster starts its event loop): they then start with the
                # engine imported and compiled, as the local pool's do (~0.3 s instead of ~2 s).
                method = "fork" if can_fork() else "spawn"
                with dask.config.set({"distributed.worker.multiprocessing-method": method}):
                    self._cluster = LocalCluster(
                        n_workers=self._n,
                        threads_per_worker=1,
                        processes=True,
                        dashboard_address=None,
                        silence_logs=logging.ERROR,
                    )
                self._client = Client(self._cluster)
            else:
                try:
                    self._client = Client(self.address, timeout=CONNECT_SECONDS)
                except (OSError, TimeoutError) as exc:
                    from ..errors import ConfigError

                    raise ConfigError(
                        f"cannot reach a Dask scheduler at {self.address} within "
                        f"{CONNECT_SECONDS:g} s ({type(exc).__name__}: {exc})",
                        key="--scheduler",
                    ) from None
        client = self._client
        info = client.scheduler_info()
        threads = sum(w.get("nthreads", 1) for w in info.get("workers", {}).values())
        self.workers = max(1, threads)
        where = "LocalCluster" if self._cluster is not None else client.scheduler.address
        self.name = f"Dask ({where}), {self.workers} worker threads"
        client.run(_dask_init, job, first)

    def submit(self, job: Job, tasks: list[Task]) -> Any:
        """Queue a batch; returns a handle."""
        assert self._client is not None, "start() first"
        return self._client.submit(worker.run_batch, job, tasks, pure=False)

    def wait(self, handles: list[Any], timeout: float) -> list[Any]:
        """The handles that are done, waiting up to ``timeout`` [s] for one."""
        from distributed import wait

        try:
            done, _ = wait(handles, timeout=timeout, return_when="FIRST_COMPLETED")
        except TimeoutError:
            return []
        return list(done)

    def result(self, handle: Any) -> list[dict]:
        """The rows of a finished batch (raises :class:`WorkerLost` when its worker died)."""
        from distributed import KilledWorker

        try:
            return handle.result()
        except KilledWorker as exc:
            raise WorkerLost(f"Dask: {exc}") from exc

    def close(self, abort: bool = False) -> None:
        """Stop the workers (``abort``: now, dropping batches in flight)."""
        client, self._client = self._client, None
        if client is not None and self._own_client:
            client.close()
        cluster, self._cluster = self._cluster, None
        if cluster is not None:
            cluster.close()


def _dask_init(job: Job, first: Task) -> None:
    """Warm a Dask worker (the first task's robot and kernels)."""
    with contextlib.suppress(ValueError):  # not the main thread: signals stay as Dask set them
        worker.init_worker()
    worker.warm(job, first)


def make_executor(executor: Any = "local", workers: int | None = None) -> Executor:
    """An executor from a name, an address, a Dask client or an :class:`Executor`.

    Args:
        executor: ``"local"`` (a process pool), ``"serial"`` (this process), ``"dask"`` (a new
            Dask ``LocalCluster``), a scheduler address (``"tcp://host:8786"``), a
            ``distributed.Client``, or an :class:`Executor`.
        workers: Processes of the local pool or the ``LocalCluster`` (default: all cores).

    Raises:
        ValueError: for anything else.
    """
    if isinstance(executor, Executor):
        return executor
    if executor is None or executor == "local":
        return PoolExecutor(workers)
    if executor == "serial":
        return SerialExecutor()
    if executor == "dask":
        return DaskExecutor(None, workers)
    if isinstance(executor, str) and "://" in executor:
        return DaskExecutor(executor)
    if type(executor).__name__ == "Client" and hasattr(executor, "submit"):
        return DaskExecutor(client=executor)
    raise ValueError(
        f"unknown executor {executor!r}: use 'local', 'serial', 'dask', a scheduler address "
        "(tcp://host:8786) or a distributed.Client"
    )
