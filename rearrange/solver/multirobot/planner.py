"""P1 existence and P2 synthesis on the FTG (Lindzey et al. 2014, Sec. 5 and 7.3).

P2: robots' start positions give the assignment at the start node; assignments propagate
forward along FTG edges until a goal-node state is reached, then the walk is turned into
trajectories (``execute``).  P1: constraints are propagated backward from the goal (the
disjunction over outgoing edges, to a fixpoint because the FTG has cycles), and CP-SAT
decides whether the start node's constraint can be met, by a given number of robots or,
without one, by some number (occupancy abstraction, see ``search``).  Either way the plan
returned is complete: a robot placement and trajectories that ``check`` replays.
"""
from __future__ import annotations

from collections import deque

from rearrange.budget import Budget, LimitReached
from rearrange.encodings.run import solve_cp_sat
from rearrange.encodings.multirobot import build_assignment_model, decode_assignment
from rearrange.geometry.boxes_decomposition import Decomposition
from rearrange.result import Result, Status
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.eg import component_name, ec_name
from rearrange.solver.multirobot.execute import execute
from rearrange.solver.multirobot.ftg import feasible_transition_graph


class Prepared:
    """Decomposition and FTG cut through the query's start and goal (Sec. 7.3)."""

    def __init__(self, world, points=(), budget=None):
        self.world = world
        self.uw = world.units
        pts = [self.uw.point(p) for p in points]
        self.dec = Decomposition(self.uw, pts, budget)
        self.ftg = feasible_transition_graph(self.dec)
        self.nodes = [self.dec.locate(p) for p in pts]

    def stats(self) -> dict:
        d = self.dec
        return {"tiles": len(d.tiles), "strata": len(d.strata), "ecs": len(d.ecs),
                "ftg_nodes": self.ftg.number_of_nodes(),
                "ftg_edges": self.ftg.number_of_edges()}


_CACHE: dict = {}
_CACHE_SIZE = 8


def prepared(world, points=(), budget=None) -> Prepared:
    """The decomposition and FTG of ``world`` cut through ``points``, remembered for the
    last few worlds (instances are immutable), so that several questions about one world
    share one decomposition."""
    key = (world, tuple(tuple(p) for p in points))
    if key not in _CACHE:
        prep = Prepared(world, points, budget)
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = prep
    return _CACHE[key]


def prepare(world, with_goal: bool = True, budget=None) -> Prepared:
    pts = [world.object_start] + ([world.object_goal] if with_goal else [])
    return prepared(world, pts, budget)


def backpropagate(prep: Prepared, goal: int, n, budget, start: int | None = None):
    """C(v) for every node, extensionally: the states (v, m) from which the goal node is
    reachable (``None`` when the budget runs out).  ``n`` robots, or the occupancy
    abstraction for ``n=None``.  Given ``start``, only nodes on some FTG path from start
    to goal are propagated through (the paper's "preferentially propagating constraints
    along edges known to lie on a path connecting the start and goal", made exact: other
    nodes cannot matter)."""
    import networkx as nx

    dec, ftg = prep.dec, prep.ftg
    nodes = range(len(dec.strata))
    if start is not None:
        nodes = sorted(({start} | nx.descendants(ftg, start)) &
                       ({goal} | nx.ancestors(ftg, goal)))
    preds: dict = {}
    for sid in nodes:
        s = dec.strata[sid]
        for counts in S.initial_assignments(s.ncomp, n):
            for _, new, _, _ in S.step(ftg, dec, (s.sid, counts), n):
                preds.setdefault(new, []).append((s.sid, counts))
        if budget.expired():
            return None
    good = {(goal, c) for c in S.initial_assignments(dec.strata[goal].ncomp, n)}
    queue = deque(good)
    while queue:
        for p in preds.get(queue.popleft(), ()):
            if p not in good:
                good.add(p)
                queue.append(p)
    return good


def decide_start(prep, good, start, n, seed, budget, minimize=False):
    """CP-SAT over the start node's backpropagated constraint C(start)."""
    allowed = sorted(c for v, c in good if v == start)
    ncomp = prep.dec.strata[start].ncomp
    model, vm = build_assignment_model(ncomp, allowed, total=n, minimize=minimize)
    try:
        out = solve_cp_sat(model, budget, seed=seed)
    except LimitReached:
        return "limit", None
    if out.feasible:
        return "sat", decode_assignment(out.solver, vm)
    return "unsat", None


def place_robots(prep, node, counts) -> list:
    """Concrete start positions (units) realising an assignment: robots of a component
    are spread over distinct strata of it (several may share one; packing is not
    limiting, Sec. 3)."""
    grid = prep.dec.grid(prep.dec.strata[node].rep)
    lab = grid.labels(0)
    out = []
    for k, m in enumerate(counts):
        cells = [(i, j) for i in range(lab.shape[0]) for j in range(lab.shape[1])
                 if lab[i, j] == k + 1]
        cells.sort(key=lambda c: (-(c[0] % 2 + c[1] % 2), c))  # tile centroids first
        out += [grid.rep(*cells[r % len(cells)]) for r in range(m)]
    return out


def plan_dict(prep, walk, robots, question, stats) -> dict:
    steps, path = execute(prep.dec, walk, robots)
    dec = prep.dec
    assignments, last = [], None
    for (node, counts), _, _, _ in walk:
        s = dec.strata[node]
        if s.ec != last:
            assignments.append({"ec": ec_name(s.ec), "counts": {
                component_name(dec, node, k): int(m) for k, m in enumerate(counts)}})
            last = s.ec
    return {"question": question, "robot_count": len(robots),
            "placement": "given" if question == "P2" else "chosen",
            "robots_start": [prep.uw.world(p) for p in robots], "object_path": path,
            "assignments": assignments, "steps": steps, "stats": stats}


def setup(world, budget):
    """(budget, prepared world, start node, goal node) for a start-to-goal question."""
    if world.object_goal is None:
        from rearrange.errors import InstanceError

        raise InstanceError(world.source, "field 'object.goal'", "this question needs a goal")
    prep = prepare(world, budget=budget)
    start, goal = prep.nodes
    return budget, prep, start, goal


def start_states(prep, node, n):
    """Every state at ``node`` with ``n`` robots (``None``: every occupancy pattern)."""
    return [(node, c) for c in S.initial_assignments(prep.dec.strata[node].ncomp, n)]


def plan_for_team(prep, start, goal, n, budget, question, stats, shortest=False):
    """A plan for ``n`` robots placed as the search finds best (every assignment at the
    start node is a source), or ``None`` when the budget runs out."""
    found, walk = S.search(prep.ftg, prep.dec, start_states(prep, start, n), goal, n, budget,
                           shortest=shortest)
    if found != "found":
        return None
    return plan_dict(prep, walk, place_robots(prep, start, walk[0][0][1]), question, stats)


def synthesize(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
               robots: int | None = None) -> Result:
    """P2: a plan from the given robot starts (P1 when the instance gives none)."""
    budget = Budget.of(budget)
    if world.robot_starts is None:
        return exist(world, budget=budget, seed=seed, progress=progress, robots=robots)
    budget, prep, start, goal = setup(world, budget)
    robots = [prep.uw.point(p) for p in world.robot_starts]
    grid = prep.dec.grid(prep.dec.strata[start].rep)
    counts = [0] * prep.dec.strata[start].ncomp
    for p in robots:
        counts[grid.component_of(p) - 1] += 1
    state = (start, tuple(counts))
    found, walk = S.search(prep.ftg, prep.dec, [state], goal, len(robots), budget)
    stats = prep.stats()
    if found == "limit":
        return Result(Status.LIMIT, None, stats)
    if found == "none":
        return Result(Status.INFEASIBLE, None, stats)
    return Result(Status.SOLVED, plan_dict(prep, walk, robots, "P2", stats), stats)


def exist(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
          robots: int | None = None) -> Result:
    """P1: does a feasible object path exist for some placement of ``robots`` robots (the
    instance's count, or any number when neither is given)?  The plan found uses the
    fewest robots that the decision needed: the given count, else the minimum (P3)."""
    budget = Budget.of(budget)
    n = robots if robots is not None else world.robot_count
    budget, prep, start, goal = setup(world, budget)
    stats = prep.stats()
    good = backpropagate(prep, goal, n, budget, start)
    if good is None:
        return Result(Status.LIMIT, None, stats)
    verdict, counts = decide_start(prep, good, start, n, seed, budget)
    if verdict != "sat":
        return Result(Status.LIMIT if verdict == "limit" else Status.INFEASIBLE, None, stats)
    if n is None:  # some number suffices: realise it with the fewest (P3)
        from rearrange.solver.multirobot.optimize import min_robots_prepared

        status, n = min_robots_prepared(prep, start, goal, budget)
        if status != "found":
            return Result(Status.LIMIT, None, stats)
        plan = plan_for_team(prep, start, goal, n, budget, "P1", stats)
    else:
        found, walk = S.search(prep.ftg, prep.dec, [(start, counts)], goal, n, budget)
        plan = None if found != "found" else plan_dict(
            prep, walk, place_robots(prep, start, counts), "P1", stats)
    if plan is None:
        return Result(Status.LIMIT, None, stats)
    return Result(Status.SOLVED, plan, stats)
