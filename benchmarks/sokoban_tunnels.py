"""Tunnel macros and the learned deadlock table on chosen Sokoban levels, against the search
without them, in the same run.

Each level (of a collection, ``--only``) is solved by ELPLAN with its composite-search
fallback (the default method) under each variant, one level and variant at a time in a
worker process of the batch layer, the variants of a level one after the other (so they
see about the same load): ``base`` (``tunnels`` and ``learned`` off: the search before
them), ``tunnels``, ``learned``, ``both`` and ``default`` (the method's defaults: tunnels on,
learned off).  The table gives, per level
and variant, the status, the seconds and the nodes the composite search expanded, and the
counts of tunnel macros and learned-deadlock cuts ("- exp": the time ran out inside a step of
the search, which then reports no counts); every plan is replayed by the checker
(``valid``).  The summary counts levels solved and the summed expansions on the levels
every variant solved.

    python benchmarks/sokoban_tunnels.py ../shared/data/sokoban/Microban.xsb \
        --only 122,139,153 --time-limit 60
"""
from __future__ import annotations

import argparse
import json
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

VARIANTS = {"base": {"tunnels": False, "learned": False},
            "tunnels": {"tunnels": True, "learned": False},
            "learned": {"tunnels": False, "learned": True},
            "both": {"tunnels": True, "learned": True},
            "default": {}}


def main(argv=None):
    from rearrange.batch import Task, run_batch
    from rearrange.io.xsb import level_to_instance, read_levels

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("levels")
    ap.add_argument("--only", required=True, metavar="N,M,...",
                    help="levels (1-based; ranges A-B), or all")
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--variants", default=",".join(VARIANTS))
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--labelled", action="store_true",
                    help="the labelled variants (each box to its row-major goal)")
    ap.add_argument("--name", default=None, help="results file stem")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    a = ap.parse_args(argv)
    import importlib
    for mod in ("rearrange.solver.push.planners", "rearrange.solver.push.composite",
                "rearrange.solver.push.ccs_heuristic", "rearrange.solver.push.deadlock",
                "rearrange.solver.push.corral", "rearrange.solver.push.tunnel",
                "rearrange.solver.push.learned"):
        importlib.import_module(mod)
    levels = read_levels(a.levels)
    keep = []
    for part in a.only.split(","):
        if part == "all":
            keep += range(1, len(levels) + 1)
        elif "-" in part:
            lo, hi = (int(x) for x in part.split("-"))
            keep += range(lo, hi + 1)
        else:
            keep.append(int(part))
    variants = a.variants.split(",")
    tasks = []
    for k in keep:
        title, board = levels[k - 1]
        data = level_to_instance(board, title, labelled=a.labelled)
        for v in variants:
            tasks.append(Task(f"{k}:{v}", data=data, method="elplan", time_limit=a.time_limit,
                              options=dict(VARIANTS[v])))
    stem = a.name or f"sokoban_tunnels_{Path(a.levels).stem.lower()}"
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    recs = run_batch(tasks, out / f"{stem}_records.jsonl", jobs=a.jobs, keep_plans=True,
                     overwrite=True)
    rows = []
    for t, rec in zip(tasks, recs):
        plan = rec["plan"] or {}
        st = plan.get("stats", {})
        level, v = t.id.split(":")
        ok = rec["status"] in ("solved", "optimal") and rec["check"] == "valid"
        rows.append({"level": int(level), "variant": v, "status": rec["status"],
                     "valid": rec["check"], "seconds": round(
                         (rec.get("times") or {}).get("time_total") or rec["wall"] or
                         2 * a.time_limit + 10, 2),
                     "expanded": st.get("astar_expanded"),
                     "tunnel_macros": st.get("astar_tunnel_macros"),
                     "learned": st.get("astar_deadlocks_learned"),
                     "pushes": plan.get("n_pushes"), "solved": ok})
    (out / f"{stem}.json").write_text(json.dumps(rows, indent=1) + "\n")
    cmd = "python benchmarks/sokoban_tunnels.py " + " ".join(
        argv if argv is not None else sys.argv[1:])
    kind = "labelled" if a.labelled else "unlabelled"
    lines = [(f"# Tunnel macros and learned deadlocks: {Path(a.levels).name} ({kind}), "
             f"levels {a.only}\n"),
             f"Command: `{cmd}`\n",
             "| level | " + " | ".join(variants) + " |", "|---" * (len(variants) + 1) + "|"]
    by = {(r["level"], r["variant"]): r for r in rows}
    for k in keep:
        cells = []
        for v in variants:
            r = by[(k, v)]
            s = (f"**{r['seconds']:.1f} s**" if r["solved"] else f"{r['status']} "
                 f"{r['seconds']:.0f} s")
            s += f", {r['expanded']} exp" if r["expanded"] is not None else ", - exp"
            if r["tunnel_macros"]:
                s += f", {r['tunnel_macros']} tun"
            if r["learned"]:
                s += f", {r['learned']} learned"
            cells.append(s)
        lines.append(f"| {k} | " + " | ".join(cells) + " |")
    lines += ["", ("| variant | solved | proved infeasible | expanded on the levels all variants "
              "solved |"), "|---|---|---|---|"]
    common = [k for k in keep if all(by[(k, v)]["solved"] for v in variants)]
    for v in variants:
        n = sum(by[(k, v)]["solved"] for k in keep)
        exp = sum(by[(k, v)]["expanded"] or 0 for k in common)
        inf = sum(by[(k, v)]["status"] == "infeasible" for k in keep)
        lines.append(f"| {v} | {n}/{len(keep)} | {inf} | {exp} ({len(common)} levels) |")
    md = "\n".join(lines) + "\n"
    (out / f"{stem}.md").write_text(md)
    print(md)


if __name__ == "__main__":
    main()
