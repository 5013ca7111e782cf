"""Which pebble method suits an instance, and the ``auto`` method that applies the rule.

The complete arrangement search (:mod:`~rearrange.solver.pebble.baseline`) visits every
arrangement reachable from the start, one conflict-free path query per candidate move, so its
cost grows with the number of *reachable arrangements* (sets of ``k`` stable poses no two of
which overlap, reachable by single moves).  The RPG planner (Sec. IV) pays per RPG instead
(``O((k + b)^2)`` minimum-conflict paths, every signature joined to the hyper-graph), which pays
off when the reachable arrangements are too many to enumerate.  When they are few -- a crowded
shelf, where most poses are blocked and each arrangement allows a handful of moves -- the
search is faster, and it is complete and proves infeasibility, which the RPG planner cannot:
on a jammed shelf the RPG planner can only spend its whole budget.  The number of reachable
arrangements is not known in advance (counting all non-overlapping ``k``-subsets of the poses
overestimates it by orders of magnitude on crowded shelves), so the rule probes:

1. no pose free beside the start or the goal: no RPG can move an object off it (an RPG holds
   an arrangement and at least one blank pose, Alg. 1), so run the search to the end;
2. otherwise run the search for at most ``search_queries`` path queries (a count, not a time,
   so that the same instance and seed give the same plan): when it finishes, its answer stands
   (a plan with the fewest actions, or infeasibility on the roadmap);
3. otherwise run the RPG planner with the remaining budget.
"""
from __future__ import annotations

import networkx as nx

from rearrange.budget import Budget
from rearrange.result import Result


def most_objects(overlap, poses) -> int:
    """The most pairwise non-overlapping poses among ``poses`` (a maximum independent set of
    the overlap graph: a maximum clique of its complement)."""
    g = nx.Graph()
    poses = sorted(int(p) for p in poses)
    g.add_nodes_from(poses)
    g.add_edges_from((p, q) for i, p in enumerate(poses) for q in poses[i + 1:]
                     if not overlap[p, q])
    clique, _ = nx.max_weight_clique(g, weight=None)
    return len(clique)


def room_beside(overlap, arrangement, poses) -> list:
    """The poses that an object could occupy beside ``arrangement`` without overlap."""
    arr = set(arrangement)
    return [p for p in poses if p not in arr and not any(overlap[p, q] for q in arr)]


def solve_auto(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
               b: int = 2, smooth: bool = True, max_rpgs: int = 5000, goal_bias: float = 0.5,
               signatures: str = "reachable", search_queries: int = 30000, roadmap=None,
               cache_dir: str | None = None) -> Result:
    """The complete search or the RPG planner, by the rule of the module docstring."""
    budget = Budget.of(budget)
    from rearrange.solver.pebble.baseline import search_arrangements
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.mcp import ConflictSearch
    from rearrange.solver.pebble.planner import solve_rpg
    from rearrange.solver.pebble.reach import reachable_poses

    rm = roadmap if roadmap is not None else roadmap_for(world, cache_dir, budget=budget)[0]
    search = ConflictSearch(rm)
    poses = reachable_poses(search)
    jammed = [name for name, arr in (("start", world.start), ("goal", world.goal))
              if not room_beside(world.pose_overlap, arr, poses)]
    limit = None if jammed else int(search_queries)
    result = search_arrangements(world, search, budget, max_queries=limit)
    chosen, why = "search", (f"no pose free beside the {jammed[0]}" if jammed
                             else "the search finished within its probe")
    if result.stats.get("cut"):
        probe = result.stats
        result = solve_rpg(world, budget=budget, seed=seed, progress=progress, b=b,
                           smooth=smooth, max_rpgs=max_rpgs, goal_bias=goal_bias,
                           signatures=signatures, roadmap=rm)
        chosen, why = "rpg", f"the search was cut after {probe['path_queries']} path queries"
        result.stats.update(probe_states=probe["states"], probe_queries=probe["path_queries"])
    result.stats.update(chosen=chosen, chosen_because=why)
    if result.plan is not None:
        result.plan["method"] = chosen
    return result
