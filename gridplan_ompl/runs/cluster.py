"""Running independent tasks on Dask: new worker processes on this machine (a LocalCluster)
or an existing cluster, through its scheduler.

Dask is an optional extra, imported only once a cluster is asked for: the default
in-process runs never load it. A task is a module-level function and arguments that
pickle (file paths, names, numbers: never OMPL objects); each worker imports this package
and builds its own OMPL objects. A worker that dies costs the task it was running: its
nanny starts a new worker, and Dask runs the task again, up to its scheduler's
``allowed-failures`` times (ALLOWED_FAILURES on a LocalCluster). A task that raises, or
that has lost that many workers and one more, is reported once the others have ended, as
a one-line GridplanTaskError naming it; a lost scheduler ends the run at once, with one
too. Leaving ``dask_client`` in any way (an error, Ctrl-C) cancels the tasks still to run
and shuts a LocalCluster down with its processes.
"""

from __future__ import annotations

import contextlib
import itertools
import logging
import os
import signal
import sys
import threading
import uuid
from collections.abc import Callable, Iterator, Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

from ompl import util as ou

from ..constants import ALLOWED_FAILURES
from ..errors import GridplanInputError, GridplanTaskError

if TYPE_CHECKING:
    from distributed import Client, Future

# Seconds to wait for an existing scheduler to answer: a wrong address fails fast.
CONNECT_TIMEOUT = 5.0
# Dask's settings while a LocalCluster runs. Its nannies restart a worker that dies; but
# Dask would also close a nanny for good once its worker has been missing for 15 s after a
# loss, which a task that crashes its workers again and again makes likely (a worker may
# take seconds to start again on a busy machine): the cluster then shrinks, and with no
# worker left the run waits for ever. So that never happens within a run; and should every
# worker be gone all the same, a task that waits a minute for one fails.
LOCAL_CLUSTER_CONFIG = {
    "distributed.deploy.lost-worker-timeout": "365d",
    "distributed.scheduler.no-workers-timeout": "60s",
}


@dataclass(frozen=True)
class Cluster:
    """Where tasks run: ``workers`` new worker processes on this machine, one thread each,
    or the existing cluster whose scheduler is at ``scheduler`` (``tcp://host:8786``)."""

    workers: int | None = None
    scheduler: str | None = None

    def __post_init__(self) -> None:
        if (self.workers is None) == (self.scheduler is None):
            raise GridplanInputError(
                "give either a number of local workers or a scheduler's address"
            )
        if self.workers is not None and not (
            isinstance(self.workers, int) and not isinstance(self.workers, bool)
            and self.workers >= 1
        ):  # fmt: skip
            raise GridplanInputError(
                f"the number of workers must be a whole number >= 1, got {self.workers!r}"
            )


@dataclass(frozen=True)
class Task:
    """``function(*args)`` on a worker; ``label`` names the task in errors."""

    label: str
    function: Callable[..., Any]
    args: tuple = ()


@contextlib.contextmanager
def dask_client(cluster: Cluster) -> Iterator[Client]:
    """A Dask client of ``cluster``: a new LocalCluster, shut down at the end of the block,
    or the scheduler at its address (GridplanInputError when it cannot be reached)."""
    try:
        import dask
        import distributed
    except ImportError:
        raise GridplanInputError(
            "running on Dask needs the dask extra: pip install 'gridplan-ompl[dask]'"
        ) from None
    # Failures are reported as one line; Dask would log them with their tracebacks (its
    # client through a logger of its own).
    handlers = [
        handler
        for name in ("distributed", "distributed.client")
        for handler in logging.getLogger(name).handlers
    ]
    levels = [handler.level for handler in handlers]
    lost = False
    try:
        for handler in handlers:
            handler.setLevel(logging.CRITICAL)
        with contextlib.ExitStack() as stack:
            if cluster.scheduler is not None:
                client = _connect(distributed, cluster.scheduler)
            else:
                stack.enter_context(dask.config.set(LOCAL_CLUSTER_CONFIG))
                local = stack.enter_context(_local_cluster(cluster))
                client = distributed.Client(local, set_as_default=False)
            stack.callback(client.close)
            try:
                yield client
            finally:
                # A client that lost its scheduler goes on trying to reconnect, and logs
                # that it stopped once it is closed: Dask's logs stay quiet then.
                lost = client.status != "running"
    finally:
        if not lost:
            for handler, level in zip(handlers, levels, strict=True):
                handler.setLevel(level)


def _local_cluster(cluster: Cluster) -> Any:
    """A LocalCluster of ``cluster.workers`` processes on this machine."""
    import distributed

    return distributed.LocalCluster(
        n_workers=cluster.workers,
        # One task per process: OMPL and numba want a process of their own, and a
        # planner's times must not share one with another task.
        threads_per_worker=1,
        processes=True,
        host="127.0.0.1",  # this machine's own cluster listens on loopback only
        dashboard_address=None,
        silence_logs=logging.CRITICAL,  # its scheduler's and nannies' logs, as above
        scheduler_kwargs={
            "allowed_failures": ALLOWED_FAILURES,
            # The scheduler's HTTP routes (health, metrics) on any free port, not on the
            # dashboard's 8787 that another cluster may hold.
            "dashboard_address": "127.0.0.1:0",
        },
        preload=[__name__],  # dask_setup and dask_teardown below
    )


def _connect(distributed: Any, address: str) -> Client:
    try:
        return distributed.Client(address, timeout=CONNECT_TIMEOUT, set_as_default=False)
    except ValueError as err:
        raise GridplanInputError(
            f"bad scheduler address {address!r} ({err}); give tcp://HOST:PORT"
        ) from None
    except (OSError, TimeoutError) as err:
        raise GridplanInputError(
            f"no Dask scheduler answered at {address} within {CONNECT_TIMEOUT:g} s ({err})"
        ) from None


def worker_slots(client: Client) -> int:
    """How many tasks the cluster runs at once now (its workers' threads), at least 1."""
    return max(1, sum(client.nthreads().values()))


def run_tasks(
    client: Client,
    tasks: Sequence[Task],
    on_result: Callable[[int, Any], None] | None = None,
) -> list[Any]:
    """Every task's result, in the order of ``tasks``; ``on_result(index, result)`` is
    called as each arrives.

    Tasks are handed to the cluster only as it has threads free for them, so that a
    worker holds just the task it runs: when it dies, that task alone counts the loss
    (Dask's allowed-failures counts every task the dead worker held). A failed task (it
    raised, or lost too many workers) does not stop the others: once they have ended,
    GridplanTaskError names the first failed task (in the order of ``tasks``) and why, and
    the others that failed. A lost scheduler raises GridplanTaskError at once. Leaving
    early cancels the tasks still to run (one already running on an existing cluster's
    worker runs to its end there).
    """
    from distributed import as_completed

    run = uuid.uuid4().hex[:8]
    log_level = ou.getLogLevel()  # the workers log what this process would
    waiting = iter(enumerate(tasks))
    submitted: dict[Future, int] = {}  # a future not yet done with: its task's index
    running = as_completed(loop=client.loop)

    def submit(count: int) -> None:
        for i, task in itertools.islice(waiting, count):
            future = client.submit(
                _call, task.function, task.args, log_level, key=f"{task.label} ({run}:{i})",
                pure=False,
            )  # fmt: skip
            submitted[future] = i
            running.add(future)

    def submit_to_free_threads() -> None:
        try:
            submit(worker_slots(client) - running.count())
        except OSError:  # CommClosedError: the scheduler is gone since the last result
            raise _lost_scheduler(client) from None

    results: list[Any] = [None] * len(tasks)
    failures: list[tuple[int, str, str]] = []  # index, label, why
    try:
        submit_to_free_threads()
        for future in running:
            index = submitted.pop(future)
            try:
                results[index] = future.result()
            except Exception:  # it failed, or lost its worker, or the cluster cancelled it
                failures.append((index, tasks[index].label, _why(client, future)))
            else:
                if on_result is not None:
                    on_result(index, results[index])
            # Its result lives on a worker until released, and would be computed again
            # if that worker died.
            future.release()
            submit_to_free_threads()
    finally:
        client.cancel(list(submitted))
    if failures:
        failures.sort(key=lambda failure: failure[0])  # in the tasks' order
        (_, label, why), others = failures[0], [repr(label) for _, label, _ in failures[1:]]
        more = f" ({len(others)} more failed: {', '.join(others)})" if others else ""
        raise GridplanTaskError(f"task {label!r} failed: {why}{more}")
    return results


def _why(client: Client, future: Future) -> str:
    """Why ``future`` gave no result; GridplanTaskError if its scheduler was lost."""
    from distributed import KilledWorker
    from distributed.client import FutureCancelledError

    if future.status == "finished":  # done, but its result could not be fetched
        raise _lost_scheduler(client)
    if future.status == "cancelled":
        try:
            future.result()
        except FutureCancelledError as cancelled:
            if cancelled.reason == "scheduler-connection-lost":
                raise _lost_scheduler(client) from None
            return f"the cluster cancelled it ({cancelled.reason})"
        return "the cluster cancelled it"
    error = future.exception()
    if isinstance(error, KilledWorker):
        return (
            f"the worker running it died on each of its {error.allowed_failures + 1} attempts "
            f"(Dask's allowed-failures is {error.allowed_failures}; the last was "
            f"{error.last_worker.address})"
        )
    return str(error)


def _lost_scheduler(client: Client) -> GridplanTaskError:
    return GridplanTaskError(
        f"lost the connection to the Dask scheduler at {client.scheduler.address} while the "
        "tasks ran"
    )


def _call(function: Callable[..., Any], args: tuple, log_level: ou.LogLevel) -> Any:
    """A task, on its worker: its error as one line that names the worker."""
    from distributed import get_worker

    worker = get_worker()
    _stop_profiler(worker)
    ou.setLogLevel(log_level)
    try:
        return function(*args)
    except Exception as error:
        what = str(error) if isinstance(error, GridplanInputError) else repr(error)
        first_line = what.strip().splitlines()[0] if what.strip() else type(error).__name__
        raise GridplanTaskError(f"{first_line} (on worker {worker.address})") from None


def _stop_profiler(worker: Any) -> None:
    """Stop the worker's statistical profiler, and wait until it has stopped.

    Every 10 ms it reads the running task's Python stack from the worker's event loop
    thread (``sys._current_frames()``), and a frame read so during one of our planners'
    solves, called back from OMPL's C++, crashes the process now and then: a segfault in
    the next OMPL call (Python 3.11, OMPL 2.0.1; reproducible without Dask, by a thread
    that calls ``sys._current_frames()`` in a loop).
    """
    stopped = threading.Event()

    def stop() -> None:
        for name in ("profile", "profile-cycle"):
            if (callback := worker.periodic_callbacks.get(name)) is not None:
                callback.stop()
        stopped.set()

    worker.loop.add_callback(stop)
    stopped.wait()


def dask_setup(worker: object) -> None:
    """Dask's preload hook, run in each LocalCluster worker process as it starts: Ctrl-C in
    a terminal reaches the whole process group, and only the client is to answer it (by
    shutting the cluster down)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def dask_teardown(worker: object) -> None:
    """Dask's preload hook as a LocalCluster worker closes: its exit would print nanobind's
    page of OMPL objects still alive on the user's terminal (og.BITstar keeps its
    SpaceInformation, an upstream cycle), which the in-process run avoids by skipping its
    own shutdown (see cli/__init__.py). Everything is reported by then."""
    os.dup2(os.open(os.devnull, os.O_WRONLY), sys.stderr.fileno())
