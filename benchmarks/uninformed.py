"""What the decomposition buys: the basic pushing planner vs. ELPLAN on the same problems.

The basic planner (Sec. IV, ``--method basic``) is a breadth-first search of the composite
configuration space (every body's anchor and the robot's region): complete and optimal in
pushes, but exponential in the number of bodies.  ELPLAN (Sec. VII) decomposes the problem
into single-body pushes ordered by precedence graphs (and falls back to the composite
search under a lower bound when it cannot).  ``--method astar`` is the composite space
searched by A* under that bound: optimal in pushes like the basic planner, so the two
columns side by side show what the bound buys.  All run through the batch layer
(``rearrange.batch``, one worker process) on random maze problems with a time limit
each; every plan is replayed by the checker of ``rearrange check``; the table reports solved
counts, median times, plan lengths and the composite states the basic planner generated.

    python benchmarks/uninformed.py                    # the committed run
    python benchmarks/uninformed.py --movables 2-8 --per-size 5 --time-limit 120
"""
from __future__ import annotations

import argparse
import sys
import tempfile
from pathlib import Path

sys.path.insert(0, str(Path(__file__).resolve().parent))

from vs_classical import (ROOT, command_line, machine_note, make_problems,  # noqa: E402
                          parse_sizes, problems_note, record, run_ours, write_results)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--movables", default="2-6", help="sizes, e.g. 2-6")
    ap.add_argument("--per-size", type=int, default=2)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--rows", type=int, default=16)
    ap.add_argument("--cols", type=int, default=24)
    ap.add_argument("--time-limit", type=float, default=30.0, help="per run, seconds")
    ap.add_argument("--methods", default="elplan,basic,astar",
                    help="methods to run, the first is the base of the ratios")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/uninformed"))
    ap.add_argument("--workdir", default=None)
    args = ap.parse_args(argv)
    work = Path(args.workdir or tempfile.mkdtemp(prefix="uninformed_"))
    problems = make_problems(parse_sizes(args.movables), args.per_size, args.seed,
                             args.rows, args.cols, work)
    rows = []
    methods = args.methods.split(",")
    results = [run_ours(problems, work / m, args.time_limit, m, records=Path(
        args.out).with_name(f"{Path(args.out).name}_{m}_records.jsonl")) for m in methods]
    for k, (n, path, _) in enumerate(problems):
        for by_method in results:
            record(rows, by_method[k], n, path)
    command = command_line("uninformed.py", argv)
    notes = [problems_note(args) + " (the generator and seed of vs_classical.md).",
             "Times: wall clock of the batch record (a worker that imported the package "
             "once: load, solve, check), medians over solved "
             "runs; ratio = first method / the others per instance solved by both (< 1: "
             "the first is faster).  `states`: composite configurations the composite "
             "searches closed (result.stats['states']; at the limit: how far it got).",
             machine_note()]
    planners = [f"ours-{m}" for m in args.methods.split(",")]
    print(write_results(rows, planners, command, Path(args.out), notes,
                        extra_cols=("states",)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
