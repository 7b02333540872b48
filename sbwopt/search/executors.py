"""Where groups of designs are evaluated: in this process, in local worker processes,
or on a Dask distributed cluster.

Every executor takes the same tasks and yields ``(group_key, block, line)`` as
groups finish: the group's rows as a :class:`~sbwopt.search.journal.RowBlock`
(columns, compact to send and to keep) and its journal line, encoded where the
group was evaluated (:func:`~sbwopt.search.journal.record_line`), so the search
process only writes it.  The rows do not depend on where they were computed,
so a search gives identical files on any executor.  The problems are sent to each worker once
(process initializer; Dask ``scatter``), not with every task.  A Dask task
holds several consecutive groups when there are many small ones (at most
:data:`DESIGNS_PER_DASK_TASK` designs, and at least 8 tasks per worker thread).

A group whose evaluation raises does not stop the others: every other group
is still evaluated and yielded (so the journal keeps it), and the failure is
raised once they are done.  Local worker processes end when the search
process dies, even by SIGKILL (``PR_SET_PDEATHSIG`` on Linux, and a watchdog
thread that polls the parent's id everywhere).

Every worker process (local, or a Dask worker on its first task), and the
process of ``sbwopt pareto`` itself, keeps allocations up to 32 MiB on the
heap and up to 64 MiB of freed heap before giving memory back (glibc
``mallopt``, Linux only).  A group allocates and frees arrays of motors ×
samples many times; handed back to the kernel at once (glibc's mmap
threshold of 128 KiB, which Dask's nanny fixes there by starting workers
with ``MALLOC_TRIM_THRESHOLD_=65536``), every allocation faults its pages in
again, and a Dask worker spent about 1.5 times the CPU time on the same
designs (benchmarks/bench_dask.py).  A process keeps the setting for its
life: at most 64 MiB more resident memory per process.
"""

from __future__ import annotations

import ctypes
import multiprocessing
import os
import pickle
import signal
import sys
import tempfile
import threading
import time
import weakref
from collections.abc import Callable, Iterable, Iterator, Sequence
from concurrent.futures import FIRST_COMPLETED, CancelledError, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from dataclasses import dataclass
from functools import partial
from typing import TYPE_CHECKING, Any, NoReturn

from ..errors import SbwoptError, UsageError

if TYPE_CHECKING:
    from ..trace import Trace
    from .evaluate import AllocationSpec
    from .journal import RowBlock

# This module imports no more than the standard library and the errors at its
# top: a spawned worker imports it to find its initializer while the parent
# waits at the pipe that brings the worker its start-up message, so the
# evaluation's modules are imported in _init_worker and _rows, where every
# worker imports them at once.

__all__ = [
    "GroupTask",
    "GroupOutput",
    "make_executor",
    "InlineExecutor",
    "LocalExecutor",
    "DaskExecutor",
    "check_scheduler_address",
    "NO_WORKER_WAIT_S",
    "DESIGNS_PER_DASK_TASK",
    "tune_malloc",
]

#: seconds a Dask run waits with no worker in the cluster before it gives up
NO_WORKER_WAIT_S = 30.0
#: seconds between checks of the cluster while waiting for results
_DASK_POLL_S = 0.2
#: seconds between a worker's checks that the search process still lives
_WATCH_S = 0.5
_PR_SET_PDEATHSIG = 1
#: glibc ``mallopt`` parameters (malloc.h) and the values the evaluation processes use, bytes
_M_TRIM_THRESHOLD, _M_MMAP_THRESHOLD = -1, -3
MMAP_THRESHOLD_BYTES = 32 * 2**20
TRIM_THRESHOLD_BYTES = 64 * 2**20
_MALLOC_TUNED = False


def tune_malloc() -> bool:
    """Keep the evaluation's large temporary arrays on the heap of this process.

    Sets glibc's mmap threshold to :data:`MMAP_THRESHOLD_BYTES` and its trim
    threshold to :data:`TRIM_THRESHOLD_BYTES` (once per process; later calls
    do nothing).  Called in every worker process and by ``sbwopt pareto`` in
    its own process; never by the library's search functions in the process
    that calls them (they leave a caller's malloc settings alone).

    Returns
    -------
    bool
        Whether the settings are in force (False off Linux, or with a C
        library that refuses them; the search is then only slower).
    """
    global _MALLOC_TUNED
    if _MALLOC_TUNED or not sys.platform.startswith("linux"):
        return _MALLOC_TUNED
    try:
        mallopt = ctypes.CDLL(None).mallopt
    except (OSError, AttributeError):
        return False
    mallopt.argtypes, mallopt.restype = (ctypes.c_int, ctypes.c_int), ctypes.c_int
    ok = mallopt(_M_MMAP_THRESHOLD, MMAP_THRESHOLD_BYTES) == 1
    _MALLOC_TUNED = ok and mallopt(_M_TRIM_THRESHOLD, TRIM_THRESHOLD_BYTES) == 1
    return _MALLOC_TUNED


def check_scheduler_address(address: Any, where: str = "scheduler") -> str:
    """``address`` if it is a Dask scheduler address ``tcp://host:port`` (or ``tls://``).

    Raises
    ------
    UsageError
        Otherwise, quoting at most 60 characters of it.
    """
    text = str(address)
    from .._validation import is_scheduler_address

    if not is_scheduler_address(text):
        raise UsageError(
            f"must be a scheduler address tcp://host:port, got {text[:60]!r}",
            where,
            "write it like tcp://10.0.0.5:8786",
        )
    return text


def _group_failure(key: str, exc: BaseException) -> SbwoptError:
    """The error a failed group ends the run with (the finished groups are kept)."""
    if isinstance(exc, SbwoptError):
        return exc
    text = " ".join(str(exc).split())[:60]
    return UsageError(
        f"evaluating the designs of {key!r} failed ({type(exc).__name__}: {text})",
        "design space",
        "the other groups are kept; run the study again to retry this one",
    )


def _collect(
    results: Iterable[tuple[GroupTask, Callable[[], Any]]],
) -> Iterator[GroupOutput]:
    """Yield each result; remember the first failure and raise it at the end."""
    failure: SbwoptError | None = None
    cause: BaseException | None = None
    for task, get in results:
        try:
            out = get()
        except SbwoptError as exc:
            failure, cause = failure or exc, cause or exc
            continue
        except Exception as exc:
            if failure is None:
                failure, cause = _group_failure(task.key, exc), exc
            continue
        yield out
    if failure is not None:
        raise failure from (cause if cause is not failure else None)


@dataclass(frozen=True)
class GroupTask:
    """Designs sharing a spring and a brake: one unit of work."""

    key: str
    spring: Any
    brake: Any
    motors: tuple
    indices: tuple[int, ...]


#: what an executor yields per finished group: its key, its rows as columns, its journal line
GroupOutput = tuple[str, "RowBlock", bytes]


def evaluate_group(*args, **kwargs):
    """:func:`sbwopt.search.evaluate.evaluate_group` (imported on its first call)."""
    from .evaluate import evaluate_group as evaluate

    return evaluate(*args, **kwargs)


def _rows(task: GroupTask, traces, weights, spec, progress=None) -> GroupOutput:
    from .journal import RowBlock, record_line

    evals = evaluate_group(
        task.spring, task.brake, task.motors, task.indices, traces, weights, spec, progress
    )
    rows = [e.to_row() for e in evals]
    del evals
    return task.key, RowBlock(rows), record_line(task.key, rows)


class InlineExecutor:
    """Evaluate in this process, one group after the other."""

    workers = 1
    kind = "inline"

    def __init__(self, traces: Sequence[Trace], weights: Sequence[float], spec: AllocationSpec):
        self._args = (list(traces), list(weights), spec)

    def run(
        self, tasks: Iterable[GroupTask], progress: Callable[[int], None] | None = None
    ) -> Iterator[GroupOutput]:
        """Yield ``(key, block, line)`` per task; ``progress`` hears of designs within a group."""
        yield from _collect((t, partial(_rows, t, *self._args, progress)) for t in tasks)

    def close(self) -> None:
        """Nothing to release."""


_STATE: tuple | None = None


def _watch_parent(parent_pid: int) -> None:
    while True:
        if os.getppid() != parent_pid:
            os._exit(1)
        time.sleep(_WATCH_S)


def _die_with_parent(parent_pid: int) -> None:
    """End this worker when the search process ``parent_pid`` ends, however it ends."""
    if sys.platform.startswith("linux"):
        try:
            libc = ctypes.CDLL(None, use_errno=True)
            libc.prctl(_PR_SET_PDEATHSIG, int(signal.SIGKILL), 0, 0, 0)
        except (OSError, AttributeError):
            pass  # the watchdog below still ends the worker
    if os.getppid() != parent_pid:  # the parent died before the signal was armed
        os._exit(1)
    threading.Thread(
        target=_watch_parent, args=(parent_pid,), daemon=True, name="sbwopt-parent-watch"
    ).start()


def _init_worker(parent_pid: int, state_path: str) -> None:
    """Set a worker up from the file of the pickled (traces, weights, spec).

    A spawned worker reads its start-up message (this initializer and its
    arguments) from a pipe, and the parent waits at that pipe until the whole
    message is read.  The state is read here, not carried in the message: a
    message larger than the pipe's buffer would leave the parent waiting for
    ever where a worker dies before reading it, and unpickling the state with
    the message would import the evaluation's modules while the parent
    waited, so the workers would start one after the other; read here, they
    import them at the same time.
    """
    global _STATE
    _die_with_parent(parent_pid)
    os.environ.setdefault("OMP_NUM_THREADS", "1")
    tune_malloc()
    with open(state_path, "rb") as f:
        _STATE = pickle.load(f)  # imports the evaluation's modules


def _work(task: GroupTask):
    assert _STATE is not None, "worker not initialised"
    return _rows(task, *_STATE)


class LocalExecutor:
    """Evaluate in ``workers`` local processes (spawned, so no state leaks from the parent)."""

    kind = "local"

    def __init__(
        self, traces: Sequence[Trace], weights: Sequence[float], spec: AllocationSpec, workers: int
    ):
        check_spawnable_main()
        self.workers = workers
        # the workers' state in a file of its own, removed on close (or at exit)
        fd, path = tempfile.mkstemp(prefix="sbwopt-workers-", suffix=".pickle")
        with os.fdopen(fd, "wb") as f:
            pickle.dump((list(traces), list(weights), spec), f, protocol=pickle.HIGHEST_PROTOCOL)
        self._state_path = path
        self._remove_state = weakref.finalize(self, _remove_file, path)
        ctx = multiprocessing.get_context("spawn")
        self._pool = ProcessPoolExecutor(
            max_workers=workers,
            mp_context=ctx,
            initializer=_init_worker,
            initargs=(os.getpid(), path),
        )

    def run(self, tasks: Iterable[GroupTask], progress=None) -> Iterator[GroupOutput]:
        """Yield ``(key, block, line)`` as tasks finish, keeping a bounded number in flight
        (``progress`` is not called: a worker reports whole groups)."""
        yield from _collect(self._finished(tasks))

    def _finished(self, tasks: Iterable[GroupTask]):
        pending: dict = {}
        it = iter(tasks)
        limit = 4 * self.workers
        exhausted = False
        finished = 0  # groups done: a pool broken before any is one that could not start
        while True:
            while not exhausted and len(pending) < limit:
                try:
                    task = next(it)
                except StopIteration:
                    exhausted = True
                    break
                try:
                    pending[self._pool.submit(_work, task)] = task
                except BrokenProcessPool:
                    raise _pool_broken(finished) from None
            if not pending:
                return
            done, _ = wait(pending, return_when=FIRST_COMPLETED)
            for fut in done:
                task = pending.pop(fut)
                if isinstance(fut.exception(), BrokenProcessPool):
                    raise _pool_broken(finished) from None
                finished += 1
                yield task, fut.result

    def close(self) -> None:
        """Shut the worker processes down and remove their state's file."""
        try:
            self._pool.shutdown(wait=True, cancel_futures=True)
        finally:
            self._remove_state()


def _remove_file(path: str) -> None:
    try:
        os.unlink(path)
    except OSError:
        pass  # already gone


def check_spawnable_main() -> None:
    """Refuse to start worker processes where they could not start.

    A spawned worker first runs the parent's main script again by its path;
    a program read from standard input (``python -``) or given by a path that
    no longer exists has none, and every worker would die before it starts.

    Raises
    ------
    UsageError
        Naming the script and the fix (a file, or one worker).
    """
    main = sys.modules.get("__main__")
    if main is None or getattr(main, "__spec__", None) is not None:
        return  # run as a module (python -m ...), or embedded: found by name
    path = getattr(main, "__file__", None)
    if path is None:  # interactive: nothing to run again
        return
    full = path if os.path.isabs(path) else os.path.join(os.getcwd(), path)
    if not os.path.exists(full):
        raise UsageError(
            f"worker processes cannot start: they would run this program again from "
            f"{path!r}, which is not a file (a program read from standard input?)",
            "workers",
            "run the program from a .py file, or evaluate in this process with workers=1",
        )


def _pool_broken(finished: int) -> UsageError:
    """The error of a broken pool, after ``finished`` groups came back."""
    if finished == 0:
        return UsageError(
            "the worker processes died before finishing any group: killed, or unable "
            "to start (each runs the program's main script again, and a script that "
            'calls the search outside `if __name__ == "__main__":` starts it again '
            "there, which multiprocessing refuses)",
            "workers",
            'call the search under `if __name__ == "__main__":`, or use workers=1',
        )
    return UsageError(
        "a worker process died during the search (killed, or out of memory)",
        "workers",
        "finished groups are kept; run the study again to resume, "
        "with fewer workers if memory ran out",
    )


#: at most this many designs in one Dask task (a task is one or more whole groups)
DESIGNS_PER_DASK_TASK = 32
#: a Dask run makes at least this many tasks per worker thread, for an even load
_DASK_TASKS_PER_THREAD = 8


def _batches(tasks: Sequence[GroupTask], threads: int) -> list[list[GroupTask]]:
    """Consecutive small groups joined into Dask tasks: the few ms of scheduling per task
    are negligible next to a group of 40 designs, not next to a group of 4; a group of
    more than half :data:`DESIGNS_PER_DASK_TASK` designs is a task of its own."""
    largest = max((len(t.indices) for t in tasks), default=1)
    per = max(
        1,
        min(
            len(tasks) // (_DASK_TASKS_PER_THREAD * max(threads, 1)),
            DESIGNS_PER_DASK_TASK // max(largest, 1),
        ),
    )
    return [list(tasks[i : i + per]) for i in range(0, len(tasks), per)]


def _dask_work(tasks: list[GroupTask], state) -> list[tuple[bool, Any]]:
    """``(True, (key, block, line))`` per group, or ``(False, error)`` for a group that raised."""
    tune_malloc()
    traces, weights, spec = state
    out: list[tuple[bool, Any]] = []
    for task in tasks:
        try:
            out.append((True, _rows(task, traces, weights, spec)))
        except Exception as exc:
            try:
                pickle.dumps(exc)
            except Exception:
                exc = RuntimeError(f"{type(exc).__name__}: {exc}")
            out.append((False, exc))
    return out


class DaskExecutor:
    """Evaluate on a Dask distributed cluster (``tcp://HOST:PORT`` or a ``Client``)."""

    kind = "dask"

    def __init__(
        self,
        traces: Sequence[Trace],
        weights: Sequence[float],
        spec: AllocationSpec,
        scheduler: Any,
    ):
        try:
            from distributed import Client
        except ImportError:
            raise UsageError(
                "evaluation on a Dask cluster needs the 'distributed' package",
                "scheduler",
                "pip install 'sbwopt[dask]'",
            ) from None
        if isinstance(scheduler, Client):
            self._client, self._own = scheduler, False
            self._address = str(
                getattr(getattr(scheduler, "scheduler", None), "address", "the client's scheduler")
            )
        else:
            self._address = check_scheduler_address(scheduler)
            self._quiet()
            try:
                self._client, self._own = Client(self._address, timeout="10s"), True
            except (OSError, TimeoutError) as exc:
                self.close()
                raise UsageError(
                    f"cannot reach the Dask scheduler at {self._address} ({type(exc).__name__})",
                    "scheduler",
                    "start the scheduler or check the address",
                ) from None
        try:
            if not self._client.nthreads():
                try:
                    self._client.wait_for_workers(1, timeout=NO_WORKER_WAIT_S)
                except TimeoutError:
                    self.close()
                    raise self._no_worker() from None
            self.workers = sum(self._client.nthreads().values()) or 1
            self._state = self._client.scatter((list(traces), list(weights), spec), broadcast=True)
        except UsageError:
            raise
        except Exception as exc:
            self.close()
            raise self._lost(exc) from None

    def _no_worker(self) -> UsageError:
        return UsageError(
            f"the Dask cluster at {self._address} has had no worker for {NO_WORKER_WAIT_S:g} s",
            "scheduler",
            "finished groups are kept; start workers and run the study again to resume",
        )

    def _lost(self, exc: BaseException | None) -> UsageError:
        if exc is None:
            why = "a task was cancelled: its worker, its data or the scheduler was lost"
        else:
            text = " ".join(str(exc).split())[:60]
            why = type(exc).__name__ + (f": {text}" if text else "")
        return UsageError(
            f"the Dask cluster at {self._address} failed during the search ({why})",
            "scheduler",
            "finished groups are kept; restart the cluster and run the study again to resume",
        )

    def run(self, tasks: Iterable[GroupTask], progress=None) -> Iterator[GroupOutput]:
        """Yield ``(key, block, line)`` as tasks finish on the cluster (``progress`` is not called).

        Raises
        ------
        UsageError
            If the scheduler is lost, or no worker is left for
            :data:`NO_WORKER_WAIT_S` seconds; the groups finished until then
            have been yielded.
        """
        yield from _collect(self._finished(tasks))

    def _finished(self, tasks: Iterable[GroupTask]):
        try:
            pending = {
                self._client.submit(_dask_work, batch, self._state, pure=False): batch
                for batch in _batches(list(tasks), self.workers)
            }
        except Exception as exc:
            raise self._lost(exc) from None
        idle_since: float | None = None
        last_check = 0.0
        while pending:
            done = [f for f in pending if f.done()]
            for fut in done:
                batch = pending.pop(fut)
                if fut.status == "error":
                    err = self._fetch(fut.exception)
                    if _is_cluster_failure(err):
                        raise self._lost(err) from None
                    for task in batch:
                        yield task, partial(_raise, err)
                elif fut.status == "finished":
                    values = self._fetch(fut.result)
                    for task, (ok, value) in zip(batch, values, strict=True):
                        yield task, partial(_identity if ok else _raise, value)
                else:  # cancelled: its worker, its input data or the scheduler was lost
                    raise self._lost(None) from None
            if done or not pending:
                continue
            now = time.monotonic()
            if now - last_check >= 1.0:
                last_check = now
                try:
                    if self._client.status not in ("running", "connecting", "newly-created"):
                        raise ConnectionError(f"client {self._client.status}")
                    n_workers = len(self._client.nthreads())
                except Exception as exc:
                    raise self._lost(exc) from None
                if n_workers:
                    idle_since = None
                elif idle_since is None:
                    idle_since = now
                elif now - idle_since >= NO_WORKER_WAIT_S:
                    raise self._no_worker()
            time.sleep(_DASK_POLL_S)

    def _fetch(self, get: Callable[[], Any]) -> Any:
        """A finished task's result or exception, fetched from the cluster: a scheduler
        or worker lost on the way (after the task finished; distributed then cancels
        the future, "already forgotten") is the cluster's failure."""
        try:
            return get()
        except CancelledError:
            raise self._lost(None) from None
        except Exception as exc:
            if _is_cluster_failure(exc):
                raise self._lost(exc) from None
            raise

    def _quiet(self) -> None:
        """Silence the ``distributed`` loggers: a failure is reported once, by the search."""
        import logging

        logger = logging.getLogger("distributed")
        self._log_level = logger.level
        logger.setLevel(logging.CRITICAL)

    def close(self) -> None:
        """Close the client if this executor opened it."""
        import logging

        if getattr(self, "_own", False):
            try:
                self._client.close(timeout=5)
            except Exception:
                pass  # the cluster is already gone
        if hasattr(self, "_log_level"):
            logging.getLogger("distributed").setLevel(self._log_level)
            del self._log_level


def _raise(exc: BaseException) -> NoReturn:
    raise exc


def _identity(value: Any) -> Any:
    return value


def _is_cluster_failure(exc: BaseException | None) -> bool:
    """Whether a task's error comes from the cluster (a lost worker), not from the task."""
    if exc is None:
        return False
    try:
        from distributed.scheduler import KilledWorker
    except ImportError:
        return False
    return isinstance(exc, KilledWorker | OSError | TimeoutError)


def make_executor(traces, weights, spec, workers: int | None = None, scheduler: Any = None):
    """The executor for ``--workers N`` / ``--scheduler ADDRESS`` (in-process for 1 worker)."""
    if scheduler is not None:
        return DaskExecutor(traces, weights, spec, scheduler)
    n = workers if workers is not None else min(2, os.cpu_count() or 1)
    if n < 1:
        raise UsageError(f"workers must be >= 1, got {n}", "workers", "use e.g. workers=2")
    if n == 1:
        return InlineExecutor(traces, weights, spec)
    return LocalExecutor(traces, weights, spec, n)
