"""Nodes the composite search expands per CPU-second on chosen Sokoban levels, for two trees
of the package side by side (e.g. ``git archive main`` unpacked, and this one).

Each (tree, level, options) runs in a fresh process (``PYTHONPATH`` = the tree): the
novelty-order search of ``solve_astar``, stopped after ``--states`` generated states, so
every run does the same work when the trees search alike (the table shows the expanded and
generated counts to check that); the figure is process CPU time of the search alone (the
imports and the level's loading come before the clock), so the machine's load matters less
than in wall-clock times.  Each run is repeated ``--repeat`` times and the least CPU time
kept.

    git archive main | tar -x -C /tmp/main_tree
    python benchmarks/push_expansion_rate.py --baseline /tmp/main_tree \\
        ../shared/data/sokoban/Microban.xsb:122 ../shared/data/sokoban/Microban_IV.txt:90
"""
from __future__ import annotations

import argparse
import json
import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]

CHILD = r"""
import json, sys, time
from rearrange.budget import Budget
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance, read_levels
from rearrange.solver.push.planners import solve_astar
import rearrange.solver.push.composite
path, k, cap, opts = sys.argv[1], int(sys.argv[2]), int(sys.argv[3]), json.loads(sys.argv[4])
title, board = read_levels(path)[k - 1]
w = load_grid_push(level_to_instance(board, title, labelled=False))
t = time.process_time()
r = solve_astar(w, budget=Budget(900), weight="novelty", max_states=cap, **opts)
print(json.dumps({"cpu": time.process_time() - t, "expanded": r.stats.get("expanded"),
                  "generated": r.stats.get("generated"), "status": r.status.value}))
"""


def run(tree: str, level: str, cap: int, opts: dict) -> dict:
    path, k = level.rsplit(":", 1)
    env = dict(os.environ, PYTHONPATH=tree)
    # run from inside the tree: ``python -c`` puts the working directory first on the path
    out = subprocess.run([sys.executable, "-c", CHILD, str(Path(path).resolve()), k, str(cap),
                          json.dumps(opts)], env=env, capture_output=True, text=True,
                         check=True, timeout=1800, cwd=tree)
    return json.loads(out.stdout.strip().splitlines()[-1])


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("levels", nargs="+", metavar="FILE:LEVEL")
    ap.add_argument("--baseline", required=True, help="the other tree (a directory)")
    ap.add_argument("--states", type=int, default=20000, help="generated states per run")
    ap.add_argument("--repeat", type=int, default=2)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" /
                                         "push_expansion_rate.md"))
    a = ap.parse_args(argv)
    off = {"tunnels": False, "learned": False}
    configs = [("baseline", a.baseline, {}), ("this, tunnels and learned off", str(ROOT), off),
               ("this, tunnels and learned on", str(ROOT),
                {"tunnels": True, "learned": True})]
    cmd = "python benchmarks/push_expansion_rate.py " + " ".join(
        argv if argv is not None else sys.argv[1:])
    lines = ["# Composite search: nodes expanded per CPU-second\n", f"Command: `{cmd}`\n",
             f"Each run stops after {a.states} generated states; least CPU of {a.repeat}.\n",
             "| level | tree | expanded | generated | CPU s | expanded / CPU s | vs baseline |",
             "|---|---|---|---|---|---|---|"]
    for level in a.levels:
        base_rate = None
        for name, tree, opts in configs:
            best = None
            for _ in range(a.repeat):
                r = run(tree, level, a.states, opts)
                if best is None or r["cpu"] < best["cpu"]:
                    best = r
            rate = best["expanded"] / best["cpu"]
            base_rate = base_rate or rate
            lines.append(f"| {Path(level).name} | {name} | {best['expanded']} | "
                         f"{best['generated']} | {best['cpu']:.2f} | {rate:.0f} | "
                         f"{rate / base_rate:.2f}x |")
            print(lines[-1], flush=True)
    md = "\n".join(lines) + "\n"
    Path(a.out).write_text(md)
    print(md)


if __name__ == "__main__":
    main()
