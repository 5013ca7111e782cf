"""Deadlocks of the composite search: states from which no plan exists (beyond the paper).

The lower bound (:mod:`~rearrange.solver.push.ccs_heuristic`) already cuts the *dead
squares*: a body on a placement from which it cannot reach a goal even alone.  This module
adds the two tests good Sokoban solvers rely on next (Junghanns & Schaeffer, *Sokoban:
enhancing general single-agent search methods using domain knowledge*, AIJ 2001, Sec. 4):

**Freeze deadlocks.**  A body is *blocked on an axis* (horizontal or vertical) when a push
along that axis can never happen in any plan from here: a wall on either side (a push needs
the destination and the robot's cell behind the body both free), a frozen body on either
side, or dead squares on both sides (a plan never puts the body on a dead square).  A body
blocked on both axes is *frozen*.  The test is recursive: a neighbour is frozen if it is
blocked on both axes with the body under test taken as a wall.  Soundness, for the set X of
bodies whose "frozen" was used in the derivation: every axis of every body of X is blocked
by walls, dead squares or bodies of X; the first body of X to move in any plan would need a
free side on the axis it moves along, or would land on a dead square -- so no body of X ever
moves again.  A state is dead when a body of X is off every goal it may end on.

**Matching deadlocks with frozen bodies.**  A frozen body of a group that stands on one of
the group's goals keeps that goal for ever; the other members must take the other goals.
When no assignment of members to goals with finite distances exists under that constraint
(the cheapest assignment is infinite), the state is dead.  (Without frozen bodies the
assignment of the lower bound already cuts these: the "bipartite deadlocks".)

Frozen sets only grow along a path (a frozen body never moves again, and what blocks it
stays), so a state inherits its parent's frozen bodies and only the pushed body's
neighbourhood is examined: a newly frozen set must contain the body just pushed, since no
other body's surroundings changed.

Where sound: the axis argument needs one-cell bodies and pushes that move one body
(``max_chain`` 1): a polyomino may slide past a wall that blocks one of its cells' axes
only on one side, and a chain push moves a blocking neighbour along.  Other worlds get no
freeze test (``FreezeTest.applies`` is False); their dead ends are the bound's alone.
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.grid import GridWorld

INF = 1 << 30


class FreezeTest:
    """Freeze and frozen-matching deadlocks for a world of one-cell bodies, max_chain 1.

    ``dead(anchors, moved, frozen, robot)`` answers ``(is_dead, frozen')`` where ``frozen``
    is the parent's frozen set as a bit mask over bodies."""

    def __init__(self, world: GridWorld, bound):
        self.world, self.bound = world, bound
        self.applies = world.max_chain == 1 and all(b.shape == ((0, 0),)
                                                    for b in world.bodies)
        if not self.applies:
            return
        H, W = world.shape
        self.W = W
        self.wall = np.asarray(world.walls, dtype=bool).ravel().tolist()
        # live[i]: placements from which body i reaches a goal of its own alone, from some
        # robot region (the complement of the dead squares)
        self.live = []
        for i in range(world.n):
            cells = set(bound.goals[i])
            for t in bound.table[i]:
                cells.update(k[0] if isinstance(k, tuple) else k for k in t)
            self.live.append(cells)
        self.goals = [set(g) for g in bound.goals]
        self.axes = ((-1, 1), (-W, W))  # neighbours along the horizontal, vertical axis

    # -- freeze ------------------------------------------------------------------------
    def _blocked(self, i, a, axis, occ, walls_now, used, live):
        lo, hi = a + axis[0], a + axis[1]
        if self.wall[lo] or self.wall[hi] or lo in walls_now or hi in walls_now:
            return True
        live_i = live[i]
        if lo not in live_i and hi not in live_i:
            return True
        for n in (lo, hi):
            j = occ.get(n)
            if j is not None and self._frozen(j, n, occ, walls_now | {a}, used, live):
                return True
        return False

    def _frozen(self, i, a, occ, walls_now, used, live):
        mark = len(used)
        if self._blocked(i, a, self.axes[0], occ, walls_now, used, live) and \
                self._blocked(i, a, self.axes[1], occ, walls_now, used, live):
            used.append(i)
            return True
        del used[mark:]  # the derivations below did not serve: forget them
        return False

    def frozen_set(self, anchors, i, frozen: int, live=None) -> int:
        """The frozen bodies after body ``i`` moved (a bit mask): the parent's plus the set
        whose freezing involves ``i``, if any.  ``live``: per body, the placements it may
        still take (default the open world's; see :meth:`dead`)."""
        if frozen >> i & 1:
            return frozen
        occ = {a: j for j, a in enumerate(anchors)}
        # bodies already frozen are walls for the test (they never move again)
        walls_now = {anchors[j] for j in range(len(anchors)) if frozen >> j & 1}
        used: list = []
        if self._frozen(i, anchors[i], occ, walls_now, used, live or self.live):
            for j in used:
                frozen |= 1 << j
        return frozen

    def dead(self, anchors, moved, frozen: int, robot: int, live=None):
        """``(is_dead, frozen set)`` for the state after a push of the bodies ``moved``.

        ``live`` (per body, a set of placements) replaces the open world's live placements:
        those of the world with the parent's frozen bodies as walls
        (:meth:`~rearrange.solver.push.frozen.FrozenBounds.live`).  Those bodies never move
        in any plan from here, so no plan puts a body where it could no longer reach a goal
        they leave free: a dead placement of that world is one for the axis argument."""
        if not self.applies:
            return False, 0
        new = frozen
        for i in moved:
            new = self.frozen_set(anchors, i, new, live)
        if new == frozen:
            return False, new
        fresh = new & ~frozen
        for j in range(len(anchors)):
            if fresh >> j & 1 and anchors[j] not in self.goals[j]:
                return True, new
        # a new frozen body on a goal: do the groups still have an assignment?
        w = self.world
        for gi in sorted({g for j in range(len(anchors))
                          if fresh >> j & 1 and (g := w.group_of[j]) is not None}):
            if not self._group_assignable(gi, anchors, new, robot):
                return True, new
        return False, new

    def _group_assignable(self, gi, anchors, frozen, robot) -> bool:
        from scipy.optimize import linear_sum_assignment  # only groups need it

        members = self.world.groups[gi]
        goals = self.bound.goals[members[0]]
        taken = {anchors[i] for i in members if frozen >> i & 1}
        cost = np.array([[0 if anchors[i] == g else INF if g in taken and anchors[i] != g
                          or (frozen >> i & 1) else self.bound.term(i, anchors[i], robot, j)
                          for j, g in enumerate(goals)] for i in members])
        rows, cols = linear_sum_assignment(cost)
        return int(cost[rows, cols].sum()) < INF
