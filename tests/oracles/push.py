"""Brute-force oracles for the push planner, written only against the reference semantics
(:func:`rearrange.geometry.grid.apply_move`), never against the planners' fast code."""
from __future__ import annotations

import heapq
import itertools
import random
from collections import defaultdict, deque

import numpy as np

from rearrange.geometry.grid import (DIRECTIONS, Body, Config, GridWorld, IllegalMove,
                                     apply_move, is_goal, occupancy)
from rearrange.solver.push.space import DIR_ORDER


def random_world(seed, size: int = 6, max_bodies: int = 3, dominoes: bool = True,
                 cof: bool = False, groups: bool = False, movable: bool = True) -> GridWorld:
    """A tiny random world: a walled square, a few interior walls, bodies of one or two
    cells with random starts and goals.  With ``movable`` (default), a body is kept only
    when the robot, alone with it, can push it home (brute force), so that most worlds are
    interesting rather than trapped in a corner.  ``seed`` is an integer or a
    ``random.Random`` (e.g. hypothesis's ``randoms()``, whose choices shrink)."""
    rng = seed if isinstance(seed, random.Random) else random.Random(seed)
    H = W = size
    walls = np.zeros((H, W), dtype=bool)
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True
    interior = [(r, c) for r in range(1, H - 1) for c in range(1, W - 1)]
    for cell in rng.sample(interior, rng.randint(0, len(interior) // 5)):
        walls[cell] = True
    free = [c for c in interior if not walls[c]]
    n = rng.randint(1, max_bodies)
    shapes = [((0, 0),)]
    if dominoes:
        shapes += [((0, 0), (0, 1)), ((0, 0), (1, 0))]

    def place(shape, taken):
        opts = []
        for r, c in free:
            cells = [(r + dr, c + dc) for dr, dc in shape]
            if all(0 <= a < H and 0 <= b < W and not walls[a, b] and (a, b) not in taken
                   for a, b in cells):
                opts.append((r, c))
        return rng.choice(opts) if opts else None

    bodies, taken, gtaken = [], set(), set()
    shape_all = rng.choice(shapes) if groups else None
    for k in range(n):
        shape = shape_all or rng.choice(shapes)
        for _ in range(20):
            s = place(shape, taken)
            g = place(shape, gtaken)
            if s is None or g is None or not movable:
                break
            mode = "any"
            probe = GridWorld(walls, (Body("P", tuple(sorted(shape)), s, g),), None, None)
            if any(single_body_costs(probe, 0, Config(r0, (s,)), g)
                   for r0 in rng.sample(free, min(3, len(free)))
                   if r0 not in {(s[0] + dr, s[1] + dc) for dr, dc in shape}):
                break
        else:
            break
        if s is None or g is None:
            break
        taken |= {(s[0] + dr, s[1] + dc) for dr, dc in shape}
        gtaken |= {(g[0] + dr, g[1] + dc) for dr, dc in shape}
        mode = "cof" if cof and rng.random() < 0.5 else "any"
        centre = (float(np.mean([dr for dr, _ in shape])), float(np.mean([dc for _, dc in shape])))
        bodies.append(Body(chr(ord("A") + k), tuple(sorted(shape)), s, g, mode, centre))
    robot_opts = [c for c in free if c not in taken]
    robot = rng.choice(robot_opts)
    rg_opts = [c for c in free if c not in gtaken]
    robot_goal = rng.choice(rg_opts) if rg_opts and rng.random() < 0.3 else None
    walls.setflags(write=False)
    grp = (tuple(range(len(bodies))),) if groups and len(bodies) > 1 else ()
    return GridWorld(walls, tuple(bodies), robot, robot_goal, 1, grp)


def _moves(world, config, only: int | None = None):
    """Every legal move from config: (letter, new config); ``only`` restricts pushes to
    one body (the others frozen)."""
    out = []
    occ = occupancy(world, config.anchors) if only is not None else None
    for letter in "lurd":
        d = DIRECTIONS[letter]
        t = (config.robot[0] + d[0], config.robot[1] + d[1])
        for L in (letter, letter.upper()):
            if only is not None and L.isupper() and occ.get(t) != only:
                continue
            try:
                out.append((L, apply_move(world, config, L)))
            except IllegalMove:
                pass
    return out


def min_pushes(world: GridWorld, max_states: int = 200_000):
    """0-1 BFS over (robot cell, anchors): the fewest pushes of any plan, or None."""
    start = world.start
    dist = {start: 0}
    dq = deque([start])
    while dq:
        c = dq.popleft()
        if is_goal(world, c):
            return dist[c]
        if len(dist) > max_states:
            raise RuntimeError("oracle budget")
        for L, n in _moves(world, c):
            w = 1 if L.isupper() else 0
            if n not in dist or dist[c] + w < dist[n]:
                dist[n] = dist[c] + w
                if w:
                    dq.append(n)
                else:
                    dq.appendleft(n)
    return None


def single_body_costs(world: GridWorld, i: int, config: Config, goal):
    """Dijkstra over (robot, anchor of body i), others frozen: every reachable end config
    with body i on ``goal`` and its lexicographic cost (pushes, moves)."""
    best = {config: (0, 0)}
    heap = [((0, 0), 0, config)]
    tie = itertools.count()
    ends = {}
    while heap:
        cost, _, c = heapq.heappop(heap)
        if best.get(c) != cost:
            continue
        if c.anchors[i] == goal:
            ends[c] = cost
        for L, n in _moves(world, c, only=i):
            nc = (cost[0] + L.isupper(), cost[1] + 1)
            if n not in best or nc < best[n]:
                best[n] = nc
                heapq.heappush(heap, (nc, next(tie), n))
    return ends


def linear_orders(world: GridWorld):
    """Every permutation of nonpreemptive pushes that solves the world (all contact
    choices tried: every robot cell each push can end on), by brute force."""
    found = []
    for perm in itertools.permutations(range(world.n)):
        if _linear(world, world.start, list(perm)):
            found.append(tuple(world.bodies[i].name for i in perm))
    return found


def _linear(world, config, order):
    if not order:
        return world.robot_goal is None or _walk(world, config, world.robot_goal)
    i = order[0]
    for end in single_body_costs(world, i, config, world.bodies[i].goal):
        if _linear(world, end, order[1:]):
            return True
    return False


def _walk(world, config, target) -> bool:
    seen, dq = {config.robot}, deque([config])
    while dq:
        c = dq.popleft()
        if c.robot == target:
            return True
        for L, n in _moves(world, c):
            if L.islower() and n.robot not in seen:
                seen.add(n.robot)
                dq.append(n)
    return False


def expand_moves(moves: str, limit: int):
    """Reference run-length expansion, one token at a time: the letters, or ``None`` for
    text that is not a move string (a stray character, a count with no letter), or
    ``"limit"`` for one of over ``limit`` steps."""
    out, i = [], 0
    while i < len(moves):
        ch = moves[i]
        if ch in " \t\n\r\f\v":
            i += 1
            continue
        j = i
        while j < len(moves) and "0" <= moves[j] <= "9":
            j += 1
        if j == len(moves) or moves[j] not in "lurdLURD":
            return None
        n = int(moves[i:j]) if j > i else 1
        if n > limit:
            return "limit"
        out.append(moves[j] * n)
        if sum(map(len, out)) > limit:
            return "limit"
        i = j + 1
    return "".join(out)


def relaxed_reach_sets(world, budget=None):
    """The relaxed world's fixpoint on sets of cells, as ``relaxed.py`` first computed it:
    the oracle of the flat version (the fixpoint does not depend on the order facts are
    found in, so the two must agree exactly).
    The placements each body reaches, and the robot's cells, in the relaxed world.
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
