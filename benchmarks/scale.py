"""Time and memory of the push planner against the number of movables.

For n in 10, 20, 32, 50, 100 it generates maze worlds sized to keep the paper's density
(16x24 cells per 10 movables), and measures, each in a fresh process (so peak memory is
the process's own): MPG construction with --jobs 1 and --jobs 2, and n^2 single-body
IsPushable searches as the baseline that MPG time is compared with; the whole plan
(ELPLAN) runs through the batch layer (``--jobs``/``--scheduler``; a worker's peak memory
is reset for each task; raw records in ``scale_<family>_records.jsonl``).

    python benchmarks/scale.py                      # n = 10 20 32 50 100, 2 worlds each
    python benchmarks/scale.py --sizes 10 20 --per-size 1
"""
from __future__ import annotations

import argparse
import csv
import math
import multiprocessing as mp
import resource
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


def spec_for(n, family="maze"):
    from rearrange.geometry.maze import FAMILIES, MazeSpec

    f = math.sqrt(n / 10)
    return MazeSpec(rows=max(10, round(16 * f)), cols=max(12, round(24 * f)), movables=n,
                    **FAMILIES[family])


def _measure(kind, n, k, seed, time_limit, family, q):
    from rearrange.solver.push.generate import generate_maze
    from rearrange.solver.push.precedence import maximal_precedence_graph
    from rearrange.solver.push.pushing import pushable_in
    from rearrange.solver.push.space import PushSpace, frozen_blocked

    worlds = list(generate_maze(spec_for(n, family), k + 1, seed=seed, keep_trivial=True))
    w = worlds[k]
    out = {}
    t = time.perf_counter()
    if kind.startswith("mpg"):
        st = {}
        g = maximal_precedence_graph(w, jobs=int(kind[-1]), stats=st)
        out = {"edges": g.number_of_edges(), "searches": st.get("ispushable_calls", 0)}
    elif kind == "baseline":
        # n(n-1) single-body searches (every body with one other frozen at its start), no
        # skipping and no heuristic: timed on a seeded sample of at most 150 pairs and
        # scaled up to all pairs
        import random

        pairs = [(i, j) for j in range(w.n) for i in range(w.n) if i != j]
        sample = random.Random(seed).sample(pairs, min(150, len(pairs)))
        for i, j in sample:
            anchors = [None] * w.n
            anchors[i] = w.bodies[i].start
            sp = PushSpace(frozen_blocked(w, anchors, j), w.bodies[j])
            pushable_in(sp, sp.flat(w.bodies[j].start), [sp.flat(w.bodies[j].goal)])
        out["scale"] = len(pairs) / len(sample)
    out["seconds"] = (time.perf_counter() - t) * out.pop("scale", 1.0)
    out["peak_mib"] = resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024
    q.put(out)


def measure(kind, n, k, seed, time_limit, family):
    ctx = mp.get_context("spawn")
    q = ctx.Queue()
    p = ctx.Process(target=_measure, args=(kind, n, k, seed, time_limit, family, q))
    p.start()
    out = q.get()
    p.join()
    return out


def plan_all(cases, seed, time_limit, family, jobs, scheduler, records):
    """The whole plan (ELPLAN) of every ``(n, k)`` world through the batch layer: one
    worker process each at a time with ``jobs=1`` (peak memory is the worker's, reset per
    task); ``{"status", "class", "plan_calls", "moves", "seconds", "peak_mib"}`` each."""
    from rearrange.batch import Task, run_batch
    from rearrange.io.grid_push import to_dict
    from rearrange.solver.push.generate import generate_maze

    tasks = []
    for n, k in cases:
        w = list(generate_maze(spec_for(n, family), k + 1, seed=seed, keep_trivial=True))[k]
        tasks.append(Task(f"n{n}:{k}", data=to_dict(w), method="elplan", time_limit=time_limit))
    out = []
    for rec in run_batch(tasks, records, jobs=jobs, scheduler=scheduler, keep_plans=True,
                         overwrite=True):
        plan = rec["plan"] or {}
        out.append({"status": rec["status"], "class": plan.get("class"),
                    "plan_calls": rec["counters"].get("plan_calls"),
                    "moves": plan.get("n_moves"),
                    "seconds": rec["times"].get("time_total", rec["wall"] or 0.0),
                    "peak_mib": rec["peak_mb"] or 0.0})
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--sizes", type=int, nargs="+", default=[10, 20, 32, 50, 100])
    ap.add_argument("--per-size", type=int, default=2)
    ap.add_argument("--seed", type=int, default=7)
    ap.add_argument("--time-limit", type=float, default=120.0)
    ap.add_argument("--family", choices=["maze", "open"], default="maze")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--jobs", type=int, default=1, help="worker processes for the plans")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler for the plans")
    ap.add_argument("--plans-only", action="store_true",
                    help="only the whole plans (no baseline or MPG timings: minutes at n=100)")
    a = ap.parse_args(argv)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    cases = [(n, k) for n in a.sizes for k in range(a.per_size)]
    plans = dict(zip(cases, plan_all(cases, a.seed, a.time_limit, a.family, a.jobs,
                                     a.scheduler, out / f"scale_{a.family}_records.jsonl")))
    rows = []
    for n in a.sizes:
        for k in range(a.per_size):
            sp = spec_for(n, a.family)
            row = {"n": n, "world": k, "size": f"{sp.rows}x{sp.cols}"}
            for kind in (("plan",) if a.plans_only else ("baseline", "mpg1", "mpg2", "plan")):
                m = plans[n, k] if kind == "plan" else measure(kind, n, k, a.seed,
                                                                 a.time_limit, a.family)
                row[f"{kind}_s"] = round(m["seconds"], 3)
                row[f"{kind}_mib"] = round(m["peak_mib"], 1)
                for key in ("edges", "searches", "status", "class", "plan_calls", "moves"):
                    if key in m:
                        row[key] = m[key]
            rows.append(row)
            print(row, flush=True)
    with open(out / f"scale_{a.family}.csv", "w", newline="") as fh:
        keys = sorted({k for r in rows for k in r}, key=lambda k: list(rows[0]).index(k)
                      if k in rows[0] else 99)
        wr = csv.DictWriter(fh, fieldnames=keys)
        wr.writeheader()
        wr.writerows(rows)
    cmd = "python benchmarks/scale.py " + " ".join(argv if argv is not None else sys.argv[1:])
    lines = [f"# Scale ({a.family} worlds)\n\nCommand: `{cmd}`. Whole-process peak memory; "
             "times in seconds "
             "(median over the worlds of a size).\n",
             "| n | grid | n(n-1) searches (baseline, sampled) | MPG jobs=1 | MPG jobs=2 | MPG/baseline | "
             "whole plan | solved | peak MiB (plan) |", "|---" * 9 + "|"]
    for n in a.sizes:
        rs = [r for r in rows if r["n"] == n]
        med = lambda k: statistics.median(r.get(k, float("nan")) for r in rs)  # noqa: E731
        solved = sum(r.get("status") in ("solved", "optimal") for r in rs)
        proved = sum(r.get("status") == "infeasible" for r in rs)
        lines.append(f"| {n} | {rs[0]['size']} | {med('baseline_s'):.2f} | {med('mpg1_s'):.2f} "
                     f"| {med('mpg2_s'):.2f} | {med('mpg1_s') / max(1e-9, med('baseline_s')):.2f} "
                     f"| {med('plan_s'):.2f} | {solved}/{len(rs)}"
                     + (f" (+{proved} proved infeasible)" if proved else "")
                     + f" | {med('plan_mib'):.0f} |")
    md = "\n".join(lines) + "\n"
    (out / f"scale_{a.family}.md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
