"""Where the runs of a study run: this process, or Dask workers.

    with Workers(jobs=2) as pool:                # a LocalCluster of 2 workers on 127.0.0.1
        a = pool.submit(fn, x)
        for key, result in pool.completed():     # as they finish; submit more from inside the loop
            ...

``Workers(jobs=1)`` runs every task here, in the order submitted (no Dask, nothing to start: a short
study starts at once). ``jobs`` > 1 starts a ``distributed.LocalCluster`` of that many single-threaded
worker processes on 127.0.0.1 (its dashboard on a free port of 127.0.0.1 too); ``scheduler="tcp://host:8786"``
uses an existing Dask scheduler and its workers instead, which must have the same mrseat installed. The
same engine runs ``mrseat tune``'s trials (:mod:`mrseat.tune`).

Ctrl-C: the local workers ignore SIGINT (they fork from multiprocessing's fork server, started with SIGINT
ignored); a Ctrl-C while they start is held and raised when the cluster is up (then closed); the process that
owns the pool takes it, the pool cancels what is in flight and closes the cluster, and
the caller keeps what had finished. BLAS, OpenMP and numba threads are pinned to one per worker (two
workers on a 2-core machine are already two cores busy).
"""
from __future__ import annotations

import itertools
import os
import signal
import time
from collections import deque

from . import interrupts
from .errors import InputError


#: how often the owner of a Dask pool looks for finished tasks [s] (and so takes a Ctrl-C, at the latest)
POLL_S = 0.05


class SchedulerError(InputError):
    """The Dask scheduler asked for cannot be reached (one line)."""


def pin_threads() -> None:
    """One BLAS/OpenMP/numba thread per process, through the environment the workers inherit."""
    for var in ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "NUMBA_NUM_THREADS"):
        os.environ[var] = "1"


def check_address(scheduler, error=SchedulerError) -> None:
    """Raise ``error`` (one line) unless ``scheduler`` is a Dask address: a known scheme, a host and a port in
    1..65535 (checked before a client is made: a client that fails to start prints its own traceback when it
    is collected)."""
    # Dask only when a scheduler is named: seconds to import
    from distributed.comm import parse_address
    from distributed.comm.addressing import parse_host_port
    from distributed.comm.registry import get_backend

    hint = f"--scheduler must be a Dask scheduler address such as tcp://127.0.0.1:8786, got {scheduler!r}"
    if not isinstance(scheduler, str) or "://" not in scheduler:
        raise error(hint)
    try:
        scheme, loc = parse_address(scheduler)
        get_backend(scheme)
        if scheme != "inproc":
            _, port = parse_host_port(loc)
            if not 1 <= int(port) <= 65535:
                raise ValueError(f"port {port} is outside 1..65535")
    except (ValueError, TypeError) as exc:
        raise error(f"{hint}: {exc}") from None


def _fork_server_ignoring_sigint() -> None:
    """Start multiprocessing's fork server (with Dask's preloads) with SIGINT ignored, if it is not running."""
    # Dask only when a pool of workers is asked for: seconds to import
    from multiprocessing import forkserver

    from distributed.utils import get_mp_context

    get_mp_context()  # the fork server's preloads (distributed, numpy, ...)
    old = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        forkserver.ensure_running()
    finally:
        signal.signal(signal.SIGINT, old)


def dask_client(workers: int, scheduler: str | None, error=SchedulerError):
    """``(client, cluster)``: the scheduler at ``scheduler``, or a new LocalCluster on 127.0.0.1 with ``workers``
    one-thread processes (``cluster`` None when it is not ours to close). ``error`` is raised, with one line,
    when the scheduler cannot be reached."""
    pin_threads()
    # Dask only when a pool of workers is asked for: seconds to import
    import dask
    from distributed import Client, LocalCluster

    dask.config.set({"distributed.worker.daemon": False, "logging.distributed": "error",
                     "distributed.worker.multiprocessing-method": "forkserver"})
    if scheduler:
        check_address(scheduler, error)
        try:
            return Client(scheduler, timeout=10), None
        except (OSError, TimeoutError, ValueError) as exc:
            raise error(f"cannot reach the Dask scheduler at {scheduler}: {exc}") from None
    # the workers must never take a Ctrl-C meant for this process (the terminal sends it to all of them): they
    # fork from multiprocessing's fork server, started here with SIGINT ignored (an ignored signal stays ignored
    # in the processes it starts); this process keeps taking Ctrl-C, held while the cluster starts (recorded by a
    # handler that does not raise inside the start) and raised once the cluster can be closed
    _fork_server_ignoring_sigint()
    old = signal.signal(signal.SIGINT, interrupts.record)
    try:
        cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                               dashboard_address="127.0.0.1:0", silence_logs=50)
    finally:
        signal.signal(signal.SIGINT, old)
    if interrupts.pressed():
        cluster.close()
        raise KeyboardInterrupt
    return Client(cluster), cluster


#: below this much work [s of one core] a pool costs more than it gives: starting a LocalCluster and loading the
#: compiled loop into each worker takes about 5 s on a 2-core machine
AUTO_MIN_WORK = 20.0


def auto_jobs(work_s: float, cores: int | None = None) -> int:
    """``--jobs auto``: 1 (this process) for a study of less than :data:`AUTO_MIN_WORK` seconds of work, else
    one worker per core, at most 2 (a 2-core machine's figures)."""
    cores = cores or os.cpu_count() or 1
    return 1 if work_s < AUTO_MIN_WORK else max(1, min(2, cores))


def _end_workers(client) -> None:
    """Kill the worker processes of our LocalCluster and wait for them (a graceful close waits for their runs)."""
    # psutil comes with distributed
    import psutil

    try:
        pids = set(client.run(os.getpid, wait=True).values()) - {os.getpid()}
    except Exception:  # noqa: BLE001 - a worker that does not answer: the graceful close will end it
        pids = set()
    procs = []
    for pid in pids:
        try:
            procs.append(psutil.Process(pid))
            procs[-1].kill()
        except (psutil.Error, TypeError):
            pass
    psutil.wait_procs(procs, timeout=2)


class Workers:
    """A pool of workers (module docstring): ``submit(fn, *args) -> key`` and ``completed()``.

    Parameters
    ----------
    jobs : int
        local worker processes (1: this process, no Dask)
    scheduler : str or None
        an existing Dask scheduler's address instead of local workers
    """

    def __init__(self, jobs: int = 1, scheduler: str | None = None):
        if not (isinstance(jobs, int) and 1 <= jobs <= 256):
            raise InputError(f"jobs must be a whole number in [1, 256], got {jobs!r}")
        self.jobs = jobs
        self.scheduler = scheduler
        self.client = self.cluster = None
        self._ids = itertools.count()
        self._queue: deque = deque()  # in this process: (key, fn, args) not yet run
        self._futures: dict = {}  # Dask: future -> key
        self._ac = None
        self._limits = None

    @property
    def local(self) -> bool:
        """Whether the tasks run in this process."""
        return self.client is None

    @property
    def size(self) -> int:
        """How many tasks run at once."""
        if self.client is None:
            return 1
        return max(1, len(self.client.scheduler_info().get("workers", {})) or self.jobs)

    def describe(self) -> str:
        """Where the runs run, for a report."""
        if self.scheduler:
            return f"Dask scheduler {self.scheduler}"
        return "this process" if self.jobs == 1 else f"Dask LocalCluster, {self.jobs} workers on 127.0.0.1"

    def __enter__(self) -> "Workers":
        if self.jobs == 1 and not self.scheduler:
            # here too one BLAS thread: its threads would spin beside the compiled loop (measured: 75 % more CPU)
            from threadpoolctl import threadpool_limits

            self._limits = threadpool_limits(1)
        if self.jobs > 1 or self.scheduler:
            self.client, self.cluster = dask_client(self.jobs, self.scheduler)
            # Dask only with a pool: seconds to import
            from distributed import as_completed

            self._ac = as_completed()
        return self

    def __exit__(self, exc_type, *exc):
        if self.client is not None:
            if exc_type is not None and self.cluster is not None:
                # Ctrl-C or an error: our workers are ended at once (a graceful close waits for the runs in
                # flight, seconds), then the cluster is closed
                _end_workers(self.client)
            elif exc_type is not None:  # another's scheduler: only our runs are cancelled
                self.client.cancel(list(self._futures))
            self.client.close()
            if self.cluster is not None:
                self.cluster.close(timeout=5)
        if self._limits is not None:
            self._limits.restore_original_limits()
            self._limits = None
        self._queue.clear()
        self._futures.clear()

    def submit(self, fn, *args) -> int:
        """Queue ``fn(*args)``; returns its key (what :meth:`completed` yields it with)."""
        key = next(self._ids)
        if self.client is None:
            self._queue.append((key, fn, args))
        else:
            f = self.client.submit(fn, *args, pure=False)
            self._futures[f] = key
            self._ac.add(f)
        return key

    def completed(self):
        """``(key, result)`` for every task as it finishes, including those submitted while iterating; ends
        when none is left. An exception in a task is raised here."""
        if self.client is None:
            while self._queue:
                key, fn, args = self._queue.popleft()
                yield key, fn(*args)
            return
        while self._futures:
            batch = self._ac.next_batch(block=False)
            if not batch:
                # never a wait without end: a SIGINT the kernel gives one of Dask's threads does not wake this
                # one, whose handler would then only run when a task finished (minutes, or never); and a
                # KeyboardInterrupt that Dask's code caught is raised again here (mrseat.interrupts)
                interrupts.check()
                time.sleep(POLL_S)
            for fut in batch:
                key = self._futures.pop(fut)
                yield key, fut.result()
