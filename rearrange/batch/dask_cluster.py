"""The Dask executor: the same tasks on an existing ``distributed`` cluster.

Each task is one ``client.submit`` of :func:`rearrange.batch.pool.run_isolated`: the Dask
worker hands it to a worker process of its own (one per Dask worker thread, started once,
importing the package once), so a task has the same memory share, hard stop and crash
handling as in the local pool, and a solve that runs out of memory or crashes never takes
the Dask worker (its heartbeats, its other tasks) down with it.  The runner above sees the
same ``(tid, outcome)`` stream as from :class:`~rearrange.batch.pool.LocalPool`, so
records, resume and retries are the same.  A Dask worker that dies itself is first handled
by the scheduler, which runs its tasks again elsewhere (its ``allowed-failures``
setting); a task that has killed that many workers comes back as ``KilledWorker`` and
becomes a crash here, which the runner retries up to ``--retries`` times.

Dask is an optional extra: ``pip install 'rearrange[dask]'`` (``dask`` and
``distributed``).
"""
from __future__ import annotations

import uuid

from rearrange.batch.pool import Crash
from rearrange.errors import RearrangeError


def _client(scheduler):
    try:
        from distributed import Client
    except ImportError:
        raise RearrangeError("--scheduler needs Dask: pip install dask distributed") from None
    if not isinstance(scheduler, str):
        return scheduler, False  # a Client (or a cluster) given by the caller
    try:
        return Client(scheduler, timeout="20s"), True
    except (OSError, TimeoutError) as exc:
        raise RearrangeError(f"--scheduler {scheduler}: cannot connect: {exc}") from None


class DaskExecutor:
    """``submit(tid, payload)`` / ``next_done()`` on a Dask cluster (an address such as
    ``tcp://host:8786``, a ``distributed.Client`` or a cluster object).  ``isolate=False``
    runs the tasks in the Dask workers' own threads instead (no memory share, no hard
    stop: a crash takes the Dask worker down and is left to the scheduler); measured on
    this machine, the isolation costs nothing visible."""

    def __init__(self, scheduler, isolate: bool = True):
        from distributed import as_completed

        self.isolate = isolate

        if hasattr(scheduler, "scheduler_address") and not hasattr(scheduler, "submit"):
            scheduler = scheduler.scheduler_address  # a cluster: connect a client to it
        self.client, self.owned = _client(scheduler)
        self.run = uuid.uuid4().hex[:8]  # keys unique across runs on one cluster
        self.futures: dict = {}
        self.attempt: dict = {}
        # with_results: the client fetches each result in the background as its task
        # finishes; fetching them one by one in next_done() cost a round trip to a worker
        # per task (about 10 ms: a third more than the local pool on small mazes)
        self.stream = as_completed(with_results=True, raise_errors=False)

    def submit(self, tid, payload: dict) -> None:
        from rearrange.batch.pool import run_isolated
        from rearrange.batch.worker import run_task

        n = self.attempt[tid] = self.attempt.get(tid, 0) + 1
        fut = self.client.submit(run_isolated if self.isolate else run_task, payload,
                                 pure=False,
                                 key=f"rearrange-batch-{self.run}-{tid}-{n}")
        self.futures[fut.key] = tid
        self.stream.add(fut)

    def next_done(self):
        fut, outcome = next(self.stream)
        tid = self.futures.pop(fut.key)
        try:
            if fut.status == "error":
                exc = fut.exception()
                return tid, Crash(_crash_text(exc))
            if fut.status == "cancelled":
                return tid, Crash("the task was cancelled on the cluster")
            if "crash" in outcome:
                return tid, Crash(*outcome["crash"])
            return tid, outcome
        finally:
            fut.release()

    def close(self, kill: bool = False) -> None:
        for key in list(self.futures):
            self.futures.pop(key, None)
        if self.owned:
            self.client.close()


def _crash_text(exc) -> str:
    name = type(exc).__name__
    if name == "KilledWorker":
        return "the workers running it died (Dask: KilledWorker)"
    return f"the task failed on the cluster: {name}: {exc}"
