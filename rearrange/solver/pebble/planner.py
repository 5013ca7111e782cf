"""Similar-part rearrangement with pebble graphs: the whole planner (Krontiris et al. 2014).

Offline: the manipulation roadmap (cached).  Online: the start and goal hyper-nodes (RPGs on
exactly the start and goal poses), bidirectional growth of the hyper-graph with RPGs of
``k + b`` poses (:mod:`~rearrange.solver.pebble.growth`), the query, pebble motion within each RPG, and smoothing (Sec. IV-F).

Guarantees: probabilistically complete within the problems whose every grasped pose is
reachable from q_s (Sec. V) and within the roadmap; not optimal; cannot prove infeasibility
(a budget that runs out gives ``LIMIT``).
"""
from __future__ import annotations

import numpy as np

from rearrange.budget import Budget
from rearrange.result import Result, Status
from rearrange.solver.pebble.plan import action_from_path, plan_length


def solve_rpg(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False, b: int = 2,
              smooth: bool = True, max_rpgs: int = 5000, goal_bias: float = 0.5,
              signatures: str = "reachable", roadmap=None, cache_dir: str | None = None) -> Result:
    budget = Budget.of(budget)
    from rearrange.progress import Progress
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.hypergraph import HyperGraph
    from rearrange.solver.pebble.mcp import ConflictSearch
    from rearrange.solver.pebble.reach import reachable_poses
    from rearrange.solver.pebble.rpg import create_rpg

    quiet = not progress
    if roadmap is None:
        with Progress(1, "roadmap edges", quiet=quiet) as bar:
            roadmap = roadmap_for(world, cache_dir, progress=bar, budget=budget)[0]
    rm = roadmap
    search = ConflictSearch(rm)
    rng = np.random.default_rng(seed)
    k = world.k
    b_asked = int(b)
    candidates = reachable_poses(search)
    if tuple(sorted(world.start)) != tuple(sorted(world.goal)):
        from rearrange.solver.pebble.choose import most_objects, room_beside

        # Sec. V's assumption: an object on a pose no roadmap path leaves (or a goal pose
        # none reaches) can never be moved there, whatever the hyper-graph holds
        lone = sorted((set(world.start) ^ set(world.goal)) - set(candidates))
        if lone:
            return Result(Status.UNKNOWN, None, {"b": int(b), "seed": int(seed),
                                                 "gave_up": f"no roadmap path from or to "
                                                            f"pose {lone[0]}"})

        # every RPG holds an arrangement of a tree and at least one blank beside it: with no
        # free pose beside the start (or the goal) no RPG can ever move an object off it, and
        # growing the hyper-graph would only spend the budget (the search decides such cases)
        for name, arr in (("start", world.start), ("goal", world.goal)):
            if not room_beside(world.pose_overlap, arr, candidates):
                return Result(Status.UNKNOWN, None, {"b": int(b), "seed": int(seed),
                                                     "gave_up": f"no pose free beside the {name}"})
        # more blanks than the pose set can hold beside k objects: RPGs of what fits
        b = max(1, min(int(b), most_objects(world.pose_overlap, candidates) - k))
    hg = HyperGraph(search, world.pose_overlap, k, signatures=signatures)
    if tuple(sorted(world.start)) != tuple(sorted(world.goal)):
        from rearrange.solver.pebble.growth import reachable_blanks

        # a plan's first move is conflict-free with the other objects standing, and so is
        # its last (paths reverse): with no such move from the start (or into the goal) the
        # roadmap holds no plan, and no RPG around it could move an object
        for name, arr in (("start", world.start), ("goal", world.goal)):
            if not reachable_blanks(hg, arr, candidates, 1, np.random.default_rng(0)):
                return Result(Status.UNKNOWN, None, {"b": int(b), "seed": int(seed),
                                                     "gave_up": f"no object of the {name} "
                                                                "has a conflict-free move"})
    start_node = hg.create_hypernodes(create_rpg(search, world.start, hg.cache, k=k))[0]
    goal_node = hg.create_hypernodes(create_rpg(search, world.goal, hg.cache, k=k))[0]
    with Progress(max_rpgs if budget.time_limit is None else int(max(1, budget.time_limit)),
                  "hyper-graph", quiet=quiet) as bar:
        ok = hg.grow(rng, int(b), start_node, goal_node, candidates, budget, max_rpgs,
                     progress=bar, targets=(world.goal, world.start), bias=goal_bias)
    stats = {"hyper_nodes": len(hg.nodes),
             "hyper_edges": hg.graph.number_of_edges() // 2, "rpgs": len(hg.rpgs),
             "connect_node_tests": hg.connect_calls, "b": b_asked, "b_used": int(b),
             "seed": int(seed),
             **{f"roadmap_{key}": v for key, v in rm.summary().items()}}
    if not ok:
        status = Status.LIMIT if budget.expired() else Status.UNKNOWN
        return Result(status, None, stats)
    node_path = hg.query(start_node, goal_node)
    moves = hg.extract(node_path, world.start)
    actions = [action_from_path(world, rm, m) for m in moves]
    stats.update(hyper_path=len(node_path), length_before_smoothing=plan_length(actions),
                 actions_before_smoothing=len(actions))
    if smooth:
        from rearrange.solver.pebble.smoothing import smooth_plan

        actions = smooth_plan(world, search, actions, budget=budget)
    stats.update(actions=len(actions), length=plan_length(actions))
    return Result(Status.SOLVED, {"actions": actions, "method": "rpg"}, stats)
