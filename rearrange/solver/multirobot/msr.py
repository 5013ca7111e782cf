"""P4, the minimum sufficient robots (Lindzey et al. 2014, Sec. 6).

MSR = the least number of robots that suffices for every feasible point-to-point object
motion: the maximum over (start, goal) pairs joined by some feasible path of the fewest
robots any path between them needs.  Constraints are propagated from every node, not just
from a goal, and joined over all outgoing edges, over the FTG condensed into its strongly
connected components so that one pass over the acyclic condensation makes it consistent:

* for a team size n, the state graph (node, assignment) is condensed into its strong
  components (scipy); in reverse topological order (networkx) of the condensation each condensed node gets the set of FTG nodes
  reachable from it, the union of its own and of all its successors' (the conjunction of
  what every outgoing edge allows, kept as a bitset);
* R_n(s), the goals reachable from s with n robots, is the union over assignments at s;
  the same pass on the occupancy abstraction gives R(s) for "some number of robots";
* more robots never hurt, so R_n grows with n; the MSR is the first n with R_n(s) = R(s)
  for every s, and the pair that needs it is one that first appears at that n.

The bound is finally obtained as a CP-SAT integer minimisation of sum_k m_k over the
start node's assignments that reach the goal (``encodings.multirobot``), which must and
does agree with the propagation.  ``engine="cpsat"`` decides P4 by CP-SAT models over
symbolic robot counts instead (``msr_model``), the cross-check of this propagation.
"""
from __future__ import annotations

import networkx as nx
import numpy as np
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import connected_components

from rearrange.budget import Budget
from rearrange.encodings.multirobot import build_assignment_model, decode_assignment
from rearrange.encodings.run import solve_cp_sat
from rearrange.result import Result, Status
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.prepare import ncomp, prepared


def reach_sets(prep, n, budget, quiet=True):
    """{state: bitset of FTG nodes reachable from it} for team size ``n`` (``None``: the
    occupancy abstraction), or ``None`` when the budget runs out."""
    from rearrange.progress import Progress

    ftg = prep.ftg
    states, index, rows, cols = [], {}, [], []
    for sid in sorted(ftg.nodes):
        for c in S.initial_assignments(ncomp(prep, sid), n):
            index[(sid, c)] = len(states)
            states.append((sid, c))
    label = "P4 any team" if n is None else f"P4 team of {n}"
    with Progress(len(states), label, quiet=quiet) as bar:
        for k, st in enumerate(states):
            for _, new, _, _ in S.step(ftg, st, n):
                rows.append(k)
                cols.append(index[new])
            if k % 512 == 0:
                bar.update(min(512, len(states) - k))
                if budget.expired():
                    return None
    m = len(states)
    # strong components of the state graph (scipy: the graph has 10^5-10^6 edges), then
    # the condensation, a DAG far smaller, ordered topologically by networkx
    graph = csr_matrix((np.ones(len(rows), dtype=np.int8), (rows, cols)), shape=(m, m))
    _, member = connected_components(graph, directed=True, connection="strong")
    la, lb = member[np.asarray(rows, dtype=np.int64)], member[np.asarray(cols, dtype=np.int64)]
    keep = la != lb
    cond = nx.DiGraph()
    cond.add_nodes_from(range(int(member.max()) + 1 if m else 0))
    cond.add_edges_from(set(zip(la[keep].tolist(), lb[keep].tolist())))
    bits = [0] * cond.number_of_nodes()
    for k, (sid, _) in enumerate(states):
        bits[member[k]] |= 1 << sid
    for c in reversed(list(nx.topological_sort(cond))):
        for d in cond.successors(c):
            bits[c] |= bits[d]
    return {st: bits[member[k]] for k, st in enumerate(states)}


def _per_node(prep, reach, n):
    out = {}
    for (sid, c), b in reach.items():
        if n is None and not any(c):
            continue  # the abstraction's placements are non-empty
        out[sid] = out.get(sid, 0) | b
    return out


def minimum_sufficient_robots(world, *, budget: Budget | None = None, seed: int = 0,
                              progress: bool = False, points=None,
                              engine: str = "auto") -> Result:
    """P4: the MSR bound of the world and a (start, goal) pair that needs it.

    ``points``: optionally, object positions to restrict starts and goals to (the strata
    containing them); by default every position of Q_M^free counts.  ``engine``:
    propagation (default) or the CP-SAT models (``msr_model``: an invariant choosing a
    pair that needs more robots, walks of the walk model for every pair)."""
    from rearrange.solver.multirobot.planner import pick_engine

    budget = Budget.of(budget)
    quiet = not progress
    prep = prepared(world, (), budget)
    stats = prep.stats()
    if pick_engine(engine, "p4", kind=getattr(world, "kind", None)) == "cpsat":
        return _msr_cp(prep, points, budget, seed, stats)
    full = reach_sets(prep, None, budget, quiet)
    if full is None:
        return Result(Status.LIMIT, None, stats)
    if points is None:
        sids = sorted(prep.ftg.nodes)
    else:
        sids = sorted({prep.locate(p) for p in points} - {None})
    mask = sum(1 << sid for sid in sids)
    target = {sid: b & mask for sid, b in _per_node(prep, full, None).items()}
    layers, prev, n = [], {sid: 1 << sid for sid in sids}, 0
    if all(target.get(sid, 1 << sid) | (1 << sid) == 1 << sid for sid in sids):
        return Result(Status.OPTIMAL, {"msr": 0, "pair": None, "stats": stats}, stats)
    while True:
        n += 1
        reach = reach_sets(prep, n, budget, quiet)
        if reach is None:
            return Result(Status.LIMIT, None, stats)
        now = {sid: b & mask for sid, b in _per_node(prep, reach, n).items()}
        layers.append(reach)
        if all(now.get(sid, 0) | (1 << sid) == target.get(sid, 0) | (1 << sid)
               for sid in sids):
            break
        prev = now
    start = next(sid for sid in sids if now.get(sid, 0) & ~prev.get(sid, 0) & ~(1 << sid))
    new = now[start] & ~prev.get(start, 0) & ~(1 << start)
    goal = (new & -new).bit_length() - 1
    bound = _cp_sat_bound(prep, layers, start, goal, seed, budget)
    stats.update(msr_team_sizes_tried=n)
    pair = [prep.node_point(start), prep.node_point(goal)]
    return Result(Status.OPTIMAL, {"msr": bound, "pair": pair, "stats": stats}, stats)


def _cp_sat_bound(prep, layers, start, goal, seed, budget) -> int:
    """min sum_k m_k over assignments at ``start`` that reach ``goal`` (CP-SAT)."""
    allowed = sorted({c for reach in layers for (sid, c), b in reach.items()
                      if sid == start and b >> goal & 1})
    model, vm = build_assignment_model(ncomp(prep, start), allowed, minimize=True)
    out = solve_cp_sat(model, budget, seed=seed)
    if not out.feasible:  # the layers hold an assignment at start that reaches goal
        raise ValueError("CP-SAT found no assignment the propagation holds")
    return int(sum(decode_assignment(out.solver, vm)))


def _msr_cp(prep, points, budget, seed, stats) -> Result:
    """P4 by the CP-SAT models (``msr_model``: the invariant choosing a pair that needs
    more robots, the walk model joining every pair)."""
    from rearrange.solver.multirobot.msr_model import msr_by_model

    if points is None:
        sids = sorted(prep.ftg.nodes)
    else:
        sids = sorted({prep.locate(p) for p in points} - {None})
    best, pair = msr_by_model(prep, sids, budget, seed, stats)
    where = None if pair is None else [prep.node_point(pair[0]), prep.node_point(pair[1])]
    return Result(Status.OPTIMAL, {"msr": best, "pair": where, "stats": stats}, stats)
