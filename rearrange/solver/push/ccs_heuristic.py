"""A lower bound on the pushes still needed, for informed search of the CCS.

Each body alone in the empty world (walls only) is the relaxation: removing the other
bodies only frees space, so the fewest pushes that bring body ``i`` from its placement to
a goal in its own pushing space (Sec. IV, :class:`PushSpace`) bound the pushes it needs
in the composite world from below.  The distance is computed once per (shape, goal) by a
reverse breadth-first search over the nodes ``(anchor, robot region)`` -- the cost-mapping
phase of PushCPath run from the goal, with the robot region taken in the empty world
(the robot's real region is a subset of that one, so the bound holds).

With ``max_chain`` 1 every push moves one body by one cell, so the sum over bodies is a
lower bound, and a body whose placement has no finite distance can never reach its goal:
that state is a dead end (the "dead squares" of Sokoban solvers, here for polyominoes and
the robot's side).  Interchangeable groups take the cheapest assignment of members to the
group's goals (the Hungarian method), a lower bound again.  With longer chains a body may
be pushed from a cell the robot cannot reach, so the terms drop the robot's region, and
one push may move up to ``max_chain`` bodies a cell each, so the bound is the sum divided
by ``max_chain`` (rounded up).

A push changes each moved body's term by at most one (so the bound by at most one) and
leaves the region of every other body's term unchanged (the robot only steps into the cell
the body left), so the bound is consistent: A* with it stays optimal in pushes.
"""
from __future__ import annotations

from collections import deque
from collections.abc import Sequence

import numpy as np

from rearrange.budget import LimitReached
from rearrange.geometry.grid import GridWorld
from rearrange.solver.push.space import DIR_ORDER, PushSpace, frozen_blocked

INF = 1 << 30


def _reverse_distances(sp: PushSpace, goal: int, regions: bool) -> dict:
    """Fewest pushes from each node to ``goal`` (any robot region at the goal)."""
    dist: dict = {}
    dq: deque = deque()
    if regions:
        for k in sp.regions_touching(goal):
            dist[(goal, k)] = 0
            dq.append((goal, k))
        while dq:
            node = dq.popleft()
            d = dist[node] + 1
            for a, k, _, _ in sp.predecessors(*node):
                if (a, k) not in dist:
                    dist[(a, k)] = d
                    dq.append((a, k))
        return dist
    dist[goal] = 0
    dq.append(goal)
    while dq:
        a2 = dq.popleft()
        d = dist[a2] + 1
        r2, c2 = divmod(a2, sp.W)
        for name in DIR_ORDER:
            a = a2 - sp.step[name]
            r, c = divmod(a, sp.W)
            if abs(r - r2) + abs(c - c2) != 1 or not sp.can_place(a) or a in dist:
                continue
            # some cell behind the body must be free for whatever pushes it
            if any(p is not None and sp.free[p]
                   for p in (sp.contact_cell(a, off) for off in sp.contacts[name])):
                dist[a] = d
                dq.append(a)
    return dist


class PushLowerBound:
    """``h(anchors, robot)``: the relaxation's pushes, or None for a dead end."""

    def __init__(self, world: GridWorld, budget=None, fixed=()):
        """``budget`` (a :class:`~rearrange.budget.Budget`) is checked between tables:
        LimitReached when it runs out.  ``fixed``: flat cells of one-cell bodies that stay
        where they are for ever (frozen on a goal, :mod:`~rearrange.solver.push.frozen`),
        walls for every other body; a goal they cover is theirs alone."""
        self.world = world
        self.regions = world.max_chain == 1
        self.W = world.shape[1]
        empty = [None] * world.n
        blocked = frozen_blocked(world, empty, -1)
        fixed = frozenset(fixed)
        if fixed:
            blocked = blocked.with_cells(divmod(a, self.W) for a in fixed)
        spaces: dict = {}
        tables: dict = {}
        self.space = []
        for b in world.bodies:
            # chains may push from any side, whatever the contact rule of the first body
            body = b if self.regions else type(b)(b.name, b.shape, b.start, b.goal)
            key = (b.shape, body.contact, body.cof)
            if key not in spaces:
                spaces[key] = PushSpace(blocked, body)
                spaces[key].budget = budget  # the tables label every placement
            self.space.append(spaces[key])
        # table[i][j]: distances of body i to the j-th goal anchor it may end on
        self.goals = [tuple(g[0] * self.W + g[1] for g in world.goal_anchors(i))
                      for i in range(world.n)]
        self.table = []
        for i, b in enumerate(world.bodies):
            row = []
            for g in self.goals[i]:
                tkey = (id(self.space[i]), g)
                if tkey not in tables:
                    if budget is not None and budget.expired():
                        raise LimitReached("time", "computing the lower bound")
                    # a fixed body's goal: only the body on it is there (distance 0, see
                    # term()); no other reaches it
                    tables[tkey] = {} if g in fixed else \
                        _reverse_distances(self.space[i], g, self.regions)
                row.append(tables[tkey])
            self.table.append(row)
        self._rows: dict = {}
        kinds: dict = {}
        self._rowkey = [kinds.setdefault((id(self.space[i]), self.goals[i]), len(kinds))
                        for i in range(world.n)]
        self._assign: dict = {}
        # the rows of the group members a push left in place, for the siblings of one
        # expansion: (the parent's terms object, {member: row})
        self._siblings: tuple = (None, {})
        self.singles = [i for i in range(world.n) if world.group_of[i] is None]
        self.position = {i: pos for pos, i in enumerate(self.singles)}
        self.fixed = fixed

    def term(self, i: int, a: int, robot: int, j: int = 0) -> int:
        """Pushes body i needs from anchor a to its j-th goal anchor."""
        if a == self.goals[i][j]:
            return 0
        if a in self.fixed:
            return INF  # a fixed body never leaves its goal
        t = self.table[i][j]
        if self.regions:
            k = self.space[i].labels(a)[robot]
            return t.get((a, k), INF)
        return t.get(a, INF)

    def terms(self, anchors, robot: int, old=None, moved=()) -> tuple | None:
        """Per-body pushes left (group members: their share of the cheapest assignment is
        not separable, so a group contributes one term), or None for a dead end.  With
        ``old`` the terms of the state before a push of the bodies ``moved``: only those
        change, since the others' robot regions do not (see the module docstring)."""
        n_single = len(self.singles)
        todo_groups: Sequence[int]
        if old is None:
            out = [0] * (n_single + len(self.world.groups))
            todo_single, todo_groups = self.singles, range(len(self.world.groups))
        else:
            out = list(old)
            todo_single = [i for i in moved if self.world.group_of[i] is None]
            todo_groups = sorted({g for i in moved
                                  if (g := self.world.group_of[i]) is not None})
        for i in todo_single:
            t = self.term(i, anchors[i], robot)
            if t >= INF:
                return None
            out[self.position[i]] = t
        for gi in todo_groups:
            c = self.group_cost(gi, anchors, robot, old, moved)
            if c >= INF:
                return None
            out[n_single + gi] = c
        return tuple(out)

    def row(self, i: int, a: int, robot: int) -> tuple:
        """``(distances, nearest goal)``: body i's distances from anchor a to each goal it
        may end on, and the index of the least (cached per placement and robot region:
        the rows of a group's assignment repeat)."""
        sp = self.space[i]
        k = sp.labels(a)[robot] if self.regions and a not in self.fixed else 0
        key = (self._rowkey[i], a, k)
        r = self._rows.get(key)
        if r is None:
            d = tuple(self.term(i, a, robot, j) for j in range(len(self.goals[i])))
            r = (d, min(range(len(d)), key=d.__getitem__))
            self._rows[key] = r
        return r

    def group_cost(self, gi: int, anchors, robot: int, old=None, moved=()) -> int:
        """The cheapest assignment of group gi's members to its goals (INF: none).

        With ``old`` (the parent's terms) and ``moved``: the rows of the members the push
        left in place are the parent's -- their placements are the same, and the robot's
        region in their push spaces too, since the robot reached its new cell without
        crossing them -- so the children of one expansion, which share ``old``, look each
        such row up once."""
        members = self.world.groups[gi]
        if old is None:
            rows = [self.row(i, anchors[i], robot) for i in members]
        else:
            parent, kept = self._siblings
            if parent is not old:
                kept = {}
                self._siblings = (old, kept)
            rows = []
            for i in members:
                if i in moved:
                    rows.append(self.row(i, anchors[i], robot))
                else:
                    r = kept.get(i)
                    if r is None:
                        r = kept[i] = self.row(i, anchors[i], robot)
                    rows.append(r)
        # the common case first: every member's nearest goal is a different one
        best = {j for _, j in rows}
        if len(best) == len(rows):
            return sum(d[j] for d, j in rows)
        key = tuple(sorted(d for d, _ in rows))
        c = self._assign.get(key)
        if c is None:
            from scipy.optimize import linear_sum_assignment  # only groups need it

            cost = np.array(key)
            rr, cc = linear_sum_assignment(cost)
            c = int(cost[rr, cc].sum())
            if len(self._assign) > 1 << 18:
                self._assign.clear()  # a bounded memo: the queue holds the memory
            self._assign[key] = c
        return c

    def dead_bodies(self, anchors, robot: int) -> list[str]:
        """Names of the bodies that cannot reach any goal they may end on, even alone,
        from the robot's side (the reason a state is a dead end)."""
        return [self.world.bodies[i].name for i in range(self.world.n)
                if all(self.term(i, anchors[i], robot, j) >= INF
                       for j in range(len(self.goals[i])))]

    def bound(self, terms) -> int:
        """The lower bound from the terms: their sum, shared among the bodies a push
        may move together."""
        return -(-sum(terms) // self.world.max_chain)

    def __call__(self, anchors, robot: int) -> int | None:
        t = self.terms(anchors, robot)
        return None if t is None else self.bound(t)
