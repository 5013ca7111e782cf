"""The composite search's orders (``--weight``) on chosen Sokoban levels, by a state cap.

Each level runs the composite search alone (``--method astar``, its deadlock tests, corrals,
goal and tunnel macros at their defaults) once per order, stopped after ``--max-states``
generated states (and, as a backstop, ``--time-limit`` seconds): the cap counts the same
on a loaded machine as on a quiet one, which a time limit does not.  Each run is a worker
process (``--jobs``).  Prints a table (solved, expansions to the plan) and writes it with
the raw records as ``<name>.md`` / ``<name>.json``; every plan counted is replayed by the
checker.

    python benchmarks/sokoban_orders.py --levels I#122,II#104 --weights novelty,portfolio,fess
"""
from __future__ import annotations

import argparse
import json
import multiprocessing as mp
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
FILES = {"I": "Microban.xsb", "II": "Microban_II.xsb", "III": "Microban_III.txt",
         "IV": "Microban_IV.txt"}


def run_one(args) -> dict:
    data_dir, coll, idx, weight, max_states, time_limit = args
    import rearrange
    from rearrange.budget import Budget, LimitReached
    from rearrange.io.grid_push import load_grid_push
    from rearrange.io.xsb import level_to_instance, read_levels
    from rearrange.solver.push.planners import solve_astar

    title, rows = read_levels(Path(data_dir) / FILES[coll])[idx - 1]
    world = load_grid_push(level_to_instance(rows, title), f"{coll}#{idx}")
    t = time.perf_counter()
    out = {"level": f"{coll}#{idx}", "weight": weight, "boxes": world.n}
    try:
        res = solve_astar(world, budget=Budget(time_limit), weight=weight,
                          max_states=max_states)
    except LimitReached:  # a macro's search may meet the time limit first
        return dict(out, status="limit", seconds=round(time.perf_counter() - t, 1),
                    expanded=None, pushes=None, valid=None)
    ok = res.status in (rearrange.Status.SOLVED, rearrange.Status.OPTIMAL)
    return dict(out, status=res.status.value, seconds=round(time.perf_counter() - t, 1),
                expanded=res.stats.get("expanded"), limit=res.stats.get("limit"),
                pushes=res.plan.get("n_pushes") if ok else None,
                valid=bool(rearrange.check(world, res)) if ok else None)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--levels", required=True, metavar="C#N,...",
                    help="levels as collection#number, collection one of I, II, III, IV")
    ap.add_argument("--weights", default="novelty,portfolio,fess")
    ap.add_argument("--max-states", type=int, default=150_000)
    ap.add_argument("--time-limit", type=float, default=300.0)
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--data", default=str(ROOT.parent / "shared" / "data" / "sokoban"))
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--name", default="sokoban_orders")
    a = ap.parse_args(argv)
    levels = [(c, int(n)) for x in a.levels.split(",") for c, n in [x.split("#")]]
    weights = a.weights.split(",")
    tasks = [(a.data, c, n, w, a.max_states, a.time_limit) for c, n in levels for w in weights]
    with mp.get_context("fork").Pool(a.jobs, maxtasksperchild=1) as pool:
        recs = list(pool.imap(run_one, tasks, chunksize=1))
    by = {(r["level"], r["weight"]): r for r in recs}
    lines = [f"| level | boxes | {' | '.join(weights)} |",
             "|---|---|" + "---|" * len(weights)]
    for c, n in levels:
        lv = f"{c}#{n}"
        cells = []
        for w in weights:
            r = by[(lv, w)]
            if r["pushes"] is not None:
                cells.append(f"**{r['expanded']} exp**, {r['pushes']} pushes"
                             + ("" if r["valid"] else " INVALID"))
            else:
                cells.append(f"{r['status']} ({r.get('limit') or 'time'}), "
                             f"{r['expanded'] if r['expanded'] is not None else '-'} exp")
        lines.append(f"| {lv} | {by[(lv, weights[0])]['boxes']} | {' | '.join(cells)} |")
    lines += ["", "| order | solved | expansions on the levels every order solved |",
              "|---|---|---|"]
    common = [lv for lv in {r["level"] for r in recs}
              if all(by[(lv, w)]["pushes"] is not None for w in weights)]
    for w in weights:
        solved = sum(by[(f"{c}#{n}", w)]["pushes"] is not None for c, n in levels)
        exp = sum(by[(lv, w)]["expanded"] for lv in common)
        lines.append(f"| {w} | {solved}/{len(levels)} | {exp} ({len(common)} levels) |")
    table = "\n".join(lines)
    print(table)
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python benchmarks/sokoban_orders.py " + " ".join(argv or sys.argv[1:])
    (out / f"{a.name}.md").write_text(
        f"# The composite search's orders on Sokoban levels, {a.max_states} generated "
        f"states a run\n\nCommand: `{cmd}`\n\n{table}\n")
    (out / f"{a.name}.json").write_text(json.dumps(recs, indent=1) + "\n")


if __name__ == "__main__":
    main()
