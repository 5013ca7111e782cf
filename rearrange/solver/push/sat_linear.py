"""Linear plans by lazy clause generation: a SAT model proposes orders, pushing checks them.

LPLAN (Sec. VI-C) is a depth-first search over the permutation net; when the precedence
graph has few edges it is, in the paper's words (Sec. VI-D), "no more than a DFS, which is
expected to backtrack".  Here the order of the nonpreemptive pushes is a SAT model
(:mod:`rearrange.encodings.push_order`: precedence literals with transitivity, the
precedence graph's edges as unit clauses, goal choices of interchangeable groups).  The
solver proposes an order; :class:`OrderCheck` checks it push by push; every failure is
explained by a clause that forbids every order failing for the same reason.  The loop ends
with a plan, or with an unsatisfiable model: a proof that no linear plan exists.

Soundness of the learned clauses (each forbids only orders that truly fail):

* geometric clauses.  When body M, pushed after the set S, cannot reach its goal even
  ignoring the robot (IsPushable, Def. 8) with S at their goals and the others at their
  starts, a subset B of the other bodies is found such that M is still unpushable with
  ONLY B frozen (S-members of B at goal, the rest at start) and nothing else present;
  this is checked by an actual IsPushable search on exactly that world.  In every order
  that pushes the members of B∩S before M and those of B\\S after M (and gives group
  bodies the same goals), M meets at least B's placements when its turn comes, and more
  obstacles never make a push possible (``max_chain`` 1: every push is the robot's own),
  so M fails there too.  Clause: NOT(b before M for b in B∩S, M before b for b in B\\S).
* prefix clauses.  When every body is pushable ignoring the robot but the order still
  fails, the failure depends on where earlier pushes left the robot.  The contact choices
  along the order are searched exhaustively (LPLAN under the Hamiltonian path of the order,
  as :func:`~rearrange.solver.push.planners.flatness` does; every final contact region
  after each push, every free goal of a group); the shortest prefix that no contact
  sequence can push is forbidden as an exact sequence: a weaker clause, always sound.
  (The robot's region is not explained geometrically: that is left for later work.)

So an unsatisfiable model proves, within the grid's resolution and LPLAN's contact model
(every robot region at a goal placement), that no linear plan exists from the start.
"""
from __future__ import annotations

import time

import numpy as np

from rearrange.budget import LimitReached
from rearrange.encodings.push_order import (
    build_order_model,
    decode_order,
    forbid,
    prefix_facts,
)
from rearrange.encodings.run import SatRun
from rearrange.solver.push.digraph import Digraph, add_path
from rearrange.solver.push.lplan import LPlan, SearchStats
from rearrange.solver.push.pushing import push_heuristic, pushable_in, sweep_in
from rearrange.solver.push.search import ForwardSearch, walk_distances
from rearrange.solver.push.space import PushSpace, frozen_blocked


def _quickxplain(stuck, background: list, changed: bool, cands: list) -> list:
    """Junker's QuickXplain: a subset-minimal part of ``cands`` that, with
    ``background``, keeps ``stuck`` true (stuck is monotone: more obstacles, more stuck).
    About k log(n / k) tests for an explanation of k bodies among n, where deleting one
    body at a time needs n."""
    if changed and stuck(background):
        return []
    if len(cands) == 1:
        return list(cands)
    half = len(cands) // 2
    c1, c2 = cands[:half], cands[half:]
    d2 = _quickxplain(stuck, background + c1, bool(c1), c2)
    d1 = _quickxplain(stuck, background + d2, bool(d2), c1)
    return d1 + d2


#: geometric clauses learned from one proposed order, at most (each costs IsPushable searches)
MAX_EXPLAIN = 1 << 30


class _AlongOrder(LPlan):
    """LPLAN under a Hamiltonian-path precedence graph that records how deep it got."""

    deepest = 0

    def _plan(self, remaining, anchors, robot, graph, free_goals, level):
        self.deepest = max(self.deepest, level)
        return super()._plan(remaining, anchors, robot, graph, free_goals, level)


class OrderCheck:
    """Checks proposed orders from one configuration and explains their failures."""

    def __init__(self, world, config, budget, stats: SearchStats, prune: bool = True,
                 seed: int = 0, max_explain: int = 1 << 30):
        self.world, self.config, self.budget, self.st = world, config, budget, stats
        self.prune, self.seed = prune, seed
        self.max_explain = max_explain  # clauses learned from one proposed order, at most
        self.start = tuple(config.anchors)
        self._h: dict = {}
        self._witness: dict = {}  # (M, goal) -> cells of a pushing path found last time
        self._cache: dict = {}

    def _count(self, key):
        self.st.extra[key] = self.st.extra.get(key, 0) + 1

    def heuristic(self, m: int, goal) -> dict:
        if (m, goal) not in self._h:
            w = self.world
            sp = PushSpace(frozen_blocked(w, [None] * w.n, m), w.bodies[m])
            self._h[(m, goal)] = push_heuristic(sp, [sp.flat(goal)])
        return self._h[(m, goal)]

    def _space(self, m: int, frozen: dict) -> PushSpace:
        w = self.world
        anchors = [frozen.get(i) for i in range(w.n)]
        return PushSpace(frozen_blocked(w, anchors, m), w.bodies[m])

    def pushable(self, m: int, goal, frozen: dict) -> bool:
        """IsPushable of body m from its start to ``goal`` with exactly ``frozen`` (body ->
        anchor) present.  A witness path that meets no frozen cell answers at once."""
        w = self.world
        cells = {r * w.shape[1] + c for i, a in frozen.items() for r, c in w.bodies[i].cells(a)}
        wit = self._witness.get((m, goal))
        if wit is not None and wit.isdisjoint(cells):
            return True
        key = (m, goal, frozenset(frozen.items()))
        if key not in self._cache:
            sp = self._space(m, frozen)
            self._count("order_ispushable_calls")
            path = sweep_in(sp, sp.flat(self.start[m]), [sp.flat(goal)], self.heuristic(m, goal))
            if path is not None:
                self._witness[(m, goal)] = path
            self._cache[key] = path is not None
        return self._cache[key]

    def explain(self, m: int, goal, frozen: dict) -> dict:
        """A subset of ``frozen`` that alone keeps body m from its goal (checked).

        First keep the bodies next to the part of m's pushing space the failed search
        explored (the others cannot touch any push it considered), then shrink that set to
        a subset-minimal one by QuickXplain; the result is checked by one more search."""
        sp = self._space(m, frozen)
        a0 = sp.flat(self.start[m])
        seen = np.zeros(sp.H * sp.W, dtype=bool)
        if sp.can_place(a0):
            fs = ForwardSearch(sp, [(a0, k) for k in sp.regions_touching(a0)])
            for a, k in fs.dist:
                seen |= np.fromiter(sp.labels(a), dtype=np.int64) == k
                seen[sp.body_cells(a)] = True
        from scipy import ndimage

        near = ndimage.binary_dilation(seen.reshape(sp.H, sp.W),
                                       structure=ndimage.generate_binary_structure(2, 1))
        w = self.world
        core = {i: a for i, a in frozen.items()
                if any(near[cell] for cell in w.bodies[i].cells(a))}
        if self.pushable(m, goal, core):  # cannot happen; keep the sound fallback
            core = dict(frozen)
        # nearest first: QuickXplain keeps, of two explanations, the one of earlier bodies
        r0, c0 = self.start[m]
        cands = sorted(core, key=lambda i: (abs(core[i][0] - r0) + abs(core[i][1] - c0),
                                            w.bodies[i].name))
        stuck = lambda keep: not self.pushable(m, goal, {i: core[i] for i in keep})  # noqa
        kept = _quickxplain(stuck, [], False, cands)
        small = {i: core[i] for i in kept}
        return small if stuck(kept) else core  # verified by the search itself

    def robot_free_failures(self, order, goals) -> list[list]:
        """The facts of a geometric clause for every push of the order that fails even
        ignoring the robot."""
        out: list[list] = []
        for k, m in enumerate(order):
            if self.budget.expired():
                raise LimitReached("time", "Plan() calls or time")
            frozen = {i: self.goal_of(i, goals) for i in order[:k]}
            frozen.update({i: self.start[i] for i in order[k + 1:]})
            gm = self.goal_of(m, goals)
            if self.pushable(m, gm, frozen):
                continue
            if len(out) >= self.max_explain:
                break
            core = self.explain(m, gm, frozen)
            home = set(order[:k])
            facts = [("before", b, m) if b in home else ("before", m, b) for b in sorted(core)]
            for b in [m] + sorted(core):
                if b in goals and (b == m or b in home):
                    facts.append(("goal", b, goals[b]))
            out.append(facts)
        return out

    def robot_region_failures(self, order, goals) -> list[list]:
        """Facts of a region clause for every push that fails from every robot region the
        previous push can leave the robot in.

        Between the push of L = order[k-1] and that of M = order[k] nothing moves, and the
        push that brought L home left the robot on a cell next to L's goal placement; so
        if M cannot be pushed home from any robot region next to L's goal (or, for k = 0,
        from the robot's start; no clause when L starts on its goal, since then it may get
        home without a push), every order that pushes exactly the set order[:k] first,
        L last, and then M fails, whatever the order inside the set."""
        w = self.world
        out = []
        for k, m in enumerate(order):
            if self.budget.expired():
                raise LimitReached("time", "Plan() calls or time")
            home = order[:k]
            if home and self.goal_of(home[-1], goals) == self.start[home[-1]]:
                continue  # L may be home without a push: the robot need not be next to it
            key = (m, order[k - 1] if k else None, frozenset(home),
                   tuple(sorted((i, goals[i]) for i in home + [m] if i in goals)))
            if key not in self._cache:
                self._cache[key] = self._region_ok(m, home, goals)
            if self._cache[key]:
                continue
            rest = [x for x in range(w.n) if x != m and x not in set(home)]
            facts = [("before", s, home[-1]) for s in home[:-1]]
            facts += [("before", home[-1], m)] if home else []
            facts += [("before", m, x) for x in rest]
            facts += [("goal", b, goals[b]) for b in home + [m] if b in goals]
            out.append(facts)
        return out

    def _region_ok(self, m: int, home, goals) -> bool:
        w = self.world
        frozen = {i: self.goal_of(i, goals) for i in home}
        frozen.update({i: self.start[i] for i in range(w.n) if i != m and i not in frozen})
        sp = self._space(m, frozen)
        a0 = sp.flat(self.start[m])
        lab = sp.labels(a0)
        if home:
            H, W = w.shape
            cells = [(r + dr, c + dc) for r, c in w.bodies[home[-1]].cells(frozen[home[-1]])
                     for dr, dc in ((-1, 0), (1, 0), (0, -1), (0, 1))]
            regions = {lab[r * W + c] for r, c in cells if 0 <= r < H and 0 <= c < W}
        else:
            regions = {lab[sp.flat(self.config.robot)]}
        sources = [(a0, k) for k in sp.regions_touching(a0) if k in regions]
        gm = sp.flat(self.goal_of(m, goals))
        if not sources:
            return a0 == gm
        self._count("order_ispushable_calls")
        return ForwardSearch(sp, sources, goal_anchors=[gm], first_goal=True).reached_goal

    def goal_of(self, i: int, goals):
        return goals.get(i, self.world.bodies[i].goal)

    def contacts_along(self, order, max_plan_calls):
        """Every contact choice along the order: (segments, None) or (None, dead prefix)."""
        w = self.world
        g = Digraph()
        g.add_nodes_from(b.name for b in w.bodies)
        add_path(g, [w.bodies[i].name for i in order])
        lp = _AlongOrder(w, self.config, g, self.budget, max_plan_calls, self.st, self.prune,
                         seed=self.seed)
        segs = lp.run()
        if segs is not None:
            return segs, None
        return None, list(order[:max(1, min(lp.deepest, w.n))])


def _robot_distances(world, config) -> list:
    """The robot's walking distance to a cell next to each body (far: unreachable)."""
    H, W = world.shape
    free = frozen_blocked(world, config.anchors, -1).inverted().flat
    dist = walk_distances(free, W, config.robot[0] * W + config.robot[1])
    out = []
    for b, a in zip(world.bodies, config.anchors):
        out.append(min((dist.get(r * W + c, 1 << 30) for r0, c0 in b.cells(a)
                        for r, c in ((r0 - 1, c0), (r0 + 1, c0), (r0, c0 - 1), (r0, c0 + 1))
                        if 0 <= r < H and 0 <= c < W), default=1 << 30))
    return out


def sat_linear_from(world, config, graph, budget, max_plan_calls=None,
                    stats: SearchStats | None = None, prune: bool = True, seed: int = 0,
                    solver: str = "cd19", max_solver_calls: int | None = None,
                    trace: list | None = None, max_explain: int | None = None):
    """Lazy clause generation for a linear plan from ``config``; the interface of
    :func:`~rearrange.solver.push.lplan.lplan_from`: (segments or None, exhausted?).
    ``None, False`` is a proof that no linear plan exists (see the module docstring).
    ``trace``, a list, receives ("geometric" | "prefix", facts) for every learned clause
    (the tests check each against brute force)."""
    st = stats if stats is not None else SearchStats()
    w = world
    if w.n == 0:
        from rearrange.solver.push.lplan import lplan_from

        return lplan_from(world, config, graph, budget, max_plan_calls, st, prune, seed=seed)
    idx = w.index
    edges = [(idx[u], idx[v]) for u, v in (graph.edges if graph is not None else ())]
    options = {}
    for members in w.groups:
        for i in members:
            sp = PushSpace(frozen_blocked(w, [None] * w.n, i), w.bodies[i])
            options[i] = [g for g in w.goal_anchors(i)
                          if pushable_in(sp, sp.flat(config.anchors[i]), [sp.flat(g)])]
    cnf, vm = build_order_model(w.n, edges, w.groups, options)
    check = OrderCheck(w, config, budget, st, prune, seed,
                       max_explain if max_explain is not None else MAX_EXPLAIN)
    ex = st.extra
    for key in ("solver_calls", "clauses_learned", "clauses_geometric", "clauses_region",
                "clauses_prefix"):
        ex.setdefault(key, 0)
    ex.setdefault("time_solver", 0.0)
    ex["order_vars"] = vm.pool.top
    calls_per_check = max(1, w.n ** 3)

    def learn(kind: str, learned: list) -> bool:
        for facts in learned:
            sat.add_clause(forbid(vm, facts))
            if trace is not None:
                trace.append((kind, facts))
        ex[f"clauses_{kind}"] += len(learned)
        ex["clauses_learned"] += len(learned)
        st.backtracks += bool(learned)
        return bool(learned)

    with SatRun(cnf.clauses, budget, name=solver) as sat:
        # the first proposal is LPLAN's order (Sec. VI-D): nearest to the robot first
        near = _robot_distances(w, config)
        rank = sorted(range(w.n), key=lambda i: (near[i], w.bodies[i].name))
        sat.set_phases([vm.before(a, b) for k, a in enumerate(rank) for b in rank[k + 1:]])
        while True:
            if budget.expired() or (max_solver_calls is not None
                                    and ex["solver_calls"] >= max_solver_calls):
                return None, True
            t = time.perf_counter()
            try:
                ok = sat.solve()
            except LimitReached:
                return None, True
            ex["time_solver"] += time.perf_counter() - t
            ex["solver_calls"] += 1
            if not ok:
                return None, False
            order, goals = decode_order(sat.model(), vm)
            try:
                # cheapest test first; the first kind of test that fails teaches
                if learn("geometric", check.robot_free_failures(order, goals)):
                    continue
                if learn("region", check.robot_region_failures(order, goals)):
                    continue
                limit = st.plan_calls + calls_per_check
                if max_plan_calls is not None:
                    limit = min(limit, max_plan_calls)
                segs, dead = check.contacts_along(order, limit)
            except LimitReached:
                return None, True
            if segs is not None:
                return segs, False
            learn("prefix", [prefix_facts(dead, w.n)])
