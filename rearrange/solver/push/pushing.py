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

from rearrange.geometry.grid import DIRECTIONS, Cell, GridWorld
from rearrange.solver.push.search import (CostMap, ForwardSearch, GoalSearch, PushPath,
                                         walk_moves)
from rearrange.solver.push.space import PushSpace, frozen_blocked


def _index(world: GridWorld, body) -> int:
    return world.index[body] if isinstance(body, str) else int(body)


def body_space(world: GridWorld, i: int, frozen=None, budget=None) -> PushSpace:
    """The pushing space of body i with the others frozen at ``frozen`` (anchors; default:
    their start placements; ``None`` entries leave a body out); searches in it honour
    ``budget``."""
    anchors = world.start.anchors if frozen is None else frozen
    sp = PushSpace(frozen_blocked(world, anchors, i), world.bodies[i])
    sp.budget = budget
    return sp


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
    if not sp.can_place(a0) or sp.blocked[robot] or r0 in sp.body_cells(a0):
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


def pushable_in(sp: PushSpace, a0: int, goals: list[int], h: dict | None = None) -> bool:
    """IsPushable on a prepared space (flat anchors).

    With ``h`` (a lower bound of the pushes from each anchor to the goals, e.g.
    :func:`push_heuristic` of the static world), the search is A*: it expands far fewer
    nodes when the body can get home, and is exhaustive, like BFS, when it cannot.
    """
    if not sp.can_place(a0):
        return False
    if a0 in goals:
        return True
    sources = [(a0, k) for k in sp.regions_touching(a0)]
    if h is None:
        return ForwardSearch(sp, sources, goal_anchors=goals, first_goal=True).reached_goal
    return GoalSearch(sp, sources, goals, h).first_goal() is not None


def push_heuristic(sp: PushSpace, goals: list[int]) -> dict[int, int]:
    """Pushes from every anchor to the nearest goal, ignoring the robot's region (only its
    contact cell must be free): a lower bound of the true pushing cost in this world and
    in any world with more obstacles.  Anchors missing from the map cannot reach a goal."""
    dist = {g: 0 for g in goals if sp.can_place(g)}
    frontier = list(dist)
    free = sp.free
    while frontier:
        nxt = []
        for a2 in frontier:
            ar, ac = divmod(a2, sp.W)
            for name, step in sp.step.items():
                dr, dc = DIRECTIONS[name]
                if not (0 <= ar - dr < sp.H and 0 <= ac - dc < sp.W):
                    continue
                a = a2 - step
                if a in dist or not sp.fits[a]:
                    continue
                if any((p := sp.contact_cell(a, off)) is not None and free[p]
                       for off in sp.contacts[name]):
                    dist[a] = dist[a2] + 1
                    nxt.append(a)
        frontier = nxt
    return dist


def relaxed_pushable(sp: PushSpace, a0: int, goals) -> bool:
    """Whether a goal anchor can be reached from ``a0`` by pushes whose contact cell is
    free, wherever the robot is (the relaxation of :func:`push_heuristic`, searched
    forward and stopped at the first goal).  It holds whenever IsPushable does, at a
    fraction of its cost (no labelling of robot regions): a cheap test that rules a
    failing search out before it runs."""
    if not sp.can_place(a0):
        return False
    goals = set(goals)
    if a0 in goals:
        return True
    H, W, fits, free = sp.H, sp.W, sp.fits, sp.free
    seen = bytearray(H * W)
    seen[a0] = 1
    frontier = [a0]
    pushes = [(step, dr, dc, [(orow, ocol, orow * W + ocol) for orow, ocol in sp.contacts[name]])
              for name, step in sp.step.items() for dr, dc in (DIRECTIONS[name],)]
    while frontier:
        nxt = []
        for a in frontier:
            ar, ac = divmod(a, W)
            for step, dr, dc, offs in pushes:
                if not (0 <= ar + dr < H and 0 <= ac + dc < W):
                    continue
                a2 = a + step
                if seen[a2] or not fits[a2]:
                    continue
                for orow, ocol, oflat in offs:
                    if 0 <= ar + orow < H and 0 <= ac + ocol < W and free[a + oflat]:
                        break
                else:
                    continue
                if a2 in goals:
                    return True
                seen[a2] = 1
                nxt.append(a2)
        frontier = nxt
    return False


def sweep_in(sp: PushSpace, a0: int, goals: list[int], h: dict | None = None) -> set[int] | None:
    """The cells one pushing path from a0 to a goal touches (body cells at every
    placement, robot cells of every walk and push), or None when there is none.

    A frozen body that touches none of these cells cannot block that path: the
    precedence tests and LPLAN's forward checking skip their searches on that ground.
    The path is found by A* with ``h`` (by default :func:`push_heuristic` of this space).
    """
    if not sp.can_place(a0):
        return None
    if a0 in goals:
        return set()
    if h is None:
        h = push_heuristic(sp, goals)
    sources = [(a0, k) for k in sp.regions_touching(a0)]
    search = GoalSearch(sp, sources, goals, h)
    end, parent = search.first_goal(), search.parent
    if end is None:
        return None
    steps = []
    node = end
    while parent[node] is not None:
        prev, p, q = parent[node]
        steps.append((prev[0], p, q, node[0]))
        node = prev
    steps.reverse()
    cells: set[int] = set()
    robot = None
    for a, p, q, a2 in steps:
        if robot is not None and robot != p:
            walk = walk_moves(sp.labels(a), sp.W, robot, p)
            assert walk is not None  # the path's next contact lies in the robot's region
            cells.update(_walk_cells(robot, walk, sp.W))
        cells.add(p)
        cells.update(sp.body_cells(a))
        cells.update(sp.body_cells(a2))
        robot = q
    return cells


def _walk_cells(p: int, walk: str, W: int) -> list[int]:
    out = [p]
    for ch in walk:
        p += {"u": -W, "d": W, "l": -1, "r": 1}[ch]
        out.append(p)
    return out


def pushable_to(sp, a0: int, goal: int, h: dict) -> bool:
    """IsPushable (A* with ``h``), its exhaustive failures ruled out first by the cheap
    relaxation :func:`relaxed_pushable` (the same
    answer)."""
    return relaxed_pushable(sp, a0, [goal]) and pushable_in(sp, a0, [goal], h)


def a_star_push_path(sp, a0: int, robot: int, goal: int, h: dict):
    """Fewest pushes of one body from ``a0`` (the robot at ``robot``) to ``goal`` in its
    pushing space, by A* (:class:`~rearrange.solver.push.search.GoalSearch`), as a
    :class:`~rearrange.solver.push.search.PushPath` (a shortest walk to every contact);
    None when there is none."""
    if not sp.can_place(a0):
        return None
    k0 = sp.labels(a0)[robot]
    if k0 == 0:
        return None
    search = GoalSearch(sp, (a0, k0), [goal], h)
    end = search.first_goal()
    if end is None:
        return None
    steps = []
    node = end
    while search.parent[node] is not None:
        prev, p, q = search.parent[node]
        steps.append((prev[0], p, node[0]))
        node = prev
    steps.reverse()
    W = sp.W
    moves, cur, anchors, cells = [], robot, [a0], [robot]
    for a, p, a2 in steps:
        walk = walk_moves(sp.labels(a), W, cur, p)
        assert walk is not None  # the search pushed from p: it is in the robot's region
        moves.append(walk)
        name = next(n for n, st in sp.step.items() if st == a2 - a)
        moves.append(name.upper())
        cur = p + sp.step[name]
        anchors.append(a2)
        cells.append(cur)
    return PushPath("".join(moves), len(steps), end[0], cur, sp.labels(end[0])[cur],
                    anchors, cells)
