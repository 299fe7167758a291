"""Dask as the engine: an embedded local cluster or an existing one, and batched maps on it.

:func:`map_batches` / :func:`imap_batches` apply a function to many items in batches (a
few per worker, so that scheduling costs little against the work) on a
``distributed.Client``, or in this process without one. The function travels to each
worker once (scattered), not with every batch; it must be importable there (the same
``epc_ros`` installed on every worker).
"""

from __future__ import annotations

import logging
import math
import os
import signal
import sys
import threading
from collections.abc import Callable, Iterator, Sequence
from contextlib import contextmanager
from dataclasses import dataclass
from typing import Any, Generic, TypeVar

T = TypeVar("T")
R = TypeVar("R")

BATCHES_PER_WORKER = 6
"""Default number of batches per worker: enough to balance uneven scenarios, few enough
that the per-task overhead (about 1 ms) stays small."""


class EngineError(RuntimeError):
    """The cluster cannot be started or reached, or a batch was lost to it."""


@dataclass(frozen=True)
class Batch(Generic[R]):
    """Results of ``items[start:start + size]``, or the error that lost the whole batch (a
    worker died, the connection broke, or ``fn`` raised on a worker: ``fn`` should return
    its failures, as :func:`~.scenario.evaluate` does)."""

    start: int
    size: int
    results: list[R] | None
    error: str | None = None


def _apply(fn: Callable[[Any], Any], items: list[Any]) -> list[Any]:
    return [fn(x) for x in items]


def n_workers(client: Any) -> int:
    """Number of worker threads the client's cluster has now."""
    workers = client.scheduler_info().get("workers", {})
    return sum(int(w.get("nthreads", 1)) for w in workers.values())


def default_batch_size(n_items: int, workers: int) -> int:
    """About :data:`BATCHES_PER_WORKER` batches per worker, at least one item each."""
    return max(1, math.ceil(n_items / (max(1, workers) * BATCHES_PER_WORKER)))


def imap_batches(fn: Callable[[T], R], items: Sequence[T], *, client: Any = None,
                 batch_size: int | None = None, progress: bool = False) -> Iterator[Batch[R]]:
    """Yield :class:`Batch` es of ``[fn(x) for x in batch]`` as they complete (any order).

    ``client``: a ``distributed.Client`` (None: run here, in order). ``batch_size``: items
    per task (default :func:`default_batch_size`). ``progress``: a tqdm bar on stderr
    (items done). Closing the iterator early (or an interrupt) cancels what is left.
    """
    items = list(items)
    if not items:
        return
    from tqdm import tqdm

    bar = tqdm(total=len(items), unit="scenario", file=sys.stderr, disable=None if progress else True,
               dynamic_ncols=True, smoothing=0.1)
    try:
        if client is None:
            size = batch_size or len(items)
            for start in range(0, len(items), size):
                chunk = items[start:start + size]
                yield Batch(start, len(chunk), _apply(fn, chunk))
                bar.update(len(chunk))
            return
        from distributed import as_completed

        size = batch_size or default_batch_size(len(items), n_workers(client))
        [fn_remote] = client.scatter([fn], broadcast=True, hash=False)
        futures = {client.submit(_apply, fn_remote, items[s:s + size], pure=False): s
                   for s in range(0, len(items), size)}
        try:
            for fut in as_completed(futures):
                start = futures[fut]
                n = min(size, len(items) - start)
                try:
                    batch = Batch(start, n, fut.result())
                except Exception as exc:  # the batch is lost, the others go on
                    batch = Batch(start, n, None, f"{type(exc).__name__}: {exc}".replace("\n", " "))
                yield batch
                bar.update(n)
                fut.release()
        finally:
            client.cancel(list(futures))
            fn_remote.release()
    finally:
        bar.close()


def map_batches(fn: Callable[[T], R], items: Sequence[T], *, client: Any = None,
                batch_size: int | None = None, progress: bool = False) -> list[R]:
    """``[fn(x) for x in items]``, computed in batches on ``client`` (see :func:`imap_batches`);
    raises :class:`EngineError` if a batch was lost (without a client, an exception of
    ``fn`` propagates as it is)."""
    out: list[Any] = [None] * len(items)
    for b in imap_batches(fn, items, client=client, batch_size=batch_size, progress=progress):
        if b.results is None:
            raise EngineError(f"items {b.start}-{b.start + b.size - 1}: {b.error}")
        out[b.start:b.start + b.size] = b.results
    return out


def cores() -> int:
    """CPU cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not Linux
        return os.cpu_count() or 1


PRELOAD = "epc_ros.sweep._preload"
"""Module the embedded cluster's forkserver imports before it forks the workers."""


@contextmanager
def _sigint_ignored() -> Iterator[None]:
    """SIGINT ignored meanwhile (when called in the main thread): processes started now
    inherit that, so Ctrl-C in a terminal, which reaches the whole process group, is handled
    by this process alone (which then shuts them down)."""
    in_main = threading.current_thread() is threading.main_thread()
    old = signal.signal(signal.SIGINT, signal.SIG_IGN) if in_main else None
    try:
        yield
    finally:
        if in_main:
            signal.signal(signal.SIGINT, old)


@contextmanager
def _sigint_held(pending: list[int]) -> Iterator[None]:
    """SIGINT meanwhile (main thread only) is recorded in ``pending`` instead of interrupting
    (a cluster cut half-way through its start cannot be closed cleanly)."""
    if threading.current_thread() is not threading.main_thread():
        yield
        return
    old = signal.signal(signal.SIGINT, lambda signum, frame: pending.append(signum))
    try:
        yield
    finally:
        signal.signal(signal.SIGINT, old)


def _start_preloaded_forkserver() -> bool:
    """Start the server the embedded cluster's workers fork from: it imports epc_ros and Dask
    and loads the compiled kernels once (:data:`PRELOAD`; in the background, while this
    process goes on), instead of each worker being a fresh interpreter that does all that
    (1-3 s of CPU per worker). It starts with SIGINT blocked, then ignores it, and so does
    every worker forked from it. False where forkserver is unavailable (then Dask's default, spawn)."""
    import multiprocessing
    import multiprocessing.forkserver
    import multiprocessing.resource_tracker

    if "forkserver" not in multiprocessing.get_all_start_methods():
        return False
    multiprocessing.get_context("forkserver").set_forkserver_preload(["distributed", PRELOAD])
    # SIGINT is held for this process meanwhile (a Ctrl-C is delivered once the server runs, not
    # lost, as with SIGINT ignored, nor cutting its start in half) and blocked while the server is
    # spawned: a blocked signal is inherited across exec, until PRELOAD ignores it. The resource
    # tracker the server needs is started first: it blocks SIGINT for its own child and unblocks
    # it after, which must not happen while the server is spawned.
    pending: list[int] = []
    in_main = threading.current_thread() is threading.main_thread()
    with _sigint_held(pending):
        multiprocessing.resource_tracker.ensure_running()
        if in_main:
            signal.pthread_sigmask(signal.SIG_BLOCK, {signal.SIGINT})
        try:
            multiprocessing.forkserver.ensure_running()
        finally:
            if in_main:
                signal.pthread_sigmask(signal.SIG_UNBLOCK, {signal.SIGINT})  # into pending, if any
    for signum in pending:
        os.kill(os.getpid(), signum)
    return True


@contextmanager
def local_client(workers: int | None = None, *, dashboard: str | None = None) -> Iterator[Any]:
    """An embedded ``LocalCluster`` on loopback: ``workers`` processes (default: one per
    core) of one thread each, forked from a preloaded server, ignoring SIGINT; the dashboard
    only if ``dashboard`` (e.g. ``127.0.0.1:8787``)."""
    forked = _start_preloaded_forkserver()  # first: its imports overlap with Dask's here
    import dask
    from distributed import Client, LocalCluster

    n = workers or cores()
    options: dict[str, object] = {
        # The workers' statistical profiler (a stack sample every 10 ms) costs about 10 % of
        # their CPU here and is seen only on the dashboard.
        "distributed.worker.profile.enabled": dashboard is not None,
        **({"distributed.worker.multiprocessing-method": "forkserver"} if forked else {}),
    }
    with dask.config.set(options):
        pending: list[int] = []
        # Ctrl-C while the cluster starts takes effect once it has started (spawned workers
        # inherit SIGINT ignored from here instead, and Ctrl-C is lost meanwhile).
        with _sigint_held(pending) if forked else _sigint_ignored():
            try:
                # Without a dashboard the scheduler still serves its HTTP endpoints (health,
                # metrics): on a free loopback port, not on 8787 (taken by any other cluster).
                http = {} if dashboard else {"dashboard": False, "dashboard_address": "127.0.0.1:0"}
                cluster = LocalCluster(n_workers=n, threads_per_worker=1, processes=True, host="127.0.0.1",
                                       dashboard_address=dashboard, silence_logs=logging.CRITICAL,
                                       scheduler_kwargs=http)
            except Exception as exc:
                raise EngineError(f"cannot start a local Dask cluster: {exc}") from None
        try:
            if pending:
                raise KeyboardInterrupt
            with Client(cluster) as client:
                yield client
        finally:
            cluster.close()


@contextmanager
def remote_client(address: str, *, timeout: float = 30.0) -> Iterator[Any]:
    """A client of the existing Dask scheduler at ``address`` (``tcp://HOST:PORT``), once it
    has at least one worker (waits up to ``timeout`` [s])."""
    from distributed import Client

    try:
        client = Client(address, timeout=timeout)
    except Exception as exc:
        raise EngineError(f"cannot connect to the Dask scheduler {address}: {exc}") from None
    try:
        try:
            client.wait_for_workers(1, timeout=timeout)
        except Exception:
            raise EngineError(f"the Dask scheduler {address} has no workers (waited {timeout:g} s)") from None
        yield client
    finally:
        client.close()
