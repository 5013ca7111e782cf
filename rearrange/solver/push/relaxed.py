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

from collections import defaultdict, deque

from rearrange.geometry.grid import DIRECTIONS, GridWorld
from rearrange.solver.push.space import DIR_ORDER


def relaxed_reach(world: GridWorld, budget=None):
    """The placements each body reaches, and the robot's cells, in the relaxed world.
    ``budget`` (a :class:`~rearrange.budget.Budget`) is ticked at every push looked at:
    with hundreds of bodies the sweep alone can take seconds.

    Event driven: a push that cannot be made yet waits on the one fact it lacks (a cell to
    become clear, or the robot to reach a pushing cell) and is looked at again only when
    that fact appears, so every push is examined a few times at most.
    """
    occupied = {cell for b in world.bodies for cell in b.cells(b.start)}
    H, W = world.shape
    clear = {(r, c) for r in range(H) for c in range(W)
             if not world.walls[r, c] and (r, c) not in occupied}
    robot: set = set()
    at: list[set] = [set() for _ in world.bodies]
    wait_clear: dict = defaultdict(list)
    wait_robot: dict = defaultdict(list)
    queue: deque = deque()

    def add_robot(x):
        stack = [x]
        while stack:
            c = stack.pop()
            if c in robot:
                continue
            robot.add(c)
            queue.extend(wait_robot.pop(c, ()))
            r, k = c
            for q in ((r - 1, k), (r + 1, k), (r, k - 1), (r, k + 1)):
                if q in clear and q not in robot:
                    stack.append(q)

    def add_clear(x):
        if x in clear:
            return
        clear.add(x)
        queue.extend(wait_clear.pop(x, ()))
        r, k = x
        if any(q in robot for q in ((r - 1, k), (r + 1, k), (r, k - 1), (r, k + 1))):
            add_robot(x)

    def add_at(i, a):
        at[i].add(a)
        queue.extend((i, a, name) for name in DIR_ORDER)

    for i, b in enumerate(world.bodies):
        add_at(i, b.start)
    add_robot(world.robot)
    while queue:
        if budget is not None:
            budget.tick("the relaxed reachability test")
        i, a, name = att = queue.popleft()
        b = world.bodies[i]
        d = DIRECTIONS[name]
        a2 = (a[0] + d[0], a[1] + d[1])
        if a2 in at[i]:
            continue
        cells = set(b.cells(a))
        new = b.cells(a2)
        if not all(world.is_free_static(x) for x in new):
            continue
        missing = next((x for x in new if x not in cells and x not in clear), None)
        if missing is not None:
            wait_clear[missing].append(att)
            continue
        pushers = [(s[0] - d[0], s[1] - d[1]) for s in cells]
        pushers = [p for p in pushers if p not in cells and world.is_free_static(p)
                   and b.allows(p, a, d)]
        ready = [p for p in pushers if p in robot]
        if not ready:
            for p in pushers:
                wait_robot[p].append(att)
            continue
        add_at(i, a2)
        for x in cells - set(new):
            add_clear(x)
        for p in ready:
            add_robot((p[0] + d[0], p[1] + d[1]))
    return at, robot


def relaxed_infeasibility(world: GridWorld, budget=None) -> str | None:
    """A proof of infeasibility from the relaxed world, or None (``max_chain`` 1 only)."""
    from rearrange.solver.push.matching import matchable

    if world.max_chain != 1:
        return None
    at, robot = relaxed_reach(world, budget)
    for i, b in enumerate(world.bodies):
        if world.group_of[i] is None and b.goal not in at[i]:
            return (f"body {b.name} cannot reach its goal even in the relaxed world "
                    "(placements and cleared cells never lost): other bodies wall it in")
    for members in world.groups:
        goals = {world.bodies[j].goal for j in members}
        if not matchable({j: at[j] & goals for j in members}, goals):
            names = ", ".join(world.bodies[j].name for j in members)
            return f"bodies {names} cannot reach distinct goals even in the relaxed world"
    if world.robot_goal is not None and world.robot_goal not in robot:
        return "the robot cannot reach its goal even in the relaxed world"
    return None
