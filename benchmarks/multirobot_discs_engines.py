"""The two engines on the disc worlds (Lindzey et al. 2014, Sec. 7: tandem pushes on a PRM
FTG), the disc variant of ``benchmarks/multirobot.py --scale``: explicit propagation of
robot assignments against the CP-SAT walk model, question by question, on the instances
``instances/multirobot/discs_*.json`` and on random polygon worlds of 5-20 obstacles
(``benchmarks/multirobot_discs.polygon_world``).

    python benchmarks/multirobot_discs_engines.py [--quick] [--limit S] [--p4-limit S]
        [--seed S] [--only p4]

Questions: P1 for teams of 2 and 3 (some placement), P2 from the instance's robot starts
(instances only), P3 fewest robots, P4 MSR.  The decomposition and PRM FTG are built once
per world before the clock starts (both engines read the same cached preparation).  Prints
a table and writes benchmarks/results/multirobot_discs_engines.json and ``.txt``.  A query
that hits ``--limit`` (``--p4-limit`` for P4, default the same) is shown as ``limit`` (its
time is a lower bound); ``--only`` asks one question (the table is then written to
``multirobot_discs_engines_<question>.txt`` and ``.json``).
"""
from __future__ import annotations

import argparse
import dataclasses
import glob
import json
import os
import random
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)

import rearrange  # noqa: E402
from rearrange.solver.multirobot.discs_prepare import with_prm  # noqa: E402
from rearrange.solver.multirobot.prepare import prepare, prepared  # noqa: E402

ENGINES = ("propagation", "cpsat")


def worlds(quick, seed):
    from multirobot_discs import polygon_world

    out = []
    for path in sorted(glob.glob(os.path.join(HERE, "..", "instances", "multirobot",
                                              "discs_*.json"))):
        out.append((os.path.basename(path)[:-5], rearrange.load(path)))
    for k in ((5,) if quick else (5, 10, 20)):
        out.append((f"random{k}", polygon_world(random.Random(seed * 1000 + k), k)))
    return out


def _query(question, w, limit, eng):
    method, kw = {"p1-2": ("p1", {"team_size": 2}), "p1-3": ("p1", {"team_size": 3}),
                  "p2": ("ftg", {}), "p3": ("min-robots", {}), "p4": ("msr", {})}[question]
    if method != "ftg":
        w = dataclasses.replace(w, robot_starts=None, robot_count=None)
    t = time.perf_counter()
    r = rearrange.solve(w, method, time_limit=limit, engine=eng, **kw)
    el = time.perf_counter() - t
    if r.status.value == "limit":
        return "limit", el
    if question == "p3":
        ans = (r.plan or {}).get("min_robots")
    elif question == "p4":
        ans = (r.plan or {}).get("msr")
    else:
        ans = r.status.value
    if r.plan and "steps" in r.plan:
        assert rearrange.check(w, r), (question, eng)  # every plan replayed
    return ans, el


def run(quick=False, limit=10.0, seed=0, p4_limit=None, only=None):
    rows = []
    for name, w in worlds(quick, seed):
        free = dataclasses.replace(w, robot_starts=None, robot_count=None)
        t = time.perf_counter()
        prepare(with_prm(free))  # warm the cache: the preparation is not timed
        prepared(with_prm(free), ())
        if w.robot_starts is not None:
            prepare(with_prm(w))
        t_prep = time.perf_counter() - t
        qs = ["p1-2", "p1-3"] + (["p2"] if w.robot_starts is not None else []) + ["p3", "p4"]
        for q in qs:
            if only is not None and q != only:
                continue
            row = {"world": name, "question": q, "t_prepare": round(t_prep, 2)}
            for eng in ENGINES:
                lim = p4_limit if q == "p4" and p4_limit is not None else limit
                row[eng], row[f"t_{eng}"] = _query(q, w, lim, eng)
            rows.append(row)
            print(table([row], head=not rows[:-1]), flush=True)
    return rows


def table(rows, head=True):
    lines = []
    if head:
        lines.append(f"{'world':>20} {'question':>8} {'propagation':>12} {'s':>7} "
                     f"{'cpsat':>12} {'s':>7} {'faster':>12}")
    for r in rows:
        a, b = r["t_propagation"], r["t_cpsat"]
        fast = "propagation" if a < b else "cpsat"
        if r["propagation"] != r["cpsat"] and "limit" not in (r["propagation"], r["cpsat"]):
            fast = "DISAGREE"
        lines.append(f"{r['world']:>20} {r['question']:>8} {str(r['propagation']):>12} "
                     f"{a:>7.2f} {str(r['cpsat']):>12} {b:>7.2f} {fast:>12}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="one random world")
    ap.add_argument("--limit", type=float, default=10.0, help="seconds per query")
    ap.add_argument("--p4-limit", type=float, default=None,
                    help="seconds per P4 query (default: --limit)")
    ap.add_argument("--only", choices=("p1-2", "p1-3", "p2", "p3", "p4"), default=None)
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    load = os.getloadavg()[0]
    rows = run(args.quick, args.limit, args.seed, args.p4_limit, args.only)
    load = (round(load, 2), round(os.getloadavg()[0], 2))
    p4 = "" if args.p4_limit is None else f", {args.p4_limit:g} s for P4"
    text = table(rows) + (f"\n(limit {args.limit:g} s a query{p4}; load average {load[0]} at the "
                          f"start, {load[1]} at the end, 2 cores shared with other "
                          "engineers' jobs)")
    tail = "" if args.only is None else "_" + args.only.replace("-", "")
    out = os.path.join(HERE, "results", f"multirobot_discs_engines{tail}.json")
    with open(out[:-5] + ".txt", "w") as fh:
        fh.write(text + "\n")
    with open(out, "w") as fh:
        json.dump({"seed": args.seed, "quick": args.quick, "limit": args.limit,
                   "p4_limit": args.p4_limit, "only": args.only,
                   "note": "2 cores shared with other engineers' jobs",
                   "load_average": load, "rows": rows},
                  fh, indent=1)
    print(f"written {out}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
