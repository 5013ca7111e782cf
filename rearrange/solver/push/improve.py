"""Fewer pushes for a plan already found (beyond the paper).

ELPLAN's plans are linear or ε-linear by construction (Sec. VII): each body is pushed home
along a shortest path of its own, perturbed bodies go out of the way and back, and nothing
asks for the fewest pushes overall.  On Microban I a fifth of its plans have more than 1.2
times the fewest pushes (#5: 12 against 6, ``benchmarks/sokoban_optimal.py``).

Once a plan of P pushes is known, A* in the composite space (weight 1, the admissible push
bound of :mod:`~rearrange.solver.push.ccs_heuristic`) is asked for a plan of fewer than P
pushes: every state whose pushes so far plus its bound reach P is cut, so the search is
much smaller than a blind A*.  It ends in one of three ways:

- a plan: it has the fewest pushes of all (A* with a consistent bound), and replaces the
  first;
- exhausted: no plan has fewer than P pushes, so the first plan has the fewest;
- its state cap (a count, so that the answer never depends on the machine's load) or the
  time ran out: the first plan stands.
"""
from __future__ import annotations

import time

from rearrange.budget import Budget, LimitReached
from rearrange.result import Result, Status

#: The improvement's default cap on generated states.  On Microban I at 60 s a level
#: (``benchmarks/sokoban_optimal.py``, docs/push_search.md) it brings every plan LM-cut can
#: check to the fewest pushes (20,000 left #83 at 1.34 times), for 7 % more time in all.
IMPROVE_STATES = 50_000


def fewer_pushes(world, res: Result, budget: Budget, max_states: int, segments_of,
                 max_memory: float | None = None, deadlocks: bool = True,
                 corrals: bool = True) -> Result:
    """``res`` (a solved plan) or a plan with fewer pushes, with the improvement's stats
    (``improve_*``).  ``segments_of(segments)`` turns the search's segments into a plan
    dict in the caller's format."""
    from rearrange.solver.push.ccs_heuristic import PushLowerBound
    from rearrange.solver.push.composite import composite_search

    before = res.plan["n_pushes"]
    t0 = time.perf_counter()
    stats = {"improve_pushes_before": before, "improve_states": 0}
    try:
        h = PushLowerBound(world, budget)
        status, segments, out = composite_search(
            world, budget, max_states, heuristic=h, weight=1, max_memory=max_memory,
            deadlocks=deadlocks, corrals=corrals, packing=False, tunnels=False,
            bound=before)
    except LimitReached:
        status, segments, out = Status.LIMIT, [], {"limit": "time"}
    stats["improve_states"] = out.get("generated", 0)
    stats["time_improve"] = round(time.perf_counter() - t0, 6)
    if status == Status.OPTIMAL:
        plan = segments_of(segments)
        stats["improve_result"] = "fewer pushes"
        evidence = [(f"composite A* below the plan's {before} pushes: a plan of "
                     f"{plan['n_pushes']}, the fewest")]
    elif status == Status.INFEASIBLE:
        plan = res.plan
        stats["improve_result"] = "fewest already"
        evidence = [(f"composite A* exhausted every plan of fewer than {before} pushes: "
                     "the plan has the fewest")]
    else:
        stats["improve_result"] = f"limit ({out.get('limit', 'time')})"
        merged = dict(res.stats, **stats)
        return Result(res.status, dict(res.plan, stats=merged), merged)
    merged = dict(res.stats, **stats)
    plan = dict(plan, status=Status.OPTIMAL.value, evidence=res.plan["evidence"] + evidence,
                stats=merged)
    return Result(Status.OPTIMAL, plan, merged)
