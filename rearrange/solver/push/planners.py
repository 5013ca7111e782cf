"""The push planner's methods, as ``rearrange solve --method`` sees them.

==========  =========================================================  ==========================
method      what it is                                                 guarantees
==========  =========================================================  ==========================
elplan      Perturb-Configuration + LPLAN (Sec. VII), the default     opportunistic; proves
                                                                       infeasibility only by the
                                                                       static test below
lplan       precedence-guided DFS over the permutation net (Sec. VI)   complete for linear
                                                                       problems (resolution)
sat-linear  a SAT model of the push order with lazy clauses            complete for linear
            (:mod:`sat_linear`), no perturbation                       problems; proves "not
                                                                       linear" when UNSAT
basic       breadth-first search of the composite configuration        complete, optimal in
            space (Sec. IV's basic planner; exponential)               pushes, proves infeasible
astar       the same space searched by (weighted) A* under a lower     complete; optimal in
            bound on the pushes left (:mod:`ccs_heuristic`), dead      pushes at weight 1, at
            ends cut; beyond the paper                                 most weight x otherwise
==========  =========================================================  ==========================

ELPLAN falls back to ``astar`` (``fallback=True``, the default) when the problem turns out
not to be ε^k-linear: the paper's planner stops there with "not shown".

Every method returns a :class:`~rearrange.result.Result` whose plan holds the class the
planner established (Sec. V) and its evidence, the order of nonpreemptive pushes, the
perturbations, the moves string and the paper's counters (Tables III-IV).
"""
from __future__ import annotations

import time
from collections.abc import Callable
from typing import Any

from rearrange.budget import Budget, LimitReached
from rearrange.geometry.grid import GridWorld
from rearrange.solver.push.digraph import Digraph, NoCycle, add_path, find_cycle
from rearrange.result import Result, Status
from rearrange.solver.push.elplan import PerturbConfiguration, Perturbation
from rearrange.solver.push.lplan import SearchStats, Segment, lplan_from
from rearrange.solver.push.matching import matchable
from rearrange.solver.push.precedence import maximal_precedence_graph, union
from rearrange.solver.push.pushing import body_space, pushable_in
from rearrange.solver.push.relaxed import relaxed_infeasibility
from rearrange.solver.push.search import walk_moves
from rearrange.solver.push.space import frozen_blocked
from rearrange.solver.push.improve import IMPROVE_STATES

#: The composite search's memory budget (MB, the whole process) when the budget sets none.
DEFAULT_MAX_MEMORY_MB = 2048.0

def static_infeasibility(world: GridWorld, budget: Budget | None = None) -> str | None:
    """A proof that no plan exists, when one body cannot reach any goal even alone.

    With ``max_chain`` 1 every push is made by the robot itself, and removing the other
    bodies only frees space; so a body that cannot be pushed home in the empty world cannot
    be pushed home at all.  Groups: no assignment of distinct reachable goals (Hall).
    Then the delete relaxation (:mod:`rearrange.solver.push.relaxed`), which sees bodies
    that wall each other in.
    """
    budget = Budget.of(budget)
    if world.max_chain != 1:
        return None
    empty = [None] * world.n
    reach = {}
    for i, b in enumerate(world.bodies):
        sp = body_space(world, i, empty, budget)
        goals = world.goal_anchors(i)
        ok = {g for g in goals if pushable_in(sp, sp.flat(b.start), [sp.flat(g)])}
        if not ok:
            return f"body {b.name} cannot be pushed to its goal even with no other body present"
        reach[i] = ok
    for members in world.groups:
        adj = {i: reach[i] for i in members}
        group_goals = {world.bodies[i].goal for i in members}
        if not matchable(adj, group_goals):
            names = ", ".join(world.bodies[i].name for i in members)
            return f"bodies {names} cannot be matched to distinct reachable goals"
    if world.robot_goal is not None:
        free = frozen_blocked(world, empty, -1).inverted().flat
        W = world.shape[1]
        if walk_moves(free, W, world.robot[0] * W + world.robot[1],
                      world.robot_goal[0] * W + world.robot_goal[1]) is None:
            return "the robot's goal cell is walled off from its start"
    return relaxed_infeasibility(world, budget)


def _cycles(g: Digraph, limit: int = 5) -> list[list[str]]:
    """Some cycles of g, deterministically: every 2-cycle (sorted), else the one cycle a
    depth-first search finds (networkx's general cycle order follows string hashing)."""
    out = sorted({tuple(sorted((u, v))) for u, v in g.edges if u != v and g.has_edge(v, u)})
    if out:
        return [list(c) for c in out[:limit]]
    try:
        cyc = find_cycle(g)
    except NoCycle:
        return []
    names = [u for u, _ in cyc]
    k = names.index(min(names))
    return [names[k:] + names[:k]]


def _plan_dict(world, status, method, cls, evidence, segments, perts, stats):
    segs = [s.to_dict() for s in segments]
    moves = "".join(s.moves for s in segments)
    return {
        "status": status.value, "method": method, "class": cls, "evidence": evidence,
        "order": [s.body for s in segments if s.kind == "push"],
        "perturbations": [p.to_dict() for p in perts],
        "segments": segs, "moves": moves if segments or status else "",
        "n_moves": len(moves), "n_pushes": sum(ch.isupper() for ch in moves),
        "stats": stats,
    }


def _finish(world, method, status, cls, evidence, segments, perts, st: SearchStats, extra, t0):
    stats = {"plan_calls": st.plan_calls, "pushcpath_calls": st.pushcpath_calls,
             "contacts_tried": st.contacts_tried, "backtracks": st.backtracks}
    stats.update(st.extra)
    stats.update(extra)
    stats["time_total"] = round(time.perf_counter() - t0, 6)
    plan = _plan_dict(world, status, method, cls, evidence, segments, perts, stats)
    return Result(status, plan if status else dict(plan, moves=None), stats)


#: With a fallback, ELPLAN's linear searches stop after ``max(ELPLAN_WORK_MIN,
#: ELPLAN_WORK_PER_N2 * n**2)`` PushCPath() calls in all (besides the n^3 Plan() calls), and
#: the composite search takes the time that is left.  A count, not a share of the time, so
#: that the stage which answers never depends on the machine's load: same instance, seed
#: and options, same plan.  On 1000 random mazes of 3-10 movables (Tables II-IV) no linear
#: plan needed more than 564 PushCPath() calls, on Microban I none more than 305; the
#: largest searches there (Microban I #107 and #144: 8700 calls and more) took 12-30 s.
ELPLAN_WORK_MIN = 2000
ELPLAN_WORK_PER_N2 = 20


def elplan_work(n: int) -> int:
    """With a fallback, the PushCPath() calls ELPLAN may make on n bodies."""
    return max(ELPLAN_WORK_MIN, ELPLAN_WORK_PER_N2 * n * n)


def all_grouped(world: GridWorld) -> bool:
    """Whether every body belongs to an interchangeable group (Sokoban's boxes): what the
    ``auto`` choices of the search order and of the improvement go by."""
    return world.n > 0 and all(g is not None for g in world.group_of)


def auto_order(world: GridWorld) -> str:
    """The composite search's order for ``weight="auto"``: the portfolio of novelty and
    greedy when every body belongs to an interchangeable group (Sokoban's boxes), novelty
    otherwise.  Measured (docs/push_search.md): on Microban the portfolio is much faster on
    some levels and loses others; on the labelled random mazes of 3-10 movables its greedy
    queue only costs (``maze_n06_s0_000``: 5 152 expansions instead of 1 860)."""
    return "portfolio" if all_grouped(world) else "novelty"


def auto_improve(world: GridWorld) -> int:
    """The improvement's state cap for ``improve="auto"``: :data:`IMPROVE_STATES` when every
    body belongs to an interchangeable group (Sokoban's boxes, where a plan is judged by its
    pushes), else 0.  Measured (docs/push_search.md): on Microban I it brings most plans to
    the fewest pushes; on the labelled mazes of 3-10 movables its cap runs out without a
    shorter plan on the larger ones and would triple a solve's time."""
    return IMPROVE_STATES if all_grouped(world) else 0


def solve_elplan(world: GridWorld, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
                 epsilon: int = 3, rounds: int = 2, precedence: bool = True, jobs: int = 1,
                 max_plan_calls: int | None = None, flat_check: int = 4, prune: bool = True,
                 linear: str = "dfs", perturb_choice: str = "beta", persist: bool = False,
                 fallback: bool = True, weight: float | str | None = "novelty",
                 max_states: int | None = None, macros: bool = False,
                 max_memory: float | None = None, deadlocks: bool = True,
                 corrals: bool = True, perturb: bool = True, packing: bool = True,
                 tunnels: bool = True, learned: bool = False,
                 improve: int | str = "auto", serial: bool = True) -> Result:
    """ELPLAN (Sec. VII-C): perturb, then LPLAN; ``rounds`` k > 2 tries ε^k-linear plans
    (Def. 6) by perturbing again when LPLAN fails.  ``perturb=False`` is plain LPLAN.
    ``precedence=False`` runs Plan() with a null precedence graph (Table III).
    ``prune=False`` is the paper's Plan() without nogood memoization and forward checking.
    ``flat_check``: up to this many bodies, a linear problem with an edgeless MPG is
    called flat only after every one of the n! orders is shown to work (Def. 2).
    ``linear="sat"`` searches for linear plans with the lazy SAT model of
    :mod:`~rearrange.solver.push.sat_linear` instead of LPLAN's DFS; ``perturb_choice``
    "fvs" perturbs a minimum feedback vertex set (:mod:`perturb_choice`), "beta" the
    paper's greedy maximum-β rule.

    ``fallback``: when ELPLAN cannot show the problem ε^k-linear (status unknown, or its
    Plan() budget ran out with time left), search the composite space (:func:`solve_astar`
    with ``weight``, default the novelty order, ``macros``, ``max_states``, ``max_memory``,
    ``deadlocks`` and ``corrals``) in the time that is left; ELPLAN's searches then stop
    after :func:`elplan_work` PushCPath() calls.  The time limit is a hard stop for both
    stages: when it runs out in ELPLAN the answer is LIMIT, never a switch to the fallback,
    so the stage that answers is decided by counts alone.  ``fallback=False`` is the
    paper's ELPLAN (Tables II-IV), with only its n^3 Plan() calls.  ``serial`` (with the
    fallback): before the composite search, the serial planner of
    :mod:`~rearrange.solver.push.serial` (from its ``SERIAL_MIN_N`` bodies on; a count of
    work holds it too).

    ``improve``: once a plan is found, A* looks for one with fewer pushes, generating at
    most this many states (:mod:`~rearrange.solver.push.improve`; 0: off, as with
    ``fallback=False``; ``"auto"``: :func:`auto_improve`).  When it finds one, or exhausts
    every plan of fewer pushes, the status is ``optimal``: the plan has the fewest
    pushes."""
    improve = auto_improve(world) if improve == "auto" else improve
    if not isinstance(improve, int) or isinstance(improve, bool) or improve < 0:
        raise ValueError(f"improve must be a count of states >= 0 or 'auto', not {improve!r}")
    res = _solve_elplan(world, budget, seed, progress, epsilon, rounds, precedence, jobs,
                        max_plan_calls, flat_check, prune, linear, perturb_choice, persist,
                        fallback, weight, max_states, macros, max_memory, deadlocks, corrals,
                        perturb, packing, tunnels, learned, serial)
    budget = Budget.of(budget)
    if not (improve and fallback and perturb) or res.status != Status.SOLVED \
            or budget.expired():
        return res
    from rearrange.solver.push.improve import fewer_pushes

    t0 = time.perf_counter() - res.stats["time_total"]
    extra = {k: res.plan[k] for k in ("fallback",) if k in res.plan}

    def segments_of(segments):
        return dict(_plan_dict(world, Status.OPTIMAL, "elplan", res.plan["class"], [],
                               segments, [], {}), **extra)

    out = fewer_pushes(world, res, budget, improve, segments_of, max_memory=max_memory,
                       deadlocks=deadlocks, corrals=corrals)
    out.stats["time_total"] = round(time.perf_counter() - t0, 6)
    return out


def _solve_elplan(world, budget, seed, progress, epsilon, rounds, precedence, jobs,
                  max_plan_calls, flat_check, prune, linear, perturb_choice, persist, fallback,
                  weight, max_states, macros, max_memory, deadlocks, corrals, perturb, packing,
                  tunnels, learned, serial=True) -> Result:
    """ELPLAN and its fallback: the first plan (see :func:`solve_elplan`)."""
    budget = Budget.of(budget)
    weight = _search_order(weight)  # a bad option fails now, not after ELPLAN's work
    t0 = time.perf_counter()
    # with a fallback, ELPLAN's work is capped: LPLAN's n^3 Plan() calls take minutes at
    # 12-16 bodies, and used to leave the complete search no time at all
    cap = elplan_work(world.n) if fallback and perturb else None
    res = _elplan(world, budget, seed, epsilon, rounds, precedence, jobs, max_plan_calls,
                  perturb, flat_check, prune, linear, perturb_choice, persist, progress, t0,
                  cap)
    if not (fallback and perturb) or res.status not in (Status.UNKNOWN, Status.LIMIT) \
            or budget.expired():
        return res
    if serial:
        from rearrange.solver.push.serial import serial_stage
        found = serial_stage(world, budget, res, t0, seed)
        if found is not None:
            return found
    # ELPLAN ran the static infeasibility test already
    try:
        alt = solve_astar(world, budget=budget, weight=weight, max_states=max_states,
                          macros=macros, progress=progress, static_test=False,
                          max_memory=max_memory, deadlocks=deadlocks, corrals=corrals,
                          packing=packing, tunnels=tunnels, learned=learned)
    except LimitReached:
        alt = Result(Status.LIMIT, {"evidence": ["composite search budget ran out (time)"]},
                     {"time_total": round(time.perf_counter() - t0, 6)})
    stats = dict(res.stats)
    stats.update({f"astar_{k}": v for k, v in alt.stats.items() if k != "time_total"})
    stats["time_astar"] = alt.stats["time_total"]
    stats["time_total"] = round(time.perf_counter() - t0, 6)
    evidence = res.plan["evidence"] + alt.plan["evidence"]
    if alt.status == Status.LIMIT:
        # the fallback is complete: more time (or states) might still find a plan
        plan = dict(res.plan, status=Status.LIMIT.value, evidence=evidence, stats=stats,
                    fallback="astar")
        return Result(Status.LIMIT, plan, stats)
    status = Status.SOLVED if alt.status == Status.OPTIMAL else alt.status
    plan = dict(alt.plan, method="elplan", fallback="astar", evidence=evidence, stats=stats)
    return Result(status, plan if status else dict(plan, moves=None), stats)


def _search_order(weight):
    """The composite search's ``weight``: a number >= 1, None or "greedy" (greedy
    best-first, returned as None), "novelty", "portfolio", "fess" or "auto"; anything else
    is a ValueError."""
    if weight == "greedy":
        return None
    if not (weight is None or weight in ("novelty", "portfolio", "fess", "auto") or
            (isinstance(weight, (int, float)) and weight >= 1)):
        raise ValueError(f"weight must be a number >= 1, 'greedy', 'novelty', 'portfolio', "
                         f"'fess' or 'auto', not {weight!r}")
    return weight


def _elplan(world, budget, seed, epsilon, rounds, precedence, jobs, max_plan_calls, perturb,
            flat_check, prune, linear, perturb_choice, persist, progress, t0,
            max_pushcpath=None) -> Result:
    """ELPLAN proper, as the paper has it (Sec. VII-C); see :func:`solve_elplan`
    (``max_pushcpath``: its cap on PushCPath() calls, None for none)."""
    st = SearchStats(max_pushcpath=max_pushcpath)
    extra: dict = {"time_precedence": 0.0, "time_perturb": 0.0, "time_search": 0.0}
    method = "elplan" if perturb else ("sat-linear" if linear == "sat" else "lplan")
    # LPLAN's search or the SAT model's: the same call, different signatures
    search: Callable[..., Any] = lplan_from
    if linear == "sat":
        from rearrange.solver.push.sat_linear import sat_linear_from
        search = sat_linear_from

        # the model's counters are there even when it is never called
        st.extra.update(solver_calls=0, clauses_learned=0)
    try:
        proof = static_infeasibility(world, budget)
    except LimitReached as exc:
        extra["budget_hit"] = True
        return _finish(world, method, Status.LIMIT, "not shown", [str(exc)], [], [], st,
                       extra, t0)
    if proof:
        return _finish(world, method, Status.INFEASIBLE, "infeasible", [proof], [], [], st,
                       extra, t0)
    tp = time.perf_counter()
    try:
        mpg = maximal_precedence_graph(world, jobs=jobs, stats=extra, budget=budget,
                                       progress=progress)
    except LimitReached as exc:
        extra["budget_hit"] = True
        return _finish(world, method, Status.LIMIT, "not shown", [str(exc)], [], [], st,
                       extra, t0)
    extra["time_precedence"] += time.perf_counter() - tp
    extra["mpg_edges"] = mpg.number_of_edges()
    cycles = _cycles(mpg)
    evidence = []
    if cycles:
        evidence.append("not linear: the MPG has cycles (Lemma 2): " +
                        "; ".join("->".join(c + [c[0]]) for c in cycles))
    config = world.start
    segments: list[Segment] = []
    perts: list[Perturbation] = []
    gi = gg = None
    rounds_done = 0
    while True:
        if not (perturb and _cycles(mpg, 1)):
            # a cycle-free MPG (or plain LPLAN): search the reduced permutation net
            graph = mpg if precedence else Digraph()
            ts = time.perf_counter()
            segs, exhausted = search(world, config, graph.copy(), budget, max_plan_calls, st,
                                     prune, seed=seed)
            extra["time_search"] += time.perf_counter() - ts
            if segs is not None:
                segments += segs
                if not perts:
                    cls = "linear"
                    if mpg.number_of_edges() == 0 and st.backtracks == 0:
                        flat, why = flatness(world, budget, flat_check, prune)
                        evidence.append(why)
                        cls = "flat" if flat else "linear"
                else:
                    k = rounds_done + 1
                    cls = "ε-linear" if k == 2 else f"ε^{k}-linear"
                    evidence.append(f"{len(perts)} perturbation(s) within ε = {epsilon}, "
                                    "then a linear plan")
                return _finish(world, method, Status.SOLVED, cls, evidence, segments, perts,
                               st, extra, t0)
            if exhausted:
                evidence.append("budget ran out (Plan() calls or time)" if max_pushcpath is None
                                else "budget ran out (Plan() calls, PushCPath() calls or time)")
                extra["budget_hit"] = True
                return _finish(world, method, Status.LIMIT, "not shown", evidence, [], perts,
                               st, extra, t0)
            if not perts and not cycles and precedence:
                evidence.append("not linear: the order model is unsatisfiable (every order "
                                "fails)" if linear == "sat" else
                                "not linear: LPLAN exhausted the reduced permutation net")
            elif perts:
                evidence.append(f"LPLAN found no linear plan after perturbation round "
                                f"{rounds_done}")
        if not perturb or rounds_done >= rounds - 1:
            return _finish(world, method, Status.UNKNOWN, "not shown", evidence, [], perts, st,
                           extra, t0)
        # Perturb-Configuration; a later round (epsilon^k, Def. 6) or a cycle-free MPG on
        # which LPLAN failed forces at least one perturbation
        tq = time.perf_counter()
        try:
            pc = PerturbConfiguration(world, config, epsilon, budget, extra, jobs, gi, gg,
                                      choice=perturb_choice, persist=persist)
            out = pc.run(force=not _cycles(mpg, 1))
        except LimitReached as exc:
            extra["budget_hit"] = True
            return _finish(world, method, Status.LIMIT, "not shown", evidence + [str(exc)], [],
                           perts, st, extra, t0)
        extra["time_perturb"] += time.perf_counter() - tq
        rounds_done += 1
        if out.reason == "time limit":
            extra["budget_hit"] = True
            return _finish(world, method, Status.LIMIT, "not shown", evidence + ["time limit"],
                           [], perts, st, extra, t0)
        if not out.success or not out.perturbations:
            evidence.append("Perturb-Configuration failed: " + (out.reason or "nothing to do"))
            return _finish(world, method, Status.UNKNOWN, "not shown", evidence, [], perts, st,
                           extra, t0)
        segments += out.segments
        perts += out.perturbations
        config, gi, gg = out.config, out.gi, out.gg
        mpg = union(gi, gg)


def flatness(world: GridWorld, budget: Budget, max_n: int, prune: bool = True):
    """Def. 2 exactly, for small n: does every permutation of nonpreemptive pushes solve
    the problem?  Each order is tried by LPLAN under the precedence graph that is that
    order's Hamiltonian path, so every contact choice is tried for it."""
    import itertools

    n = world.n
    if n > max_n:
        return False, (f"edgeless MPG and the first order tried succeeded; flatness (all {n}! "
                       f"orders) not checked above {max_n} bodies")
    names = [b.name for b in world.bodies]
    for perm in itertools.permutations(sorted(names)):
        g = Digraph()
        g.add_nodes_from(names)
        add_path(g, perm)
        segs, exhausted = lplan_from(world, world.start, g, budget, None, SearchStats(),
                                     prune)
        if segs is None:
            if exhausted:
                return False, "flatness unknown: budget ran out while checking every order"
            return False, (f"not flat: the order {' -> '.join(perm)} fails although the MPG "
                           "is edgeless")
    return True, f"flat: all {len(list(itertools.permutations(names)))} orders succeed (Def. 2)"


def solve_lplan(world: GridWorld, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
                precedence: bool = True, jobs: int = 1, max_plan_calls: int | None = None,
                flat_check: int = 4, prune: bool = True) -> Result:
    """LPLAN alone (Sec. VI-C): no perturbation."""
    budget = Budget.of(budget)
    return solve_elplan(world, budget=budget, seed=seed, progress=progress,
                        precedence=precedence, jobs=jobs, max_plan_calls=max_plan_calls,
                        flat_check=flat_check, prune=prune, perturb=False, fallback=False)


def solve_sat_linear(world: GridWorld, *, budget: Budget | None = None, seed: int = 0,
                     progress: bool = False, precedence: bool = True, jobs: int = 1,
                     max_plan_calls: int | None = None, flat_check: int = 4,
                     prune: bool = True) -> Result:
    """Linear plans by lazy clause generation (:mod:`sat_linear`), no perturbation."""
    budget = Budget.of(budget)
    return solve_elplan(world, budget=budget, seed=seed, progress=progress,
                        precedence=precedence, jobs=jobs, max_plan_calls=max_plan_calls,
                        flat_check=flat_check, prune=prune, perturb=False, fallback=False,
                        linear="sat")


def solve_basic(world: GridWorld, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
                max_states: int = 3_000_000) -> Result:
    """The basic pushing planner over the composite configuration space (Sec. IV)."""
    budget = Budget.of(budget)
    from rearrange.solver.push.composite import composite_search

    t0 = time.perf_counter()
    status, segments, extra = composite_search(world, budget, max_states)
    cls = {Status.OPTIMAL: f"{world.max_chain}-sequential" if world.max_chain > 1 else
           "1-sequential", Status.INFEASIBLE: "infeasible"}.get(status, "not shown")
    evidence = {Status.OPTIMAL: ["composite search: fewest pushes"],
                Status.INFEASIBLE: ["composite search exhausted every reachable state"]
                }.get(status, ["composite search budget ran out"])
    return _finish(world, "basic", status, cls, evidence, segments, [], SearchStats(), extra,
                   t0)


def solve_astar(world: GridWorld, *, budget: Budget | None = None, seed: int = 0, progress: bool = False,
                weight: float | str | None = 1.0, max_states: int | None = None,
                macros: bool = False, max_memory: float | None = None,
                deadlocks: bool = True, corrals: bool = True, packing: bool = True,
                tunnels: bool = True, learned: bool = False,
                static_test: bool = True) -> Result:
    """Composite-space search under the relaxation's lower bound (beyond the paper).

    ``weight`` 1 is A*, optimal in pushes (status ``optimal``); a larger weight trades that
    for speed (plans within ``weight`` times the fewest pushes, status ``solved``); ``None``
    is greedy best-first, ``"novelty"`` best-first width search
    (:class:`~rearrange.solver.push.composite.Novelty`), ``"portfolio"`` the two taking
    turns over one closed set, ``"fess"`` those two and the feature-space order of
    :mod:`~rearrange.solver.push.fess` in turn, and ``"auto"`` one of those
    (:func:`auto_order`).  ``macros``: after a push, also
    keep pushing that body while its bound drops, as one successor (fewer, longer steps;
    no longer optimal).  An exhausted search proves the problem infeasible.
    ``static_test=False`` skips :func:`static_infeasibility` (for a caller that ran it).
    ``max_memory``: megabytes the process may hold before the search says limit (the
    states it keeps are its memory; None: nine tenths of the budget's memory limit, or
    :data:`DEFAULT_MAX_MEMORY_MB` without one); ``max_states``: an optional cap on the states generated.  ``deadlocks``: cut
    freeze deadlocks (:mod:`~rearrange.solver.push.deadlock`); ``corrals``: PI-corral
    pruning and corral deadlocks (:mod:`~rearrange.solver.push.corral`); ``packing``: goal
    macros along a packing order, except at weight 1 (:mod:`~rearrange.solver.push.packing`);
    ``tunnels``: tunnel macros, except at weight 1 (:mod:`~rearrange.solver.push.tunnel`);
    ``learned``: the learned deadlock table (:mod:`~rearrange.solver.push.learned`)."""
    budget = Budget.of(budget)
    from rearrange.solver.push.ccs_heuristic import PushLowerBound
    from rearrange.solver.push.composite import composite_search

    weight = _search_order(weight)
    if weight == "auto":
        weight = auto_order(world)
    t0 = time.perf_counter()
    proof = static_infeasibility(world, budget) if static_test else None
    if proof:
        return _finish(world, "astar", Status.INFEASIBLE, "infeasible", [proof], [], [],
                       SearchStats(), {}, t0)
    try:
        h = PushLowerBound(world, budget)
    except LimitReached as exc:
        return _finish(world, "astar", Status.LIMIT, "not shown", [str(exc)], [], [],
                       SearchStats(), {"limit": "time"}, t0)
    extra = {"time_heuristic": round(time.perf_counter() - t0, 6)}
    if max_memory is None:
        # stop before the operating system's limit does, with the states' count in stats;
        # a caller that set no limit gets a modest one (a shared machine's share)
        max_memory = (0.9 * budget.memory_limit_mb if budget.memory_limit_mb is not None
                      else DEFAULT_MAX_MEMORY_MB)
    status, segments, out = composite_search(world, budget, max_states, heuristic=h,
                                             weight=weight, macros=macros, progress=progress,
                                             max_memory=max_memory, deadlocks=deadlocks,
                                             corrals=corrals, packing=packing,
                                             tunnels=tunnels, learned=learned)
    extra.update(out)
    seq = f"{world.max_chain}-sequential"
    cls = {Status.OPTIMAL: seq, Status.SOLVED: seq, Status.INFEASIBLE: "infeasible"}.get(
        status, "not shown")
    how = "fewest pushes" if status == Status.OPTIMAL else (
        "greedy best-first" if weight is None else "best-first width search"
        if weight == "novelty" else "novelty and greedy orders in turn"
        if weight == "portfolio" else "novelty, greedy and feature-space orders in turn"
        if weight == "fess" else f"weighted A* (w = {weight})")
    evidence = {Status.OPTIMAL: [f"composite A*: {how}"],
                Status.SOLVED: [f"composite search, {how}: a plan"],
                Status.INFEASIBLE: [_dead_start(world, h) or
                                    "composite A* exhausted every reachable live state"]
                }.get(status, [f"composite search budget ran out "
                               f"({extra.get('limit', 'time')})"])
    return _finish(world, "astar", status, cls, evidence, segments, [], SearchStats(), extra,
                   t0)


def _dead_start(world: GridWorld, h) -> str | None:
    """Why the start itself is a dead end for the lower bound, if it is."""
    W = world.shape[1]
    anchors = tuple(a[0] * W + a[1] for a in world.start.anchors)
    dead = h.dead_bodies(anchors, world.robot[0] * W + world.robot[1])
    if not dead:
        return None
    return (f"bod{'ies' if len(dead) > 1 else 'y'} {', '.join(dead)} cannot be pushed to a "
            "goal even alone, from the side of the robot's start region")
