"""The basic pushing planner for one body: PushCPath, IsPushable and the cost map (Sec. IV).

*Cost mapping* propagates backwards from the goal over the admissible neighbours (the
reverse pushes of :class:`~rearrange.solver.push.space.PushSpace`), giving each node its
pushing cost to the goal; *restoration* descends that map from any start.  A map depends
only on the frozen world, the body and the goal, so one map serves every query on them
(ELPLAN's Perturb() asks it about every placement of the ε-neighbourhood).

PushCPath's cost is lexicographic: fewest pushes, then fewest robot moves (walks between
contacts included).  Pushes are counted exactly by breadth-first search over
``(anchor, region)`` nodes; moves are then minimized by Dijkstra over ``(anchor, robot
cell)`` restricted to the nodes that lie on push-optimal paths.
"""
from __future__ import annotations

import functools
import heapq
from collections import deque
from dataclasses import dataclass
from typing import Sequence

from rearrange.solver.push.space import PushSpace


@dataclass
class PushPath:
    """A pushing C-path of one body: the moves string (transits and pushes), its counts,
    and where body and robot end."""

    moves: str
    pushes: int
    anchor: int   # flat
    robot: int    # flat
    region: int   # label of the robot's component at the end
    anchors: list  # flat anchors visited, in order (start first)
    robot_cells: list  # flat robot cells visited by walks and pushes

    @property
    def walks(self) -> int:
        return len(self.moves) - self.pushes


@functools.lru_cache(maxsize=16)
def neighbours(n: int, W: int) -> tuple[tuple[int, ...], ...]:
    """The 4-neighbours of every flat cell of an (n / W) x W grid, computed once a shape:
    the walks' BFS is the hot loop of the small-problem path."""
    return tuple(tuple(q for q, ok in ((p - W, p >= W), (p + W, p + W < n),
                                       (p - 1, p % W > 0), (p + 1, p % W < W - 1)) if ok)
                 for p in range(n))


def walk_distances(cells: Sequence[int], W: int, src: int, targets=None,
                   region: int | None = None) -> dict[int, int]:
    """BFS distances from src over flat cells (4-connected), layer by layer: the cells
    where ``cells`` is non-zero (free cells, 1; or a label list, any region), or with
    ``region`` those labelled ``region``.  With ``targets``, it stops once all of them are
    reached (every cell nearer than the farthest target is then in the map)."""
    free = cells if region is None else [x == region for x in cells]
    nbrs = neighbours(len(free), W)
    dist = {src: 0}
    frontier = [src]
    d = 0
    left = set(targets) - {src} if targets is not None else None
    while frontier:
        if left is not None and not left:
            break
        d += 1
        nxt = []
        for p in frontier:
            for q in nbrs[p]:
                if free[q] and q not in dist:
                    dist[q] = d
                    nxt.append(q)
                    if left is not None:
                        left.discard(q)
        frontier = nxt
    return dist


def walk_moves(cells: Sequence[int], W: int, src: int, dst: int) -> str | None:
    """Shortest walk from src to dst over the non-zero ``cells`` (flat; as in
    :func:`walk_distances`) as lower-case letters (deterministic: BFS from dst, then
    descend taking the first improving neighbour in the order u, l, r, d)."""
    if src == dst:
        return ""
    dist = walk_distances(cells, W, dst, (src,))
    if src not in dist:
        return None
    out, p = [], src
    while p != dst:
        c = p % W
        for q, letter, ok in ((p - W, "u", p >= W), (p - 1, "l", c > 0),
                              (p + 1, "r", c < W - 1), (p + W, "d", p + W < len(cells))):
            if ok and dist.get(q, -1) == dist[p] - 1:
                out.append(letter)
                p = q
                break
    return "".join(out)


class CostMap:
    """Backward cost mapping from a set of goal anchors (Sec. IV-B, first phase).

    ``cost[(anchor, region)]`` is the least number of pushes that bring the body from that
    node onto one of the goals.  With ``robot_goal`` only goal nodes whose region holds
    that cell count as goals.
    """

    def __init__(self, space: PushSpace, goal_anchors, robot_goal: int | None = None):
        self.space = space
        self.cost: dict[tuple[int, int], int] = {}
        dq: deque[tuple[int, int]] = deque()
        for g in goal_anchors:
            if not space.can_place(g):
                continue
            lab = space.labels(g)
            ks = ({lab[robot_goal]} - {0}) if robot_goal is not None else set(lab) - {0}
            for k in sorted(ks):
                self.cost[(g, k)] = 0
                dq.append((g, k))
        while dq:
            node = dq.popleft()
            c = self.cost[node] + 1
            for a, k, _, _ in space.predecessors(*node):
                if (a, k) not in self.cost:
                    self.cost[(a, k)] = c
                    dq.append((a, k))

    def cost_from(self, anchor: int, robot: int | None = None) -> int | None:
        """Pushes to the goal from a placement: from the robot's cell, or, with ``robot``
        None, from the best region (IsPushable ignores the robot's start, Sec. VI-B)."""
        if not self.space.can_place(anchor):
            return None
        lab = self.space.labels(anchor)
        if robot is not None:
            return self.cost.get((anchor, lab[robot]))
        ks = set(self.space.regions_touching(anchor))
        ks |= {x for x in set(lab) if x and self.cost.get((anchor, x)) == 0}
        vals = [self.cost[(anchor, k)] for k in ks if (anchor, k) in self.cost]
        return min(vals) if vals else None

    def restore(self, anchor: int, robot: int) -> PushPath | None:
        """Restoration phase: descend the map from (anchor, robot), pushes-then-moves optimal."""
        lab = self.space.labels(anchor)
        k = lab[robot]
        if (anchor, k) not in self.cost:
            return None
        return _cheapest_descent(self.space, anchor, robot, self.cost.get)


def _cheapest_descent(space: PushSpace, anchor: int, robot: int, togo,
                      final_robot: int | None = None):
    """Dijkstra in robot moves over (anchor, robot cell) states whose node lies on a
    push-optimal path (``togo(node)`` drops by one with every push)."""
    W = space.W
    start = (anchor, robot)
    best = {start: 0}
    parent: dict[tuple[int, int], tuple[tuple[int, int], str, int] | None] = {start: None}
    heap = [(0, anchor, robot)]
    done = None
    while heap:
        m, a, r = heapq.heappop(heap)
        if best.get((a, r), None) != m:
            continue
        lab = space.labels(a)
        k = lab[r]
        left = togo((a, k))
        if left == 0:
            extra = 0
            if final_robot is not None:
                dist = walk_distances(lab, W, r, region=k)
                if final_robot not in dist:
                    continue
                extra = dist[final_robot]
            done = (m + extra, a, r)
            break  # Dijkstra: the first goal state popped is the cheapest in moves
        moves_on = [(name, p, a2, k2, q) for name, p, a2, k2, q in space.successors(a, k)
                    if togo((a2, k2)) == left - 1]
        if not moves_on:
            continue
        dist = walk_distances(lab, W, r, {p for _, p, _, _, _ in moves_on}, region=k)
        for name, p, a2, k2, q in moves_on:
            nm = m + dist[p] + 1
            if nm < best.get((a2, q), 1 << 60):
                best[(a2, q)] = nm
                parent[(a2, q)] = ((a, r), name, p)
                heapq.heappush(heap, (nm, a2, q))
    if done is None:
        return None
    # rebuild the moves: walk to each contact, push, ...
    _, a, r = done
    steps = []
    link = parent[(a, r)]
    while link is not None:
        prev, name, p = link
        steps.append((prev, name, p))
        link = parent[prev]
    steps.reverse()
    moves, anchors, cells = [], [anchor], [robot]
    cur_r = robot
    for (pa, pr), name, p in steps:
        lab = space.labels(pa)
        w = walk_moves(lab, W, cur_r, p)
        assert w is not None  # the contact is in the robot's region: its distance was found
        moves.append(w)
        cells.extend(_trace(cur_r, w, W))
        moves.append(name.upper())
        cur_r = p + space.step[name]
        cells.append(cur_r)
        anchors.append(pa + space.step[name])
    a_end = anchors[-1]
    if final_robot is not None:
        lab = space.labels(a_end)
        w = walk_moves(lab, W, cur_r, final_robot)
        assert w is not None  # final_robot was in the robot's region (checked above)
        moves.append(w)
        cells.extend(_trace(cur_r, w, W))
        cur_r = final_robot
    lab = space.labels(a_end)
    return PushPath("".join(moves), len(steps), a_end, cur_r, lab[cur_r], anchors, cells)


def _trace(p: int, walk: str, W: int) -> list[int]:
    out = []
    for ch in walk:
        p += {"u": -W, "d": W, "l": -1, "r": 1}[ch]
        out.append(p)
    return out


class ForwardSearch:
    """Breadth-first search in pushes from start nodes over the reachable pushing space.

    Keeps every node's push distance and its shortest-path predecessors, so that one
    search answers, for every goal region, "the cheapest pushing C-path that ends there"
    (the contact enumeration of LPLAN), and gives Perturb() the ε-neighbourhood ordered by
    pushing distance.  ``first_goal`` stops at the first node on a goal anchor
    (IsPushable needs no more); ``allowed`` (a set of anchors) confines the propagation.
    """

    def __init__(self, space: PushSpace, sources, max_pushes: int | None = None,
                 goal_anchors=None, first_goal: bool = False, allowed=None):
        self.space = space
        self.dist: dict[tuple[int, int], int] = {}
        self.preds: dict[tuple[int, int], list] = {}
        self.cells: dict[tuple[int, int], int] = {}  # robot cell of the discovering push
        goals = set(goal_anchors or ())
        self.reached_goal = False
        dq: deque[tuple[int, int]] = deque()
        for node in sources:
            if node not in self.dist:
                self.dist[node] = 0
                self.preds[node] = []
                dq.append(node)
                if node[0] in goals:
                    self.reached_goal = True
        if first_goal and self.reached_goal:
            return
        while dq:
            node = dq.popleft()
            d = self.dist[node]
            if max_pushes is not None and d >= max_pushes:
                continue
            for _, _, a2, k2, q in space.successors(*node):
                nxt = (a2, k2)
                if allowed is not None and a2 not in allowed:
                    continue  # the propagation stops at the rim of the neighbourhood
                if nxt not in self.dist:
                    self.dist[nxt] = d + 1
                    self.preds[nxt] = [node]
                    self.cells[nxt] = q
                    dq.append(nxt)
                    if a2 in goals:
                        self.reached_goal = True
                        if first_goal:
                            return
                elif self.dist[nxt] == d + 1:
                    self.preds[nxt].append(node)

    def robot_cell(self, node, start_robot: int) -> int:
        """A robot cell in the node's region: where the push that found it left the robot
        (the start cell for a start node)."""
        return self.cells.get(node, start_robot)

    def nodes_at(self, anchor: int) -> list[tuple[int, int]]:
        return sorted(n for n in self.dist if n[0] == anchor)

    def path_to(self, start_anchor: int, start_robot: int, target: tuple[int, int],
                final_robot: int | None = None) -> PushPath | None:
        """Pushes-then-moves optimal pushing C-path from (start_anchor, start_robot) to the
        node ``target`` (the search must have been started from that start)."""
        if target not in self.dist:
            return None
        togo = _distance_to(self, target)
        k0 = self.space.labels(start_anchor)[start_robot]
        if (start_anchor, k0) not in togo:
            return None
        return _cheapest_descent(self.space, start_anchor, start_robot, togo.get, final_robot)


def _distance_to(fs: ForwardSearch, target) -> dict:
    """Remaining pushes to ``target`` for every node on a shortest path to it (walking the
    BFS DAG of predecessors backwards)."""
    togo = {target: 0}
    dq = deque([target])
    while dq:
        node = dq.popleft()
        for p in fs.preds[node]:
            if p not in togo:
                togo[p] = togo[node] + 1
                dq.append(p)
    return togo


class GoalSearch:
    """A* in pushes over ``(anchor, region)`` nodes from source nodes towards goal anchors:
    the one A* of the push planner.

    ``source`` is a node or a list of nodes, ``goal`` an anchor or a collection of anchors;
    ``h`` maps anchors to a lower bound of the pushes to a goal
    (:func:`~rearrange.solver.push.pushing.push_heuristic`, a relaxation, hence
    consistent); anchors missing from it cannot reach a goal and are not expanded.
    ``parent[node] = (previous node, contact cell, robot cell after the push)`` (None for
    a source) holds the pushes found.  Two ways to stop:

    * :meth:`next_goal`, resumable, returns the goal nodes one at a time in order of push
      distance (with a consistent heuristic, goal nodes, whose bound is 0, leave the queue
      in order of their true cost), so LPLAN pays for a second final contact only when the
      first one failed;
    * :meth:`first_goal` returns the first goal node generated, one expansion sooner
      (IsPushable and the sweep witness need only one).
    """

    def __init__(self, space: PushSpace, source, goal, h: dict):
        self.space, self.h = space, h
        self.goals = set(goal) if isinstance(goal, (set, frozenset, list, tuple)) else {goal}
        sources = [source] if isinstance(source, tuple) else list(source)
        self.g: dict[tuple[int, int], int] = {}
        self.parent: dict = {}
        self.heap: list = []
        for node in sources:
            if node[0] in h and node not in self.g:
                self.g[node] = 0
                self.parent[node] = None
                heapq.heappush(self.heap, (h[node[0]], 0, node))
        self.closed: set = set()
        self._pending = None

    def robot_cell(self, node, start_robot: int) -> int:
        """Where the push that reached ``node`` left the robot (``start_robot`` for a
        source)."""
        step = self.parent.get(node)
        return start_robot if step is None else step[2]

    def _expand(self, node, ng, stop: bool = False):
        """Relax the pushes from ``node``; with ``stop``, return the first improved
        successor on a goal anchor instead of queueing it."""
        for _, p, a2, k2, q in self.space.successors(*node):
            hh = self.h.get(a2)
            nxt = (a2, k2)
            if hh is None or self.g.get(nxt, 1 << 30) <= ng + 1:
                continue
            self.g[nxt] = ng + 1
            self.parent[nxt] = (node, p, q)
            if stop and a2 in self.goals:
                return nxt
            heapq.heappush(self.heap, (ng + 1 + hh, -(ng + 1), nxt))
        return None

    def _pop(self):
        """The open node of least bound (ties: the deeper), or None when none is left."""
        while self.heap:
            _, ng, node = heapq.heappop(self.heap)
            ng = -ng
            if node in self.closed or self.g.get(node) != ng:
                continue  # a stale entry: the node was reached by fewer pushes since
            self.closed.add(node)
            return node, ng
        return None

    def first_goal(self):
        """The first goal node generated (fewest pushes, as the heuristic is consistent),
        or None; the search is then spent."""
        while (top := self._pop()) is not None:
            end = self._expand(*top, stop=True)
            if end is not None:
                return end
        return None

    def next_goal(self):
        """The next goal node in order of push distance, or None when there is none."""
        if self._pending is not None:
            self._expand(*self._pending)
            self._pending = None
        while (top := self._pop()) is not None:
            node = top[0]
            if node[0] in self.goals:
                self._pending = top  # a body at its goal may still be pushed on
                return node
            self._expand(*top)
        return None
