"""The push planner on Sokoban levels: how many it solves, and how it fails on the rest.

Each level is imported as a grid-push instance (one interchangeable group: unlabelled), and,
with ``--labelled``, also as a labelled variant (each box to the goal assigned in row-major
order; ``--labelled-only``: that variant alone).  Every level is solved with ELPLAN (the default method) under a per-level time
limit, each level in a worker process of the batch layer (``--jobs`` local workers
or ``--scheduler`` a Dask cluster; raw records in ``sokoban_<file>_records.jsonl``); ELPLAN falls back to the composite search when it
cannot show a level ε^k-linear (``--no-fallback``: the paper's ELPLAN alone), and the table
says which of the two solved each level.  A failure is reported with its reason: the class
is not covered (the precedence graph has cycles ELPLAN's perturbation does not break, or
LPLAN exhausts the permutation net) and the fallback ran out of time, a budget ran out, or
infeasibility was proved.  With ``--basic`` the breadth-first composite search is run on
the levels left unsolved.

    python benchmarks/sokoban.py ../shared/data/sokoban/Microban.xsb --time-limit 10
"""
from __future__ import annotations

import argparse
import csv
import sys
from collections import Counter
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))


#: A plan was found (``optimal``: and it has the fewest pushes).
SOLVED = ("solved", "optimal")


def reason(plan: dict, status: str) -> str:
    ev = " ".join(plan.get("evidence", []))
    if status in SOLVED:
        return "solved by the fallback" if plan.get("fallback") else "solved by ELPLAN"
    if status == "infeasible":
        return "infeasible (proved)"
    why = "budget (Plan() calls or time)"
    if status == "limit" and not plan.get("fallback"):
        return why
    if "MPG has cycles" in ev:
        why = "not ε-linear: cycles the perturbation cannot break"
    elif "exhausted the reduced" in ev:
        why = "not linear: LPLAN exhausted the net"
    if plan.get("fallback"):
        why += "; the composite search ran out of time"
    return why


def run_all(runs, jobs=1, scheduler=None, records=None):
    """Every ``(id, data, method, time_limit, opts)`` through the batch layer (each level
    in a worker process, stopped hard at twice its time limit + 10 s): one result dict
    each, in order."""
    from rearrange.batch import Task, run_batch

    tasks = [Task(i, data=data, method=method, time_limit=tl, options=opts)
             for i, data, method, tl, opts in runs]
    recs = run_batch(tasks, records, jobs=jobs, scheduler=scheduler, keep_plans=True,
                     overwrite=True)
    out = []
    for rec in recs:
        plan, status = rec["plan"] or {}, rec["status"]
        if status not in ("solved", "optimal", "infeasible", "limit", "unknown"):
            status = "error"  # a record of bad input or a crash: the reason says which
        hard = rec["wall"] is None and status == "limit"
        seconds = 2 * rec["time_limit"] + 10 if hard else rec["times"].get("time_total",
                                                                             rec["wall"])
        out.append({"status": status, "class": plan.get("class"), "seconds": seconds,
                    "reason": "budget (hard stop)" if hard else
                    (rec["error"] if status == "error" else reason(plan, status)),
                    "moves": plan.get("n_moves"), "pushes": plan.get("n_pushes"),
                    "valid": rec["check"] == "valid" if rec["check"] else None})
    return out


def main(argv=None):
    from rearrange.io.xsb import level_to_instance, read_levels

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("levels")
    ap.add_argument("--time-limit", type=float, default=10.0)
    ap.add_argument("--labelled", action="store_true", help="also the labelled variants")
    ap.add_argument("--labelled-only", action="store_true",
                    help="only the labelled variants (files named ..._labelled)")
    ap.add_argument("--basic", action="store_true",
                    help="composite search on the levels ELPLAN does not solve")
    ap.add_argument("--no-fallback", action="store_true",
                    help="the paper's ELPLAN alone (no composite search when it gives up)")
    ap.add_argument("--first", type=int, default=None, help="only the first N levels")
    ap.add_argument("--levels-range", default=None, metavar="A-B",
                    help="only levels A to B (1-based, inclusive): a long collection in "
                         "parts, each part's files named by its range")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--weight", default=None,
                    help="ELPLAN's fallback order (default: the method's default)")
    ap.add_argument("--only", default=None, metavar="N,M,...",
                    help="only these levels (1-based): the unsolved ones and a sample")
    ap.add_argument("--jobs", type=int, default=1, help="local worker processes")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler, tcp://HOST:PORT")
    a = ap.parse_args(argv)
    # every level runs in a fork of this process: import the planners once here, so that
    # no level pays for loading numpy/scipy inside its time limit (seconds under load)
    import importlib
    for mod in ("rearrange.solver.push.planners", "rearrange.solver.push.composite",
                "rearrange.solver.push.ccs_heuristic", "rearrange.solver.push.deadlock",
                "rearrange.solver.push.corral"):
        try:
            importlib.import_module(mod)
        except ImportError:  # an older tree without that module
            pass
    levels = list(enumerate(read_levels(a.levels)[: a.first]))
    stem = Path(a.levels).stem.lower()
    if a.levels_range:
        lo, hi = (int(x) for x in a.levels_range.split("-"))
        levels = levels[lo - 1: hi]
        stem += f"_{lo}-{hi}"
    if a.only:
        keep = {int(x) for x in a.only.split(",")}
        levels = [(k, lv) for k, lv in levels if k + 1 in keep]
        stem += "_only"
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    rows, datas = [], []
    variants = [True] if a.labelled_only else [False, True] if a.labelled else [False]
    if a.labelled_only:
        stem += "_labelled"
    for k, (title, board) in levels:
        for labelled in variants:
            data = level_to_instance(board, title, labelled=labelled)
            rows.append({"level": k + 1, "title": title, "variant": "labelled" if labelled
                         else "unlabelled", "boxes": len(data.get("bodies", {}))})
            datas.append(data)
    ids = [f"{r['level']}:{r['variant']}" for r in rows]
    opts = {"fallback": False} if a.no_fallback else {}
    if a.weight is not None:
        opts["weight"] = None if a.weight == "greedy" else (
            a.weight if a.weight in ("novelty", "portfolio", "fess", "auto") else float(a.weight))
    for row, res in zip(rows, run_all([(i, d, "elplan", a.time_limit, opts)
                                       for i, d in zip(ids, datas)], a.jobs, a.scheduler,
                                      out / f"sokoban_{stem}_records.jsonl")):
        row.update({f"elplan_{key}": v for key, v in res.items()})
    rest = [j for j, r in enumerate(rows) if a.basic
            and r["elplan_status"] not in ("solved", "optimal", "infeasible")]
    for j, b in zip(rest, run_all([(ids[j], datas[j], "basic", a.time_limit, {}) for j in rest],
                                  a.jobs, a.scheduler,
                                  out / f"sokoban_{stem}_basic_records.jsonl" if rest else None)):
        rows[j].update({f"basic_{key}": v for key, v in b.items()})
    for row in rows:
        print(f"{row['level']:4d} {row['variant']:10s} boxes={row['boxes']:2d} "
              f"{row['elplan_status']:10s} {row['elplan_seconds']:6.2f}s {row['elplan_reason']}"
              + (f" | basic: {row['basic_status']}" if "basic_status" in row else ""),
              flush=True)
    with open(out / f"sokoban_{stem}.csv", "w", newline="") as fh:
        keys = []
        for r in rows:
            keys += [k for k in r if k not in keys]
        wr = csv.DictWriter(fh, fieldnames=keys)
        wr.writeheader()
        wr.writerows(rows)
    cmd = "python benchmarks/sokoban.py " + " ".join(argv if argv is not None else sys.argv[1:])
    part = f" (levels {a.levels_range} only)" if a.levels_range else ""
    part += f" (levels {a.only} only)" if a.only else ""
    lines = [f"# Sokoban: {Path(a.levels).name}{part}\n", f"Command: `{cmd}`\n",
             "| variant | levels | solved | by ELPLAN | by the fallback | solved by basic "
             "(of the rest) | median time solved (s) |", "|---|---|---|---|---|---|---|"]
    for v in ("unlabelled", "labelled"):
        rs = [r for r in rows if r["variant"] == v]
        if not rs:
            continue
        solved = [r for r in rs if r["elplan_status"] in SOLVED and r["elplan_valid"]]
        by_fallback = sum(r["elplan_reason"] == "solved by the fallback" for r in solved)
        basic = sum(r.get("basic_status") in ("optimal", "solved") for r in rs)
        times = sorted(r["elplan_seconds"] for r in solved)
        med = f"{times[len(times) // 2]:.2f}" if times else "-"
        lines.append(f"| {v} | {len(rs)} | {len(solved)} | {len(solved) - by_fallback} | "
                     f"{by_fallback if not a.no_fallback else '-'} | "
                     f"{basic if a.basic else '-'} | {med} |")
    lines += ["", "Why the rest were not solved:", "",
              "| variant | reason | levels |", "|---|---|---|"]
    for v in ("unlabelled", "labelled"):
        c = Counter(r["elplan_reason"] for r in rows if r["variant"] == v and
                    r["elplan_status"] not in SOLVED)
        for why, cnt in c.most_common():
            lines.append(f"| {v} | {why} | {cnt} |")
    md = "\n".join(lines) + "\n"
    (out / f"sokoban_{stem}.md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
