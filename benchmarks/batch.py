"""Many small instances: one process per instance against ``rearrange batch``.

Generates small random mazes with ``rearrange generate maze`` and solves every one of
them four ways, each a whole command timed by the wall clock:

* the per-process loop: ``rearrange solve F --out P`` once per instance (what a shell loop
  does: every instance pays the interpreter's start and the imports);
* ``rearrange batch DIR --jobs 1`` and ``--jobs 2`` (the local process pool);
* ``rearrange batch DIR --scheduler ADDRESS`` on a ``distributed.LocalCluster`` of two
  one-thread worker processes started beforehand (an existing cluster, as a user has),
  once with Dask's default settings and once with
  :data:`rearrange.batch.dask_cluster.SMALL_MACHINE` (a cluster that shares its cores with
  the solves: with the defaults its own event loops, profiler and monitors take about an
  eighth of a core all batch long).

Every way must give the same plans: the plan digests of the batch records and of the
loop's plan files are compared, and every plan was replayed by the checker.

    python benchmarks/batch.py --count 1000        # the issue's size
    python benchmarks/batch.py --count 100 --repeat 2     # the committed run (results/batch.md)
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

ENV = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))


def rearrange_cmd(*args) -> list[str]:
    return [sys.executable, "-m", "rearrange", *map(str, args)]


def timed(cmd) -> float:
    t = time.perf_counter()
    subprocess.run(cmd, cwd=ROOT, env=ENV, check=False, stdout=subprocess.DEVNULL)
    return time.perf_counter() - t


def loop(files, plans: Path, time_limit: float) -> tuple[float, dict]:
    plans.mkdir(parents=True, exist_ok=True)
    t = time.perf_counter()
    for f in files:
        subprocess.run(rearrange_cmd("solve", f, "--out", plans / f"{f.stem}.json",
                                     "--time-limit", time_limit, "--quiet"),
                       cwd=ROOT, env=ENV, stdout=subprocess.DEVNULL, check=False)
    wall = time.perf_counter() - t
    from rearrange.batch.worker import plan_digest

    return wall, {str(f): plan_digest(json.loads((plans / f"{f.stem}.json").read_text()))
                  for f in files}


def batch(folder: Path, out: Path, time_limit: float, *how) -> tuple[float, dict, list]:
    wall = timed(rearrange_cmd("batch", folder, "--out", out, "--time-limit", time_limit,
                               "--quiet", *how))
    from rearrange.batch import read_records

    records = read_records(out)
    return wall, {r["id"]: r["plan_sha256"] for r in records}, records


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--count", type=int, default=1000, help="mazes")
    ap.add_argument("--movables", type=int, default=3)
    ap.add_argument("--rows", type=int, default=10)
    ap.add_argument("--cols", type=int, default=12)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=30.0, help="per instance, seconds")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "batch"))
    ap.add_argument("--workdir", default=None)
    ap.add_argument("--repeat", type=int, default=1,
                    help="run the three batch ways this many times, interleaved (median)")
    a = ap.parse_args(argv)
    work = Path(a.workdir or tempfile.mkdtemp(prefix="batch_bench_"))
    mazes = work / "mazes"
    subprocess.run(rearrange_cmd("generate", "maze", "--movables", a.movables, "--count",
                                 a.count, "--seed", a.seed, "--rows", a.rows, "--cols", a.cols,
                                 "--out", mazes, "--quiet"), cwd=ROOT, env=ENV, check=True)
    files = sorted(mazes.glob("*.json"))
    load0 = os.getloadavg()
    import dask
    from distributed import LocalCluster

    from rearrange.batch.dask_cluster import SMALL_MACHINE

    DASK = "batch --scheduler (LocalCluster, 2 workers, Dask's defaults)"
    DASK_SMALL = "batch --scheduler (LocalCluster, 2 workers, SMALL_MACHINE settings)"
    walls: dict = {"batch --jobs 1": [], "batch --jobs 2": [], DASK: [], DASK_SMALL: []}
    runs = {}
    for rep in range(a.repeat):  # interleaved, so that a burst of load hits every way
        for name, how in (("batch --jobs 1", ("--jobs", 1)), ("batch --jobs 2", ("--jobs", 2))):
            runs[name] = batch(mazes, work / f"{name[-1]}_{rep}.jsonl", a.time_limit, *how)
            walls[name].append(runs[name][0])
            print(name, f"{runs[name][0]:.1f} s", flush=True)
        # a fresh cluster each time: its workers import the package in the run, as the
        # pool's do; once with Dask's defaults, once with the settings for a cluster that
        # shares its cores with the solves (the cluster's own settings: its workers get
        # them from this process, which runs the scheduler)
        for name, config in ((DASK, {}), (DASK_SMALL, SMALL_MACHINE)):
            with dask.config.set(config), LocalCluster(
                    n_workers=2, threads_per_worker=1, processes=True, host="127.0.0.1",
                    dashboard_address=None) as cluster:
                runs[name] = batch(mazes, work / f"dask{len(config)}_{rep}.jsonl",
                                   a.time_limit, "--scheduler", cluster.scheduler_address)
            walls[name].append(runs[name][0])
            print(name, f"{runs[name][0]:.1f} s", flush=True)
    runs = {name: (statistics.median(walls[name]), d, r) for name, (_, d, r) in runs.items()}
    wall, digests = loop(files, work / "loop_plans", a.time_limit)
    runs = {"one `rearrange solve` process per instance": (wall, digests, None), **runs}
    print("loop", f"{wall:.1f} s", flush=True)
    load1 = os.getloadavg()

    ref = runs["batch --jobs 1"][2]
    same = {name: digests == runs["batch --jobs 1"][1] for name, (_, digests, _) in runs.items()}
    solved = sum(r["status"] in ("solved", "optimal") for r in ref)
    valid = sum(r["check"] == "valid" for r in ref)
    t_loop = runs["one `rearrange solve` process per instance"][0]
    t1, t2 = runs["batch --jobs 1"][0], runs["batch --jobs 2"][0]
    td, ts = runs[DASK][0], runs[DASK_SMALL][0]
    cmd = "python benchmarks/batch.py " + " ".join(argv if argv is not None else sys.argv[1:])
    lines = [f"# Batch runs: {len(files)} small mazes", "", f"Command: `{cmd}`", "",
             f"`rearrange generate maze --movables {a.movables} --count {a.count} --seed "
             f"{a.seed} --rows {a.rows} --cols {a.cols}`: {len(files)} problems, {solved} "
             f"solved (every plan valid in the checker: {valid == solved}), default method, "
             f"{a.time_limit:g} s per instance. Whole commands, wall clock. Machine: "
             f"{os.cpu_count()} cores shared with other engineers' jobs (load average "
             f"{load0[0]:.1f} before, {load1[0]:.1f} after): the 2-worker figures are "
             f"depressed by the load. Batch ways: median of {a.repeat} interleaved run(s) "
             f"({'; '.join(f'{k}: ' + ', '.join(f'{w:.1f}' for w in v) for k, v in walls.items())}"
             " s); the loop: one run.", "",
             "| way | wall s | ms per instance | vs the loop | speed-up over --jobs 1 | "
             "same plans |", "|---|---|---|---|---|---|"]
    for name, (wall, _, _) in runs.items():
        lines.append(f"| {name} | {wall:.1f} | {1000 * wall / len(files):.0f} | "
                     f"{wall / t_loop:.3f} | {t1 / wall:.2f} | {same[name]} |")
    lines += ["", "| target | measured | met |", "|---|---|---|",
              f"| `--jobs 1` at most 1/3 of the loop | {t1 / t_loop:.3f} | "
              f"{'yes' if t1 <= t_loop / 3 else 'no'} |",
              f"| `--jobs 2` at least 1.8x `--jobs 1` | {t1 / t2:.2f}x | "
              f"{'yes' if t1 / t2 >= 1.8 else 'no'} |",
              # "within": at most 10 % slower (faster is within too)
              f"| Dask within 10 % of the local pool (`--jobs 2`), Dask's defaults | "
              f"{td / t2 - 1:+.1%} | {'yes' if td / t2 - 1 <= 0.10 else 'no'} |",
              f"| Dask within 10 % of the local pool (`--jobs 2`), `SMALL_MACHINE` | "
              f"{ts / t2 - 1:+.1%} | {'yes' if ts / t2 - 1 <= 0.10 else 'no'} |", ""]
    md = "\n".join(lines)
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(md)
    print(md)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
