"""P1-P3 decided by the CP-SAT walk model (``encodings.multirobot_walk``) instead of by
enumerating robot assignments (Lindzey et al. 2014, Sec. 5-6).

The model asks for a walk of at most T steps with symbolic robot counts.  It is solved for
growing T (iterative deepening: the FTG distance from start to goal, then doubling), until a
walk is found or T reaches a length every shortest walk fits in:

* a team of fixed size n: a shortest walk in the state graph (node, assignment) visits no
  state twice, so it has fewer steps than there are states on start-to-goal nodes,
  ``B(n) = sum_v C(n + ncomp(v) - 1, ncomp(v) - 1)``.  This is where walks that revisit a
  node with the robots redistributed are counted: each visit of v is a different
  assignment of v, at most C(n + ncomp(v) - 1, ncomp(v) - 1) of them;
* some team (P1 without a team size, P3): a walk exists for some team iff one exists in
  the occupancy abstraction (``search``), and the team realising an abstract walk follows
  the same node sequence, so a walk of fewer than ``B_occ = sum_v (2^ncomp(v) - 1)`` steps
  exists if any does; no walk of T >= B_occ - 1 steps proves that no team can do it;
* the fewest robots (P3): the minimum N_T over walks of at most T steps is exact once
  T >= B(N_T - 1) - 1 (every walk of a smaller team then fits in the horizon: B grows with
  n).  Where more robots never hurt (:func:`monotone`, true of box worlds) the proof
  model fixes the team to N_T - 1 instead of bounding it.  No walk needs fewer robots
  than the smallest pusher team of an edge from the start towards the goal (its first
  push takes a whole team), so N_T equal to that is exact at once: 1 in box worlds, 2
  with tandems.  A walk of T pushes never needs more than one robot per pusher (a robot
  that never pushes can be taken out: its flow is removed unit by unit), so
  N <= T * team size.

The bounds are worst cases; a time budget that ends first gives ``Status.LIMIT``.

Proofs that do not depend on the horizon.  Whenever a horizon T finds no walk for a team of
n (P1 and P2 with a given team, and the P3 optimality proof for the smaller teams), two
further CP-SAT models are asked:

* once per team size, an inductive invariant of the state graph that bounds the robots in
  every set of components at every node (``encodings.multirobot_invariant``): cheap, sound,
  not complete;
* at every such horizon, the *completeness threshold* (``encodings.multirobot_induction``,
  k-induction after Sheeran, Singh & Stalmarck 2000): when no loop-free path of T + 1
  steps of the state graph leaves the start states, or none enters the goal states, every
  shortest walk has at most T steps, so the horizon T already covered all walks.  The state
  graph is finite, so some horizon always closes the argument: with it the model's answer
  is complete, and far earlier than the bound B(n) where the state graph allows only
  short loop-free paths (staircases: at the first horizon).  Asked first briefly alone
  (:data:`PLAIN_WORK`), then with the *visit caps* of ``recurrence`` (per FTG
  component, decided by small models): implied linear constraints that let CP-SAT's LP
  count the steps a loop-free path can spend in each component, and whose recurrence
  bound K closes every horizon T >= K.

Each has a share of the budget (:data:`INVARIANT_SECONDS`, :data:`INVARIANT_SHARE`,
:data:`INDUCTION_SHARE`); one that runs out proves nothing and the deepening goes on, and
the budget ending gives ``Status.LIMIT``, never a wrong answer.
"""
from __future__ import annotations

from math import comb

from rearrange.budget import LimitReached
from rearrange.encodings.multirobot_induction import build_loop_free_model
from rearrange.encodings.multirobot_invariant import build_invariant_model
from rearrange.encodings.multirobot_walk import build_walk_model, decode_walk
from rearrange.encodings.run import solve_cp_sat
from rearrange.solver.multirobot.prepare import ncomp
from rearrange.solver.multirobot.recurrence import visit_caps


def hops(ftg):
    """(nodes, {node: row}, D): the fewest FTG edges from every node to every other, as
    an integer matrix (-1: no path), one breadth-first search per node in scipy.  P4 asks
    the walk model for hundreds of pairs on one roadmap, and two Python searches a pair
    were a tenth of its time.  Cached in the graph's attributes with a reference to the
    graph, so that a copy of the FTG (``planner.realise`` removes edges from one), which
    shares the attributes, gets its own."""
    import weakref

    got = ftg.graph.get("walk_hops")
    if got is None or got[0]() is not ftg:
        import numpy as np
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import shortest_path

        nodes = sorted(ftg.nodes)
        row = {v: i for i, v in enumerate(nodes)}
        ij = np.asarray([(row[u], row[v]) for u, v in ftg.edges], dtype=np.int64).reshape(-1, 2)
        adj = csr_matrix((np.ones(len(ij)), (ij[:, 0], ij[:, 1])), shape=(len(nodes),) * 2)
        d = shortest_path(adj, method="D", unweighted=True)
        d[np.isinf(d)] = -1
        ftg.graph["walk_hops"] = (weakref.ref(ftg), nodes, row, d.astype(np.int32))
    return ftg.graph["walk_hops"][1:]


def relevant(prep, start, goal):
    """(nodes on some start-to-goal FTG walk, distances from start, distances to goal)."""
    nodes, row, d = hops(prep.ftg)
    a, b = d[row[start]], d[:, row[goal]]
    ds = {nodes[i]: int(a[i]) for i in (a >= 0).nonzero()[0]}
    dg = {nodes[i]: int(b[i]) for i in (b >= 0).nonzero()[0]}
    return sorted(v for v in ds if v in dg), ds, dg


def state_bound(prep, nodes, n: int) -> int:
    """Number of states (node, assignment of n robots) over ``nodes``."""
    return sum(comb(n + k - 1, k - 1) if k else int(n == 0)
               for k in (ncomp(prep, v) for v in nodes))


def occupancy_bound(prep, nodes) -> int:
    return sum(max(1, 2 ** ncomp(prep, v) - 1) for v in nodes)


def _cached(ftg, key, compute):
    """A property of the FTG, computed once and kept in its graph attributes (P4 asks
    the walk model thousands of times on one roadmap of thousands of edges)."""
    if key not in ftg.graph:
        ftg.graph[key] = compute()
    return ftg.graph[key]


def _team_size(prep) -> int:
    return _cached(prep.ftg, "walk_team_size", lambda: max(
        [len(t) for _, _, d in prep.ftg.edges(data=True) for t in d["edge"].pushers] + [1]))


def monotone(prep) -> bool:
    """Do more robots never hurt?  True when every pusher may also move as a plain robot
    (each team pair is in the edge's relation): an extra robot then shadows one already
    there, pushers included, so a walk for n robots is one for n + 1."""
    return _cached(prep.ftg, "walk_monotone", lambda: all(
        p in set(d["edge"].relation) for _, _, d in prep.ftg.edges(data=True)
        for t in d["edge"].pushers for p in t))


def to_walk(prep, decoded):
    """The model's walk in the format of ``search.search`` (for ``plan_dict``)."""
    out = []
    for node, counts, move in decoded["steps"]:
        if move is None:
            out.append(((node, counts), None, None, None))
        else:
            _, (u, v), team, flow = move
            out.append(((node, counts), prep.ftg.edges[u, v]["edge"], team, flow))
    return out


def cp_walk(prep, start, goal, budget, seed=0, team=None, start_counts=None,
            minimize=False, prove=True, stats=None, at_least=0, deepen=0, give_up=None):
    """("found", walk, N, proven), ("none", None, None, True), or, when ``give_up``
    horizons found no walk for a free team, ("unknown", None, None, False) (for a caller
    with a cheaper proof that no team can).  ``team``: fixed N (else
    free); ``minimize``: fewest robots, ``proven`` says whether that minimum is exact
    (``prove=False``: the fewest over the first horizon that has a walk); ``at_least``:
    a number of robots the caller has proved necessary (a walk of that many is then
    the fewest at once); ``deepen``: with a fixed team, the horizon is doubled this many
    times before proofs are asked (for a caller that expects a walk: the proofs of a
    short horizon are wasted on a walk that is merely longer).  Raises ``LimitReached``
    when the budget ends first."""
    stats = {} if stats is None else stats
    if start == goal:
        k, n = ncomp(prep, start), team or 0
        if start_counts is not None:
            counts = tuple(start_counts)
        elif k == 0:  # no room for a robot with the object there: only an empty team
            if n:
                return "none", None, None, True
            counts = ()
        else:
            counts = tuple([n] + [0] * (k - 1))
        return "found", [((start, counts), None, None, None)], n, True
    nodes, ds, dg = relevant(prep, start, goal)
    if goal not in ds:
        return "none", None, None, True
    size = _team_size(prep)
    # the first push leaves the start along an edge towards the goal and takes a whole
    # team: no walk has fewer robots than the smallest such team (2 with tandem pushes)
    least = max(at_least, min((len(t) for v in prep.ftg.successors(start) if v in dg
                               for t in prep.ftg.edges[start, v]["edge"].pushers),
                              default=1))
    if team is not None:
        bound = state_bound(prep, nodes, team) - 1
    else:
        bound = occupancy_bound(prep, nodes) - 1
    T = max(1, ds[goal])
    best = None  # (walk, N) of the best walk found
    mono = monotone(prep)
    tried = set()  # the team sizes the invariant was asked about
    proved = set()  # the team sizes proved too small for walks of any length
    stretches: dict = {}  # team size -> (visit caps, recurrence bound K) or None

    def cannot(sizes, T):
        """Is every team size in ``sizes`` proved too small, for walks of any length, now
        that no walk of at most ``T`` steps exists for it?  By an invariant (asked once
        per size), by the recurrence bound K (``recurrence``: T >= K) or by the
        completeness threshold (``shortest_below``: no loop-free path of T + 1 steps,
        with the visit caps of ``recurrence`` as implied constraints)."""
        for k in sizes:
            if k in proved:
                continue
            if k not in tried:
                tried.add(k)
                if too_few(prep, start, goal, k, budget, seed, nodes, start_counts, stats):
                    proved.add(k)
                    continue
                # the threshold alone, briefly: short staircases close before the caps
                # would be computed
                if shortest_below(prep, start, goal, k, T + 1, budget, seed, start_counts,
                                  stats, ds, dg, work=PLAIN_WORK):
                    proved.add(k)
                    continue
                stretches[k] = visit_caps(prep.ftg, nodes, start, goal, k,
                                          lambda c, k=k: state_bound(prep, c, k), budget,
                                          seed, stats)
            caps, K = stretches[k] or ((), None)
            if K is not None and T >= K:
                proved.add(k)
                continue
            if not shortest_below(prep, start, goal, k, T + 1, budget, seed, start_counts,
                                  stats, ds, dg, visits=caps):
                return False
            proved.add(k)
        return True
    while True:
        budget.check("CP-SAT walk model")
        if best is None:  # search: a walk of at most T steps (the fewest robots if asked)
            out, dec = _solve(prep, start, goal, T, budget, seed, stats, ds, dg, team=team,
                              team_max=team if team is not None else size * T,
                              minimize=minimize, start_counts=start_counts,
                              expect=deepen > 0)
            was_min = minimize and team is None
            if dec is None:
                if T >= bound or (team is not None and deepen <= 0 and cannot([team], T)):
                    return "none", None, None, True
                if team is None and give_up is not None:
                    give_up -= 1
                    if give_up <= 0:
                        return "unknown", None, None, False
                T = min(2 * T, bound)
                deepen -= 1
                continue
        else:  # proof: no walk of at most T steps for fewer robots than the best
            n = best[1] - 1
            out, dec = _solve(prep, start, goal, T, budget, seed, stats, ds, dg,
                              team=n if mono else None, team_max=n, minimize=not mono,
                              start_counts=start_counts)
            was_min = not mono
            if dec is None:
                if T >= state_bound(prep, nodes, n) - 1 or \
                        cannot([n] if mono else range(least, n + 1), T):
                    return "found", best[0], best[1], True
                T = min(2 * T, state_bound(prep, nodes, n) - 1)
                continue
        best = (to_walk(prep, dec), dec["team"])
        if not minimize or best[1] <= least:
            return "found", best[0], best[1], True
        if not prove:
            return "found", best[0], best[1], False
        if was_min and out.status == "optimal" and \
                T >= state_bound(prep, nodes, best[1] - 1) - 1:
            return "found", best[0], best[1], True


#: The invariant's share of a query: at most this many seconds and this fraction of the
#: time left (a world without an invariant makes CP-SAT prove that none exists).
INVARIANT_SECONDS, INVARIANT_SHARE = 30.0, 0.25


def too_few(prep, start, goal, n, budget, seed=0, nodes=None, start_counts=None,
            stats=None) -> bool:
    """Does an inductive invariant (``encodings.multirobot_invariant``) prove that ``n``
    robots cannot push the object from ``start`` to ``goal``, for walks of any length?
    ``False`` proves nothing (no invariant of the template, or its share of the budget
    ran out)."""
    if nodes is None:
        nodes = relevant(prep, start, goal)[0]
    if start not in nodes or goal not in nodes:
        return True  # no FTG path at all
    model, _ = build_invariant_model(prep.ftg, start, goal, n, start_counts=start_counts,
                                     nodes=nodes)
    rem = budget.remaining()
    share = budget.sub(INVARIANT_SECONDS if rem is None else
                       min(INVARIANT_SECONDS, INVARIANT_SHARE * rem))
    try:
        out = solve_cp_sat(model, share, seed=seed)
    except LimitReached:
        if budget.expired():
            raise
        return False  # its share ran out: the deepening goes on
    if stats is not None:
        stats["cp_invariants"] = stats.get("cp_invariants", 0) + 1
        if out.feasible:
            stats["cp_invariant_proofs"] = stats.get("cp_invariant_proofs", 0) + 1
    return out.feasible


#: The completeness threshold's share of a query, per direction and horizon: at most this
#: fraction of the time left (the deepening goes on when it runs out).
INDUCTION_SHARE = 0.4


#: CP-SAT's deterministic time (about seconds, per direction) the completeness threshold
#: gets without the visit caps, the first time a team size asks it: deterministic, so that
#: whether the caps are computed does not depend on the machine's load.
PLAIN_WORK = 1.0


def shortest_below(prep, start, goal, n, k, budget, seed=0, start_counts=None, stats=None,
                   ds=None, dg=None, visits=(), work=None) -> bool:
    """Is every shortest walk for ``n`` robots shorter than ``k`` steps?  True when no
    loop-free path of ``k`` steps leaves the start states, or none enters the goal states
    (``encodings.multirobot_induction``); then a horizon of ``k - 1`` without a walk
    proves that none exists.  ``False`` proves nothing (such paths exist, or the share of
    the budget ran out, or ``work``, CP-SAT's deterministic time a direction)."""
    for backward in (True, False):
        model, _ = build_loop_free_model(prep.ftg, start, goal, n, k, backward=backward,
                                         start_counts=start_counts, dist_from=ds,
                                         dist_to=dg, visits=visits)
        rem = budget.remaining()
        share = budget if rem is None else budget.sub(INDUCTION_SHARE * rem)
        try:
            out = solve_cp_sat(model, share, seed=seed, work=work)
        except LimitReached:
            if budget.expired():
                raise
            continue
        if stats is not None:
            stats["cp_induction"] = stats.get("cp_induction", 0) + 1
            stats["cp_induction_k"] = k
        if not out.feasible:
            if stats is not None:
                stats["cp_induction_proofs"] = stats.get("cp_induction_proofs", 0) + 1
            return True
    return False


#: CP-SAT's search parameters for a walk model the caller expects to be feasible (P4's
#: walks for every pair): of a 40 ms call on a 500-variable model, 30 ms were presolve,
#: most of it probing and symmetry detection, which only pay off in proofs.  Measured on
#: 200 such models of a random disc roadmap: 1.8x faster, the same answers.
FIND_PARAMS = {"cp_model_probing_level": 0, "symmetry_level": 0}


def _solve(prep, start, goal, T, budget, seed, stats, ds, dg, *, team, team_max, minimize,
           start_counts, expect=False):
    """One walk model: (outcome, decoded walk or None when infeasible).  ``expect``: the
    caller expects a walk (search parameters for finding, :data:`FIND_PARAMS`)."""
    model, vm = build_walk_model(prep.ftg, start, goal, T, team=team, team_max=team_max,
                                 minimize_team=minimize and team is None,
                                 start_counts=start_counts, dist_from=ds, dist_to=dg)
    out = solve_cp_sat(model, budget, seed=seed, params=FIND_PARAMS if expect else None)
    stats["cp_models"] = stats.get("cp_models", 0) + 1
    stats["cp_horizon"] = T
    stats["cp_variables"] = stats.get("cp_variables", 0) + len(model.proto.variables)
    return out, (decode_walk(out.solver, vm) if out.feasible else None)
