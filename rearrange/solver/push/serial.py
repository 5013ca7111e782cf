"""Serial planning with parking: one body at a time, the others as obstacles, blockers
moved aside (beyond the paper; its Sec. VI-VII machinery with an unbounded perturbation).

The paper's ELPLAN perturbs bodies within ε cells once (or k times, Def. 6) and then needs
a linear plan (Def. 1): every body pushed home in one nonpreemptive push, in an order of
the precedence graph.  Crowded mazes of 20 and more labelled bodies are rarely ε^k-linear
for a small ε: a body's way home runs through several others, which must go somewhere
out of the way first, and they may have to move again later.  This module searches the
space that the paper's two kinds of step span, with the robot's true reachability:

* a **goal push**: a nonpreemptive push of one body onto its goal, the others frozen
  (PushCPath of Sec. IV, :class:`~rearrange.solver.push.search.CostMap`), allowed only when
  every body still away from home can still be pushed home with the bodies at home frozen
  (LPLAN's forward check, Sec. VI-C), and preferred for bodies whose goal lies on no other
  pending body's way home (the precedence relation of the MPG, Sec. VI-A, read as a
  packing order: fill first the goals that block no one);
* a **parking push**: a perturbation (Sec. VII-A) without the ε bound, of a body that lies
  on the swept cells (:func:`~rearrange.solver.push.pushing.sweep_in`) of the next body's
  way home, to the nearest placement off those cells (and, when possible, off the goals
  still to be filled) from which it can still reach its own goal in the static world.

The steps are searched depth first, goal pushes before parking pushes, with every visited
configuration (anchors and the robot's region) remembered so that no step sequence comes
back to one; a branch whose steps all fail or revisit is backtracked.  The work, counted in
single-body searches, is capped (:data:`WORK_PER_N`), never the clock, so that the same
instance, seed and options give the same plan.

The parking steps are in :mod:`~rearrange.solver.push.parking`.

It is incomplete: it proves nothing when it fails (the composite search, which is
complete, then takes the time that is left).  It applies to labelled bodies (no
interchangeable groups) with ``max_chain`` 1.
"""
from __future__ import annotations

import random

from rearrange.geometry.grid import GridWorld
from rearrange.solver.push.lplan import Segment
from rearrange.solver.push.parking import ParkingSteps
from rearrange.solver.push.pushing import (a_star_push_path, body_space, push_heuristic,
                                           relaxed_pushable, sweep_in)
from rearrange.solver.push.search import CostMap, walk_distances, walk_moves
from rearrange.solver.push.space import frozen_blocked

#: Below this many bodies ELPLAN's fallback goes straight to the composite search, which
#: solves most random mazes of 3-9 bodies within seconds (Tables II-IV), where a failed
#: serial search would only add its time (``maze_n07_s0_000`` of vs_classical: 4 s); at
#: 10 bodies the serial planner solves in half a second what the composite search cannot
#: in 60 s (``maze_n10_s0_000``).
SERIAL_MIN_N = 10
#: The single-body searches the serial planner may make, per body.
WORK_PER_N = 400
#: Pending bodies whose blockers a configuration's parking pushes clear, best first.
TARGETS = 2


#: Work of a restart, per body, times the Luby sequence; and the jitter of a later run's
#: scores (a score counts the pending ways a body's goal blocks).
RESTART_UNIT = 50
RESTART_N = 20
JITTER = 2.0


class _OutOfWork(Exception):
    pass


class SerialPlanner(ParkingSteps):
    """The depth-first search of goal pushes and parking pushes described above (the
    parking steps in :class:`~rearrange.solver.push.parking.ParkingSteps`)."""

    def __init__(self, world: GridWorld, budget, max_work: int | None = None,
                 reroute: bool = False, targets: int = 2, seed: int = 0):
        self.world = world
        self.reroute = self._reroute0 = reroute  # parking off the re-routed way too
        self.targets = targets
        self.budget = budget
        self.H, self.W = world.shape
        W = self.W
        self.n = world.n
        self.applies = world.max_chain == 1 and not world.groups and world.n > 0
        self.max_work = max_work if max_work is not None else WORK_PER_N * max(1, world.n)
        self.work = 0
        self.seed = seed
        self._rng: random.Random | None = None
        self._run_end = self.max_work
        self.stats = {"serial_work": 0, "serial_goal_pushes": 0, "serial_parks": 0,
                      "serial_backtracks": 0, "serial_runs": 0}
        if not self.applies:
            return
        self.goal = [b.goal[0] * W + b.goal[1] for b in world.bodies]
        self.goal_cells = [frozenset(self.goal[i] + dr * W + dc for dr, dc in b.shape)
                           for i, b in enumerate(world.bodies)]
        # the static world: a placement from which a body cannot reach its goal even alone
        # is never a parking place (the dead squares of the lower bound)
        empty = [None] * self.n
        self.static = []
        for i in range(self.n):
            sp = body_space(world, i, empty, budget)
            self.static.append((sp, CostMap(sp, [self.goal[i]])))
        # pushes to the goal in the walls-only world: a lower bound in every world, the
        # single-body searches' A* heuristic
        self._h = [push_heuristic(sp, [self.goal[i]]) for i, (sp, _) in
                   enumerate(self.static)]
        self._sweeps: dict = {}  # (body, anchor) -> (home, the last way found)
        self._ways: dict = {}  # ((body, anchor), home) -> the way found with that home
        self._static_ways: dict = {}  # (body, anchor) -> its way in the walls-only world

    # -- helpers ---------------------------------------------------------------------------
    def _tick(self, k: int = 1) -> None:
        self.work += k
        self.stats["serial_work"] = self.work
        if self.work > self._run_end:
            raise _OutOfWork
        self.budget.check("serial planner")

    def _cells(self, i: int, a: int) -> list[int]:
        W = self.W
        return [a + dr * W + dc for dr, dc in self.world.bodies[i].shape]

    def _cells_anchor(self, a: int) -> tuple[int, int]:
        return divmod(a, self.W)

    def _frozen(self, anchors, keep) -> list:
        """Cell anchors of the bodies in ``keep`` (the others left out of the world)."""
        return [divmod(a, self.W) if j in keep else None for j, a in enumerate(anchors)]

    def _alive_static(self, i: int, a: int) -> bool:
        return self.static[i][1].cost_from(a) is not None

    def _sweep(self, i: int, anchors, home: frozenset):
        """The cells of one way home of body i with only the bodies at home frozen (None:
        there is none).  A way found before from the same placement is kept while it
        touches no body at home (bodies that left home only free space)."""
        key = (i, anchors[i])
        cells = self._ways.get((key, home), False)
        if cells is not False:
            return cells
        old = self._sweeps.get(key)
        if old is not None:
            home0, cells = old
            if home0 == home:
                return cells
            if cells is not None and all(cells.isdisjoint(self.goal_cells[j])
                                         for j in home if j != i):
                return cells
        cells = self._static_way(i, anchors[i])
        if cells is not None and not all(cells.isdisjoint(self.goal_cells[j])
                                         for j in home if j != i):
            self._tick()
            sp = body_space(self.world, i, self._frozen(anchors, home - {i}), self.budget)
            cells = (sweep_in(sp, anchors[i], [self.goal[i]], self._h[i])
                     if relaxed_pushable(sp, anchors[i], [self.goal[i]]) else None)
        if len(self._sweeps) > 50_000:
            self._sweeps.clear()
            self._ways.clear()
        self._sweeps[key] = (home, cells)
        self._ways[key, home] = cells
        return cells

    def _static_way(self, i: int, a: int):
        """The cells of one way home of body i from anchor a in the walls-only world (None:
        there is none, in any world).  While they touch no body at home, that way is one
        with the bodies at home frozen too; the static space keeps its robot regions from
        search to search, where a fresh space labels every placement again (at 100
        bodies, a tenth of a second a way)."""
        key = (i, a)
        if key not in self._static_ways:
            self._tick()
            self._static_ways[key] = sweep_in(self.static[i][0], a, [self.goal[i]],
                                              self._h[i])
        return self._static_ways[key]

    def _home(self, anchors) -> frozenset:
        return frozenset(i for i in range(self.n) if anchors[i] == self.goal[i])

    def _key(self, anchors, robot: int):
        free = bytearray(frozen_blocked(self.world, self._frozen(anchors, range(self.n)),
                                        -1).inverted().flat)
        region = walk_distances(free, self.W, robot)
        return tuple(anchors), min(region)

    # -- the steps ---------------------------------------------------------------------------
    def _order(self, anchors, home) -> list[int]:
        """Pending bodies, those whose goal blocks fewest other pending ways home first."""
        pending = [i for i in range(self.n) if i not in home]
        sweeps = {j: self._sweep(j, anchors, home) for j in pending}
        score = {}
        for i in pending:
            score[i] = sum(1 for j in pending if j != i and sweeps[j] is not None
                           and not self.goal_cells[i].isdisjoint(sweeps[j]))
        rng = self._rng
        jitter = {i: rng.random() * JITTER for i in pending} if rng is not None else {}
        return sorted(pending, key=lambda i: (score[i] + jitter.get(i, 0.0),
                                              sweeps[i] is None, self.world.bodies[i].name))

    def _goal_push(self, anchors, robot, i, home, stranded=None):
        """The moves that push body i home from here, or None (no way, or a way that
        strands another pending body: then ``stranded[i]`` is that body)."""
        self._tick()
        sp = body_space(self.world, i, self._frozen(anchors, set(range(self.n)) - {i}),
                        self.budget)
        if not sp.can_place(anchors[i]) or sp.labels(anchors[i])[robot] == 0:
            return None
        if not relaxed_pushable(sp, anchors[i], [self.goal[i]]):
            return None  # walled in by the frozen bodies: no search needed
        # the forward check first: it needs only where body i ends, and its ways are
        # mostly known already (the next configuration's order asks for them)
        new = anchors[:i] + (self.goal[i],) + anchors[i + 1:]
        home2 = home | {i}
        for j in range(self.n):
            if j in home2:
                continue
            s = self._sweep(j, anchors, home)
            if s is not None and self.goal_cells[i].isdisjoint(s):
                continue  # i at home leaves that way open
            if self._sweep(j, new, home2) is None:
                if stranded is not None:
                    stranded[i] = j
                return None
        return a_star_push_path(sp, anchors[i], robot, self.goal[i], self._h[i])

    def _steps(self, anchors, robot):
        """Yield ``(body, path, kind)`` steps from a configuration, best first."""
        home = self._home(anchors)
        order = self._order(anchors, home)
        # goal pushes first for bodies whose way home (bodies at home frozen, the others
        # left out) crosses no other pending body: the others' searches mostly fail, at
        # the price of a whole pushing-space search each
        occupied = {}
        for j in order:
            for c in self._cells(j, anchors[j]):
                occupied[c] = j

        def clear(i):
            way = self._sweep(i, anchors, home)
            return way is not None and all(occupied.get(c, i) == i for c in way)

        first = [i for i in order if clear(i)]
        stranded: dict = {}
        sealing = []
        for i in first + [i for i in order if i not in set(first)]:
            path = self._goal_push(anchors, robot, i, home, stranded)
            if path is None:
                continue
            new = anchors[:i] + (self.goal[i],) + anchors[i + 1:]
            if self._sealed_off(new, path.robot, home | {i}):
                sealing.append((i, path))
                continue
            yield i, path, "push"
        for i, path in sealing:
            yield i, path, "push"
        pending_goals = set()
        for i in order:
            pending_goals |= self.goal_cells[i]
        tried = 0
        for i in order:
            if tried >= self.targets:
                break
            blockers, movable, sweep = self._blockers(anchors, robot, i, home)
            if blockers:
                tried += 1
            for j in blockers:
                soft = pending_goals - self.goal_cells[j]
                for path in self._parkings(anchors, robot, j, i, home, movable, sweep, soft):
                    yield j, path, "perturb"
        # bodies kept from home only by the forward check: the body they would strand is
        # moved to where its way home avoids their goal
        for i in [i for i in order if i in stranded][:self.targets]:
            j = stranded[i]
            for path in self._unstrandings(anchors, robot, i, j, home):
                yield j, path, "perturb"

    # -- the search ----------------------------------------------------------------------
    def solve(self):
        """Segments of a plan, or None when no run found one within the work.

        Restarts: a depth-first search that took a wrong turn early churns through the
        parkings below it.  Runs are given work on the Luby schedule (units of
        :meth:`_run_unit`), the first two in the plain order, later ones with
        the bodies' scores jittered by a generator seeded from ``seed`` and the run number
        (as LPLAN's restarts, :mod:`~rearrange.solver.push.lplan`); odd runs park off the
        way's cells only (``reroute`` False), even ones off the re-routed way too."""
        if not self.applies:
            return None
        from rearrange.solver.push.lplan import luby

        run = 0
        while self.work < self.max_work:
            run += 1
            # runs 1 and 2 in the plain order, strict parking then re-routed parking; then
            # the two in turn, jittered
            self._rng = random.Random(self.seed * 1_000_003 + run) if run > 2 else None
            self.reroute = self._reroute0 if run % 2 else not self._reroute0
            self._run_end = min(self.max_work, self.work + luby(run) * self._run_unit())
            self.stats["serial_runs"] = run
            work0 = self.work
            try:
                segs = self._dfs()
            except _OutOfWork:
                continue
            if segs is not None:
                return segs
            if self.work == work0:
                # a search that tried no step (every body home, the robot's goal out of
                # reach) comes out the same in every run: without this, the loop spun
                return None
        return None

    def _run_unit(self) -> int:
        """Work of a run of Luby length 1: :data:`RESTART_UNIT` per body, times n /
        :data:`RESTART_N` beyond that many bodies, since a configuration's step costs grow
        with n too (its order asks for every pending body's way home, and goal pushes
        are tried body after body): at 100 bodies a run of 50 n units ended before half
        the bodies were home, and each restart began again from the start."""
        return RESTART_UNIT * self.n * max(1, self.n // RESTART_N)

    def _dfs(self):
        W = self.W
        anchors = tuple(a[0] * W + a[1] for a in self.world.start.anchors)
        robot = self.world.robot[0] * W + self.world.robot[1]
        visited = {self._key(anchors, robot)}
        # the DFS stack: (anchors, robot, step generator, segment that led here)
        stack = [(anchors, robot, self._steps(anchors, robot), None)]
        while stack:
            anchors, robot, gen, _ = stack[-1]
            if len(self._home(anchors)) == self.n:
                tail = self._finish_walk(anchors, robot)
                if tail is not None:
                    segs = [s for _, _, _, s in stack[1:]]
                    return segs + tail
                stack.pop()
                continue
            step = next(gen, None)
            if step is None:
                stack.pop()
                self.stats["serial_backtracks"] += 1
                continue
            j, path, kind = step
            new = anchors[:j] + (path.anchor,) + anchors[j + 1:]
            key = self._key(new, path.robot)
            if key in visited:
                continue
            visited.add(key)
            self.stats["serial_goal_pushes" if kind == "push" else "serial_parks"] += 1
            seg = Segment(self.world.bodies[j].name, path.moves, path.pushes, kind=kind,
                          goal=divmod(path.anchor, W) if kind == "perturb" else None)
            seg.start = divmod(anchors[j], W)  # where the body was: the plan's record
            stack.append((new, path.robot, self._steps(new, path.robot), seg))
        return None

    def _finish_walk(self, anchors, robot):
        rg = self.world.robot_goal
        if rg is None:
            return []
        free = bytearray(frozen_blocked(self.world, self._frozen(anchors, range(self.n)),
                                        -1).inverted().flat)
        walk = walk_moves(free, self.W, robot, rg[0] * self.W + rg[1])
        if walk is None:
            return None
        return [Segment(None, walk, 0, kind="walk")] if walk else []


def serial_stage(world: GridWorld, budget, res, t0: float, seed: int = 0):
    """ELPLAN's fallback stage before the composite search: a SOLVED Result (the plan's
    segments are the goal pushes and parking pushes), or None to go on.  ``res`` is
    ELPLAN's own Result (its evidence and counters are kept)."""
    import time

    from rearrange.budget import LimitReached
    from rearrange.result import Result, Status
    from rearrange.solver.push.elplan import Perturbation
    from rearrange.solver.push.planners import _plan_dict

    if world.n < SERIAL_MIN_N:
        return None
    planner = SerialPlanner(world, budget, seed=seed)
    if not planner.applies:
        return None
    ts = time.perf_counter()
    try:
        segs = planner.solve()
    except LimitReached:
        segs = None  # the time ran out: the caller's budget check says limit
    stats = dict(res.stats)  # the stage's counters are kept whether or not it finished
    stats.update(planner.stats)
    stats["time_serial"] = round(time.perf_counter() - ts, 6)
    if segs is None:
        res.stats.update(stats)
        return None
    stats["time_total"] = round(time.perf_counter() - t0, 6)
    perts = [Perturbation(s.body, s.start, s.goal, s.pushes, None) for s in segs
             if s.kind == "perturb"]
    evidence = list(res.plan.get("evidence", [])) + [
        f"serial planner: {planner.stats['serial_goal_pushes']} goal pushes and "
        f"{planner.stats['serial_parks']} parking pushes (bodies moved aside), the others "
        "frozen each time"]
    plan = _plan_dict(world, Status.SOLVED, "elplan", "not shown", evidence, segs, perts,
                      stats)
    plan["fallback"] = "serial"
    return Result(Status.SOLVED, plan, stats)
