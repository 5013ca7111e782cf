"""``rearrange batch``: the local pool and a real Dask cluster give the same records; a
worker killed mid-run costs nothing; an interrupted run resumes; bad input and a memory
overrun are records and the batch goes on.  Every plan obtained is replayed."""
from __future__ import annotations

import json
import os
import re
import shutil
import signal
import threading
import time
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import rearrange
from rearrange import cli
from rearrange.batch import Task, read_records, run_batch

ROOT = Path(__file__).resolve().parents[1]
PUSH = ROOT / "instances" / "push"
QUICK = ["p2_linear", "p3_linear", "chain_double_push", "infeasible", "fig8_contact_mode"]
#: the fields that must not depend on the executor or the number of workers
OUTCOME = ("id", "key", "kind", "method", "status", "plan_length", "plan_sha256", "check",
           "counters", "error")


def make_tasks() -> list[Task]:
    tasks = [Task(f"push/{n}", file=str(PUSH / f"{n}.json"), time_limit=120) for n in QUICK]
    # A* (optimal, so the same plan every run): the one whose worker is killed mid-run
    tasks.insert(3, Task("push/p4_eps_linear:astar", file=str(PUSH / "p4_eps_linear.json"),
                         method="astar", time_limit=120))
    return tasks


SLOW = 3


def outcomes(records) -> dict:
    return {r["key"]: {k: r[k] for k in OUTCOME} for r in records}


def replay_all(records) -> None:
    """The test's own replay of every plan file, beside the record's verdict."""
    for r in records:
        if r["status"] in ("solved", "optimal"):
            assert r["check"] == "valid", r
            plan = json.loads(Path(r["plan_file"]).read_text())
            assert rearrange.check(rearrange.load(r["file"]), plan), r["id"]


@pytest.fixture(scope="module")
def cluster():
    distributed = pytest.importorskip("distributed")
    import dask

    from rearrange.batch.dask_cluster import SMALL_MACHINE

    # the settings docs/batch.md gives for a cluster sharing its cores with the solves
    with dask.config.set(SMALL_MACHINE), distributed.LocalCluster(n_workers=2, threads_per_worker=1, processes=True,
                                  host="127.0.0.1", dashboard_address=None) as c:
        yield c


@pytest.fixture(scope="module")
def reference(tmp_path_factory):
    """The local pool, two workers."""
    d = tmp_path_factory.mktemp("reference")
    records = run_batch(make_tasks(), d / "r.jsonl", jobs=2, plans_dir=d / "plans",
                        no_timings=True)
    replay_all(records)
    return records


def test_the_dask_cluster_gives_the_pool_s_records(reference, cluster, tmp_path):
    out = tmp_path / "dask.jsonl"
    records = run_batch(make_tasks(), out, scheduler=cluster.scheduler_address,
                        plans_dir=tmp_path / "plans", no_timings=True)
    replay_all(records)
    assert outcomes(records) == outcomes(reference)
    for mine, ref in zip(records, reference):  # the plan files, byte for byte
        assert Path(mine["plan_file"]).read_bytes() == Path(ref["plan_file"]).read_bytes()
    assert outcomes(read_records(out)) == outcomes(reference)  # the file says the same
    # a memory share, set in the tasks' own worker processes, leaves the Dask workers be
    shared = run_batch([t.with_(memory_limit_mb=4000) for t in make_tasks()], None,
                       scheduler=cluster.scheduler_address)
    assert [{**o, "key": None} for o in outcomes(shared).values()] == \
        [{**o, "key": None} for o in outcomes(reference).values()]
    assert {r["status"] for r in records} == {"solved", "optimal", "infeasible"}
    assert all(r["wall"] > 0 and r["cpu"] >= 0 and r["peak_mb"] > 0 for r in records)


def test_a_pool_worker_killed_mid_run_is_retried(reference, tmp_path):
    killed = []

    def on_start(task, pid):
        if task.id == reference[SLOW]["id"] and not killed:
            killed.append(pid)
            os.kill(pid, signal.SIGKILL)  # at once: the composite search is fast now

    out = tmp_path / "r.jsonl"
    records = run_batch(make_tasks(), out, jobs=2, plans_dir=tmp_path / "plans",
                        on_start=on_start, retries=1)
    assert killed
    slow = records[SLOW]
    assert slow["attempts"] == 2
    assert slow["failures"] == ["crashed: worker process killed by SIGKILL"]
    assert outcomes(records) == outcomes(reference)
    assert len(read_records(out)) == len(records)  # one record per instance, no more
    replay_all(records)


def test_a_dask_worker_killed_mid_run_loses_nothing(reference, cluster, tmp_path):
    from distributed import Client

    with Client(cluster.scheduler_address) as client:
        client.wait_for_workers(2)
        pids = client.run(os.getpid)
        box = {}

        def batch():
            try:
                box["records"] = run_batch(make_tasks(), tmp_path / "r.jsonl",
                                           scheduler=cluster.scheduler_address,
                                           plans_dir=tmp_path / "plans")
            except BaseException as exc:  # noqa: BLE001 - re-raised below
                box["error"] = exc

        th = threading.Thread(target=batch)
        th.start()
        victim, t0 = None, time.monotonic()
        while victim is None and th.is_alive() and time.monotonic() - t0 < 60:
            for worker, keys in client.processing().items():
                if any(re.search(rf"[-_]{SLOW}\.\d+(_|$)", str(k)) for k in keys):
                    victim = worker
            time.sleep(0.05)
        assert victim is not None, "the slow task was never seen running"
        time.sleep(0.3)
        os.kill(pids[victim], signal.SIGKILL)
        th.join(120)
        assert "error" not in box, box.get("error")
        records = box["records"]
        assert outcomes(records) == outcomes(reference)
        replay_all(records)
        # The nanny brings a new worker.  Until the scheduler has dropped the dead one, a
        # broadcast to it fails, so ask only the workers that answer, for up to a minute.
        deadline, live = time.monotonic() + 60, {}
        while time.monotonic() < deadline:
            live = client.run(os.getpid, on_error="ignore")
            if len(live) >= 2 and pids[victim] not in live.values():
                break
            time.sleep(0.2)
        assert len(live) >= 2 and pids[victim] not in live.values(), live


def test_an_interrupted_run_resumes_and_loses_nothing(reference, tmp_path):
    out = tmp_path / "r.jsonl"
    seen = []

    def stop_after_two(record):
        seen.append(record["id"])
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_batch(make_tasks(), out, jobs=1, plans_dir=tmp_path / "plans",
                  on_record=stop_after_two)
    first = out.read_bytes()
    assert first.count(b"\n") == 2 and first.endswith(b"\n")
    with open(out, "ab") as fh:  # and a line cut off by a machine going down
        fh.write(b'{"id": "push/p2_lin')
    ran = []
    records = run_batch(make_tasks(), out, jobs=2, plans_dir=tmp_path / "plans", resume=True,
                        on_start=lambda task, pid: ran.append(task.id))
    assert sorted(ran) == sorted(r["id"] for r in reference if r["id"] not in seen)
    text = out.read_bytes()
    assert text.startswith(first) and text.count(b"\n") == len(reference)
    assert outcomes(records) == outcomes(reference)
    assert outcomes(read_records(out)) == outcomes(reference)
    replay_all(records)
    again = []
    run_batch(make_tasks(), out, jobs=1, resume=True, on_start=lambda t, p: again.append(t))
    assert again == []  # nothing left to do
    other = [t.with_(seed=1) for t in make_tasks()]
    assert not {t.key for t in other} & {r["key"] for r in records}  # other options: rerun


def test_bad_input_and_a_memory_overrun_in_one_batch(tmp_path, capsys):
    from rearrange.geometry.maze import MazeSpec
    from rearrange.io.grid_push import to_dict
    from rearrange.solver.push.generate import generate_maze

    d = tmp_path / "in"
    d.mkdir()
    for name in ("chain_double_push", "infeasible"):
        shutil.copy(PUSH / f"{name}.json", d / f"{name}.json")
    (d / "bad.json").write_text('{"kind": "grid-push", "map": 3}')
    (d / "levels.xsb").write_text("; 1\n#####\n#@$.#\n#####\n\n; 2\n######\n#@ $.#\n######\n")
    # breadth-first search of eight bodies' composite space: far more than 16 MB
    hog = next(generate_maze(MazeSpec(movables=8), 1, seed=1))
    (d / "sub").mkdir()
    (d / "sub" / "hog.json").write_text(json.dumps(to_dict(hog)))
    out = tmp_path / "r.jsonl"
    code = cli.main(["batch", str(d), "--recursive", "--out", str(out), "--method", "basic",
                     "--time-limit", "60", "--memory-limit", "16", "--retries", "1",
                     "--jobs", "2", "--plans", str(tmp_path / "plans"), "--quiet"])
    assert code == 1  # a bad file and an overrun: the batch finished, and says so
    by = {Path(r["id"]).name: r for r in read_records(out)}
    assert sorted(by) == ["bad.json", "chain_double_push.json", "hog.json", "infeasible.json",
                          "levels.xsb#1", "levels.xsb#2"]
    bad = by["bad.json"]
    assert bad["status"] == "error" and "\n" not in bad["error"]
    assert bad["error"].startswith(f"{d / 'bad.json'}: field '")  # names file and field
    hog_rec = by["hog.json"]
    assert hog_rec["status"] == "memory" and hog_rec["attempts"] == 2
    assert hog_rec["failures"] == ["memory: memory limit of 16 MB reached"]
    assert by["infeasible.json"]["status"] == "infeasible"
    for name in ("chain_double_push.json", "levels.xsb#1", "levels.xsb#2"):
        assert by[name]["status"] == "optimal" and by[name]["check"] == "valid"
    plan = json.loads(Path(by["levels.xsb#2"]["plan_file"]).read_text())
    assert plan["moves"] == "rR"
    capsys.readouterr()
    assert cli.main(["batch", "--summary", str(out), "--csv"]) == 0
    lines = capsys.readouterr().out.splitlines()
    assert lines[0] == "kind,status,count,median_s,max_s"
    assert {tuple(x.split(",")[:3]) for x in lines[1:]} == {
        ("-", "error", "1"), ("grid-push", "infeasible", "1"), ("grid-push", "memory", "1"),
        ("grid-push", "optimal", "3")}


def test_a_task_past_its_hard_stop_is_killed_and_the_batch_goes_on(monkeypatch, tmp_path):
    from rearrange.batch import pool

    # the hard stop (twice the time limit + 10 s) made short: the A* run takes about 1 s
    monkeypatch.setattr(pool, "hard_stop", lambda limit: 0.3 if limit == 120 else None)
    tasks = [make_tasks()[SLOW], Task("push/p2_linear", file=str(PUSH / "p2_linear.json"))]
    slow, quick = run_batch(tasks, tmp_path / "r.jsonl", jobs=1, retries=1)
    assert slow["status"] == "limit" and slow["attempts"] == 1  # not retried
    assert slow["error"].startswith("killed at the hard stop")
    assert quick["status"] == "solved" and quick["check"] == "valid"


@given(st.integers(0, 5000), st.integers(1, 64))
def test_dask_groups_cover_the_tasks_and_shrink_to_single_tasks(n, threads):
    """Guided self-scheduling: the groups take every task once, none is larger than
    MAX_GROUP, they never grow, and the last ones (one a thread's share) are single tasks,
    so no worker waits for another's long group at the end."""
    from rearrange.batch.dask_cluster import GROUPS_PER_THREAD, MAX_GROUP, group_sizes

    sizes = group_sizes(n, threads)
    assert sum(sizes) == n
    assert all(1 <= s <= MAX_GROUP for s in sizes)
    assert sizes == sorted(sizes, reverse=True)
    tail = min(n, threads * GROUPS_PER_THREAD)
    assert sizes[len(sizes) - tail:] == [1] * tail


def test_a_worker_whose_pool_has_gone_ends_quietly():
    """A worker started as the pool closes (a replacement for one that crashed at the end
    of a batch) finds its pipe closed: it returns instead of raising BrokenPipeError,
    which multiprocessing would print as a traceback."""
    import multiprocessing as mp
    import signal

    from rearrange.batch.pool import _worker_main

    ours, theirs = mp.Pipe()
    ours.close()
    handler = signal.getsignal(signal.SIGINT)
    try:
        assert _worker_main(theirs) is None
    finally:
        signal.signal(signal.SIGINT, handler)
        theirs.close()
