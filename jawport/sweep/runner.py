"""Execution of sample tasks: in-process (serial) or on dask.distributed.

Both executors call back ``on_result`` / ``on_failure`` in the client process as each
sample finishes, where the store writes it at once. With dask:

* no scheduler address: a ``LocalCluster`` of ``workers`` processes (default: one per core,
  as dask counts cores) with one thread each, started and closed with the run;
* ``tcp://HOST:PORT``: a ``Client`` of that scheduler, whose workers (``dask worker ...``)
  must be able to import jawport; the executor checks that they answer, import the engines
  and run the same package versions before it submits anything.

The sweep's base (:mod:`jawport.sweep.base`) reaches the workers in a worker plugin
(:mod:`jawport.sweep.worker_plugin`), registered before the first task and removed after the
last; it owns each worker's engine sessions (one FMU instance, one DART skeleton...).

Each task's key is ``jawport-sweep-<hash>`` (a hash appears once per run, so there is one
task per distinct input). A worker that dies mid-task is the scheduler's business: its
processing tasks go back to the queue and run elsewhere; a task whose workers died more than
``distributed.scheduler.allowed-failures`` times (default 3) errs with ``KilledWorker`` and
is recorded as failed. That setting belongs to the scheduler: it is applied here for a
LocalCluster, and must be set where the user starts ``dask scheduler`` otherwise.
``retries`` re-runs tasks that *raised* (a transient engine error), not dead workers.

``worker-saturation`` is set to 1.0 for a LocalCluster (dask's default 1.1 sends a 1-thread
worker 2 tasks): a worker then holds only the task it runs, so a sample that kills its
worker does not count against an innocent one queued behind it. For a remote cluster, set
``DASK_DISTRIBUTED__SCHEDULER__WORKER_SATURATION=1.0`` (and ``..._ALLOWED_FAILURES``) where
the scheduler starts.
"""

from __future__ import annotations

import contextlib
import gc
import hashlib
import logging
import shutil
import signal
import threading
import time
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Protocol

from jawport.ground.errors import ClusterError, raise_ending_behind
from jawport.sweep.base import SweepBase
from jawport.sweep.sample import SampleTask, evaluate_batch, evaluate_sample
from jawport.sweep.sessions import Sessions

OnResult = Callable[[dict[str, Any]], None]
OnFailure = Callable[[str, str], None]

KEY_PREFIX = "jawport-sweep-"


class Executor(Protocol):
    """Runs tasks and calls back, in this process, as each finishes."""

    @property
    def description(self) -> str: ...

    def run(self, tasks: Sequence[SampleTask], on_result: OnResult,
            on_failure: OnFailure) -> None: ...


@dataclass(frozen=True)
class SerialExecutor:
    """Runs every task in this process, in order (for debugging and for reference runs)."""

    sessions: Sessions
    description: str = "serial"

    def run(self, tasks: Sequence[SampleTask], on_result: OnResult,
            on_failure: OnFailure) -> None:
        for task in tasks:
            try:
                result = evaluate_sample(task, self.sessions)
            except Exception as error:  # a model failure is a failed sample, not a crash
                raise_ending_behind(error)
                on_failure(task.digest, f"{type(error).__name__}: {error}")
            else:
                on_result(result)


@dataclass(frozen=True)
class DaskExecutor:
    """Runs tasks through a connected ``distributed.Client``.

    Results are taken in batches as they complete (one gather round-trip per batch). While
    waiting it polls the scheduler's worker count every ``poll`` seconds: with no worker for
    ``worker_timeout`` seconds it gives up with ClusterError (dask itself would wait forever
    for a worker to come back); what finished is stored already.
    """

    client: Any
    description: str
    retries: int = 0
    worker_timeout: float = 120.0
    poll: float = 1.0
    batch: int = 1  # samples per dask task

    def run(self, tasks: Sequence[SampleTask], on_result: OnResult,
            on_failure: OnFailure) -> None:
        from distributed import as_completed

        if not tasks:
            return
        chunks = [tuple(tasks[k:k + self.batch]) for k in range(0, len(tasks), self.batch)]
        futures = self.client.map(evaluate_batch, chunks, key=[_key(chunk) for chunk in chunks], retries=self.retries)
        members = {future.key: chunk for future, chunk in zip(futures, chunks)}
        pending = as_completed(futures, with_results=True, raise_errors=False)
        watch = _WorkerWatch(self.client, self.worker_timeout, self.poll)
        try:
            while not pending.is_empty():
                if pending.has_ready():
                    for future, result in pending.next_batch(block=False):
                        _deliver(members[future.key], result, on_result, on_failure)
                        future.release()  # its result may leave the worker's memory
                    continue
                time.sleep(0.02)
                watch.check(pending.count())
        finally:
            remaining = [future for future in futures if not future.done()]
            if remaining:  # interrupted: free the cluster (a remote one lives on)
                self.client.cancel(remaining)


def _key(chunk: tuple[SampleTask, ...]) -> str:
    """A dask key per task: the sample's hash, or the hash of a batch's hashes."""
    if len(chunk) == 1:
        return KEY_PREFIX + chunk[0].digest
    return KEY_PREFIX + "batch-" + hashlib.sha256("".join(t.digest for t in chunk).encode()).hexdigest()


def _deliver(chunk: tuple[SampleTask, ...], result: Any, on_result: OnResult, on_failure: OnFailure) -> None:
    """Hand one as_completed result (a batch's list of samples, or the task's error) to the callbacks."""
    error = _error_of(result)
    if error is not None or not isinstance(result, list) or len(result) != len(chunk):
        reason = (f"{type(error).__name__}: {error}" if error is not None
                  else f"unexpected result {type(result).__name__}")
        for task in chunk:
            on_failure(task.digest, reason)
        return
    for task, item in zip(chunk, result):
        if not isinstance(item, dict) or item.get("hash") != task.digest:  # cannot happen: a batch keeps its order
            on_failure(task.digest, "unexpected result")
        elif "error" in item:
            on_failure(task.digest, item["error"])
        else:
            on_result(item)


class _WorkerWatch:
    """Polls the scheduler's worker count; gives up after ``timeout`` seconds without a worker."""

    def __init__(self, client: Any, timeout: float, poll: float):
        self.client, self.timeout, self.poll = client, timeout, poll
        self.last_poll = self.seen = time.monotonic()

    def check(self, waiting: int) -> None:
        now = time.monotonic()
        if now - self.last_poll < self.poll:
            return
        self.last_poll = now
        if self.client.nthreads():
            self.seen = now
        elif now - self.seen > self.timeout:
            raise ClusterError(f"no dask worker left for {self.timeout:g} s; {waiting} tasks not computed "
                               f"(run again to resume)")


def _error_of(result: Any) -> BaseException | None:
    """The exception in an as_completed(with_results=True, raise_errors=False) result.

    For an erred future that "result" is the ``(type, exception, traceback)`` tuple of
    ``distributed.utils.clean_exception``; for a cancelled one, the CancelledError. Decide
    from the result, never from ``future.status`` read later: by then a worker may have died
    and its finished key be "lost" (recomputing), and ``future.exception()`` would *block*
    until the recomputation ends -- forever if no worker is left.
    """
    if isinstance(result, BaseException):
        return result
    if isinstance(result, tuple) and len(result) == 3 and isinstance(result[1], BaseException):
        return result[1]
    return None


def _probe(open_session: str) -> dict[str, str]:
    """Runs on each worker: can it import the engine, and with which versions."""
    import distributed
    import numpy

    from jawport.sweep.engines import load_function
    from jawport.version import __version__

    load_function(open_session)
    return {"jawport": __version__, "numpy": numpy.__version__, "distributed": distributed.__version__}


def check_workers(client: Any, timeout: float, open_session: str) -> int:
    """Wait for a worker, check that all import the engine with our versions; return count."""
    try:
        client.wait_for_workers(1, timeout=timeout)
    except TimeoutError:
        raise ClusterError(f"no dask worker joined the scheduler within {timeout:g} s "
                           f"(start some with: dask worker {client.scheduler.address})") from None
    local = _probe(open_session)
    try:
        remote = client.run(_probe, open_session)
    except Exception as error:
        raise ClusterError(f"the dask workers cannot run the sweep: {type(error).__name__}: "
                           f"{error} (is jawport installed on every worker?)") from None
    for worker, versions in remote.items():
        if versions != local:
            raise ClusterError(f"worker {worker} runs {versions}, this client {local}: install "
                               f"the same versions on every worker")
    return len(remote)


@dataclass(frozen=True)
class ClusterOptions:
    """Where the samples run, and the dask settings a LocalCluster's scheduler gets."""

    scheduler: str | None = None  # None: start a LocalCluster
    workers: int | None = None    # LocalCluster size; None: one per core; 0: serial
    retries: int = 0
    allowed_failures: int = 3     # for a LocalCluster's scheduler
    worker_saturation: float = 1.0  # idem: tasks in flight per worker thread (dask: 1.1)
    connect_timeout: float = 10.0
    worker_timeout: float = 120.0  # for the first worker to join, or while none is left
    batch: int = 1                 # samples per dask task


@contextlib.contextmanager
def _scratch_folder(scratch: Path | None) -> Iterator[tuple[dict, dict]]:
    """(dask settings, worker keywords) that put a LocalCluster's temporary files in ``scratch``:
    dask's own temporary directory, and the workers' ``TMPDIR`` through the nanny's ``env`` keyword
    (dask's ``pre-spawn-environ`` setting yields to a ``TMPDIR`` the command already has, and sets it
    in the command's own environment); ``scratch`` is removed at the end."""
    if scratch is None:
        yield {}, {}
        return
    scratch.mkdir(parents=True, exist_ok=True)
    try:
        yield {"temporary-directory": str(scratch)}, {"env": {"TMPDIR": str(scratch)}}
    finally:
        shutil.rmtree(scratch, ignore_errors=True)


@contextlib.contextmanager
def _local_cluster(options: ClusterOptions, scratch: Path | None = None) -> Iterator[tuple[Any, str]]:
    import dask
    from dask.system import CPU_COUNT
    from distributed import Client, LocalCluster

    from jawport.sweep.worker_plugin import LeaveCtrlCToTheCommand

    workers = options.workers or CPU_COUNT
    with _scratch_folder(scratch) as (scratch_settings, scratch_keywords):
        with dask.config.set({"distributed.scheduler.allowed-failures": options.allowed_failures,
                              "distributed.scheduler.worker-saturation": options.worker_saturation,
                              **scratch_settings}), _ctrl_c_ignored_while_workers_start():
            cluster = LocalCluster(n_workers=workers, threads_per_worker=1, processes=True,
                                   dashboard_address=None, host="127.0.0.1", **scratch_keywords)
            client = Client(cluster)
            client.wait_for_workers(workers, timeout=options.worker_timeout)
            client.register_plugin(LeaveCtrlCToTheCommand())
        with _dask_logs_held() as hold_dask_logs, cluster, client, _logs_held_on_ctrl_c(hold_dask_logs):
            try:
                yield client, f"LocalCluster({workers} workers x 1 thread)"
            except BaseException:  # Ctrl-C, or the error the command reports in its own line
                hold_dask_logs()
                raise


@contextlib.contextmanager
def _ctrl_c_ignored_while_workers_start() -> Iterator[None]:
    """SIGINT ignored while the LocalCluster starts its worker processes and until every one has joined,
    so that they inherit it ignored (an ignored signal survives their exec) and a Ctrl-C reaches no
    half-started worker; a Ctrl-C in this second of start-up is not seen (press it again). Workers
    that start later ignore it through :class:`~jawport.sweep.worker_plugin.LeaveCtrlCToTheCommand`.
    Off the main thread nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    previous = signal.signal(signal.SIGINT, signal.SIG_IGN)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _logs_held_on_ctrl_c(hold: Callable[[], None]) -> Iterator[None]:
    """Ctrl-C holds dask's logs the moment it comes (before anything unwinds and closes the cluster),
    then interrupts as Python does. Off the main thread nothing changes."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return

    def interrupt(_signum, _frame):
        hold()
        raise KeyboardInterrupt

    previous = signal.signal(signal.SIGINT, interrupt)
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, previous)


@contextlib.contextmanager
def _dask_logs_held() -> Iterator[Callable[[], None]]:
    """A function that holds every ``distributed`` logger, and asyncio's, to critical messages, and
    their levels restored at the block's end: on Ctrl-C, while the cluster closes (its scheduler warns
    of each worker removed with results and of broadcasts to closed workers; asyncio reports each of
    those broadcasts' futures that nobody awaited when it is collected), so that the command's one
    line says what happened. Held futures are collected before the levels come back."""
    previous: dict[str, int] = {}

    def hold() -> None:
        names = ["asyncio", "distributed",
                 *(n for n in logging.Logger.manager.loggerDict if n.startswith("distributed."))]
        for name in names:
            logger = logging.getLogger(name)
            previous.setdefault(name, logger.level)
            logger.setLevel(logging.CRITICAL)

    try:
        yield hold
    finally:
        if previous:
            gc.collect()
        for name, level in previous.items():
            logging.getLogger(name).setLevel(level)


@contextlib.contextmanager
def _remote_client(options: ClusterOptions) -> Iterator[tuple[Any, str]]:
    from distributed import Client

    assert options.scheduler is not None
    timeout = min(options.connect_timeout, options.worker_timeout)
    try:
        _answer_within(options.scheduler, timeout)
        client = Client(options.scheduler, timeout=timeout)
    except (OSError, TimeoutError, ValueError) as error:
        reason = str(error).strip() or f"no answer within {timeout:g} s"
        raise ClusterError(f"cannot reach the dask scheduler at {options.scheduler}: {reason}") from None
    with client:
        yield client, options.scheduler


def _answer_within(address: str, timeout: float) -> None:
    """Open a dask connection to ``address`` and close it: a TimeoutError when no handshake comes
    within ``timeout`` s (dask's Client and ``comm.connect`` wait forever on a server that accepts
    the TCP connection but never answers), an OSError at once where nothing listens."""
    import asyncio

    from distributed.comm import connect

    _refused_at_once(address, timeout)

    async def handshake():
        comm = await asyncio.wait_for(connect(address, timeout=timeout), timeout)
        await comm.close()

    asyncio.run(handshake())


def _refused_at_once(address: str, timeout: float) -> None:
    """An OSError when a TCP or TLS ``address`` refuses the connection (dask's ``connect`` would try
    again for the whole ``timeout``); other transports are left to dask."""
    import socket

    from distributed.comm.addressing import parse_address, parse_host_port

    scheme, location = parse_address(address)
    if scheme in ("tcp", "tls"):
        socket.create_connection(parse_host_port(location), timeout=timeout).close()


def check_scheduler(options: ClusterOptions) -> None:
    """Refuse a ``--scheduler`` that cannot be reached, before the sweep writes anything."""
    if options.scheduler is not None:
        with _remote_client(options):
            pass


@contextlib.contextmanager
def _plugin_registered(client: Any, base: SweepBase) -> Iterator[None]:
    """The sweep's worker plugin on every worker (joining ones too) while the sweep runs."""
    from jawport.sweep.worker_plugin import SweepPlugin

    plugin = SweepPlugin(base)
    client.register_plugin(plugin)
    try:
        yield
    finally:
        with contextlib.suppress(Exception):  # a closed or unreachable cluster keeps nothing of ours
            client.unregister_worker_plugin(plugin.name)


@contextlib.contextmanager
def open_executor(options: ClusterOptions, base: SweepBase, open_session: str,
                  scratch: Path | None = None) -> Iterator[tuple[Executor, float]]:
    """Yield (executor, seconds spent starting or connecting); close everything afterwards. A
    LocalCluster's workers and dask keep their temporary files in ``scratch``, removed at the end
    whatever ended the sweep."""
    start = time.perf_counter()
    if options.scheduler is None and options.workers == 0:
        sessions = Sessions(base)
        try:
            yield SerialExecutor(sessions), 0.0
        finally:
            sessions.close()
        return
    opened = _local_cluster(options, scratch) if options.scheduler is None else _remote_client(options)
    with opened as (client, description):
        count = check_workers(client, options.worker_timeout, open_session)
        with _plugin_registered(client, base):
            yield (DaskExecutor(client, f"{description} ({count} workers at start)", options.retries,
                                options.worker_timeout, batch=options.batch), time.perf_counter() - start)
