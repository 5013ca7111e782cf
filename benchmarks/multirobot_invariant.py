"""How often the horizon-free invariant (``encodings.multirobot_invariant``) proves a team
too small, against the brute-force oracle, on random small box worlds and the staircases.

    python benchmarks/multirobot_invariant.py [--worlds 300] [--seed 0]

Random worlds are drawn by the property tests' strategies (integer worlds and corridor
mazes, teams of 1-3); each pair brute force calls infeasible counts as *trivial* when the
FTG has no start-to-goal path at all, else as *with a path*, and the invariant either
proves it or not.  A pair brute force can solve that the invariant "proves" is a bug
(the script exits 1).  Staircases: the needed team minus one.  Writes
``benchmarks/results/multirobot_invariant.json``.
"""
from __future__ import annotations

import argparse
import json
import os
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, os.path.join(HERE, ".."))
sys.path.insert(0, HERE)

from rearrange.budget import Budget  # noqa: E402
from rearrange.solver.multirobot.bruteforce import Oracle  # noqa: E402
from rearrange.solver.multirobot.prepare import setup  # noqa: E402
from rearrange.solver.multirobot.walk import relevant, too_few  # noqa: E402


def random_pairs(worlds: int, seed: int) -> dict:
    from hypothesis import HealthCheck, given, settings
    from hypothesis import strategies as st

    from tests.test_multirobot_oracle import _usable, corridor_worlds, integer_worlds

    counts = {"worlds": 0, "feasible": 0, "infeasible_trivial": 0, "infeasible_path": 0,
              "proved_path": 0, "unsound": 0}

    @settings(max_examples=worlds, deadline=None, database=None, derandomize=True,
              suppress_health_check=list(HealthCheck))
    @given(st.one_of(corridor_worlds(), integer_worlds()))
    def run(world):
        if not _usable(world):
            return
        counts["worlds"] += 1
        oracle = Oracle(world)
        _, prep, start, goal = setup(world, Budget(60))
        nodes = relevant(prep, start, goal)[0]
        for n in (1, 2, 3):
            proved = too_few(prep, start, goal, n, Budget(60))
            if oracle.reachable(n):
                counts["feasible"] += 1
                counts["unsound"] += proved
            elif goal not in nodes:
                counts["infeasible_trivial"] += 1
            else:
                counts["infeasible_path"] += 1
                counts["proved_path"] += proved

    run()
    return counts


def staircases() -> list:
    from multirobot import staircase

    rows = []
    for turns in (1, 2, 3, 4, 9):
        w = staircase(turns)
        _, prep, start, goal = setup(w, Budget(60))
        t = time.perf_counter()
        proved = too_few(prep, start, goal, turns, Budget(60))
        rows.append({"turns": turns, "team": turns, "proved": proved,
                     "seconds": round(time.perf_counter() - t, 3)})
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", type=int, default=300)
    ap.add_argument("--seed", type=int, default=0, help="(the strategies are derandomized)")
    ap.add_argument("--out", default=os.path.join(HERE, "results",
                                                  "multirobot_invariant.json"))
    a = ap.parse_args(argv)
    t = time.perf_counter()
    counts = random_pairs(a.worlds, a.seed)
    stairs = staircases()
    print("random worlds (teams 1-3):", json.dumps(counts))
    for r in stairs:
        print(f"staircase of {r['turns']} turns, {r['team']} robots (one fewer than needed): "
              f"{'proved' if r['proved'] else 'no invariant'} in {r['seconds']} s")
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as fh:
        json.dump({"random": counts, "staircases": stairs,
                   "seconds": round(time.perf_counter() - t, 1),
                   "note": "2 cores shared with other engineers' jobs"}, fh, indent=1)
    return 1 if counts["unsound"] else 0


if __name__ == "__main__":
    raise SystemExit(main())
