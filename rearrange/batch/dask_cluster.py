"""The Dask executor: the same tasks on an existing ``distributed`` cluster.

Tasks go to the cluster in groups (:data:`MAX_GROUP` at most, a few groups per worker
thread), each group one ``client.submit`` of :func:`rearrange.batch.pool.run_isolated_group`:
a Dask task costs a few milliseconds of scheduling and transfer whatever it holds, which on
small instances was a third of the solve time.  The Dask worker hands each task of the
group to a worker process of its own (one per Dask worker thread, started once,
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
from collections import deque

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


#: Dask settings for a cluster whose processes share a few cores with the solves (a
#: ``LocalCluster`` on a laptop, a scheduler on a worker machine).  With Dask's defaults an
#: idle cluster of a scheduler and two one-thread workers took 12-13 % of a core on this
#: 2-core machine (its event-loop tick every 20 ms in every server, the workers' sampling
#: profiler every 10 ms, the system monitor every 0.5 s, work stealing every 0.1 s), taken
#: from the solves all batch long; with these 3-4 %.  The cluster's own settings, not the
#: client's: set them where the scheduler and workers start, e.g.
#: ``with dask.config.set(SMALL_MACHINE): LocalCluster(...)``, or in ``~/.config/dask/``.
#: (A batch's tasks are whole solves of milliseconds to minutes, so none of them is needed
#: at that rate: no task is small enough for work stealing to pay, and a worker blocked
#: for 1 s is no event.)
SMALL_MACHINE = {
    "distributed.admin.tick.interval": "1s",
    "distributed.admin.system-monitor.interval": "5s",
    "distributed.worker.profile.enabled": False,
    "distributed.scheduler.work-stealing": False,
}

#: Tasks of one Dask task at most: enough to make the scheduler's cost per task small,
#: few enough that a group that has to run again (its Dask worker died) is little work.
MAX_GROUP = 16
#: Groups per worker thread the tasks still to send are cut into at least, so that the
#: cluster balances them (a long instance does not hold a whole share of the batch).
GROUPS_PER_THREAD = 4


def group_sizes(n: int, threads: int) -> list[int]:
    """Sizes of the groups ``n`` tasks are sent in: guided self-scheduling (Polychronopoulos
    & Kuck 1987), each group a ``GROUPS_PER_THREAD * threads``-th of the tasks not yet
    grouped, at most :data:`MAX_GROUP`.  The groups shrink towards the end of the batch,
    so the last ones are single tasks and no worker idles while another finishes a long
    group: with equal groups of 16, the batch ended up to a whole group's time after one
    worker had run out of work.

    >>> group_sizes(40, 2)
    [5, 4, 3, 3, 3, 2, 2, 2, 2, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1, 1]
    """
    sizes = []
    share = max(1, threads) * GROUPS_PER_THREAD
    while n > 0:
        size = min(MAX_GROUP, max(1, n // share))
        sizes.append(size)
        n -= size
    return sizes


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
        self.futures: dict = {}  # key -> the tids of its group, in order
        self.attempt: dict = {}
        self.queued: list = []  # (tid, payload) submitted, not yet sent
        self.answers: deque = deque()  # (tid, outcome) of finished groups, not yet taken
        # with_results: the client fetches each result in the background as its task
        # finishes; fetching them one by one in next_done() cost a round trip to a worker
        # per task (about 10 ms: a third more than the local pool on small mazes)
        self.stream = as_completed(with_results=True, raise_errors=False)

    def submit(self, tid, payload: dict) -> None:
        self.attempt[tid] = self.attempt.get(tid, 0) + 1
        self.queued.append((tid, payload))

    def _send(self) -> None:
        """The queued tasks to the cluster, cut into groups."""
        from rearrange.batch.pool import run_group, run_isolated_group

        threads = sum(self.client.nthreads().values())
        i = 0
        for size in group_sizes(len(self.queued), threads):
            group = self.queued[i:i + size]
            i += size
            tids = [tid for tid, _ in group]
            # the key names each task and attempt of the group: "...-3.1_4.1_5.2"
            name = "_".join(f"{tid}.{self.attempt[tid]}" for tid in tids)
            fut = self.client.submit(run_isolated_group if self.isolate else run_group,
                                     [p for _, p in group], pure=False,
                                     key=f"rearrange-batch-{self.run}-{name}")
            self.futures[fut.key] = tids
            self.stream.add(fut)
        self.queued = []

    def next_done(self):
        if self.queued:
            self._send()
        while not self.answers:
            fut, outcomes = next(self.stream)
            tids = self.futures.pop(fut.key)
            try:
                if fut.status == "error":
                    crash = Crash(_crash_text(fut.exception()))
                    self.answers.extend((tid, crash) for tid in tids)
                elif fut.status == "cancelled":
                    crash = Crash("the task was cancelled on the cluster")
                    self.answers.extend((tid, crash) for tid in tids)
                else:
                    self.answers.extend(
                        (tid, Crash(*out["crash"]) if "crash" in out else out)
                        for tid, out in zip(tids, outcomes))
            finally:
                fut.release()
        return self.answers.popleft()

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
