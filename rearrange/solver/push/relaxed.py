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
from rearrange.solver.push.search import neighbours
from rearrange.solver.push.space import DIR_ORDER, fitting_anchors


def relaxed_reach(world: GridWorld, budget=None):
    """The placements each body reaches, and the robot's cells, in the relaxed world:
    ``(at, robot)``, a set of anchors per body and a set of cells.  ``budget`` (a
    :class:`~rearrange.budget.Budget`) is ticked at every push looked at: with hundreds of
    bodies the sweep alone can take seconds.

    Event driven: a push that cannot be made yet waits on the one fact it lacks (a cell to
    become clear, or the robot to reach a pushing cell) and is looked at again only when
    that fact appears, so every push is examined a few times at most.  On flat cells and
    bytes, as the pushing spaces are: it runs in every solve.
    """
    H, W = world.shape
    nbrs = neighbours(H * W, W)
    floor = world.walls.inverted().flat
    clear = bytearray(floor)
    shapes = [tuple(dr * W + dc for dr, dc in b.shape) for b in world.bodies]
    for b, shape in zip(world.bodies, shapes):
        a = b.start[0] * W + b.start[1]
        for s in shape:
            clear[a + s] = 0
    fits = [fitting_anchors(floor, H, W, b.shape) for b in world.bodies]
    robot = bytearray(H * W)
    at: list[set[int]] = [set() for _ in world.bodies]
    wait_clear: dict = defaultdict(list)
    wait_robot: dict = defaultdict(list)
    queue: deque = deque()

    def add_robot(x):
        stack = [x]
        while stack:
            c = stack.pop()
            if robot[c]:
                continue
            robot[c] = 1
            if c in wait_robot:
                queue.extend(wait_robot.pop(c))
            stack.extend(q for q in nbrs[c] if clear[q] and not robot[q])

    def add_clear(x):
        if clear[x]:
            return
        clear[x] = 1
        if x in wait_clear:
            queue.extend(wait_clear.pop(x))
        if any(robot[q] for q in nbrs[x]):
            add_robot(x)

    def add_at(i, a):
        at[i].add(a)
        queue.extend((i, a, name) for name in DIR_ORDER)

    for i, b in enumerate(world.bodies):
        add_at(i, b.start[0] * W + b.start[1])
    add_robot(world.robot[0] * W + world.robot[1])
    wall = world.walls.flat
    while queue:
        if budget is not None:
            budget.tick("the relaxed reachability test")
        i, a, name = att = queue.popleft()
        dr, dc = DIRECTIONS[name]
        ar, ac = divmod(a, W)
        if not (0 <= ar + dr < H and 0 <= ac + dc < W):
            continue
        step = dr * W + dc
        a2 = a + step
        if a2 in at[i] or not fits[i][a2]:
            continue
        cells = [a + s for s in shapes[i]]
        body = set(cells)
        new = [a2 + s for s in shapes[i]]
        missing = next((x for x in new if x not in body and not clear[x]), None)
        if missing is not None:
            wait_clear[missing].append(att)
            continue
        b = world.bodies[i]
        pushers = []
        for (sr, sc), x in zip(b.shape, cells):
            r, c = ar + sr - dr, ac + sc - dc    # behind the body's cell x
            p = x - step
            if 0 <= r < H and 0 <= c < W and p not in body and not wall[p] and \
                    (b.contact == "any" or b.allows((r, c), (ar, ac), (dr, dc))):
                pushers.append(p)
        ready = [p for p in pushers if robot[p]]
        if not ready:
            for p in pushers:
                wait_robot[p].append(att)
            continue
        add_at(i, a2)
        for x in body.difference(new):
            add_clear(x)
        for p in ready:
            add_robot(p + step)
    return ([{divmod(a, W) for a in anchors} for anchors in at],
            {divmod(c, W) for c in range(H * W) if robot[c]})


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
