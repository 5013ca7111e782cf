"""The batch runner: tasks in, one record per task out, whichever executor runs them.

The runner owns everything that must not depend on the executor: which tasks are still to
do (``resume``), retries after a crash or a memory overrun, writing records and plans,
the progress bar.  Executors (:class:`~rearrange.batch.pool.LocalPool`,
:class:`~rearrange.batch.dask_cluster.DaskExecutor`) only run payloads and report
``(tid, outcome)``.  Since each task is solved on its own, from its own seed, the records
(timings aside) and the plans are the same for any executor and any number of workers.
"""
from __future__ import annotations

import json
import time
from pathlib import Path

from rearrange.batch.pool import Crash
from rearrange.batch.records import SOLVED, RecordWriter, latest_by_key, read_records
from rearrange.batch.tasks import Task, check_unique, plan_file_name
from rearrange.errors import RearrangeError

#: outcomes that are retried: the instance may well succeed on a fresh worker
RETRIED = ("crashed", "memory")


def run_batch(tasks: list[Task], out=None, *, jobs: int | None = None, scheduler=None,
              resume: bool = False, plans_dir=None, retries: int = 1,
              progress: bool = False, keep_plans: bool = False, on_start=None,
              on_record=None, overwrite: bool = False, no_timings: bool = False) -> list[dict]:
    """Solve every task; return one record per task, in the order of ``tasks``.

    ``out``: the JSON Lines results file, appended to as each task finishes (it must not
    exist unless ``resume``); ``jobs``: local worker processes (default: the cores);
    ``scheduler``: a Dask scheduler address (``tcp://host:8786``), ``Client`` or cluster
    instead of the local pool; ``resume``: skip the tasks whose key has a record in
    ``out`` already; ``plans_dir``: write each plan file there (``plan_file`` in the
    record); ``retries``: how many more times a task that crashed its worker or ran out
    of memory is run; ``keep_plans``: also return each plan dict under ``"plan"`` (never
    written to ``out``); ``on_start(task, pid)``: called when the local pool hands a task
    to a worker; ``on_record(record)``: called as each record is written; ``overwrite``:
    start ``out`` afresh (the benchmarks' raw records, rewritten by every run);
    ``no_timings``: plan files without their timing stats (byte-identical across runs).

    A task still running twice its time limit + 10 s after it started is stopped (its
    worker process is killed, on Dask too): status ``limit``, not retried.
    """
    check_unique(tasks)
    if retries < 0:
        raise RearrangeError(f"--retries must be 0 or more, not {retries}")
    done: dict[str, dict] = {}
    if out is not None:
        out = Path(out)
        if overwrite and out.exists():
            out.unlink()
        if resume and out.exists():
            done = latest_by_key(read_records(out, repair=True))
        elif out.exists() and out.stat().st_size and not resume:
            raise RearrangeError(f"{out}: exists already (--resume continues it; remove it "
                                 "to start afresh)")
    by_tid = dict(enumerate(tasks))
    todo = [tid for tid, t in by_tid.items() if t.key not in done]
    records: dict[int, dict] = {tid: done[t.key] for tid, t in by_tid.items() if t.key in done}
    plans: dict[int, dict | None] = {}
    if plans_dir is not None:
        Path(plans_dir).mkdir(parents=True, exist_ok=True)
    writer = RecordWriter(out) if out is not None else None
    executor = _executor(jobs, scheduler, on_start, by_tid) if todo else None
    bar = _Bar(len(todo), progress)
    attempts = {tid: 0 for tid in todo}
    failures: dict[int, list[str]] = {tid: [] for tid in todo}
    try:
        for tid in todo:
            assert executor is not None  # made whenever there is a task to do
            attempts[tid] += 1
            executor.submit(tid, by_tid[tid].payload())
        left = len(todo)
        while left:
            assert executor is not None
            tid, outcome = executor.next_done()
            task = by_tid[tid]
            record, plan = _record_of(task, outcome)
            if record["status"] in RETRIED and attempts[tid] <= retries:
                failures[tid].append(f"{record['status']}: {record['error']}")
                attempts[tid] += 1
                executor.submit(tid, task.payload())
                continue
            record["attempts"] = attempts[tid]
            record["failures"] = failures[tid]
            if plans_dir is not None and plan is not None:
                from rearrange.io.files import write_json_atomic

                path = Path(plans_dir) / plan_file_name(task.id)
                if no_timings:
                    from rearrange.io.plans import without_timings

                    plan = without_timings(plan)
                write_json_atomic(path, plan)
                record["plan_file"] = str(path)
            if writer is not None:
                writer.write(record)
            records[tid] = record
            if keep_plans:
                plans[tid] = plan
            left -= 1
            bar.update(record)
            if on_record is not None:
                on_record(record)
    except BaseException:
        if executor is not None:
            executor.close(kill=True)
            executor = None
        raise
    finally:
        bar.close()
        if writer is not None:
            writer.close()
        if executor is not None:
            executor.close()
    result = [records[tid] for tid in by_tid]
    if keep_plans:
        result = [dict(r, plan=plans.get(tid, _plan_from_file(r))) for tid, r in
                  zip(by_tid, result)]
    return result


def _executor(jobs, scheduler, on_start, by_tid):
    if scheduler is not None:
        from rearrange.batch.dask_cluster import DaskExecutor

        return DaskExecutor(scheduler)
    from rearrange.batch.pool import LocalPool, default_jobs

    hook = None if on_start is None else (lambda tid, pid: on_start(by_tid[tid], pid))
    n = default_jobs() if jobs is None else int(jobs)
    if n < 1:
        raise RearrangeError(f"--jobs must be at least 1, not {n}")
    return LocalPool(min(n, len(by_tid)), on_start=hook)


def _record_of(task: Task, outcome) -> tuple[dict, dict | None]:
    if isinstance(outcome, Crash):
        from rearrange.batch.worker import base_record

        record = base_record(task.payload())
        record.update(status=outcome.status, error=outcome.message, wall=None, cpu=None,
                      peak_mb=None)
        return record, None
    return outcome["record"], outcome["plan"]


def _plan_from_file(record: dict):
    path = record.get("plan_file")
    if path and Path(path).exists():
        return json.loads(Path(path).read_text())
    return None


class _Bar:
    """done / total, solved so far, rate and ETA, on a terminal only."""

    def __init__(self, total: int, enabled: bool):
        from rearrange.progress import Progress

        self.bar = Progress(total, "batch", quiet=not enabled)
        self.total, self.done, self.solved = total, 0, 0
        self.t0 = time.perf_counter()

    def update(self, record: dict) -> None:
        self.done += 1
        self.solved += record.get("status") in SOLVED
        el = time.perf_counter() - self.t0
        rate = self.done / el if el > 0 else 0.0
        eta = (self.total - self.done) / rate if rate else 0.0
        self.bar.update(1, f"solved {self.solved}  {rate:.1f}/s  ETA {eta:.0f}s")

    def close(self) -> None:
        self.bar.close()
