"""Where the tasks of a sweep run: in this process, in local worker processes, or on Dask.

:func:`run_tasks` is the one interface: a pure function and an iterable of
its arguments in, results out in completion order. At most a few tasks per
worker are in flight, so the task list may be a generator over a grid of
any size. However the iteration ends (exhausted, an exception, an
interrupt, or closed early), every worker process this module started is
terminated and joined before :func:`run_tasks` returns control.
"""

from __future__ import annotations

import json
import logging
import os
import shutil
import signal
import socket
import subprocess
import sys
import tempfile
import threading
import time
import warnings
from collections.abc import Callable, Generator, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from concurrent.futures.process import BrokenProcessPool
from contextlib import contextmanager
from pathlib import Path
from typing import Any, Literal

from .errors import UnderactError

Backend = Literal["process", "serial", "dask"]
#: Tasks in flight per worker: enough to keep workers busy, few enough to bound memory.
IN_FLIGHT = 2
#: Seconds to wait for a Dask scheduler before giving up.
DASK_CONNECT_TIMEOUT = 3.0
#: Seconds a terminated worker gets to exit before it is killed.
JOIN_TIMEOUT = 1.0
#: Seconds between checks of :data:`STOP` while waiting for workers.
POLL = 0.2
#: Set (by a signal handler) to stop every run at its next check: a KeyboardInterrupt
#: raised from a handler can be swallowed by C callbacks (JIT caches), this cannot.
STOP = threading.Event()


_deferred = threading.local()


@contextmanager
def deferring_signals() -> Iterator[None]:
    """A block during which a signal handler must only set :data:`STOP`, not raise:
    compiled (JIT) code runs here and an exception raised inside its callbacks
    turns into a SystemError. :func:`check_stop` right after the block raises."""
    depth = getattr(_deferred, "depth", 0)
    _deferred.depth = depth + 1
    try:
        yield
    finally:
        _deferred.depth = depth
    check_stop()


def signals_deferred() -> bool:
    """Whether the calling thread is inside :func:`deferring_signals`."""
    return getattr(_deferred, "depth", 0) > 0


def check_stop() -> None:
    """Raise KeyboardInterrupt if a stop was requested (:data:`STOP`)."""
    if STOP.is_set():
        raise KeyboardInterrupt




def default_jobs() -> int:
    """Cores available to this process."""
    return len(os.sched_getaffinity(0)) if hasattr(os, "sched_getaffinity") else os.cpu_count() or 1


def check_engine(backend: str, jobs: int | None, dask_address: str | None) -> int:
    """Validate the backend options (:func:`underact.validation.check_engine`); the workers to use.

    A ``jobs`` above the available cores is capped, with a warning.

    Raises
    ------
    InvalidParameterError
        For an unknown backend, ``jobs`` < 1, or ``dask_address`` without ``backend="dask"``.
    """
    from .validation import check_engine as check

    workers, note = check(jobs, backend, dask_address)
    if note:
        warnings.warn(note, stacklevel=3)
    return workers


#: ``prctl`` option asking the kernel for a signal when the parent exits (linux/prctl.h).
PR_SET_PDEATHSIG = 1
#: Seconds between a worker's checks that its parent is alive, where the kernel cannot tell it.
PARENT_POLL = 0.5


def _die_with(parent: int) -> None:
    """End this process as soon as process ``parent`` is gone, however it ended.

    On Linux the kernel kills it when the parent exits (``PR_SET_PDEATHSIG``), even when
    the parent was killed with SIGKILL and could run no cleanup, so no chunk is written
    after the parent died; elsewhere a thread checks the parent every :data:`PARENT_POLL`
    seconds. Either way a parent already gone before the check ends it at once.
    """
    armed = _death_signal()
    if os.getppid() != parent:  # it died before the death signal was armed
        os._exit(1)
    if not armed:
        threading.Thread(target=_watch_parent, args=(parent,), daemon=True).start()


def _death_signal() -> bool:
    """Have the kernel send this process SIGKILL when its parent exits (Linux); whether it will."""
    if not sys.platform.startswith("linux"):
        return False
    import ctypes

    try:
        return bool(ctypes.CDLL(None).prctl(PR_SET_PDEATHSIG, signal.SIGKILL, 0, 0, 0) == 0)
    except (OSError, AttributeError):
        return False


def _watch_parent(parent: int) -> None:
    while os.getppid() == parent:
        time.sleep(PARENT_POLL)
    os._exit(1)


def _worker_signals(parent: int) -> None:
    """Workers leave SIGINT to the parent (which terminates them), die on SIGTERM, and die
    with the parent (:func:`_die_with`)."""
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    signal.signal(signal.SIGTERM, signal.SIG_DFL)
    _die_with(parent)


def terminate_pool(pool: ProcessPoolExecutor) -> None:
    """Stop a process pool now: cancel what is queued, terminate and join every worker."""
    processes = list((getattr(pool, "_processes", None) or {}).values())
    for p in processes:
        if p.is_alive():
            p.terminate()
    pool.shutdown(wait=False, cancel_futures=True)
    for p in processes:
        p.join(JOIN_TIMEOUT)
        if p.is_alive():
            p.kill()
            p.join()


def process_pool(workers: int) -> ProcessPoolExecutor:
    """A local process pool whose workers ignore SIGINT (see :func:`terminate_pool`) and end
    when this process ends, even killed (:func:`_die_with`).

    The kernel's death signal follows the thread that started a worker: create and use the
    pool from one thread that lives as long as it (the main thread, here).
    """
    return ProcessPoolExecutor(max_workers=workers, initializer=_worker_signals,
                               initargs=(os.getpid(),))


def _bounded(submit: Callable[[Any], Any], tasks: Iterator[Any], limit: int,
             wait_any: Callable[[set[Any]], set[Any]]) -> Iterator[Any]:
    """Keep at most ``limit`` futures in flight; yield each finished future."""
    pending: set[Any] = set()
    for task in tasks:
        check_stop()
        pending.add(submit(task))
        while len(pending) >= limit:
            done = wait_any(pending)
            pending -= done
            yield from done
    while pending:
        done = wait_any(pending)
        pending -= done
        yield from done


def _run_serial(func: Callable[[Any], Any], tasks: Iterator[Any], jobs: int,
                address: str | None) -> Generator[Any, None, None]:
    for task in tasks:
        check_stop()
        yield func(task)


def _first_completed(pending: set[Future[Any]]) -> set[Future[Any]]:
    while True:
        done = wait(pending, timeout=POLL, return_when=FIRST_COMPLETED).done
        check_stop()
        if done:
            return done


def _run_process(func: Callable[[Any], Any], tasks: Iterator[Any], jobs: int,
                 address: str | None) -> Generator[Any, None, None]:
    pool = process_pool(jobs)
    finished = False
    try:
        for future in _bounded(lambda t: pool.submit(func, t), tasks, IN_FLIGHT * jobs,
                               _first_completed):
            yield future.result()
        finished = True
    except BrokenProcessPool:
        raise UnderactError("a worker process died (killed or out of memory)") from None
    finally:
        if finished:
            pool.shutdown(wait=True)
        else:
            terminate_pool(pool)


def _probe(address: str) -> None:
    """Fail at once if a ``tcp://host:port`` scheduler address refuses connections."""
    host, _, port = address.removeprefix("tcp://").rpartition(":")
    if address.startswith("tcp://") and port.isdigit():
        socket.create_connection((host.strip("[]"), int(port)), timeout=DASK_CONNECT_TIMEOUT).close()


def _unreachable(address: str, exc: BaseException) -> UnderactError:
    reason = str(exc).splitlines()[0] if str(exc) else type(exc).__name__
    return UnderactError(f"cannot reach the Dask scheduler at {address} ({reason[:120]}); "
                         "is it running?")


def check_reachable(backend: str, address: str | None) -> None:
    """Before any work: refuse a Dask scheduler address that does not accept connections."""
    if backend == "dask" and address is not None:
        try:
            _probe(address)
        except (OSError, ValueError) as exc:
            raise _unreachable(address, exc) from None


#: Environment variable marking the processes of a local Dask cluster with the pid of the
#: underact process that started them (tests look for leftovers by it).
OWNER_VARIABLE = "UNDERACT_DASK_OWNER"
#: Seconds to wait for a local Dask cluster to start.
START_TIMEOUT = 120.0


def _wait_for(ready: Callable[[], bool], what: str) -> None:
    deadline = time.monotonic() + START_TIMEOUT
    while not ready():
        check_stop()
        if time.monotonic() > deadline:
            raise UnderactError(f"{what} did not start within {START_TIMEOUT:g} s")
        time.sleep(POLL / 4)


class LocalDask:
    """A ``dask scheduler`` and ``jobs`` single-thread ``dask worker`` processes on 127.0.0.1.

    Each runs in a session of its own, so a terminal's Ctrl-C (sent to the
    whole foreground process group) reaches only underact, which then stops
    them: :meth:`close` terminates each session and kills what is left. Each
    also dies with underact, even one killed by SIGKILL (:func:`_death_signal`).
    """

    def __init__(self, jobs: int) -> None:
        _LIVE.add(self)
        self.folder = Path(tempfile.mkdtemp(prefix="underact-dask-"))
        info = self.folder / "scheduler.json"
        self.procs: list[subprocess.Popen[bytes]] = []
        try:
            self._start(["distributed.cli.dask_scheduler", "--host", "127.0.0.1", "--port", "0",
                         "--no-dashboard", "--scheduler-file", str(info)])
            _wait_for(lambda: self._address(info) is not None, "the Dask scheduler")
            self.address = str(self._address(info))
            for _ in range(jobs):
                self._start(["distributed.cli.dask_worker", self.address, "--host", "127.0.0.1",
                             "--nthreads", "1", "--no-nanny", "--no-dashboard", "--local-directory",
                             str(self.folder)])
        except BaseException:
            self.close()
            raise

    def _start(self, args: list[str]) -> None:
        env = {**os.environ, OWNER_VARIABLE: str(os.getpid())}
        with deferring_signals():  # an interrupt inside Popen would lose the started process
            # the death signal survives the exec: killed with underact, even by SIGKILL
            self.procs.append(subprocess.Popen([sys.executable, "-m", *args], env=env,
                                               stdout=subprocess.DEVNULL,
                                               stderr=subprocess.DEVNULL, start_new_session=True,
                                               preexec_fn=_death_signal))

    def _address(self, info: Path) -> str | None:
        if any(p.poll() is not None for p in self.procs):
            raise UnderactError("the local Dask scheduler exited at start")
        try:
            return str(json.loads(info.read_text())["address"])
        except (OSError, ValueError, KeyError):
            return None

    def close(self) -> None:
        """Terminate every process of the cluster (whole sessions), kill what remains."""
        for p in self.procs:
            _signal_session(p.pid, signal.SIGTERM)
        deadline = time.monotonic() + JOIN_TIMEOUT
        for p in self.procs:
            try:
                p.wait(max(0.0, deadline - time.monotonic()))
            except subprocess.TimeoutExpired:
                pass
        for p in self.procs:
            _signal_session(p.pid, signal.SIGKILL)
            p.wait()
        shutil.rmtree(self.folder, ignore_errors=True)
        _LIVE.discard(self)


#: Local Dask clusters running now, for :func:`emergency_stop`.
_LIVE: set[LocalDask] = set()


def emergency_stop() -> None:
    """Kill every worker this process started (local pools and Dask clusters), from any thread.

    The last resort of a signal handler when the orderly stop takes too long.
    """
    import multiprocessing

    for cluster in list(_LIVE):
        cluster.close()
    for child in multiprocessing.active_children():
        child.kill()
        child.join(JOIN_TIMEOUT)


def _signal_session(pid: int, sig: int) -> None:
    try:
        os.killpg(pid, sig)
    except (ProcessLookupError, PermissionError):
        pass


def _dask_client(address: str | None, jobs: int) -> tuple[Any, LocalDask | None]:
    """A Dask client on ``address``, or on a new :class:`LocalDask` of ``jobs`` workers."""
    try:
        from dask.distributed import Client
    except ImportError:
        raise UnderactError("backend dask needs dask.distributed: pip install 'underact[dask]'") from None
    if address is not None:
        try:
            _probe(address)
            return Client(address, timeout=DASK_CONNECT_TIMEOUT), None
        except (OSError, TimeoutError, ValueError, TypeError) as exc:
            raise _unreachable(address, exc) from None
    cluster = LocalDask(jobs)
    client = None
    try:
        client = Client(cluster.address, timeout=START_TIMEOUT)
        _wait_for(lambda: len(client.scheduler_info(n_workers=-1).get("workers", {})) >= jobs,
                  "the local Dask workers")
        return client, cluster
    except BaseException:
        _quiet_dask()
        if client is not None:
            client.close(timeout=JOIN_TIMEOUT)
        cluster.close()
        raise


def _quiet_dask() -> None:
    """Stopping early: the client's complaints about a closing cluster are not news."""
    logging.getLogger("distributed").setLevel(logging.CRITICAL + 1)


def _run_dask(func: Callable[[Any], Any], tasks: Iterator[Any], jobs: int,
              address: str | None) -> Generator[Any, None, None]:
    from dask.distributed import wait as dask_wait

    client, cluster = _dask_client(address, jobs)
    workers = max(1, len(client.scheduler_info().get("workers", {})) or jobs)
    futures: set[Any] = set()

    def submit(task: Any) -> Any:
        future = client.submit(func, task, pure=False)
        futures.add(future)
        return future

    def first(pending: set[Any]) -> set[Any]:
        while True:
            try:
                done = dask_wait(list(pending), timeout=POLL, return_when="FIRST_COMPLETED").done
            except TimeoutError:
                done = set()
            check_stop()
            if done:
                return set(done)

    finished = False
    try:
        for future in _bounded(submit, tasks, IN_FLIGHT * workers, first):
            futures.discard(future)
            yield future.result()
        finished = True
    finally:
        if not finished:
            _quiet_dask()
        try:
            if futures:
                client.cancel(list(futures), force=True)
            client.close(timeout=JOIN_TIMEOUT)
        except Exception:  # a client that does not close in time goes with its cluster
            pass
        if cluster is not None:
            cluster.close()


_RUNNERS = {"serial": _run_serial, "process": _run_process, "dask": _run_dask}


def run_tasks(func: Callable[[Any], Any], tasks: Iterable[Any], *, backend: str = "serial",
              jobs: int = 1, address: str | None = None) -> Generator[Any, None, None]:
    """Evaluate ``func(task)`` for every task; results in completion order.

    Parameters
    ----------
    func : callable
        A pure, picklable (module-level) function of one argument.
    tasks : iterable
        Its arguments; consumed lazily, a few per worker ahead.
    backend : {"process", "serial", "dask"}
        Local processes (``jobs`` of them), this process, or Dask (the
        scheduler at ``address``, or a LocalCluster of ``jobs`` workers).
    jobs : int
        Workers of the local backends.
    address : str, optional
        Dask scheduler address, e.g. ``tcp://10.0.0.5:8786``.

    Returns
    -------
    iterator
        Use it inside ``contextlib.closing`` (or exhaust it) so that workers
        are stopped when the loop ends early.
    """
    return _RUNNERS[backend](func, iter(tasks), jobs, address)
