"""A deadlock table learned during the composite search (one-cell bodies, ``max_chain`` 1),
beyond the paper.

The learned deadlock patterns of Sokoban solvers (Junghanns & Schaeffer, AIJ 2001, Sec. 4,
"pattern searches"; YASS, Sokolution): a small set of bodies, here the body just pushed
(when a wall is beside it: in the open, patterns are alive, and trying them cost a third of
the search's time on 18-box levels) and up to three bodies around it, is proved dead by a
bounded sub-search on the walls with those bodies alone; the pattern is stored, and any
later state that holds it is cut.

**The sub-search.**  On the world with only the pattern's bodies (every other body
removed), breadth-first search over (the pattern's anchors, the robot's region), from
every region the robot could stand in, through the legal single pushes.  It *succeeds* at
a state where every pattern body is on a goal it may end on -- or, to stop early on the
patterns that are plainly alive, where every cell the pattern started on is empty.  It
fails when it exhausts every state reachable without a success; it gives up (unknown,
the pattern is kept alive) after :data:`SUB_NODES` states.

**Why a failed pattern is dead.**  Take a state that holds the pattern and has a plan.
Remove the other bodies: every push of the plan that moves a pattern body is still legal
(fewer bodies only free cells: the robot reaches more, each destination is still free),
and the pushes of the removed bodies are dropped.  So from the robot's region of the sub-
world that holds its cell, the sub-search reaches the pattern's bodies all on their goals,
a success (an earlier success only stops it sooner).  Extra success states never make a
live pattern fail.  A pattern that fails from every robot region is therefore dead wherever
the robot is and whatever the other bodies do, and the table holds only such patterns:
it cuts only states with no plan, so every guarantee of the search stays.

A pattern is a set of (cell, goal set) pairs: bodies that may end on the same goals are
interchangeable in it, so one pattern serves every labelling of equal bodies.
"""
from __future__ import annotations

from collections import deque

import numpy as np

from rearrange.geometry.grid import GridWorld
from rearrange.geometry.label import label4

#: States one pattern's sub-search may visit before it gives up (the pattern kept alive).
SUB_NODES = 200
#: Most bodies around the pushed one in a pattern.
MAX_OTHERS = 3


class DeadlockTable:
    """Dead patterns proved by sub-searches, and their matching in later states."""

    def __init__(self, world: GridWorld, budget=None):
        self.applies = world.max_chain == 1 and all(b.shape == ((0, 0),)
                                                    for b in world.bodies)
        if not self.applies:
            return
        self.budget = budget
        H, W = world.shape
        self.W, self.cells = W, H * W
        walls = np.asarray(world.walls, dtype=bool)
        self.free_grid = ~walls
        self.free0 = self.free_grid.ravel().tolist()
        # the neighbours of each free cell, in the order u, l, r, d (none off the grid)
        self.nbrs = []
        for p in range(H * W):
            r, c = divmod(p, W)
            self.nbrs.append([q for q, ok in ((p - W, r > 0), (p - 1, c > 0), (p + 1, c < W - 1),
                                              (p + W, r < H - 1)) if ok and self.free0[q]])
        goals = [frozenset(g[0] * W + g[1] for g in world.goal_anchors(i))
                 for i in range(world.n)]
        # bodies with the same goals are alike in a pattern: gid numbers the goal sets
        self.gsets: list = []
        index: dict = {}
        for g in goals:
            if g not in index:
                index[g] = len(self.gsets)
                self.gsets.append(g)
        self.gid = [index[g] for g in goals]
        self.goals = goals
        self.K = len(self.gsets)
        # the free cells of the 8 around each cell, nearest first (the sides, then the
        # corners), none across the grid's edge
        self.near = []
        for p in range(H * W):
            r, c = divmod(p, W)
            self.near.append([(r + dr) * W + c + dc for dr, dc in
                              ((-1, 0), (0, -1), (0, 1), (1, 0), (-1, -1), (-1, 1), (1, -1),
                               (1, 1))
                              if 0 <= r + dr < H and 0 <= c + dc < W
                              and self.free0[(r + dr) * W + c + dc]])
        # cells with a wall beside them (on a side, not a corner)
        self.walled = [self.free0[p] and len(self.nbrs[p]) < 4 for p in range(H * W)]
        # a pattern is the sorted tuple of cell * K + gid of its bodies
        self.known: dict = {}  # pattern -> dead (bool), every pattern tried
        self.dead_at: dict = {}  # cell -> dead patterns holding that cell
        self.tried = 0

    def dead(self, anchors, i: int, occ=None, was: int = -1) -> bool:
        """Whether the state holds a dead pattern around body i (the body just pushed).
        ``occ``: the body on each cell before body i moved there from cell ``was`` (-1
        for none; the other bodies stood still), to save building it."""
        b = anchors[i]
        if occ is None:
            at = dict(zip(anchors, range(len(anchors)))).get
        else:
            def at(c, _occ=occ, _b=b, _i=i, _was=was):
                if c == _b:
                    return _i
                j = _occ[c] if c != _was else -1
                return j if j >= 0 else None
        gid, K = self.gid, self.K
        for pat in self.dead_at.get(b, ()):
            for v in pat:
                j = at(v // K)
                if j is None or gid[j] != v % K:
                    break
            else:
                return True
        others = []
        for q in self.near[b]:
            j = at(q)
            if j is not None:
                others.append(j)
                if len(others) == MAX_OTHERS:
                    break
        if not others or not self.walled[b]:
            return False  # only patterns against a wall are tried: in the open they live
        members = [i] + others
        goals = self.goals
        if all(anchors[j] in goals[j] for j in members):
            return False  # every body home: a goal pattern, not worth a sub-search
        pat = tuple(sorted(anchors[j] * K + gid[j] for j in members))
        dead = self.known.get(pat)
        if dead is None:
            dead = self._prove(pat)
            self.known[pat] = dead
            if dead:
                for v in pat:
                    self.dead_at.setdefault(v // K, []).append(pat)
        return dead

    def _labels(self, cells) -> np.ndarray:
        """Labels of the regions of free cells around the pattern's bodies on ``cells``
        (flat; 0 on walls and bodies), numbered in raster order of their first cell."""
        free = self.free_grid.copy()
        free.ravel()[list(cells)] = False
        return label4(free)[0].ravel()

    def _prove(self, pat) -> bool:
        """Whether the sub-search fails from every robot region (the pattern is dead)."""
        if self.budget is not None:
            self.budget.tick()
        self.tried += 1
        K = self.K
        cells0 = tuple(v // K for v in pat)
        goals = tuple(self.gsets[v % K] for v in pat)  # each pattern body's goals, in order
        W = self.W
        steps = (-W, -1, 1, W)
        nbrs = self.nbrs
        start_cells = set(cells0)
        lab0 = self._labels(cells0)
        # one robot cell in each region: the region's first cell
        _, firsts = np.unique(lab0, return_index=True)
        starts = [int(f) for f in firsts if lab0[f] > 0]
        expanded: set = set()
        nodes = 0
        for start in starts:
            # a node is (cells, robot cell); its key, (cells, first cell of the robot's
            # region), is only worked out when it is taken from the queue: one labelling
            # per node expanded, none per node generated
            dq = deque([(cells0, start)])
            queued = {(cells0, start)}
            while dq:
                cells, robot = dq.popleft()
                lab = self._labels(cells) if cells != cells0 else lab0
                k = lab[robot]
                key = (cells, int(np.argmax(lab == k)))
                if key in expanded:
                    continue
                expanded.add(key)
                nodes += 1
                if nodes > SUB_NODES:
                    return False  # unknown: kept alive
                labl = lab.tolist()
                occupied = set(cells)
                for m, x in enumerate(cells):
                    near = nbrs[x]
                    for d in steps:
                        behind, dest = x - d, x + d
                        if behind not in near or labl[behind] != k or dest not in near \
                                or dest in occupied:
                            continue
                        new = list(cells)
                        new[m] = dest
                        if all(new[j] in goals[j] for j in range(len(new))) or \
                                start_cells.isdisjoint(new):
                            return False  # a success: the pattern is alive
                        child = (tuple(new), x)  # the robot ends where the body was
                        if child not in queued:
                            queued.add(child)
                            dq.append(child)
        return True
