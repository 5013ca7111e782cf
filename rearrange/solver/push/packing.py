"""Goal macros along a packing order computed by retrograde search (one-cell bodies,
``max_chain`` 1): the goal-room macros of Sokoban solvers (Junghanns & Schaeffer 2001)
and the packing order of FESS (Shoham & Schaeffer 2020), beyond the paper.

**The packing order.**  Computed once, on the walls alone, by retrograde search: start
from every goal filled and empty the goals one at a time, each time the goal whose body
can be *pulled* (a push run backwards) in the fewest pulls to a cell off the goals that
bodies can reach from their starts (:func:`reachable_cells`), the other filled goals
standing still; ties go to the lower cell.  Emptying from the entrance inwards means
filling from the far end outwards: the reverse of the emptying order is the packing order.
When at some point no filled goal can be emptied, there is no order and no macro.  The
order is a guide, not a proof: a level may need a goal filled out of this order (a macro
then simply never fires there), which is why the macro is only an extra successor.

**The macro.**  At a state whose filled goals are exactly the first ``j`` of the order,
the body the last push moved (every body, at the start) is pushed to goal ``j + 1`` if it
may end there and a breadth-first search over its placements and the robot's regions,
the other bodies standing still, finds pushes that take it there.  Those pushes are one
extra successor, of their length in pushes.

**Why it is sound.**  The macro only adds a successor: every single push is still
generated, so the search reaches every state it reached before, stays complete, and an
exhausted search still proves infeasibility.  A macro's pushes are legal by construction
(each from the robot's region, into a free cell), and every plan is replayed by the
checker.  It shortens no path's cost, but it changes which state is expanded first, so
A* at weight 1, whose plans must have the fewest pushes, runs without it.
"""
from __future__ import annotations

from collections import deque

import numpy as np

from rearrange.geometry.grid import DIRECTIONS, GridWorld
from rearrange.geometry.label import BlockedRegions, label4
from rearrange.solver.push.space import DIR_ORDER

#: Nodes (placement, robot region) one macro's search may visit: a macro is a shortcut,
#: not a second search.
MACRO_NODES = 400
#: Failed macro searches remembered (then forgotten all at once): see ``macro``.
FAILED_KEPT = 20_000


class PackingMacros:
    """The packing order of a world's goals and the goal macros along it."""

    def __init__(self, world: GridWorld, budget=None):
        self.world = world
        self.budget = budget  # checked at every labelling of a macro's search too
        self.H, self.W = world.shape
        self.applies = world.max_chain == 1 and all(b.shape == ((0, 0),)
                                                    for b in world.bodies)
        self.order: list[int] = []
        # (target, the other bodies' anchors) -> nodes of a macro search that exhausted
        # without reaching the target: a later search from any of them fails too
        self._failed: dict = {}
        if not self.applies:
            return
        W = self.W
        self.walls = np.asarray(world.walls, dtype=bool).ravel()
        self.step = {n: DIRECTIONS[n][0] * W + DIRECTIONS[n][1] for n in DIR_ORDER}
        # goals[i]: flat goal cells body i may end on; owners[g]: bodies that may end on g
        self.goals = [frozenset(g[0] * W + g[1] for g in world.goal_anchors(i))
                      for i in range(world.n)]
        self.owners: dict[int, set[int]] = {}
        for i, gs in enumerate(self.goals):
            for g in gs:
                self.owners.setdefault(g, set()).add(i)
        starts = [b.start[0] * W + b.start[1] for b in world.bodies]
        live = reachable_cells(self.walls, self.H, W, starts, budget)
        order = packing_order(self.walls, self.H, W, sorted(self.owners), budget, live)
        self.order = order or []
        self.applies = bool(order)

    def next_goal(self, anchors) -> int | None:
        """The goal to fill next, or None when the filled goals are not a prefix of the
        order (or all are filled)."""
        filled = {a for i, a in enumerate(anchors) if a in self.goals[i]}
        j = 0
        while j < len(self.order) and self.order[j] in filled:
            j += 1
        if j == len(self.order) or len(filled) != j:
            return None
        return self.order[j]

    def macro(self, anchors, lab, k: int, i: int, target: int):
        """Pushes ``[(contact cell, direction), ...]`` that take body i from its anchor to
        ``target`` with the others standing still, the robot starting in region k of the
        labels ``lab`` (a list); None when the search finds none within its nodes."""
        if target not in self.goals[i] or anchors[i] in self.goals[i]:
            return None  # a body on a goal stays: moving it would empty a filled goal
        W, N = self.W, self.H * self.W
        others = [a for j, a in enumerate(anchors) if j != i]
        a0 = anchors[i]
        # the bodies that stand still and the target decide the search: one that exhausted
        # from a node fails from every node it visited (the siblings of a state, which push
        # body i elsewhere, and their children ask again and again)
        memo = (target, tuple(others))
        failed = self._failed.get(memo)
        if failed is not None and (a0, k) in failed:
            return None
        free = ~self.walls
        free[others] = False
        labels: dict[int, list] = {a0: lab}

        def labels_at(a):
            got = labels.get(a)
            if got is None:
                if self.budget is not None:
                    self.budget.check("a goal macro")
                f = free.copy()
                f[a] = False
                got = label4(f.reshape(self.H, W))[0].ravel().tolist()
                labels[a] = got
            return got

        start = (a0, k)
        parent: dict = {start: None}
        dq = deque([start])
        while dq and len(parent) < MACRO_NODES:
            node = dq.popleft()
            a, kk = node
            la = labels_at(a)
            for name in DIR_ORDER:
                s = self.step[name]
                dest, p = a + s, a - s
                if not _adjacent(a, dest, W, N) or not _adjacent(a, p, W, N) or not free[dest] \
                        or la[p] != kk:
                    continue
                ld = labels_at(dest)
                nxt = (dest, ld[a])  # the robot ends in the cell the body left
                if nxt in parent:
                    continue
                parent[nxt] = (node, p, name)
                if dest == target:
                    pushes = []
                    while parent[nxt] is not None:
                        nxt, p, name = parent[nxt]
                        pushes.append((p, name))
                    return pushes[::-1]
                dq.append(nxt)
        if not dq:  # exhausted, not cut short by MACRO_NODES
            if len(self._failed) >= FAILED_KEPT:
                self._failed.clear()
            if failed is None:
                self._failed[memo] = set(parent)
            else:
                failed.update(parent)
        return None


def _adjacent(a: int, b: int, W: int, N: int) -> bool:
    """Whether flat cell b is on the grid of N cells and a neighbour of a (not across a
    row's end)."""
    ra, ca = divmod(a, W)
    rb, cb = divmod(b, W)
    return 0 <= b < N and abs(ra - rb) + abs(ca - cb) == 1


def packing_order(walls: np.ndarray, H: int, W: int, goals: list[int],
                  budget=None, live=None) -> list[int] | None:
    """The goals in the order to fill them (see the module docstring), or None when some
    set of filled goals has none that can be emptied.  ``walls`` is flat; ``live``: the
    cells a pulled body may end on (default: any cell off the goals)."""
    goal_set = set(goals)
    filled = set(goals)
    emptied: list[int] = []
    while filled:
        if budget is not None:
            budget.check("the packing order")
        best = None
        for g in sorted(filled):
            n = _pulls_off(walls, H, W, g, filled - {g}, goal_set, live, budget)
            if n is not None and (best is None or n < best[0]):
                best = (n, g)
        if best is None:
            return None
        filled.discard(best[1])
        emptied.append(best[1])
    return emptied[::-1]


def _pulls_off(walls, H: int, W: int, g: int, obstacles, goal_set, live=None,
               budget=None) -> int | None:
    """Fewest pulls that take a body from goal g to a cell off the goals, the walls and
    ``obstacles`` standing still (breadth-first over placement and robot region): a pull
    in direction d has the robot at ``c + d`` step to ``c + 2d`` and the body follow to
    ``c + d``, the reverse of a push."""
    N = H * W
    free = ~walls
    free[list(obstacles)] = False
    regions = BlockedRegions(free, H, W, budget, "the packing order")

    def labels_at(c):
        return regions.at(c)

    lab = labels_at(g)
    starts = sorted({int(lab[g + s]) for s in (1, -1, W, -W)
                     if _adjacent(g, g + s, W, N) and free[g + s]} - {0})
    dist = {(g, k): 0 for k in starts}
    dq = deque(dist)
    while dq:
        c, k = dq.popleft()
        lc = labels_at(c)
        for s in (1, -1, W, -W):
            r, r2 = c + s, c + 2 * s
            if not (_adjacent(c, r, W, N) and _adjacent(r, r2, W, N)) or not free[r] \
                    or not free[r2] or lc[r] != k:
                continue
            nxt = (r, int(labels_at(r)[r2]))  # the robot stands at r2 after the pull
            if nxt in dist:
                continue
            dist[nxt] = dist[(c, k)] + 1
            if r not in goal_set and (live is None or r in live):
                return dist[nxt]
            dq.append(nxt)
    return None


def reachable_cells(walls, H: int, W: int, starts, budget=None) -> set[int]:
    """Every cell a lone body can be pushed to from one of ``starts`` on the walls alone,
    the robot starting beside it (breadth-first over placement and robot region)."""
    N = H * W
    free = ~walls
    regions = BlockedRegions(free, H, W, budget, "the cells bodies can reach")

    def labels_at(c):
        return regions.at(c)

    seen: set = set()
    for s in sorted(set(starts)):
        if free[s]:
            lab = labels_at(s)
            seen |= {(s, int(lab[s + d])) for d in (1, -1, W, -W)
                     if _adjacent(s, s + d, W, N) and free[s + d]}
    dq = deque(sorted(seen))
    while dq:
        c, k = dq.popleft()
        lc = labels_at(c)
        for d in (1, -1, W, -W):
            dest, p = c + d, c - d
            if not (_adjacent(c, dest, W, N) and _adjacent(c, p, W, N)) or not free[dest] \
                    or lc[p] != k:
                continue
            nxt = (dest, int(labels_at(dest)[c]))  # the robot ends where the body was
            if nxt not in seen:
                seen.add(nxt)
                dq.append(nxt)
    # a start is reached with no push at all, even one walled in with no room for the robot
    return {c for c, _ in seen} | {s for s in starts if free[s]}
