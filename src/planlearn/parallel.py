"""One small executor interface for fanning independent jobs out to processes or a Ray cluster.

Jobs are ``(function, argument)`` pairs of module-level functions and plain data, so that the same
job list runs serially, on a local process pool or on a Ray cluster with identical results: every job
carries its own seed, none depends on the order in which jobs finish.

Which executor ``make_executor(workers)`` builds can be chosen per call (``kind=``, ``address=``) or for a
whole command with ``use_executor(ExecutorSpec(...))``: the CLI sets it once from ``--executor/--address``
and every library call below it that fans out (dataset generation, experiments) picks it up without
threading an extra parameter through each signature.
"""

from __future__ import annotations

import contextlib
import multiprocessing as mp
import os
import signal
import socket
import sys
from collections.abc import Callable, Iterable, Iterator
from concurrent.futures import FIRST_COMPLETED, Future, ProcessPoolExecutor, wait
from contextvars import ContextVar
from dataclasses import dataclass
from typing import Any, Protocol, TypeVar

from planlearn.errors import MissingDependencyError, PlanlearnError
from planlearn.interrupts import COMMAND_SIGNALS, signals_held

A = TypeVar("A")
R = TypeVar("R")


class Executor(Protocol):
    def map_unordered(self, fn: Callable[[A], R], args: Iterable[A]) -> Iterator[tuple[A, R]]: ...


class SerialExecutor:
    """Runs jobs in this process, in order (tests, debugging, ``--workers 1``)."""

    def map_unordered(self, fn: Callable[[A], R], args: Iterable[A]) -> Iterator[tuple[A, R]]:
        for arg in args:
            yield arg, fn(arg)


def start_method() -> str | None:
    """How the process pool starts its workers: ``fork`` where the platform has it — cheap, and fine because each
    worker builds its own MuJoCo models after the fork — but ``forkserver`` while this process runs Ray, whose
    threads a fork would copy mid-state (a forked worker segfaulted once); None: the platform's default."""
    methods = mp.get_all_start_methods()
    if "fork" not in methods:
        return None
    ray = sys.modules.get("ray")  # imported only by those who use it: not imported means not running
    if ray is not None and ray.is_initialized():
        return "forkserver" if "forkserver" in methods else "spawn"
    return "fork"


class ProcessExecutor:
    """A local process pool; results are yielded as they finish, each with the argument that made it."""

    def __init__(self, workers: int | None = None) -> None:
        self.workers = workers or os.cpu_count() or 1

    def map_unordered(self, fn: Callable[[A], R], args: Iterable[A]) -> Iterator[tuple[A, R]]:
        method = start_method()
        ctx = mp.get_context(method) if method else None
        before = set(mp.active_children())
        pool = ProcessPoolExecutor(max_workers=self.workers, mp_context=ctx, initializer=_worker_signals)
        pending: dict[Future[R], A] = {}
        try:
            pending = {pool.submit(fn, a): a for a in args}
            while pending:
                done, _ = wait(pending, return_when=FIRST_COMPLETED)
                for fut in done:
                    arg = pending.pop(fut)
                    yield arg, fut.result()
        except BaseException:
            _stop(pool, set(mp.active_children()) - before)
            raise
        pool.shutdown(wait=True)


def _worker_signals() -> None:
    """A worker leaves interrupts to its parent, whose handlers a fork copies: Ctrl-C (the terminal sends it to every
    process of the job) is ignored — the parent stops the pool —, and the other ending signals end the worker at
    once, as a terminated process should, with no traceback."""
    for sig in COMMAND_SIGNALS:
        signal.signal(sig, signal.SIG_DFL)
    signal.signal(signal.SIGINT, signal.SIG_IGN)


def _stop(pool: ProcessPoolExecutor, workers: set[Any]) -> None:
    """End a pool at once: an interrupt, or a consumer that stopped. Its workers are terminated, not waited for: a
    SIGTERM or SIGHUP reaches this process alone, and a shutdown that waits would wait for every running job — or for
    ever, when the interrupt's repeat cuts the shutdown short and the workers never get the word to stop. The queued
    jobs are cancelled by the shutdown; the running ones fail with the broken pool, and nobody reads them."""
    with signals_held():  # the interrupt's repeat must not cut this short: the workers would outlive the command
        pool.shutdown(wait=False, cancel_futures=True)
        for process in workers:
            process.terminate()
        for process in workers:
            process.join(timeout=5)


# ---- Ray ------------------------------------------------------------------------------------------------------
RAY_MISSING = "the Ray executor needs ray: pip install 'planlearn[ray]' (or pip install ray)"


def ray_available() -> bool:
    """Whether ``import ray`` would work, without importing it (that costs about 0.3 s)."""
    import importlib.util

    return importlib.util.find_spec("ray") is not None


def _call(fn: Callable[[Any], Any], arg: Any) -> Any:
    """The one remote task: the job function is shipped by reference (module-level, importable on the worker)."""
    return fn(arg)


class RayExecutor:
    """Ray tasks wrapping the same job functions; results are yielded as they finish.

    ``address=None`` starts a private local instance with ``num_cpus=workers`` (and shuts it down afterwards);
    ``"auto"`` joins the cluster this machine is part of (``ray start --head`` / ``--address``), and
    ``"ray://host:10001"`` connects through Ray Client. A Ray session that is already running in this process
    (``ray.init`` by the caller) is used as it is and left running.

    Each ``map_unordered`` call connects and disconnects unless the executor is held open with ``with``,
    which keeps one session (and its warm worker processes) across calls.
    """

    def __init__(
        self, address: str | None = None, workers: int = 2, runtime_env: dict[str, object] | None = None
    ) -> None:
        if address is None and workers < 1:
            raise ValueError(f"a local Ray instance needs at least 1 worker, got {workers}")
        self.address = address
        self.workers = workers
        self.runtime_env = runtime_env
        self._depth = 0  # nesting of open sessions (``with`` blocks and running map_unordered calls)
        self._started = False  # this executor called ray.init, so it must call ray.shutdown

    # ---- the session ------------------------------------------------------------------------------------
    def __enter__(self) -> RayExecutor:
        self._open()
        return self

    def __exit__(self, *exc: object) -> None:
        self._close()

    def _open(self) -> Any:
        try:
            import ray
        except ImportError:
            raise MissingDependencyError(RAY_MISSING) from None
        if self._depth == 0 and not ray.is_initialized():
            import logging

            kwargs: dict[str, Any] = {} if self.runtime_env is None else {"runtime_env": self.runtime_env}
            if self.address is None:
                ray.init(
                    address="local",  # a private instance, even where `ray start` left a cluster to join
                    num_cpus=self.workers,
                    include_dashboard=False,
                    logging_level=logging.WARNING,  # the banner and INFO lines would drown a progress bar
                    log_to_driver=False,  # job functions print nothing; workers' warnings stay in Ray's logs
                    **kwargs,
                )
            else:
                if self.address != "auto":
                    check_reachable(self.address)  # ray.init would retry an unreachable address for minutes
                if self.address.startswith("ray://"):
                    ray.init(address=self.address, **kwargs)  # Ray Client forwards other options to the server
                else:
                    ray.init(address=self.address, logging_level=logging.WARNING, log_to_driver=False, **kwargs)
            self._started = True
        self._depth += 1
        return ray

    def _close(self) -> None:
        self._depth -= 1
        if self._depth == 0 and self._started:
            import ray

            ray.shutdown()
            self._started = False

    # ---- jobs -------------------------------------------------------------------------------------------
    def map_unordered(self, fn: Callable[[A], R], args: Iterable[A]) -> Iterator[tuple[A, R]]:
        ray = self._open()
        try:
            remote = ray.remote(num_cpus=1, max_retries=0)(_call)  # a retried job would run twice: fail loudly
            # A bounded window of jobs in flight: arguments are consumed lazily (a generator of a million jobs
            # is fine) and the object store holds a few results, not all of them.
            window = 2 * max(1, int(ray.cluster_resources().get("CPU", self.workers)))
            fn_ref = ray.put(fn)  # shipped once, not once per task
            todo = iter(args)
            pending: dict[Any, A] = {}
            try:
                while True:
                    for arg in todo:
                        pending[remote.remote(fn_ref, arg)] = arg
                        if len(pending) >= window:
                            break
                    if not pending:
                        return
                    done, _ = ray.wait(list(pending), num_returns=1)
                    for ref in done:
                        arg = pending.pop(ref)
                        yield arg, ray.get(ref)
            finally:
                for ref in pending:  # the caller stopped early or a job failed: do not leave work running
                    ray.cancel(ref, force=True)
        finally:
            self._close()


def check_reachable(address: str, timeout_s: float = 5.0) -> None:
    """Refuse a Ray address (``HOST:PORT`` or ``ray://HOST:PORT``) that does not accept a TCP connection."""
    hostport = address.removeprefix("ray://")
    host, _, port = hostport.rpartition(":")
    if not host or not port.isdigit():
        raise PlanlearnError(f"--address {address!r}: expected HOST:PORT, ray://HOST:PORT or auto")
    try:
        with socket.create_connection((host, int(port)), timeout=timeout_s):
            pass
    except OSError as exc:
        raise PlanlearnError(f"cannot reach the Ray cluster at {address}: {exc.strerror or exc}") from None


# ---- choosing an executor ----------------------------------------------------------------------------------
EXECUTOR_KINDS = ("process", "ray", "serial")


@dataclass(frozen=True)
class ExecutorSpec:
    """Which executor ``make_executor`` builds when a call does not say: the CLI's ``--executor/--address``."""

    kind: str = "process"
    address: str | None = None

    def __post_init__(self) -> None:
        if self.kind not in EXECUTOR_KINDS:
            raise ValueError(f"unknown executor {self.kind!r}; known: {', '.join(EXECUTOR_KINDS)}")
        if self.address is not None and self.kind != "ray":
            raise ValueError(f"--address names a Ray cluster; it needs --executor ray, not {self.kind}")


_DEFAULT: ContextVar[ExecutorSpec | None] = ContextVar("planlearn_executor", default=None)  # None: the process pool


@contextlib.contextmanager
def use_executor(spec: ExecutorSpec) -> Iterator[ExecutorSpec]:
    """Within the block, ``make_executor(workers)`` without ``kind`` builds ``spec``'s executor."""
    token = _DEFAULT.set(spec)
    try:
        yield spec
    finally:
        _DEFAULT.reset(token)


def make_executor(workers: int, kind: str | None = None, address: str | None = None) -> Executor:
    """``kind`` "process" (the default: serial for one worker), "ray" or "serial"; ``None`` takes the
    ``use_executor`` setting. ``address`` is the Ray cluster (``None``: a local instance of ``workers`` CPUs)."""
    if kind is None:
        spec = _DEFAULT.get() or ExecutorSpec()
        kind, address = spec.kind, address if address is not None else spec.address
    ExecutorSpec(kind, address)  # validates the pair
    if kind == "ray":
        return RayExecutor(address, workers)
    if kind == "serial" or workers <= 1:
        return SerialExecutor()
    return ProcessExecutor(workers)
