"""PushCPath() and IsPushable() on a world, with the other bodies frozen (Sec. IV, VI-B).

>>> from rearrange.io.grid_push import load_grid_push
>>> w = load_grid_push({"kind": "grid-push", "map": ["######", "#@A  #", "######"],
...                     "goal": ["######", "#   A#", "######"]})
>>> push_c_path(w, "A", ((1, 1), (1, 2)), (1, 4)).moves
'RR'
>>> is_pushable(w, "A", (1, 4), (1, 2))
False
"""
from __future__ import annotations

from rearrange.geometry.grid import Cell, GridWorld
from rearrange.solver.push.search import CostMap, ForwardSearch, PushPath
from rearrange.solver.push.space import PushSpace, frozen_blocked


def _index(world: GridWorld, body) -> int:
    return world.index[body] if isinstance(body, str) else int(body)


def body_space(world: GridWorld, i: int, frozen=None) -> PushSpace:
    """The pushing space of body i with the others frozen at ``frozen`` (anchors; default:
    their start placements; ``None`` entries leave a body out)."""
    anchors = world.start.anchors if frozen is None else frozen
    return PushSpace(frozen_blocked(world, anchors, i), world.bodies[i])


def push_c_path(world: GridWorld, body, start: tuple[Cell, Cell], goal, *, frozen=None,
                robot_goal: Cell | None = None) -> PushPath | None:
    """PushCPath (Def. 10): a pushing C-path of one body from ``start = (robot cell,
    anchor)`` to the goal anchor ``goal`` (or a ``(robot cell, anchor)`` pair), every
    transit move included; fewest pushes, then fewest moves.  ``None`` if none exists.
    """
    i = _index(world, body)
    sp = body_space(world, i, frozen)
    if isinstance(goal[0], tuple):
        robot_goal, goal = goal
    robot, anchor = start
    a0, r0 = sp.flat(anchor), sp.flat(robot)
    if not sp.can_place(a0) or sp.blocked[robot] or r0 in set(sp.body_cells(a0).tolist()):
        return None
    cmap = CostMap(sp, [sp.flat(goal)], None if robot_goal is None else sp.flat(robot_goal))
    return cmap.restore(a0, r0)


def is_pushable(world: GridWorld, body, q0: Cell, qG, *, frozen=None) -> bool:
    """IsPushable (Def. 8): can the body be pushed from anchor q0 to anchor qG (or to any of
    a list of anchors), ignoring where the robot starts and ends?"""
    i = _index(world, body)
    sp = body_space(world, i, frozen)
    goals = [qG] if isinstance(qG[0], int) else list(qG)
    return pushable_in(sp, sp.flat(q0), [sp.flat(g) for g in goals])


def pushable_in(sp: PushSpace, a0: int, goals: list[int]) -> bool:
    """IsPushable on a prepared space (flat anchors)."""
    if not sp.can_place(a0):
        return False
    if a0 in goals:
        return True
    sources = [(a0, k) for k in sp.regions_touching(a0)]
    return ForwardSearch(sp, sources, goal_anchors=goals, first_goal=True).reached_goal


def sweep_in(sp: PushSpace, a0: int, goals: list[int]) -> set[int] | None:
    """The cells one unconstrained pushing path from a0 to a goal touches (body cells at
    every placement, robot cells of every walk and push), or None when there is none.

    Used to skip precedence tests: a frozen body that touches none of these cells cannot
    block that path."""
    if not sp.can_place(a0):
        return None
    if a0 in goals:
        return set()
    sources = [(a0, k) for k in sp.regions_touching(a0)]
    fs = ForwardSearch(sp, sources, goal_anchors=goals, first_goal=True)
    if not fs.reached_goal:
        return None
    target = min((n for n in fs.dist if n[0] in goals), key=lambda n: (fs.dist[n], n))
    # start the walk from some contact cell of the chosen source region
    from rearrange.solver.push.search import _distance_to

    togo = _distance_to(fs, target)
    src = next(n for n in sorted(sources) if n in togo)
    lab = sp.labels(a0)
    robot = next(p for name in sp.contacts for off in sp.contacts[name]
                 if (p := sp.contact_cell(a0, off)) is not None and lab[p] == src[1])
    path = fs.path_to(a0, robot, target)
    cells = set(path.robot_cells)
    for a in path.anchors:
        cells.update(sp.body_cells(a).tolist())
    return cells
