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
from rearrange.encodings.multirobot import build_assignment_model, decode_assignment
from rearrange.encodings.run import solve_cp_sat
from rearrange.result import Result, Status
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.prepare import (Prepared, PreparedProblem,  # noqa: F401
                                                 ncomp, prepare, prepared, setup)


def backpropagate(prep: PreparedProblem, goal: int, n, budget, start: int | None = None):
    """C(v) for every node, extensionally: the states (v, m) from which the goal node is
    reachable (``None`` when the budget runs out).  ``n`` robots, or the occupancy
    abstraction for ``n=None``.  Given ``start``, only nodes on some FTG path from start
    to goal are propagated through (the paper's "preferentially propagating constraints
    along edges known to lie on a path connecting the start and goal", made exact: other
    nodes cannot matter)."""
    import networkx as nx

    ftg = prep.ftg
    nodes = sorted(ftg.nodes)
    if start is not None:
        nodes = sorted(({start} | nx.descendants(ftg, start)) &
                       ({goal} | nx.ancestors(ftg, goal)))
    preds: dict = {}
    for sid in nodes:
        for counts in S.initial_assignments(ncomp(prep, sid), n):
            for _, new, _, _ in S.step(ftg, (sid, counts), n):
                preds.setdefault(new, []).append((sid, counts))
        if budget.expired():
            return None
    good = {(goal, c) for c in S.initial_assignments(ncomp(prep, goal), n)}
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
    model, vm = build_assignment_model(ncomp(prep, start), allowed, total=n, minimize=minimize)
    try:
        out = solve_cp_sat(model, budget, seed=seed)
    except LimitReached:
        return "limit", None
    if out.feasible:
        return "sat", decode_assignment(out.solver, vm)
    return "unsat", None


def place_robots(prep, node, counts) -> list:
    """Concrete start positions realising an assignment (the problem's own hook)."""
    return prep.place_robots(node, counts)


def plan_dict(prep, walk, robots, question, stats) -> dict:
    steps, path = prep.execute(walk, robots)
    assignments, last = [], None
    for (node, counts), _, _, _ in walk:
        ec, names = prep.node_names(node)
        if ec != last:
            assignments.append({"ec": ec, "counts": {
                names[k]: int(m) for k, m in enumerate(counts)}})
            last = ec
    return {"question": question, "robot_count": len(robots),
            "placement": "given" if question == "P2" else "chosen",
            "robots_start": [prep.to_world(p) for p in robots], "object_path": path,
            "assignments": assignments, "steps": steps, "stats": stats}


def start_states(prep, node, n):
    """Every state at ``node`` with ``n`` robots (``None``: every occupancy pattern)."""
    return [(node, c) for c in S.initial_assignments(ncomp(prep, node), n)]


#: Walks tried when the executor cannot realise one (each retry drops the FTG edge it
#: failed on).  Transits no longer fail on narrow passages (the exact path finder of
#: ``geometry.discs_paths`` connects whatever the planner's components connect); a retry
#: is left for the rarer failures of waiting room between robots; ``exec_repairs``
#: counts them.
REPAIRS = 4


def realise(prep, sources, goal, n, budget, question, stats, robots=None, shortest=False):
    """("found", plan), ("none", None) or ("limit", None): a walk from ``sources`` found
    by the search, turned into trajectories.  When the executor fails on an edge of the
    walk (``ExecutionError.edge``), that edge is left out and the search is run again,
    at most :data:`REPAIRS` times; every plan is still replayed by the checker."""
    ftg = prep.ftg
    for attempt in range(REPAIRS + 1):
        found, walk = S.search(ftg, sources, goal, n, budget, shortest=shortest)
        if found == "none" and attempt:  # no walk left that avoids the failed edges
            raise failure
        if found != "found":
            return found, None
        start_robots = robots if robots is not None else \
            place_robots(prep, walk[0][0][0], walk[0][0][1])
        try:
            return "found", plan_dict(prep, walk, start_robots, question, stats)
        except RuntimeError as exc:  # the disc executor's ExecutionError
            edge = getattr(exc, "edge", None)
            if edge is None or attempt == REPAIRS:
                raise
            failure = exc
            stats["exec_repairs"] = stats.get("exec_repairs", 0) + 1
            if ftg is prep.ftg:
                ftg = ftg.copy()
            ftg.remove_edge(*edge)
    raise failure  # not reached


def plan_for_team(prep, start, goal, n, budget, question, stats, shortest=False):
    """A plan for ``n`` robots placed as the search finds best (every assignment at the
    start node is a source), or ``None`` when the budget runs out (or no walk is left
    that the executor can realise)."""
    found, plan = realise(prep, start_states(prep, start, n), goal, n, budget, question,
                          stats, shortest=shortest)
    return plan


#: The engine each question uses by default ("auto"): the faster one in
#: ``benchmarks/multirobot.py --scale``; see docs/multirobot.md.
ENGINES = ("auto", "propagation", "cpsat")


def pick_engine(engine: str, question: str, team: int | None = None,
                kind: str | None = None) -> str:
    """Resolve ``"auto"``: ``"portfolio"`` for P1 with a large fixed team in a box world
    (the CP-SAT walk model finds walks fast but proves infeasibility slowly; propagation
    enumerates C(n+k-1, k-1) assignments per node), explicit propagation otherwise.  In a
    disc world (``kind`` ``"multirobot-discs"``) propagation for every question: its
    nodes have at most a few components, so it enumerates little, while the walk model
    grows with the PRM's thousands of edges (``benchmarks/multirobot_discs_engines.py``,
    docs/multirobot.md)."""
    if engine not in ENGINES:
        from rearrange.options import OptionError

        raise OptionError(question, "engine", f"must be one of {', '.join(ENGINES)}, "
                          f"got {engine!r}")
    if engine != "auto":
        return engine
    if kind == "multirobot-discs":
        return "propagation"
    if question == "p1" and team is not None and team >= CPSAT_TEAM:
        return "portfolio"
    return "propagation"


#: From this team size on, "auto" asks P1 of the CP-SAT walk model first.
CPSAT_TEAM = 6
#: The portfolio's share for the walk model: this many seconds at most, and at most this
#: fraction of the time left; then explicit propagation takes the rest.
PORTFOLIO_SECONDS, PORTFOLIO_SHARE = 2.0, 0.25


def _cp_plan(prep, start, goal, budget, seed, question, stats, team=None,
             start_counts=None, robots=None, minimize=False, prove=True):
    """(status, plan) from the CP-SAT walk model (``walk.cp_walk``)."""
    from rearrange.solver.multirobot.walk import cp_walk

    found, walk, n, proven = cp_walk(prep, start, goal, budget, seed, team=team,
                                     start_counts=start_counts, minimize=minimize,
                                     prove=prove, stats=stats)
    if found != "found":
        return Status.INFEASIBLE, None
    if robots is None:
        robots = place_robots(prep, start, walk[0][0][1])
    plan = plan_dict(prep, walk, robots, question, stats)
    return (Status.OPTIMAL if minimize and proven else Status.SOLVED), plan


def synthesize(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
               robots: int | None = None, engine: str = "auto") -> Result:
    """P2: a plan from the given robot starts (P1 when the instance gives none)."""
    budget = Budget.of(budget)
    if world.robot_starts is None:
        return exist(world, budget=budget, seed=seed, progress=progress, robots=robots,
                     engine=engine)
    budget, prep, start, goal = setup(world, budget)
    given = prep.given_robots()  # the instance's robot starts
    state = (start, prep.counts_of(start, given))
    if pick_engine(engine, "p2", len(given), getattr(world, "kind", None)) == "cpsat":
        stats = prep.stats()
        status, plan = _cp_plan(prep, start, goal, budget, seed, "P2", stats,
                                team=len(given), start_counts=state[1], robots=given)
        return Result(status, plan, stats)
    stats = prep.stats()
    found, plan = realise(prep, [state], goal, len(given), budget, "P2", stats, robots=given)
    if found == "limit":
        return Result(Status.LIMIT, None, stats)
    if found == "none":
        return Result(Status.INFEASIBLE, None, stats)
    return Result(Status.SOLVED, plan, stats)


def exist(world, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
          robots: int | None = None, engine: str = "auto") -> Result:
    """P1: does a feasible object path exist for some placement of ``robots`` robots (the
    instance's count, or any number when neither is given)?  The plan found uses the
    fewest robots that the decision needed: the given count, else the minimum (P3)."""
    budget = Budget.of(budget)
    n = robots if robots is not None else world.robot_count
    budget, prep, start, goal = setup(world, budget)
    stats = prep.stats()
    chosen = pick_engine(engine, "p1", n, getattr(world, "kind", None))
    if chosen in ("cpsat", "portfolio"):
        share = budget
        if chosen == "portfolio":
            rem = budget.remaining()
            share = budget.sub(PORTFOLIO_SECONDS if rem is None else
                               min(PORTFOLIO_SECONDS, PORTFOLIO_SHARE * rem))
        try:
            status, plan = _cp_plan(prep, start, goal, share, seed, "P1", stats, team=n,
                                    minimize=n is None, prove=False)
            stats["engine"] = "cpsat"
            return Result(Status.SOLVED if status is Status.OPTIMAL else status, plan, stats)
        except LimitReached:
            if chosen == "cpsat" or budget.expired():
                raise
        stats["engine"] = "propagation"  # the model's share ran out: enumerate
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
        found, plan = realise(prep, [(start, counts)], goal, n, budget, "P1", stats)
    if plan is None:
        return Result(Status.LIMIT, None, stats)
    return Result(Status.SOLVED, plan, stats)
