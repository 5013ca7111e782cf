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
from typing import TYPE_CHECKING

from rearrange.budget import Budget
from rearrange.result import Result, Status
from rearrange.solver.pebble.plan import action_from_path, plan_length

if TYPE_CHECKING:
    from rearrange.solver.pebble.mcp import ConflictPath


def solve_baseline(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
                   roadmap=None, cache_dir: str | None = None) -> Result:
    budget = Budget.of(budget)
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.mcp import ConflictSearch

    rm = roadmap if roadmap is not None else roadmap_for(world, cache_dir, budget=budget)[0]
    return search_arrangements(world, ConflictSearch(rm), budget)


def search_arrangements(world, search, budget: Budget, max_queries: int | None = None) -> Result:
    """The breadth-first search; ``max_queries`` path queries at most, after which the result
    is ``UNKNOWN`` with no plan (``stats["cut"]``) so that a caller can switch methods."""
    rm = search.rm
    start, goal = frozenset(world.start), frozenset(world.goal)
    parent: dict[frozenset[int], tuple[frozenset[int], ConflictPath] | None] = {start: None}
    queue = deque([start])
    queries = 0
    found = start == goal
    while queue and not found:
        if budget.expired():
            return Result(Status.LIMIT, None, {"states": len(parent),
                                                "path_queries": queries, **rm.summary()})
        if max_queries is not None and queries >= max_queries:
            return Result(Status.UNKNOWN, None, {"states": len(parent), "path_queries": queries,
                                                  "cut": True})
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
    paths: list[ConflictPath] = []
    link = parent[goal]
    while link is not None:
        s, path = link
        paths.append(path)
        link = parent[s]
    actions = [action_from_path(world, rm, p) for p in reversed(paths)]
    stats.update(actions=len(actions), length=plan_length(actions))
    return Result(Status.OPTIMAL, {"actions": actions}, stats)
