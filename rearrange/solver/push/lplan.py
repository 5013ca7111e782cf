"""LPLAN: precedence-guided DFS over the permutation net (Sec. VI-B, VI-C).

A node of the permutation net N_P(S) is the set of bodies already pushed home; an edge
is one nonpreemptive push (Def. 1).  ``Plan()`` descends only along bodies of zero
in-degree in the remaining precedence graph (Lemma 1), orders them by distance from the
robot, and after each push tries every final contact configuration the robot can be left
in (the contact-mode problem, Fig. 8): here, every robot region at the body's goal
placement, since two robot cells of one region are interchangeable.

The search is complete for linear problems (resolution complete: the grid is the
resolution) unless a budget stops it: ``max_plan_calls`` (default n^3, as in Sec. IX) and
the time limit (and, in ELPLAN with a fallback, a cap on its PushCPath() calls).

Beyond the paper (``prune=True``, the default; ``prune=False`` is the paper's Plan()):

* restarts: a chronological DFS that took a wrong turn early (a body pushed home that
  walls in three others, say) backtracks through every order of the bodies after it.  The
  search is restarted on the Luby schedule (in units of n Plan() calls), the first run in
  the paper's order, later runs with the robot distances that order CURRENT jittered by a
  seeded random number generator; nodes proved failed stay failed across restarts, so the
  search stays complete within the overall budget;

* a node of the permutation net together with the robot's region fixes the whole rest of
  the problem (the bodies pushed are on their goals, the others where they started), so a
  node that failed once is never searched again (memoized nogoods);
* forward checking: every body still to be pushed must remain pushable home with the
  bodies already home frozen (they never move again), else the node fails at once.

The DFS decides (body, goal, final robot region) per level; the moves of each push, with
its transits, are computed once at the end, pushes-then-moves optimal for that decision.

Interchangeable bodies (similar parts) may end on any still-free goal of their group; the
choice is part of the search, pruned by a matching test: every remaining body of the
group must still be able to reach a distinct free goal (alone, in the static world).
"""
from __future__ import annotations

import random
from dataclasses import dataclass, field

from rearrange.budget import Budget, LimitReached
from rearrange.geometry.grid import Config, GridWorld
from rearrange.solver.push.digraph import Digraph
from rearrange.solver.push.matching import matchable
from rearrange.solver.push.pushing import push_heuristic, sweep_in
from rearrange.solver.push.search import (
    CostMap,
    ForwardSearch,
    GoalSearch,
    walk_distances,
    walk_moves,
)
from rearrange.solver.push.space import PushSpace, frozen_blocked


class _Restart(Exception):
    """Raised inside the DFS when a restart's share of the Plan() budget is spent."""


def robot_distance(world: GridWorld, anchors, i: int, dist: dict) -> int:
    """Walking distance from the robot (``dist``: its BFS distances by flat cell) to the
    nearest cell beside body i; large when it cannot reach the body."""
    W = world.shape[1]
    best = 1 << 30
    for r, c in world.bodies[i].cells(anchors[i]):
        for q in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if world.in_bounds(q):
                best = min(best, dist.get(q[0] * W + q[1], best))
    return best


def luby(i: int) -> int:
    """The Luby sequence 1 1 2 1 1 2 4 1 1 2 ... (i >= 1): restart lengths with a
    logarithmic overhead against the best fixed length."""
    k = 1
    while (1 << k) - 1 < i:
        k += 1
    if i == (1 << k) - 1:
        return 1 << (k - 1)
    return luby(i - (1 << (k - 1)) + 1)


@dataclass
class Segment:
    """One nonpreemptive push (or a perturbation push, or the robot's final walk)."""

    body: str | None
    moves: str
    pushes: int
    kind: str = "push"  # "push" | "perturb" | "walk"
    goal: tuple | None = None

    def to_dict(self) -> dict:
        d: dict = {"kind": self.kind, "body": self.body, "moves": self.moves, "pushes": self.pushes}
        if self.goal is not None:
            d["to"] = list(self.goal)
        return d


@dataclass
class SearchStats:
    plan_calls: int = 0
    pushcpath_calls: int = 0
    contacts_tried: int = 0
    backtracks: int = 0
    extra: dict = field(default_factory=dict)
    #: a cap on ``pushcpath_calls`` over every search that counts into these stats (None:
    #: none): a count of work, so that where a search stops never depends on the clock
    max_pushcpath: int | None = None


class LPlan:
    """One LPLAN run from a configuration (usually Q_0, or ELPLAN's Q_perturb)."""

    def __init__(self, world: GridWorld, config: Config, graph: Digraph | None,
                 budget: Budget, max_plan_calls: int | None = None,
                 stats: SearchStats | None = None, prune: bool = True,
                 first_contact: bool = False, seed: int = 0):
        self.world = world
        self.config = config
        self.graph = graph if graph is not None else Digraph()
        self.graph.add_nodes_from(b.name for b in world.bodies)
        self.budget = budget
        n = world.n
        self.max_calls = max_plan_calls if max_plan_calls is not None else max(1, n ** 3)
        self.stats = stats or SearchStats()
        self.prune = prune
        self.first_contact = first_contact  # the careless planner of Fig. 8 (one contact)
        self.H, self.W = world.shape
        self._static_maps: dict = {}
        self._failed: set = set()
        self.seed = seed
        self._rng: random.Random | None = None  # None: the paper's order; else restart jitter
        self._restart_at: int | None = None     # plan_calls at which the current run restarts
        self._h: dict = {}
        self._depth: dict = {}      # push distance of each decided goal node
        self._fc_cache: dict = {}   # (body, goals, home) -> False: proved stuck
        self._fc_paths: dict = {}   # (body, anchor, goals) -> cells of a witness path

    # -- helpers -----------------------------------------------------------------------
    def _flat(self, cell):
        return cell[0] * self.W + cell[1]

    def _heuristic(self, i: int, goal) -> dict:
        """Static push distances of body i to a goal anchor, or to the nearest of a tuple
        of them (walls only), for A*."""
        b = self.world.bodies[i]
        goals = goal if isinstance(goal[0], tuple) else (goal,)
        key = (b.shape, b.contact, b.cof, goals)
        h = self._h.get(key)
        if h is None:
            sp = PushSpace(frozen_blocked(self.world, [None] * self.world.n, i), b)
            h = self._h[key] = push_heuristic(sp, [sp.flat(g) for g in goals])
        return h

    def _static_reach(self, i: int, anchor, goal) -> bool:
        """Can body i be pushed alone (static world) from anchor to goal?  (cached maps)"""
        b = self.world.bodies[i]
        key = (b.shape, b.contact, b.cof, goal)
        cm = self._static_maps.get(key)
        if cm is None:
            sp = PushSpace(frozen_blocked(self.world, [None] * self.world.n, i), b)
            cm = CostMap(sp, [sp.flat(goal)])
            self._static_maps[key] = cm
        return cm.cost_from(self._flat(anchor)) is not None

    def _group_ok(self, remaining: set, anchors, free_goals: dict) -> bool:
        for gi, members in enumerate(self.world.groups):
            rest = [i for i in members if i in remaining]
            if not rest:
                continue
            goals = free_goals[gi]
            adj = {i: {g for g in goals if self._static_reach(i, anchors[i], g)} for i in rest}
            if not matchable(adj, goals):
                return False
        return True

    def _forward_ok(self, remaining: set, anchors, free_goals) -> bool:
        """Forward checking: each body still to push can get home past the bodies that are
        home already (those never move again).  A pushing path found once is kept as a
        witness and reused while no body home touches its cells."""
        w = self.world
        home = [None if i in remaining else anchors[i] for i in range(w.n)]
        home_cells = {r * self.W + c for i, a in enumerate(home) if a is not None
                      for r, c in w.bodies[i].cells(a)}
        for j in sorted(remaining):
            gi = w.group_of[j]
            goals = (w.bodies[j].goal,) if gi is None else tuple(sorted(free_goals[gi]))
            wkey = (j, anchors[j], goals)
            witness = self._fc_paths.get(wkey)
            if witness is not None and witness.isdisjoint(home_cells):
                continue
            key = (wkey, tuple(home))
            if key in self._fc_cache:
                return False
            frozen = list(home)
            frozen[j] = None
            sp = PushSpace(frozen_blocked(w, frozen, j), w.bodies[j])
            cells = sweep_in(sp, sp.flat(anchors[j]), [sp.flat(g) for g in goals],
                             self._heuristic(j, goals))
            if cells is None:
                self._fc_cache[key] = False
                return False
            self._fc_paths[wkey] = cells
        return True

    def _robot_view(self, anchors, robot):
        """Walking distances from the robot and its region's canonical cell."""
        free = frozen_blocked(self.world, anchors, -1).inverted().flat
        dist = walk_distances(free, self.W, self._flat(robot))
        return dist, min(dist)

    def _order(self, candidates, anchors, dist):
        """Sort CURRENT by the robot's walking distance to each body (Sec. VI-D)."""
        w = self.world

        def d(i):
            return robot_distance(w, anchors, i, dist)

        if self._rng is None:
            return sorted(candidates, key=lambda i: (d(i), w.bodies[i].name))
        jitter = {i: self._rng.random() for i in sorted(candidates)}
        return sorted(candidates, key=lambda i: ((d(i) + 1) * (0.25 + 2 * jitter[i]),
                                                 w.bodies[i].name))

    # -- the search ----------------------------------------------------------------------
    def run(self) -> list[Segment] | None:
        w = self.world
        remaining = set(range(w.n))
        free_goals = {gi: {w.bodies[i].goal for i in m} for gi, m in enumerate(w.groups)}
        if w.n == 0:
            return self._final_walk(list(self.config.anchors), self.config.robot, [])
        if not self._group_ok(remaining, self.config.anchors, free_goals):
            return None
        run = 0
        while True:
            if self.prune:
                run += 1
                self._restart_at = self.stats.plan_calls + max(1, w.n) * 4 * luby(run)
                self._rng = None if run == 1 else random.Random(f"{self.seed}/{run}")
            try:
                decisions = self._plan(remaining, list(self.config.anchors), self.config.robot,
                                       self.graph.copy(), free_goals, 1)
                break
            except _Restart:
                self.stats.extra["restarts"] = self.stats.extra.get("restarts", 0) + 1
        return None if decisions is None else self._realize(decisions)

    def _final_walk(self, anchors, robot, tail):
        rg = self.world.robot_goal
        if rg is None or rg == robot:
            return tail
        free = frozen_blocked(self.world, anchors, -1).inverted().flat
        moves = walk_moves(free, self.W, self._flat(robot), self._flat(rg))
        if moves is None:
            return None
        return tail + [Segment(None, moves, 0, kind="walk")]

    def _realize(self, decisions) -> list[Segment]:
        """The moves of each decided push, pushes-then-moves optimal from where the robot
        really stands (a cell of the region the DFS assumed)."""
        w = self.world
        anchors, robot = list(self.config.anchors), self.config.robot
        segs = []
        for k, (i, goal, node) in enumerate(decisions):
            sp = PushSpace(frozen_blocked(w, anchors, i), w.bodies[i])
            a0, r0 = sp.flat(anchors[i]), sp.flat(robot)
            # the DFS found the node at push distance g: breadth-first to that depth only
            g = self._depth.get((tuple(anchors), i, node))
            fs = ForwardSearch(sp, [(a0, sp.labels(a0)[r0])], max_pushes=g)
            final = None
            if k == len(decisions) - 1 and w.robot_goal is not None:
                final = sp.flat(w.robot_goal)
            path = fs.path_to(a0, r0, node, final)
            assert path is not None  # the DFS reached this node from here
            segs.append(Segment(w.bodies[i].name, path.moves, path.pushes, goal=goal))
            anchors[i] = goal
            robot = sp.cell(path.robot)
        return segs

    def _plan(self, remaining: set, anchors: list, robot, graph: Digraph, free_goals,
              level: int):
        """Procedure Plan() of Sec. VI-C: the decisions (body, goal, final region) from
        here on, or None."""
        st = self.stats
        st.plan_calls += 1
        if st.plan_calls > self.max_calls or self.budget.expired() or \
                (st.max_pushcpath is not None and st.pushcpath_calls >= st.max_pushcpath):
            raise LimitReached("time", "Plan() calls or time")
        if self._restart_at is not None and st.plan_calls > self._restart_at:
            raise _Restart()
        w = self.world
        dist, canon = self._robot_view(anchors, robot)
        key = (frozenset((i, anchors[i]) for i in range(w.n) if i not in remaining), canon)
        if self.prune:
            if key in self._failed:
                st.extra["memo_hits"] = st.extra.get("memo_hits", 0) + 1
                st.backtracks += 1
                return None
            if not self._forward_ok(remaining, anchors, free_goals):
                st.extra["forward_prunes"] = st.extra.get("forward_prunes", 0) + 1
                self._failed.add(key)
                st.backtracks += 1
                return None
        names = {w.bodies[i].name: i for i in remaining}
        current = [names[v] for v in graph.nodes if v in names and graph.in_degree(v) == 0]
        last = len(remaining) == 1
        for i in self._order(current, anchors, dist):
            body = w.bodies[i]
            gi = w.group_of[i]
            goals = [body.goal] if gi is None else sorted(free_goals[gi])
            sp = PushSpace(frozen_blocked(w, anchors, i), body)
            a0, r0 = sp.flat(anchors[i]), sp.flat(robot)
            k0 = sp.labels(a0)[r0]
            g2 = graph.copy()
            g2.remove_node(body.name)
            for goal in goals:
                if gi is not None:
                    free2 = dict(free_goals)
                    free2[gi] = free_goals[gi] - {goal}
                    if not self._group_ok(remaining - {i}, anchors, free2):
                        continue
                else:
                    free2 = free_goals
                ag = sp.flat(goal)
                kg = None
                if last and w.robot_goal is not None:
                    kg = sp.labels(ag)[sp.flat(w.robot_goal)] if sp.can_place(ag) else -1
                st.pushcpath_calls += 1
                gs = GoalSearch(sp, (a0, k0), ag, self._heuristic(i, goal))
                while (node := gs.next_goal()) is not None:
                    if kg is not None and node[1] != kg:
                        continue
                    st.contacts_tried += 1
                    self._depth[(tuple(anchors), i, node)] = gs.g[node]
                    if last:
                        return [(i, goal, node)]
                    new_anchors = list(anchors)
                    new_anchors[i] = goal
                    new_robot = sp.cell(gs.robot_cell(node, r0))
                    rest = self._plan(remaining - {i}, new_anchors, new_robot, g2, free2,
                                      level + 1)
                    if rest is not None:
                        return [(i, goal, node)] + rest
                    if self.first_contact:
                        break  # the careless planner of Fig. 8 tries one contact only
        st.backtracks += 1
        self._failed.add(key)
        return None


def lplan_from(world: GridWorld, config: Config, graph, budget: Budget,
               max_plan_calls=None, stats: SearchStats | None = None, prune: bool = True,
               first_contact: bool = False, seed: int = 0):
    """Run LPLAN; returns (segments or None, exhausted?).  ``first_contact`` tries only the
    first final contact after each push (the careless planner of Fig. 8)."""
    lp = LPlan(world, config, graph, budget, max_plan_calls, stats, prune, first_contact,
               seed)
    try:
        segs = lp.run()
    except LimitReached:
        return None, True
    return segs, False
