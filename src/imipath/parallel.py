"""Where long jobs run their work units: a local process pool, or a Ray cluster.

A job (a benchmark, a dataset, a reproduction) splits into units (an instance, a shard, a run)
and hands them to :func:`run_unordered` with a per-worker ``initializer``; results come back to the
driver as they finish, and the driver alone writes the job's files (atomically, resumably). So the
executor never changes a result, only where it is computed: a run started on Ray resumes locally
and the other way round.

- ``"local"``: a pool of ``workers`` spawned processes on this machine.
- ``"ray"``: ``workers`` Ray actors (one CPU each). ``address=None`` starts a local Ray runtime
  with ``workers`` CPUs; ``"auto"`` or ``"ray://HOST:10001"`` joins a running cluster
  (``ray start --head`` on the head node). Ray is the optional extra ``imipath[ray]``; the workers
  must have the same imipath version installed, and the data folder at the same path.

Worker processes run one thread each (:data:`THREAD_ENV` = 1), so timings stay comparable.
"""

from __future__ import annotations

import contextlib
import os
import signal
from collections import deque
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from dataclasses import dataclass
from multiprocessing import get_context
from typing import Any, Generic, TypeVar

from imipath.errors import ConfigError, ExecutorError

T = TypeVar("T")
R = TypeVar("R")

EXECUTORS: tuple[str, ...] = ("local", "ray")
"""Executor names."""

THREAD_ENV: tuple[str, ...] = (
    "OMP_NUM_THREADS",
    "MKL_NUM_THREADS",
    "OPENBLAS_NUM_THREADS",
    "NUMEXPR_NUM_THREADS",
    "VECLIB_MAXIMUM_THREADS",
    "NUMBA_NUM_THREADS",
)
"""Environment variables set to ``1`` for worker processes."""

POLL_S = 0.5
"""How often the local driver wakes while waiting (keeps Ctrl-C responsive)."""


@dataclass(frozen=True, kw_only=True)
class Executor:
    """Where work units run.

    Attributes:
        kind: one of :data:`EXECUTORS`.
        address: Ray only: ``None`` (a local runtime), ``"auto"`` or a cluster address.
    """

    kind: str = "local"
    address: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in EXECUTORS:
            raise ConfigError(f"executor must be one of {', '.join(EXECUTORS)}; got {self.kind!r}")
        if self.address is not None and self.kind != "ray":
            raise ConfigError("an executor address (--ray-address) needs the ray executor")


@contextlib.contextmanager
def one_thread_env() -> Iterator[None]:
    """Set :data:`THREAD_ENV` to 1 while the block runs (child processes inherit it)."""
    saved = {k: os.environ.get(k) for k in THREAD_ENV}
    os.environ.update(dict.fromkeys(THREAD_ENV, "1"))
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def run_unordered(
    fn: Callable[[T], R],
    items: Iterable[T],
    *,
    workers: int,
    initializer: Callable[..., None] | None = None,
    initargs: tuple[Any, ...] = (),
    executor: Executor | None = None,
) -> Iterator[tuple[T, R]]:
    """``(item, fn(item))`` for every item, in the order they finish, on ``workers`` workers.

    ``fn``, ``initializer`` and ``initargs`` must be picklable (module-level functions). Each
    worker calls ``initializer(*initargs)`` once before its first item. Closing the iterator early
    (an exception, Ctrl-C) cancels what has not started and stops the workers.

    Raises:
        ConfigError: ``workers < 1``, or the Ray executor without the ``[ray]`` extra.
    """
    if isinstance(workers, bool) or not isinstance(workers, int) or workers < 1:
        raise ConfigError(f"workers must be a positive integer, got {workers!r}")
    todo = list(items)
    if not todo:
        return
    chosen = executor or Executor()
    work = _Work(fn, todo, workers, initializer, initargs)
    yield from _ray(work, chosen.address) if chosen.kind == "ray" else _local(work)


@dataclass(frozen=True)
class _Work(Generic[T, R]):
    """The arguments of :func:`run_unordered`: ``fn`` over the non-empty ``todo`` on at most
    ``workers`` workers, each calling ``initializer(*initargs)`` first."""

    fn: Callable[[T], R]
    todo: list[T]
    workers: int
    initializer: Callable[..., None] | None
    initargs: tuple[Any, ...]

    @property
    def size(self) -> int:
        """The number of workers to start (no more than the items)."""
        return min(self.workers, len(self.todo))


def _local(work: _Work[T, R]) -> Iterator[tuple[T, R]]:
    with spawning():  # every worker starts at a submit, in here
        pool = local_pool(work.size, work.initializer, work.initargs)
        futures: dict[Future[R], T] = {pool.submit(work.fn, item): item for item in work.todo}
    pending = set(futures)
    try:
        while pending:
            done, pending = wait(pending, timeout=POLL_S, return_when=FIRST_COMPLETED)
            for fut in done:
                yield futures[fut], fut.result()
    except (KeyboardInterrupt, GeneratorExit):
        stop_workers(pool)  # results already handed out stay with the caller
        raise
    finally:
        pool.shutdown(wait=True, cancel_futures=True)


@contextlib.contextmanager
def spawning() -> Iterator[None]:
    """Where local workers start (at the pool's first submits): one thread each, Ctrl-C
    ignored (:func:`one_thread_env`, :func:`workers_ignore_ctrl_c`)."""
    with one_thread_env(), workers_ignore_ctrl_c():
        yield


def local_pool(
    workers: int, initializer: Callable[..., None] | None = None, initargs: tuple[Any, ...] = ()
) -> ProcessPoolExecutor:
    """A pool of ``workers`` spawned processes that die with this one (submit inside
    :func:`spawning`); each calls ``initializer(*initargs)`` first."""
    return ProcessPoolExecutor(
        max_workers=workers,
        mp_context=get_context("spawn"),
        initializer=_start_worker,
        initargs=(os.getpid(), initializer, initargs),
    )


PR_SET_PDEATHSIG = 1
"""The ``prctl`` option that sends a signal to a process when its parent ends (Linux)."""


def _start_worker(
    parent: int, initializer: Callable[..., None] | None, initargs: tuple[Any, ...]
) -> None:
    """Ask the system to end this worker with SIGTERM when its parent ends, killed or not."""
    with contextlib.suppress(OSError, AttributeError):
        import ctypes

        ctypes.CDLL(None, use_errno=True).prctl(PR_SET_PDEATHSIG, signal.SIGTERM)
    if os.getppid() != parent:  # the parent ended before the request was made
        os._exit(1)
    if initializer is not None:
        initializer(*initargs)


@contextlib.contextmanager
def signal_handled(
    signum: int, handler: Callable[[int, Any], object] | signal.Handlers
) -> Iterator[None]:
    """Handle ``signum`` with ``handler`` (a function, ``SIG_IGN`` or ``SIG_DFL``) while the
    block runs, then restore the previous handler; off the main thread, leave signals alone."""
    try:
        previous = signal.signal(signum, handler)
    except ValueError:  # not the main thread: leave the signals alone
        yield
        return
    try:
        yield
    finally:
        signal.signal(signum, previous)


def workers_ignore_ctrl_c() -> contextlib.AbstractContextManager[None]:
    """Ignore SIGINT while worker processes start (they inherit it): Ctrl-C reaches the parent
    alone, which stops the pool and exits with one line instead of a traceback per worker."""
    return signal_handled(signal.SIGINT, signal.SIG_IGN)


def stop_workers(pool: ProcessPoolExecutor) -> None:
    """Terminate the workers now rather than wait for their running items."""
    processes = getattr(pool, "_processes", None) or {}
    for process in list(processes.values()):
        with contextlib.suppress(OSError, AttributeError):
            process.terminate()


def _import_ray() -> Any:
    try:
        import ray
    except ImportError:
        raise ConfigError(
            'the ray executor needs Ray: pip install "imipath[ray]" (or use --executor local)'
        ) from None
    return ray


def _ray_init(ray: Any, workers: int, address: str | None) -> None:
    """Start (``address=None``) or join a Ray runtime.

    Raises:
        ExecutorError: Ray did not come up (Ray raises a bare ``Exception`` when its node
            times out during startup, e.g. under a memory limit such as ``ulimit -v``).
    """
    env = {"env_vars": dict.fromkeys(THREAD_ENV, "1")}
    where = "a local Ray runtime" if address is None else f"Ray at {address}"
    try:
        if address is None:
            ray.init(
                num_cpus=workers, include_dashboard=False, log_to_driver=False, runtime_env=env
            )
        else:
            ray.init(address=address, log_to_driver=False, runtime_env=env)
    except Exception as exc:  # noqa: BLE001 - Ray's startup failures are bare Exceptions
        with contextlib.suppress(Exception):
            ray.shutdown()
        reason = str(exc).split(". ")[0].strip(" .")[:120] or type(exc).__name__
        raise ExecutorError(
            f"could not start {where} ({reason}); check the memory limit (ulimit -v) and free "
            "memory, or use --executor local"
        ) from None


@contextlib.contextmanager
def session(executor: Executor | None, workers: int) -> Iterator[None]:
    """Keep one Ray runtime up for several jobs (each :func:`run_unordered` call then joins it
    instead of starting its own); a no-op for the local executor or when Ray is already up."""
    if executor is None or executor.kind != "ray":
        yield
        return
    ray = _import_ray()
    if ray.is_initialized():
        yield
        return
    _ray_init(ray, workers, executor.address)
    try:
        yield
    finally:
        ray.shutdown()


class _RayWorker:
    """A Ray actor: runs ``initializer`` once, then one ``fn(item)`` per call."""

    def __init__(self, initializer: Callable[..., None] | None, initargs: tuple[Any, ...]) -> None:
        os.environ.update(dict.fromkeys(THREAD_ENV, "1"))
        if initializer is not None:
            initializer(*initargs)

    def run(self, fn: Callable[[Any], Any], item: Any) -> Any:
        return fn(item)


def _ray(work: _Work[T, R], address: str | None) -> Iterator[tuple[T, R]]:
    ray = _import_ray()
    started = not ray.is_initialized()
    if started:
        _ray_init(ray, work.workers, address)
    actor: Any = ray.remote(num_cpus=1)(_RayWorker)
    actors: list[Any] = [actor.remote(work.initializer, work.initargs) for _ in range(work.size)]
    idle = list(actors)
    queue = deque(enumerate(work.todo))
    running: dict[Any, tuple[int, Any]] = {}  # object ref -> (item index, its actor)
    try:
        while queue or running:
            while queue and idle:
                k, item = queue.popleft()
                worker = idle.pop()
                running[worker.run.remote(work.fn, item)] = (k, worker)
            ready, _ = ray.wait(list(running), num_returns=1, timeout=POLL_S)
            for ref in ready:
                k, worker = running.pop(ref)
                idle.append(worker)
                yield work.todo[k], ray.get(ref)
    finally:
        for ref in running:
            ray.cancel(ref, force=True)
        for a in actors:
            ray.kill(a)
        if started:
            ray.shutdown()
