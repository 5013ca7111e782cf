"""Infeasibility by delete relaxation: facts only accumulate.

In the relaxed world a body may stand at every placement it ever reached at once, a cell
once vacated stays clear, and the robot stands at every cell it ever reached.  Every real
plan (with ``max_chain`` 1) is also a relaxed plan, so a goal the relaxed world cannot
reach proves the problem infeasible.  This sees what the single-body test cannot: bodies
that wall each other in (two boxes side by side against a wall, a body that can only leave
through a cell another body holds), the dead ends classical planners find with their
relaxed-reachability test.  Cost: a few sweeps over the placements each body can reach.
"""
from __future__ import annotations

from rearrange.geometry.grid import DIRECTIONS, GridWorld
from rearrange.solver.push.space import DIR_ORDER


def _flood(world: GridWorld, robot: set, clear: set) -> set:
    H, W = world.shape
    stack = list(robot)
    seen = set(robot)
    while stack:
        r, c = stack.pop()
        for q in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if q in clear and q not in seen:
                seen.add(q)
                stack.append(q)
    return seen


def relaxed_reach(world: GridWorld):
    """The placements each body reaches, and the robot's cells, in the relaxed world."""
    occupied = {cell for b in world.bodies for cell in b.cells(b.start)}
    H, W = world.shape
    clear = {(r, c) for r in range(H) for c in range(W)
             if not world.walls[r, c] and (r, c) not in occupied}
    robot = _flood(world, {world.robot}, clear)
    at = [{b.start} for b in world.bodies]
    changed = True
    while changed:
        changed = False
        for i, b in enumerate(world.bodies):
            for a in list(at[i]):
                cells = set(b.cells(a))
                for name in DIR_ORDER:
                    d = DIRECTIONS[name]
                    a2 = (a[0] + d[0], a[1] + d[1])
                    if a2 in at[i]:
                        continue
                    new = b.cells(a2)
                    if not all(world.is_free_static(x) for x in new):
                        continue
                    if not all(x in clear for x in new if x not in cells):
                        continue
                    pushers = [(s[0] - d[0], s[1] - d[1]) for s in cells
                               if (s[0] - d[0], s[1] - d[1]) not in cells]
                    pushers = [p for p in pushers if p in robot and b.allows(p, a, d)]
                    if not pushers:
                        continue
                    at[i].add(a2)
                    left = cells - set(new)
                    clear |= left
                    robot |= {(p[0] + d[0], p[1] + d[1]) for p in pushers}
                    changed = True
            robot = _flood(world, robot, clear)
    return at, robot


def relaxed_infeasibility(world: GridWorld) -> str | None:
    """A proof of infeasibility from the relaxed world, or None (``max_chain`` 1 only)."""
    from rearrange.solver.push.lplan import _matchable

    if world.max_chain != 1:
        return None
    at, robot = relaxed_reach(world)
    for i, b in enumerate(world.bodies):
        if world.group_of[i] is None and b.goal not in at[i]:
            return (f"body {b.name} cannot reach its goal even in the relaxed world "
                    "(placements and cleared cells never lost): other bodies wall it in")
    for members in world.groups:
        goals = {world.bodies[j].goal for j in members}
        if not _matchable({j: at[j] & goals for j in members}, goals):
            names = ", ".join(world.bodies[j].name for j in members)
            return f"bodies {names} cannot reach distinct goals even in the relaxed world"
    if world.robot_goal is not None and world.robot_goal not in robot:
        return "the robot cannot reach its goal even in the relaxed world"
    return None
