"""Parking pushes of the serial planner: a blocker of the next body's way home moved
aside (the paper's perturbation, Sec. VII-A, without its ε bound).

The way home of a pending body is the one that crosses fewest cells of the other bodies
(a Dijkstra over its placements, :meth:`ParkingSteps._way`); the bodies on it are its
blockers (:meth:`ParkingSteps._blockers`), and each is pushed to the nearest placements
off that way (and, when possible, off the goals still to fill) from which it keeps a way
home past the bodies at home (:meth:`ParkingSteps._parkings`).  A body kept from home
only by the forward check has the body it would strand parked where that one's way home
avoids its goal (:meth:`ParkingSteps._unstrandings`).  With them is the test of whether a
goal push walls bodies off from the robot (:meth:`ParkingSteps._sealed_off`), which
orders the goal pushes.  The methods are those of
:class:`~rearrange.solver.push.serial.SerialPlanner` (a mixin: they use its world, its
work counter and its helpers), kept here so that each module stays small.
"""
from __future__ import annotations

from rearrange.geometry.grid import DIRECTIONS
from rearrange.solver.push.pushing import a_star_push_path, body_space, pushable_to
from rearrange.solver.push.search import ForwardSearch, walk_distances, walk_moves
from rearrange.solver.push.space import frozen_blocked

#: Pushes a parking search may look ahead, and parking placements tried per blocker.
PARK_PUSHES = 40
PARK_CHOICES = 2
PARK_TRIES = 12
#: The cost of a cell of another body on a way home, against 1 a push (see ``_way``).
CROSS_COST = 20


class ParkingSteps:
    """The parking steps of :class:`~rearrange.solver.push.serial.SerialPlanner`."""

    def _way(self, i, anchors, robot, home, movable):
        """The cells of the way home of body i that crosses the fewest cells of the bodies
        in ``movable`` (they are left out, the others frozen): Dijkstra over its
        placements, each push costing 1 plus :data:`CROSS_COST` per such cell under the
        body or the robot; then the robot's walks between the pushes.  None: no way."""
        import heapq

        self._tick()
        keep = set(range(self.n)) - movable - {i}
        sp = body_space(self.world, i, self._frozen(anchors, keep), self.budget)
        a0, goal = anchors[i], self.goal[i]
        if not sp.can_place(a0):
            return None
        occ = set()
        for j in movable:
            if j != i:
                occ.update(self._cells(j, anchors[j]))
        H, W = self.H, self.W
        dist, parent = {a0: 0}, {a0: None}
        heap = [(0, a0)]
        while heap:
            d, a = heapq.heappop(heap)
            if d != dist[a]:
                continue
            if a == goal:
                break
            ar, ac = divmod(a, W)
            for name, step in sp.step.items():
                dr, dc = DIRECTIONS[name]
                if not (0 <= ar + dr < H and 0 <= ac + dc < W):
                    continue
                a2 = a + step
                if not sp.fits[a2]:
                    continue
                best = None
                for off in sp.contacts[name]:
                    p = sp.contact_cell(a, off)
                    if p is not None and sp.free[p]:
                        c = p in occ
                        best = c if best is None else min(best, c)
                if best is None:
                    continue
                over = sum(1 for x in self._cells(i, a2) if x in occ) + best
                d2 = d + 1 + CROSS_COST * over
                if d2 < dist.get(a2, 1 << 60):
                    dist[a2] = d2
                    parent[a2] = (a, name)
                    heapq.heappush(heap, (d2, a2))
        if goal not in dist:
            return None
        steps = []
        a = goal
        while parent[a] is not None:
            prev, name = parent[a]
            steps.append((prev, name))
            a = prev
        steps.reverse()
        cells = set(self._cells(i, a0))
        walk_from = robot
        for a, name in steps:
            cs = [p for off in sp.contacts[name]
                  if (p := sp.contact_cell(a, off)) is not None and sp.free[p]]
            p = min(cs, key=lambda x: (x in occ, x))
            free = bytearray(sp.free)
            for x in self._cells(i, a):
                free[x] = 0
            walk = walk_moves(free, W, walk_from, p) if free[walk_from] else None
            if walk is None:
                # a body at home walls the robot off: through the walls only, so that the
                # bodies on that walk become blockers
                free = bytearray(self.world.walls.inverted().flat)
                for x in self._cells(i, a):
                    free[x] = 0
                walk = walk_moves(free, W, walk_from, p)
            if walk is not None:
                q = walk_from
                for ch in walk:
                    q += {"u": -W, "d": W, "l": -1, "r": 1}[ch]
                    cells.add(q)
            cells.add(p)
            cells.update(self._cells(i, a + sp.step[name]))
            walk_from = p + sp.step[name]
        return cells

    def _blockers(self, anchors, robot, i, home):
        """Bodies on the cells of body i's way home that crosses fewest of them (the
        robot's walk to the body included), nearest to the robot first."""
        movable = set(range(self.n)) - home
        sweep = self._way(i, anchors, robot, home, movable)
        if sweep is None:  # a body at home is in the way: any other body may have to move
            movable = set(range(self.n))
            sweep = self._way(i, anchors, robot, home, movable)
            if sweep is None:
                return [], movable, set()
        free = bytearray(self.world.walls.inverted().flat)
        dist = walk_distances(free, self.W, robot)
        out = [j for j in range(self.n)
               if j != i and not sweep.isdisjoint(self._cells(j, anchors[j]))]
        out.sort(key=lambda j: (min(dist.get(c, 1 << 30) for c in self._cells(j, anchors[j])), j))
        return out, movable, sweep

    def _moves(self, anchors, robot, j):
        """Where body j can be parked: the forward search of its pushes from where it
        stands, the others frozen (at most PARK_PUSHES pushes), and the placements
        ``(anchor, robot region, pushes, cells)`` it reaches, other than where it is,
        that stay alive on the walls alone and are not its own goal: home is a goal
        push's business, which passes the forward check a parking push skips (a body
        parked on its goal in a doorway strands the bodies still to come through it).
        None when body j cannot be pushed from here."""
        self._tick()
        sp = body_space(self.world, j, self._frozen(anchors, set(range(self.n)) - {j}),
                        self.budget)
        a0 = anchors[j]
        if not sp.can_place(a0):
            return None
        k0 = sp.labels(a0)[robot]
        if k0 == 0:
            return None
        fs = ForwardSearch(sp, [(a0, k0)], max_pushes=PARK_PUSHES)
        moves = [(a, k, d, self._cells(j, a)) for (a, k), d in fs.dist.items()
                 if d and a != self.goal[j] and self._alive_static(j, a)]
        return fs, moves

    def _parkings(self, anchors, robot, j, i, home, movable, avoid, soft):
        """Up to PARK_CHOICES pushing paths of body j (a blocker of body i's way home) to
        placements off that way's cells ``avoid``, or else off the way that body i then
        takes (recomputed with j parked: the way may go round it); fewest pushes first and
        those off ``soft`` (goals still to fill) before the others; j must keep a way home
        past the bodies at home."""
        found = self._moves(anchors, robot, j)
        if found is None:
            return []
        fs, moves = found
        a0 = anchors[j]
        cands = [(not avoid.isdisjoint(cells), not soft.isdisjoint(cells), d, a, k)
                 for a, k, d, cells in moves]
        cands.sort()
        # a parking place must leave the body a way home past the bodies at home (they
        # never move again unless they block a way): else the search strands it there
        others = home - {j}
        sph = body_space(self.world, j, self._frozen(anchors, others), self.budget)
        hj = self._h[j]
        out, seen, tries = [], set(), 0
        for on_way, _, _, a, k in cands:
            if a in seen:
                continue
            seen.add(a)
            if on_way:
                if not self.reroute:
                    break
                tries += 1
                if tries > PARK_TRIES:
                    break
            self._tick()
            if not pushable_to(sph, a, self.goal[j], hj):
                continue
            path = fs.path_to(a0, robot, (a, k))
            if path is None:
                continue
            if on_way:
                new = anchors[:j] + (a,) + anchors[j + 1:]
                way = self._way(i, new, path.robot, home - {j}, movable)
                if way is None or not way.isdisjoint(self._cells(j, a)):
                    continue
            out.append(path)
            if len(out) >= PARK_CHOICES:
                break
        return out

    def _unstrandings(self, anchors, robot, i, j, home):
        """Up to PARK_CHOICES pushing paths of body j to placements from which it keeps a
        way home with body i at home too, when body i could go home now but its goal
        lies across every way home of body j (the goal push's forward check fails on
        j): a cycle of the MPG's precedence (Sec. VI-A) between where the bodies are and
        where they go, broken as the paper's perturbation does (Sec. VII-A, without its
        ε bound).  Placements off body i's own path home first, fewest pushes first."""
        self._tick()
        spi = body_space(self.world, i, self._frozen(anchors, set(range(self.n)) - {i}),
                         self.budget)
        if not spi.can_place(anchors[i]) or spi.labels(anchors[i])[robot] == 0:
            return []
        way = a_star_push_path(spi, anchors[i], robot, self.goal[i], self._h[i])
        if way is None:
            return []  # body i cannot go home anyway: nothing to make room for
        avoid = set(way.robot_cells)
        for a in way.anchors:
            avoid.update(self._cells(i, a))
        found = self._moves(anchors, robot, j)
        if found is None:
            return []
        fs, moves = found
        a0 = anchors[j]
        cands = [(not avoid.isdisjoint(cells), d, a, k) for a, k, d, cells in moves
                 if self.goal_cells[i].isdisjoint(cells)]
        cands.sort()
        home2 = home | {i}
        out, seen, tries = [], set(), 0
        for _, _, a, k in cands:
            if a in seen:
                continue
            seen.add(a)
            tries += 1
            if tries > PARK_TRIES:
                break
            new = anchors[:j] + (a,) + anchors[j + 1:]
            new = new[:i] + (self.goal[i],) + new[i + 1:]
            if self._sweep(j, new, home2) is None:
                continue
            path = fs.path_to(a0, robot, (a, k))
            if path is None:
                continue
            out.append(path)
            if len(out) >= PARK_CHOICES:
                break
        return out

    def _sealed_off(self, anchors, robot, home):
        """Whether some body away from home is walled off from the robot by the walls and
        the bodies at home (the others left out): the forward check's ways start from any
        side of a body, but a goal that closes a doorway behind the robot leaves the
        bodies beyond it where no push can reach them (at 100 bodies, the search stalled
        three quarters done, every body left in a region four bodies at home sealed).
        Such a goal push is tried after the others, not ruled out: a body at home may
        still be moved aside later, and some plans need that."""
        free = bytearray(frozen_blocked(self.world, self._frozen(anchors, home), -1)
                         .inverted().flat)
        region = walk_distances(free, self.W, robot)
        W = self.W
        for j in range(self.n):
            if j in home:
                continue
            cells = self._cells(j, anchors[j])
            if not any(c + d in region for c in cells for d in (-W, -1, 1, W)):
                return True
        return False
