"""How often the horizon-free proofs prove a team too small, against the brute-force
oracle, on random small box worlds and the staircases: the inductive invariant
(``encodings.multirobot_invariant``) alone, and the complete CP-SAT engine (walk model,
invariant and the completeness threshold of ``encodings.multirobot_induction``).

    python benchmarks/multirobot_invariant.py [--worlds 300] [--seed S] [--limit 20]

Random worlds are drawn by the property tests' strategies (integer worlds and corridor
mazes, teams of 1-3); each pair brute force calls infeasible counts as *trivial* when the
FTG has no start-to-goal path at all or the start node has no room for the team, else as
*with a path*, and the invariant either
proves it or not; the complete engine (``engine="cpsat"``, ``--limit`` seconds a query)
answers every pair, and its answers are compared with brute force.  A pair brute force can
solve that either "proves" infeasible, or one it cannot that the engine solves, is a bug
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
from rearrange.solver.multirobot.prepare import ncomp, setup  # noqa: E402
from rearrange.solver.multirobot.search import initial_assignments  # noqa: E402
from rearrange.budget import LimitReached  # noqa: E402
from rearrange.solver.multirobot.walk import cp_walk, relevant  # noqa: E402
from rearrange.solver.multirobot.walk import too_few as invariant_too_few  # noqa: E402


def complete(world, n, limit):
    """(answer, seconds) of the complete CP-SAT engine: "infeasible", "solved", "limit"."""
    import rearrange

    t = time.perf_counter()
    r = rearrange.solve(world, "p1", robots=n, engine="cpsat", time_limit=limit)
    if r.plan is not None:
        assert rearrange.check(world, r), "a plan that does not replay"
    return r.status.value if r.status.value != "optimal" else "solved", \
        time.perf_counter() - t


#: Every question ``run`` asks, with both proofs' answers (filled by :func:`too_few`).
ASKED: list = []
LIMIT = [20.0]


def too_few(prep, start, goal, n, budget):
    """The invariant's answer, as ``run`` asks it; also records the complete engine's
    (``walk.cp_walk``, the walk model with invariant and completeness threshold)."""
    proved = invariant_too_few(prep, start, goal, n, budget)
    t = time.perf_counter()
    try:
        found = cp_walk(prep, start, goal, Budget(LIMIT[0]), team=n)[0]
    except LimitReached:
        found = "limit"
    room = bool(initial_assignments(ncomp(prep, start), n))
    reachable = Oracle(prep.world).reachable(n)
    ASKED.append({"n": n, "invariant": proved, "complete": found, "room": room,
                  "wrong": found == "limit" or (found == "found") != reachable,
                  "path": goal in relevant(prep, start, goal)[0],
                  "seconds": round(time.perf_counter() - t, 3)})
    return proved


def random_pairs(worlds: int, seed: int | None, limit: float = 20.0) -> dict:
    """Counts over the random worlds.  ``run`` is kept as it was written when the
    invariant was measured first: the derandomized draws hash its source, so the same
    299 worlds are drawn (``seed`` draws others)."""
    from hypothesis import HealthCheck, given, settings
    from hypothesis import seed as hseed
    from hypothesis import strategies as st

    from tests.test_multirobot_oracle import _usable, corridor_worlds, integer_worlds

    LIMIT[0] = limit
    del ASKED[:]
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

    if seed is not None:
        run = hseed(seed)(run)  # an explicit seed comes before derandomize
    run()
    # the complete engine's answers, beside the oracle's classification above
    none = [q for q in ASKED if q["complete"] == "none"]
    found = [q for q in ASKED if q["complete"] == "found"]
    hard = [q for q in none if q["path"]]
    counts.update(
        complete_found=len(found), complete_none=len(none),
        complete_limit=sum(q["complete"] == "limit" for q in ASKED),
        # a wrong answer (or none): the engine against brute force, pair by pair
        complete_wrong=sum(q["wrong"] and q["complete"] != "limit" for q in ASKED),
        complete_proved_path=len(hard),
        path_no_room=sum(not q["room"] for q in hard),
        path_seconds=[q["seconds"] for q in hard],
        complete_seconds_max=max([q["seconds"] for q in ASKED] + [0.0]))
    return counts


def staircases(limit: float, turns_list=(1, 2, 3, 4, 9, 19)) -> list:
    from multirobot import staircase

    rows = []
    for turns in turns_list:
        w = staircase(turns)
        _, prep, start, goal = setup(w, Budget(60))
        t = time.perf_counter()
        proved = invariant_too_few(prep, start, goal, turns, Budget(60))
        row = {"turns": turns, "team": turns, "proved": proved,
               "seconds": round(time.perf_counter() - t, 3)}
        answer, secs = complete(w, turns, limit)
        row.update(complete=answer, complete_seconds=round(secs, 3))
        rows.append(row)
    return rows


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--worlds", type=int, default=300)
    ap.add_argument("--seed", type=int, default=None,
                    help="seed of the worlds' draws (default: the derandomized ones)")
    ap.add_argument("--limit", type=float, default=20.0,
                    help="seconds a query of the complete engine on a random world")
    ap.add_argument("--stairs-limit", type=float, default=60.0,
                    help="seconds a query of the complete engine on a staircase")
    ap.add_argument("--no-stairs", action="store_true")
    ap.add_argument("--out", default=os.path.join(HERE, "results",
                                                  "multirobot_invariant.json"))
    a = ap.parse_args(argv)
    t = time.perf_counter()
    counts = random_pairs(a.worlds, a.seed, a.limit)
    stairs = [] if a.no_stairs else staircases(a.stairs_limit)
    print("random worlds (teams 1-3):", json.dumps(counts))
    for r in stairs:
        print(f"staircase of {r['turns']} turns, {r['team']} robots (one fewer than needed): "
              f"invariant {'proved' if r['proved'] else 'none'} in {r['seconds']} s; "
              f"complete engine {r['complete']} in {r['complete_seconds']} s")
    os.makedirs(os.path.dirname(a.out), exist_ok=True)
    with open(a.out, "w") as fh:
        json.dump({"random": counts, "staircases": stairs, "seed": a.seed,
                   "seconds": round(time.perf_counter() - t, 1),
                   "note": "2 cores shared with other engineers' jobs"}, fh, indent=1)
    wrong = counts["complete_wrong"] + sum(r["complete"] == "solved" for r in stairs)
    return 1 if counts["unsound"] or wrong else 0


if __name__ == "__main__":
    raise SystemExit(main())
