"""P3 optimization on the FTG (Lindzey et al. 2014, Sec. 5, last paragraph): "ordering the
FTG traversal" by the number of robots or by object path length.

Minimum robots.  The occupancy abstraction (``search``) decides whether any number works
and yields a walk; the fewest robots that walk needs bounds the answer; the exact
assignment search is run for each smaller team size (more robots never hurt, so the first
that succeeds is the minimum).  Shortest path.  Dijkstra over the abstraction gives the
shortest object path over FTG nodes that some team can push; the exact search with that
walk's robot count returns a plan of the same length.
"""
from __future__ import annotations

from rearrange.budget import Budget
from rearrange.result import Result, Status
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.planner import plan_for_team, start_states
from rearrange.solver.multirobot.prepare import setup


def min_robots_prepared(prep, start, goal, budget):
    """("found", k), ("none", None) or ("limit", None)."""
    if start == goal:
        return "found", 0
    found, walk = S.search(prep.ftg, start_states(prep, start, None), goal, None,
                           budget, shortest=True)
    if found != "found":
        return found, None
    bound = S.walk_robot_count(prep.ftg, [s[0][0] for s in walk], budget)
    if bound is None:
        return "limit", None
    for n in range(1, bound):
        found, _ = S.search(prep.ftg, start_states(prep, start, n), goal, n, budget)
        if found == "limit":
            return "limit", None
        if found == "found":
            return "found", n
    return "found", bound


def min_robots(world, *, budget: Budget | None = None, seed: int = 0,
               progress: bool = False, engine: str = "auto") -> Result:
    """P3: the fewest robots that can push the object from start to goal, with a plan
    (``engine``: explicit propagation, or the CP-SAT walk model minimising the team)."""
    from rearrange.solver.multirobot.planner import _cp_plan, pick_engine

    budget, prep, start, goal = setup(world, Budget.of(budget))
    if pick_engine(engine, "p3", kind=getattr(world, "kind", None)) == "cpsat":
        stats = prep.stats()
        status, plan = _cp_plan(prep, start, goal, budget, seed, "P3-min", stats,
                                minimize=True)
        if plan is None:
            return Result(status, {"min_robots": None}, stats)
        plan["min_robots"] = plan["robot_count"]
        return Result(status, plan, stats)
    status, k = min_robots_prepared(prep, start, goal, budget)
    stats = prep.stats()
    if status == "limit":
        return Result(Status.LIMIT, None, stats)
    if status == "none":
        return Result(Status.INFEASIBLE, {"min_robots": None}, stats)
    plan = plan_for_team(prep, start, goal, k, budget, "P3-min", stats)
    if plan is None:
        return Result(Status.LIMIT, None, stats)
    plan["min_robots"] = k
    return Result(Status.OPTIMAL, plan, stats)


def shortest_path(world, *, budget: Budget | None = None, seed: int = 0,
                  progress: bool = False) -> Result:
    """P3: the shortest feasible object path over the FTG, and the robots it needs."""
    budget, prep, start, goal = setup(world, Budget.of(budget))
    stats = prep.stats()
    found, walk = S.search(prep.ftg, start_states(prep, start, None), goal, None,
                           budget, shortest=True)
    if found != "found":
        return Result(Status.LIMIT if found == "limit" else Status.INFEASIBLE, None, stats)
    k = S.walk_robot_count(prep.ftg, [s[0][0] for s in walk], budget)
    if k is None:
        return Result(Status.LIMIT, None, stats)
    plan = plan_for_team(prep, start, goal, k, budget, "P3-shortest", stats, shortest=True)
    if plan is None:
        return Result(Status.LIMIT, None, stats)
    plan["length"] = sum(abs(a[0] - b[0]) + abs(a[1] - b[1])
                         for a, b in zip(plan["object_path"], plan["object_path"][1:]))
    plan["robot_count"] = k
    return Result(Status.OPTIMAL, plan, stats)
