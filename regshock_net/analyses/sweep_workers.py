"""Where a study's points run outside the calling thread: the one place a worker process is set
up (``prepare_worker``), the points cut into tasks (``chunks``), and the pool of local worker
processes (``run_processes``).

A worker is set up once per process, before its first point: it holds BLAS to one thread for
the rest of its life (threadpoolctl, and the environment for libraries loaded later), so two
workers on two cores do not each wake a BLAS thread per product; it moves what it inherited
(the imports, the reduced modes) out of the cyclic garbage collector's reach (gc.freeze), so a
full collection neither scans those ~80,000 objects (44 ms on the velocity rig's warm heap) nor
writes to their pages, which a forked worker shares with its parent until written; and then it
runs the callables of ``WORKER_HOOKS`` (the place for a compiled kernel's warm-up, say). A
serial study holds the same BLAS limit for its duration (``study_threads``), once rather than
per point.

Local workers are forked where the platform allows it, so they inherit the model factory and
what it caches; they leave Ctrl-C to their parent (which stops them), die on SIGTERM, and die
with their parent: on Linux each asks for SIGKILL when the process that started it dies (prctl
PR_SET_PDEATHSIG), elsewhere a thread watches its parent.
"""
from __future__ import annotations

import contextlib
import gc
import os
import signal
import sys
import threading
import time
from typing import Callable, Iterator, Mapping, Sequence

from ..core.errors import AnalysisError
from ..sim.threads import single_threaded_blas

CHUNK = 16      # points per task at most: a task costs ~0.2-0.3 ms of CPU in the parent, a rig point ~10 ms
TAIL = 4        # the last tasks hold at most 1/TAIL of a worker's share of the points still to hand out
BLAS_VARIABLES = ("OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS", "BLIS_NUM_THREADS")

WORKER_HOOKS: list[Callable[[], None]] = []
"""Callables run once in each worker process after ``prepare_worker``'s BLAS limit (append to
it at import time; a local worker forked later runs them, a Dask worker on its first task)."""

_WORKER: dict = {}        # this process as a worker: "ready" once set up, "rows" of a local worker


class ClusterLost(AnalysisError):
    """The workers of a study stopped answering: the Dask scheduler at `address` (never
    reached, or lost during the study), or a worker process that died. The rows that finished
    before are the caller's (a resumable study has them in its file)."""

    def __init__(self, address: str, message: str):
        self.address = address
        super().__init__(message)


def prepare_worker() -> None:
    """Set this process up to evaluate a study's points, once (later calls return at once):
    BLAS held to one thread until the process ends, the objects it holds so far frozen out of
    the cyclic garbage collector, then ``WORKER_HOOKS``."""
    if _WORKER.get("ready"):
        return
    for name in BLAS_VARIABLES:                 # libraries this worker loads from now on
        os.environ[name] = "1"
    hold = contextlib.ExitStack()
    hold.enter_context(single_threaded_blas())  # those already loaded (forked from the parent)
    _WORKER["blas"] = hold                      # kept open: closed only with the process
    gc.freeze()                                 # long-lived: never scanned again by a full collection
    _WORKER["ready"] = True
    for hook in WORKER_HOOKS:
        hook()


@contextlib.contextmanager
def study_threads() -> Iterator[None]:
    """BLAS held to one thread for a study evaluated in this process (once, not per point)."""
    with single_threaded_blas():
        yield


def chunks(points: Sequence[Mapping[str, float]], workers: int) -> list[list]:
    """The points in order, cut into tasks of consecutive points: up to CHUNK each, and at most
    1/TAIL of each worker's share of the points still to hand out (guided scheduling), so that a
    long study pays the inter-process traffic once per CHUNK points and its last tasks are small
    enough for the workers to finish together. Each row is computed alone, so the rows do not
    depend on the grouping."""
    out, start, n = [], 0, len(points)
    while start < n:
        size = max(1, min(CHUNK, (n - start) // (TAIL * max(workers, 1))))
        out.append(list(points[start:start + size]))
        start += size
    return out


def default_workers() -> int:
    """All the cores this process may use."""
    try:
        return max(1, len(os.sched_getaffinity(0)))
    except AttributeError:         # not on Linux
        return max(1, os.cpu_count() or 1)


# --- local worker processes -----------------------------------------------------------------------

def _init_local_worker(rows: Callable[[Sequence[Mapping[str, float]]], list[dict]], parent: int) -> None:
    """A local worker: it leaves Ctrl-C to its parent (which stops it), dies on SIGTERM, dies
    with its parent, and is set up (``prepare_worker``) before its first task."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)       # Ctrl-C reaches the whole process group
    signal.signal(signal.SIGTERM, signal.SIG_DFL)      # forked: not the command's handler
    _die_with_parent(parent)
    _WORKER["rows"] = rows
    prepare_worker()


def _die_with_parent(parent: int) -> None:
    """SIGKILL when the parent dies: prctl(PR_SET_PDEATHSIG) on Linux, else a thread that
    watches the parent's pid; and exit now if the parent died before this was set."""
    armed = False
    if sys.platform.startswith("linux"):
        try:
            import ctypes
            libc = ctypes.CDLL(None, use_errno=True)
            armed = libc.prctl(1, int(signal.SIGKILL), 0, 0, 0) == 0          # 1 = PR_SET_PDEATHSIG
        except (OSError, AttributeError):
            armed = False
    if os.getppid() != parent:
        os._exit(1)
    if not armed:
        def watch():
            while os.getppid() == parent:
                time.sleep(1.0)
            os._exit(1)
        threading.Thread(target=watch, name="regshock-parent-watch", daemon=True).start()


def _evaluate_in_worker(points: Sequence[Mapping[str, float]]) -> list[dict]:
    return _WORKER["rows"](points)


def run_processes(rows: Callable[[Sequence[Mapping[str, float]]], list[dict]], points: Sequence[Mapping[str, float]],
                  workers: int) -> Iterator[dict]:
    """Rows of the points, as their tasks finish, from `workers` local processes; `rows` maps
    a task's points to their rows. ClusterLost if a worker dies."""
    import multiprocessing
    from concurrent.futures import ProcessPoolExecutor, as_completed
    from concurrent.futures.process import BrokenProcessPool
    # fork: the workers inherit the factory and what it holds (nothing to pickle), and the BLAS
    # controller made here first (scipy.linalg's import and threadpoolctl's look at the loaded
    # libraries: 0.3 s of CPU in each worker otherwise, 20 ms for both after it)
    ctx = multiprocessing.get_context("fork" if "fork" in multiprocessing.get_all_start_methods() else "spawn")
    if ctx.get_start_method() == "fork":
        with single_threaded_blas():
            pass
    pool = ProcessPoolExecutor(max_workers=min(workers, len(points)), mp_context=ctx,
                               initializer=_init_local_worker, initargs=(rows, os.getpid()))
    try:
        futures = [pool.submit(_evaluate_in_worker, task) for task in chunks(points, workers)]
        for f in as_completed(futures):
            yield from f.result()
    except BrokenProcessPool as exc:
        stop_pool(pool)
        raise ClusterLost("local", f"a worker process died ({exc or 'killed'})") from None
    except BaseException:           # the caller stopped (GeneratorExit, Ctrl-C, SIGTERM) or failed
        stop_pool(pool)
        raise
    pool.shutdown()


def stop_pool(pool, grace: float = 5.0) -> None:
    """Terminate the pool's workers now (not after their tasks) and wait for them to go."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for p in processes:
        with contextlib.suppress(Exception):
            p.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    from multiprocessing.connection import wait
    pending = [p.sentinel for p in processes]
    deadline = time.monotonic() + grace
    while pending and time.monotonic() < deadline:
        ready = wait(pending, timeout=max(0.0, deadline - time.monotonic()))
        pending = [s for s in pending if s not in ready]
    for p in processes:
        if p.sentinel in pending:
            with contextlib.suppress(Exception):
                p.kill()
    manager = getattr(pool, "_executor_manager_thread", None)
    if manager is not None:         # let it close its wakeup pipe before the interpreter's exit hook
        manager.join(grace)         # writes to it (a race that printed a traceback on Ctrl-C, Python 3.11)
