"""The work of one task, inside a worker process (local pool or Dask worker).

:func:`run_task` loads the instance, solves it through :func:`rearrange.solve`, replays
the plan with the system's checker (the one ``rearrange check`` uses) and returns the
record with the plan.  Everything that can go wrong with one instance becomes a record:
bad input is ``error`` with the one-line message, running out of the memory share is
``memory``, an unexpected exception is ``exception``.  Only the death of the process
itself cannot be reported from here; the executor turns it into ``crashed``.

The memory share (``memory_limit_mb``) is enforced by the operating system: the soft data
limit (``RLIMIT_DATA``: the heap and private mappings, what the searches allocate; the
limit :mod:`rearrange.memory` sets for ``rearrange solve``) of the worker process is set,
for the duration of the task, to the data the process holds when the task starts plus the
share, so an allocation beyond it fails (``MemoryError``, which the registry reports as
``Status.LIMIT`` with ``limit: "memory"``) instead of swapping the machine.
A worker imports each system's modules once (:func:`warm_up`, on its first instance of
that kind), before the share is measured and outside the task's timings, so no task pays
for, or is charged with, the imports.
"""
from __future__ import annotations

import hashlib
import json
import resource
import time

_WARM: set = set()


def warm_up(kind: str | None = None) -> float:
    """Import a kind's adapter and method modules, once per process (a worker runs many
    tasks); the seconds it took (0 when they were imported already)."""
    if kind is None or kind in _WARM:
        return 0.0
    t = time.perf_counter()
    from rearrange.systems import SYSTEMS, methods

    if kind in SYSTEMS:
        for m in methods(kind):
            try:
                m.resolve()
            except ImportError:
                pass  # an optional dependency: the task that needs it reports it
        # the grid labeller imports scipy only once a search has labelled many grids:
        # here, before the task's memory share is set, not in the middle of its search
        from rearrange.geometry.label import preload
        preload()
    _WARM.add(kind)
    return time.perf_counter() - t


def _warm_readers() -> None:
    """The instance readers of every kind, before the first task is timed."""
    if "readers" in _WARM:
        return
    import importlib
    import pkgutil

    import rearrange.io

    for mod in pkgutil.iter_modules(rearrange.io.__path__):
        importlib.import_module(f"rearrange.io.{mod.name}")
    _WARM.add("readers")


def run_task(payload: dict) -> dict:
    """``{"record": {...}, "plan": plan dict or None}`` for one task payload
    (:meth:`rearrange.batch.tasks.Task.payload`).  Wall and CPU time cover loading,
    solving and checking; the first import of a system's modules is not charged."""
    _warm_readers()
    limit = payload.get("memory_limit_mb")
    wall0, cpu0 = time.perf_counter(), time.process_time()
    record = base_record(payload)
    plan, saved, warm = None, None, [0.0, 0.0]
    try:
        inst = load_instance(payload)
        record["kind"] = inst.kind
        c = time.process_time()
        warm[0] = warm_up(inst.kind)
        warm[1] = time.process_time() - c
        saved = _limit_memory(limit) if limit else None
        _reset_peak()
        plan = _solve(inst, payload, record)
    except MemoryError:
        plan = None
        record.update(status="memory", error=f"memory limit of {limit:g} MB reached"
                      if limit else "out of memory")
    except Exception as exc:  # noqa: BLE001 - every failure of one instance is a record
        from rearrange.errors import RearrangeError

        plan = None
        if isinstance(exc, RearrangeError):
            record.update(status="error", error=str(exc))
        else:
            record.update(status="exception", error=f"{type(exc).__name__}: {exc}")
    finally:
        if saved is not None:
            resource.setrlimit(resource.RLIMIT_DATA, saved)
    if record["status"] == "limit" and record["counters"].get("limit") == "memory":
        plan = None
        record.update(status="memory", plan_sha256=None, error=f"memory limit of {limit:g} MB reached"
                      if limit else "out of memory")
    record["wall"] = round(time.perf_counter() - wall0 - warm[0], 6)
    record["cpu"] = round(time.process_time() - cpu0 - warm[1], 6)
    record["peak_mb"] = _peak_mb()
    return {"record": record, "plan": plan}


def base_record(payload: dict) -> dict:
    """The fields every record has, in the order every record has them."""
    return {"id": payload["id"], "file": payload.get("file"), "level": payload.get("level"),
            "kind": None, "method": payload.get("method"), "options": payload.get("options"),
            "seed": payload.get("seed"), "time_limit": payload.get("time_limit"),
            "memory_limit_mb": payload.get("memory_limit_mb"), "key": payload["key"],
            "status": None, "plan_length": None, "plan_sha256": None, "check": None,
            "counters": {}, "times": {}, "error": None}


def load_instance(payload: dict):
    """The task's instance: from its dict, its JSON file, or a level of its collection."""
    from rearrange.errors import InstanceError

    data, source = payload.get("data"), payload.get("file") or payload["id"]
    if data is None and payload.get("level") is not None:
        from rearrange.io.xsb import level_to_instance, read_collection

        credit, levels = read_collection(source)
        k = int(payload["level"])
        if not 1 <= k <= len(levels):
            raise InstanceError(source, f"level {k}", f"the file has {len(levels)} level(s)")
        title, rows = levels[k - 1]
        data = level_to_instance(rows, title, note=credit, source=source)
        source = f"{source}: level {title}"
    elif data is None and source.endswith(".xsb"):
        from rearrange.io.xsb import read_levels

        if not read_levels(source):
            raise InstanceError(source, None, "no Sokoban level in the file")
    from rearrange.io import load, load_data

    return load(source) if data is None else load_data(data, source)


def _solve(inst, payload: dict, record: dict):
    import rearrange
    from rearrange.systems import adapter

    ad = adapter(inst.kind)
    record["method"] = payload.get("method") or ad.DEFAULT_METHOD
    result = rearrange.solve(inst, record["method"], time_limit=payload.get("time_limit"),
                             seed=payload.get("seed") or 0, **(payload.get("options") or {}))
    plan = rearrange.plan_to_dict(inst, result)
    record["status"] = result.status.value
    from rearrange.io.plans import check, is_timing

    for k, v in sorted(result.stats.items()):
        if is_timing(k) and isinstance(v, (int, float)):  # timings vary run to run
            record["times"][k] = round(v, 6)
        elif isinstance(v, (int, float, str, bool)) or v is None:
            record["counters"][k] = v
    if result:
        record["plan_length"] = plan_length(plan)
        record["check"] = str(check(inst, plan, payload["id"]))  # as `rearrange check`
    record["plan_sha256"] = plan_digest(plan)
    return plan


def plan_length(plan: dict) -> int | None:
    """Steps of a plan in its system's unit: moves (push), steps (multirobot), actions
    (pebble)."""
    if isinstance(plan.get("moves"), str):
        return sum(ch.lower() in "lurd" for ch in plan["moves"])
    for key in ("steps", "actions"):
        if isinstance(plan.get(key), list):
            return len(plan[key])
    return None


def plan_digest(plan: dict) -> str:
    """SHA-256 of the plan file without its timings (``rearrange solve --no-timings``):
    equal digests, the same plan file byte for byte."""
    from rearrange.io.plans import without_timings

    text = json.dumps(without_timings(plan), sort_keys=True)
    return hashlib.sha256(text.encode()).hexdigest()


def _data_bytes() -> int | None:
    """The process's data segment (``VmData``: heap and private mappings), Linux."""
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmData:"):
                    return int(line.split()[1]) * 1024
    except (OSError, ValueError, IndexError):
        pass
    return None


def _limit_memory(limit_mb: float):
    """Cap the data segment at what the process holds now plus the share; returns the old
    limits, to be put back."""
    saved = resource.getrlimit(resource.RLIMIT_DATA)
    now = _data_bytes()
    if now is None:
        return None
    cap = now + int(limit_mb * 2 ** 20)
    hard = saved[1]
    if hard != resource.RLIM_INFINITY:
        cap = min(cap, hard)
    resource.setrlimit(resource.RLIMIT_DATA, (cap, hard))
    return saved


def _reset_peak() -> None:
    """Linux: start the peak-resident counter (VmHWM) afresh, so the record's peak is this
    task's, not the worker's since it started."""
    try:
        with open("/proc/self/clear_refs", "w") as fh:
            fh.write("5")
    except OSError:
        pass


def _peak_mb() -> float:
    try:
        with open("/proc/self/status") as fh:
            for line in fh:
                if line.startswith("VmHWM:"):
                    return round(int(line.split()[1]) / 1024, 1)
    except OSError:
        pass
    return round(resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024, 1)
