"""The random problem generator of Sec. IX: maze worlds, kept only when non-trivial.

"Each generated problem was first submitted to a flat-problem planner and considered non
trivial only upon its failure."  The flat-problem planner (Sec. VI-A) takes one arbitrary
permutation (here: by name) and pushes each body home in turn with the others as
obstacles, taking the first contact each time; no backtracking.  Problems that are
provably infeasible by the static test (a body that cannot get home even alone) are
redrawn too: they say nothing about the planners.
"""
from __future__ import annotations

from rearrange.budget import Budget
from rearrange.geometry.grid import GridWorld
from rearrange.geometry.maze import MazeSpec, random_maze_world
from rearrange.solver.push.digraph import Digraph, add_path


def flat_planner_solves(world: GridWorld) -> bool:
    """The flat-problem planner: one arbitrary order, one contact per push."""
    from rearrange.solver.push.lplan import SearchStats, lplan_from

    g = Digraph()
    names = sorted(b.name for b in world.bodies)
    g.add_nodes_from(names)
    add_path(g, names)
    # max_plan_calls = n: a single descent, the first contact of each push (no backtrack)
    segs, _ = lplan_from(world, world.start, g, Budget(None), max(1, world.n), SearchStats(),
                         prune=False, first_contact=True)
    return segs is not None


def _movable_alone(walls, body) -> bool:
    """Can the body be pushed home in the empty world?  (Redraws hopeless goals.)"""
    from rearrange.solver.push.pushing import pushable_in
    from rearrange.solver.push.space import PushSpace

    sp = PushSpace(walls, body)
    return pushable_in(sp, sp.flat(body.start), [sp.flat(body.goal)])


def generate_maze(spec: MazeSpec, count: int, seed: int = 0, keep_trivial: bool = False,
                  max_tries: int | None = None):
    """Yield ``count`` problems (GridWorld) for a spec, deterministic for a seed."""
    from rearrange.solver.push.planners import static_infeasibility

    made, k = 0, 0
    limit = max_tries if max_tries is not None else 200 * max(1, count)
    while made < count and k < limit:
        world = random_maze_world(spec, [seed, spec.movables, k], movable=_movable_alone)
        k += 1
        if world is None or static_infeasibility(world):
            continue
        if not keep_trivial and flat_planner_solves(world):
            continue
        made += 1
        yield world
