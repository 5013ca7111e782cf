"""Brute-force oracle for integer box worlds (used to test the FTG).

Model.  The object, the obstacles, the workspace and the robots have integer coordinates
and sizes (unit robots in the tests of the issue; any integer size works).  A state is
(object position, multiset of robot positions), all on the integer lattice; robots may
share a position (the paper's interchangeable robots with packing density not limiting,
Sec. 3).  Moves: one robot steps by one unit to a position that is free with the object
where it is, or one robot in face-to-face contact with the object's trailing face (overlap
of length >= 1) pushes it one unit along the inward normal; the robot follows, and no other
robot may overlap the object's new place.  Nothing of the decomposition is used.

Correspondence with the continuous model of Sec. 7, on such worlds.  (1) With integer
boxes, Q_R^free(q_M) for integer q_M is a union of closed unit cells, edges and vertices of
the integer lattice, so two lattice positions are connected in it iff they are joined by
lattice steps: "free within a component" equals "reachable by unit steps".  (2) All
critical coordinates of the decomposition are integers, so connectivity changes and push
feasibility change only at integer object positions; a continuous push is a sequence of
unit pushes with the same effect on the components.  (3) A continuous contact of positive
length with integer faces contains a lattice contact.  Both models therefore answer P1 and
P3 identically; the tests check this claim on random worlds rather than assume it.
"""
from __future__ import annotations

import itertools
from collections import deque

DIRS = ((1, 0), (-1, 0), (0, 1), (0, -1))


class Oracle:
    def __init__(self, world):
        self.world = world
        x0, y0, x1, y1 = (int(v) for v in world.workspace)
        self.ws = (x0, y0, x1, y1)
        self.obs = [tuple(int(v) for v in o) for o in world.obstacles]
        self.wm, self.hm = (int(v) for v in world.object_size)
        self.wr, self.hr = (int(v) for v in world.robot_size)
        assert all(float(v).is_integer() for v in world.workspace + world.robot_size +
                   world.object_size + tuple(c for o in world.obstacles for c in o)), \
            "the oracle needs an integer world"
        self.cells = [(x, y) for x in range(x0, x1 - self.wr + 1)
                      for y in range(y0, y1 - self.hr + 1)
                      if not any(_hit(self._rbox((x, y)), o) for o in self.obs)]
        self.objects = {(x, y) for x in range(x0, x1 - self.wm + 1)
                        for y in range(y0, y1 - self.hm + 1)
                        if not any(_hit((x, y, x + self.wm, y + self.hm), o) for o in self.obs)}
        self._free = {}

    def free(self, q) -> frozenset:
        """Robot cells free with the object at ``q``."""
        if q not in self._free:
            box = (q[0], q[1], q[0] + self.wm, q[1] + self.hm)
            self._free[q] = frozenset(c for c in self.cells if not _hit(self._rbox(c), box))
        return self._free[q]

    def successors(self, state):
        q, robots = state
        free = self.free(q)
        for i, r in enumerate(robots):
            if i and robots[i - 1] == r:
                continue  # same cell as the previous robot: same moves
            rest = robots[:i] + robots[i + 1:]
            for d in DIRS:
                c = (r[0] + d[0], r[1] + d[1])
                if c in free:
                    yield (q, tuple(sorted(rest + (c,))))
                if self._pushes(q, r, d):
                    q2 = (q[0] + d[0], q[1] + d[1])
                    # the pusher follows; a robot wider than the object's face sweeps
                    # cells beside the object's old place, which must be free too
                    if q2 in self.objects and c in self.free(q2) and \
                            not any(self._inside(o, q2) for o in rest):
                        yield (q2, tuple(sorted(rest + (c,))))

    def _rbox(self, c):
        return (c[0], c[1], c[0] + self.wr, c[1] + self.hr)

    def _pushes(self, q, r, d) -> bool:
        if d[0]:
            face = q[0] - self.wr if d[0] > 0 else q[0] + self.wm
            return r[0] == face and q[1] - self.hr < r[1] < q[1] + self.hm
        face = q[1] - self.hr if d[1] > 0 else q[1] + self.hm
        return r[1] == face and q[0] - self.wr < r[0] < q[0] + self.wm

    def _inside(self, r, q) -> bool:
        """Does a robot at ``r`` overlap the object at ``q``?"""
        return _hit(self._rbox(r), (q[0], q[1], q[0] + self.wm, q[1] + self.hm))

    def reachable(self, n: int, starts=None, max_states: int = 200000):
        """Can the object reach the goal with ``n`` robots (from ``starts``, or from any
        placement)?  ``None`` when ``max_states`` states were not enough."""
        start = tuple(int(v) for v in self.world.object_start)
        goal = tuple(int(v) for v in self.world.object_goal)
        if starts is not None:
            sources = [(start, tuple(sorted(tuple(int(v) for v in p) for p in starts)))]
        else:
            free = sorted(self.free(start))
            sources = [(start, combo) for combo in
                       itertools.combinations_with_replacement(free, n)]
        seen = set(sources)
        queue = deque(sources)
        while queue:
            state = queue.popleft()
            if state[0] == goal:
                return True
            for new in self.successors(state):
                if new not in seen:
                    if len(seen) >= max_states:
                        return None
                    seen.add(new)
                    queue.append(new)
        return False

    def min_robots(self, cap: int, max_states: int = 200000):
        """Fewest robots (0..cap) that reach the goal; ``"more"`` if none up to ``cap``;
        ``None`` if the state budget ran out first."""
        if tuple(self.world.object_start) == tuple(self.world.object_goal):
            return 0
        for n in range(1, cap + 1):
            r = self.reachable(n, max_states=max_states)
            if r is None:
                return None
            if r:
                return n
        return "more"


def _hit(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]
