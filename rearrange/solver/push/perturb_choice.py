"""Which bodies to perturb, as an optimization (an alternative to Sec. VII-A's rule).

Perturb-Configuration (Sec. VII-A) perturbs, greedily, the reachable body with the largest
β (out-degree in the initial precedence graph) until the union of the initial and goal
precedence graphs is acyclic.  The bodies whose perturbation can make it acyclic are
exactly the feedback vertex sets of that union: here a minimum one is computed by MaxSAT
(RC2) with implicit hitting sets: soft clauses "keep v", and for every cycle of the graph
left after removing the chosen set, a hard clause "remove one of its bodies"; repeat
until no cycle is left (the last optimum hits every cycle, so it is a minimum FVS).

Bodies the robot cannot reach now cost n + 1 times more (they can be perturbed only after
others moved); bodies already handled cannot be chosen again.  Among the minimum sets, ties
go to the bodies the greedy rule would take first.
"""
from __future__ import annotations

from rearrange.encodings.fvs import build_fvs_model, cycle_clause, decode_fvs
from rearrange.encodings.run import solve_maxsat
from rearrange.solver.push.digraph import Digraph, NoCycle, find_cycle


def min_feedback_vertex_set(graph: Digraph, weights: dict | None = None,
                            forbidden=(), budget=None) -> list | None:
    """A minimum-weight set of nodes whose removal leaves ``graph`` acyclic (sorted), or
    None when no such set avoids ``forbidden``.  Deterministic.  Implicit hitting sets:
    solve, find a cycle the optimum misses, forbid missing it, solve again."""
    wcnf, vm = build_fvs_model(graph.nodes, weights, forbidden)
    while True:
        chosen = decode_fvs(solve_maxsat(wcnf, budget), vm)
        if chosen is None:
            return None
        rest = graph.subgraph([v for v in vm["nodes"] if v not in set(chosen)])
        try:
            cycle = find_cycle(rest)
        except NoCycle:
            return chosen
        wcnf.append(cycle_clause(vm, [u for u, _ in cycle]))


def choose_fvs(pc, reach: set, handled: set):
    """The next body for :class:`~rearrange.solver.push.elplan.PerturbConfiguration` to
    perturb: a reachable member of a minimum FVS of the union graph (largest β first, then
    the paper's select()), or None when no reachable body is in one (the caller then falls
    back to the greedy rule)."""
    from rearrange.solver.push.precedence import union

    w = pc.world
    g = union(pc.gi, pc.gg)
    names = {w.bodies[i].name: i for i in range(w.n)}
    # fewest bodies first (K each); among minimum sets, the bodies the greedy rule would
    # take first (largest β, then select(): nearest the robot), by a rank below K / n
    order, left = [], sorted(reach)
    while left:
        top = max(pc.beta(i) for i in left)
        pick = pc._select([i for i in left if pc.beta(i) == top])
        order.append(pick)
        left.remove(pick)
    K = w.n * w.n + 1
    rank = {w.bodies[i].name: r for r, i in enumerate(order)}
    weights = {v: (K + rank[v] if v in rank else (w.n + 1) * K) for v in g.nodes}
    fvs = min_feedback_vertex_set(g, weights, {w.bodies[i].name for i in handled},
                                  budget=pc.budget)
    pc.stats["fvs_calls"] = pc.stats.get("fvs_calls", 0) + 1
    if not fvs:
        return None
    pc.stats.setdefault("fvs_size", len(fvs))
    cands = [names[v] for v in fvs if names[v] in reach]
    if not cands:
        return None
    top = max(pc.beta(i) for i in cands)
    return pc._select([i for i in cands if pc.beta(i) == top])
