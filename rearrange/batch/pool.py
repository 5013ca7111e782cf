"""The local executor: a pool of worker processes, each importing the package once.

Unlike :class:`concurrent.futures.ProcessPoolExecutor`, whose pool breaks as a whole when
one worker dies, every worker here has its own pipe and runs one task at a time, so the
pool knows which task a dead worker held: that task is reported ``crashed`` (and retried
by the runner), a fresh worker takes the dead one's place, and the other workers go on.

The Dask executor uses one such pool of one worker inside each Dask worker thread
(:func:`run_isolated`), so that a task there has the same memory share, hard stop and
crash handling as here.

Workers are started with ``spawn`` (a clean interpreter: nothing inherited from a parent
that may hold threads, e.g. a Dask client) and ignore Ctrl-C, which the parent handles.
"""
from __future__ import annotations

import multiprocessing as mp
import os
import signal
import threading
import time
from collections import deque
from dataclasses import dataclass
from multiprocessing.connection import wait

from rearrange.errors import RearrangeError


@dataclass
class Crash:
    """A task whose worker process died before it could answer (``status`` "crashed"), or
    was stopped at the hard stop because it overran its time limit ("limit")."""

    message: str
    status: str = "crashed"


def hard_stop(time_limit: float | None) -> float | None:
    """Seconds after which a task's worker is killed: a solve that does not stop at its
    own budget must not hold the batch up (twice the limit, and 10 s for the checker)."""
    return None if time_limit is None else 2 * float(time_limit) + 10.0


def _worker_main(conn) -> None:
    signal.signal(signal.SIGINT, signal.SIG_IGN)
    from rearrange.batch.worker import run_task

    # a pipe the pool has closed (the batch ended, or gave up on this worker) ends the
    # worker quietly: a send into it raises BrokenPipeError, which would otherwise print
    # a traceback as the worker exits
    try:
        conn.send("ready")
        while True:
            try:
                msg = conn.recv()
            except (EOFError, OSError):
                return
            if msg is None:
                return
            tid, payload = msg
            conn.send((tid, run_task(payload)))
    except (BrokenPipeError, OSError):
        return


class _Worker:
    def __init__(self, ctx):
        self.conn, child = ctx.Pipe()
        self.proc = ctx.Process(target=_worker_main, args=(child,), daemon=True,
                                name="rearrange-batch-worker")
        me = mp.current_process()._config
        daemonic = me.get("daemon")
        if daemonic:
            # inside a Dask worker (itself a daemonic process), which runs each task in a
            # worker of its own: multiprocessing refuses a daemon children only to keep it
            # from orphaning them, and ours exit when their pipe closes
            me["daemon"] = False
        try:
            self.proc.start()
        finally:
            if daemonic:
                me["daemon"] = daemonic
        child.close()
        self.busy = None  # (tid, payload) while running a task
        self.ready = False  # True once it has imported the package
        self.stop = None  # seconds the busy task may run before the hard stop
        self.deadline = None  # monotonic time of the busy task's hard stop
        self.stopped = None  # the hard stop's message once it has killed the process


def exit_text(code: int | None) -> str:
    if code is None:
        return "worker lost"
    if code < 0:
        try:
            name = signal.Signals(-code).name
        except ValueError:
            name = f"signal {-code}"
        return f"worker process killed by {name}"
    return f"worker process exited with code {code}"


class LocalPool:
    """``submit(tid, payload)`` queues a task, ``next_done()`` blocks for the next
    ``(tid, outcome)``: the worker's answer, or a :class:`Crash`.

    ``on_start(tid, pid)`` (optional) is called when a task is handed to a worker.
    """

    def __init__(self, jobs: int, on_start=None):
        self.ctx = mp.get_context("spawn")
        self.jobs = max(1, int(jobs))
        self.on_start = on_start
        self.pending: deque = deque()
        self.done: deque = deque()
        self.workers = [_Worker(self.ctx) for _ in range(self.jobs)]

    def submit(self, tid, payload: dict) -> None:
        self.pending.append((tid, payload))
        self._dispatch()

    def _dispatch(self) -> None:
        for w in self.workers:
            if w.busy is None and self.pending:
                tid, payload = self.pending.popleft()
                w.busy = (tid, payload)
                w.stop = hard_stop(payload.get("time_limit"))
                w.deadline = self._deadline(w)
                try:
                    w.conn.send((tid, payload))
                except (BrokenPipeError, OSError):
                    pass  # the worker is dead already: its sentinel says so below
                if self.on_start is not None:
                    self.on_start(tid, w.proc.pid)

    def next_done(self):
        while not self.done:
            busy = [w for w in self.workers if w.busy is not None]
            if not busy:
                raise RuntimeError("next_done() with nothing submitted")
            deadlines = [w.deadline for w in busy if w.deadline is not None]
            timeout = max(0.0, min(deadlines) - time.monotonic()) if deadlines else None
            ready = set(wait([w.conn for w in busy] + [w.proc.sentinel for w in busy],
                             timeout))
            for w in busy:
                if (w.deadline is not None and time.monotonic() > w.deadline
                        and not w.stopped and not w.conn.poll()):
                    w.stopped = (f"killed at the hard stop, {w.stop:g} s after it started "
                                 "(twice its time limit + 10 s)")
                    w.proc.kill()
            for w in busy:
                if w.conn in ready or w.proc.sentinel in ready:
                    self._collect(w)
            self._dispatch()
        return self.done.popleft()

    @staticmethod
    def _deadline(w: _Worker):
        """The hard stop counts from when the task can start: the worker has its imports."""
        if w.busy is None or not w.ready or w.stop is None:
            return None
        return time.monotonic() + w.stop

    def _collect(self, w: _Worker) -> None:
        try:
            while w.conn.poll():
                msg = w.conn.recv()
                if msg == "ready":
                    w.ready = True
                    w.deadline = self._deadline(w)
                    continue
                tid, outcome = msg
                w.busy = None
                self.done.append((tid, outcome))
                if w.stopped:  # it answered as it was being killed: the answer stands
                    self._replace(w)
                return
        except (EOFError, OSError):
            w.proc.join(timeout=10)  # the pipe closed: the process is on its way out
        if w.proc.is_alive():
            return
        w.proc.join()
        if not w.ready and not w.stopped:
            # not a task's crash: no worker can start, so retrying would only loop
            raise RearrangeError(
                f"a batch worker could not start ({exit_text(w.proc.exitcode)}); a script "
                "that runs a batch must guard its main code with "
                "`if __name__ == \"__main__\":` (workers are spawned)")
        tid, _ = w.busy
        self.done.append((tid, Crash(w.stopped, "limit") if w.stopped
                          else Crash(exit_text(w.proc.exitcode))))
        self._replace(w)

    def _replace(self, w: _Worker) -> None:
        w.proc.join()
        w.conn.close()
        self.workers[self.workers.index(w)] = _Worker(self.ctx)

    def worker_pids(self) -> list[int]:
        return [w.proc.pid for w in self.workers]

    def close(self, kill: bool = False) -> None:
        for w in self.workers:
            if kill:
                w.proc.kill()
            else:
                try:
                    w.conn.send(None)
                except (BrokenPipeError, OSError):
                    pass
        for w in self.workers:
            w.proc.join(timeout=5)
            if w.proc.is_alive():
                w.proc.kill()
                w.proc.join()
            w.conn.close()


def default_jobs() -> int:
    """The cores this process may run on."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:
        return os.cpu_count() or 1


_LOCAL = threading.local()


def run_isolated(payload: dict) -> dict:
    """Run one task in this thread's own worker process (started on first use, replaced
    when it dies): the worker's answer, or ``{"crash": [message, status]}``.  Used inside a
    Dask worker, whose process must not be the one a memory limit or a crash hits."""
    pool = getattr(_LOCAL, "pool", None)
    if pool is None:
        pool = _LOCAL.pool = LocalPool(1)
    pool.submit(0, payload)
    _, outcome = pool.next_done()
    if isinstance(outcome, Crash):
        return {"crash": [outcome.message, outcome.status]}
    return outcome


def run_isolated_group(payloads: list) -> list:
    """:func:`run_isolated` for each of several tasks in turn: one Dask task for a group
    of small ones, whose answers (or crashes) are each their own."""
    return [run_isolated(p) for p in payloads]


def run_group(payloads: list) -> list:
    """:func:`~rearrange.batch.worker.run_task` for each of several tasks, in this thread
    (the Dask executor without isolation)."""
    from rearrange.batch.worker import run_task

    return [run_task(p) for p in payloads]
