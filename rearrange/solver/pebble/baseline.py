"""Baseline: complete search over unlabelled arrangements of the roadmap's pose set
(Krontiris et al. 2014, Sec. VII asks for, but does not run, a brute-force comparison).

A state is a set of ``k`` occupied stable poses; a step moves one object from an occupied pose
``p`` to a free pose ``p2`` that overlaps no other object, and is allowed when the roadmap has
a three-segment path with no conflict given the other ``k - 1`` objects.  Breadth-first
search, so the plan has the fewest pick-and-place actions of all plans on this roadmap; when
the search exhausts every reachable arrangement the answer is INFEASIBLE (on this roadmap).
"""
from __future__ import annotations

from collections import deque

from rearrange.budget import Budget
from rearrange.result import Result, Status
from rearrange.solver.pebble.plan import action_from_path, plan_length


def solve_baseline(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
                   roadmap=None, cache_dir: str | None = None) -> Result:
    budget = Budget.of(budget)
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.mcp import ConflictSearch

    rm = roadmap if roadmap is not None else roadmap_for(world, cache_dir, budget=budget)[0]
    search = ConflictSearch(rm)
    start, goal = frozenset(world.start), frozenset(world.goal)
    parent = {start: None}
    queue = deque([start])
    queries = 0
    found = start == goal
    while queue and not found:
        if budget.expired():
            return Result(Status.LIMIT, None, {"states": len(parent),
                                                "path_queries": queries, **rm.summary()})
        alpha = queue.popleft()
        for p in sorted(alpha):
            rest = alpha - {p}
            for p2 in range(rm.n_poses):
                if p2 in alpha or any(world.pose_overlap[p2, o] for o in rest):
                    continue
                nxt = rest | {p2}
                if nxt in parent:
                    continue
                queries += 1
                path = search.free_path(p, p2, rest)
                if path is None:
                    continue
                parent[nxt] = (alpha, path)
                if nxt == goal:
                    found = True
                    break
                queue.append(nxt)
            if found:
                break
    stats = {"states": len(parent), "path_queries": queries,
             **{f"roadmap_{k}": v for k, v in rm.summary().items()}}
    if not found:
        return Result(Status.INFEASIBLE, None, stats)
    paths, s = [], goal
    while parent[s] is not None:
        s, path = parent[s]
        paths.append(path)
    actions = [action_from_path(world, rm, p) for p in reversed(paths)]
    stats.update(actions=len(actions), length=plan_length(actions))
    return Result(Status.OPTIMAL, {"actions": actions}, stats)
