"""Where a loop-free path of the state graph can linger, component by component of the FTG:
implied constraints for the completeness threshold of the walk model
(``encodings.multirobot_induction``) on the walks of Lindzey et al. 2014, Sec. 5-6, and a
bound on the recurrence diameter (Biere, Cimatti, Clarke & Zhu, *Symbolic Model Checking
without BDDs*, TACAS 1999, Sec. 5; split by the system's structure as Kroening &
Strichman, *Efficient Computation of Recurrence Diameters*, VMCAI 2003, do).

A loop-free path of the state graph (FTG node, robots per component) passes through the
strongly connected components of the FTG in the order of the condensation, a DAG, and
through each in *one* stretch: leaving one and coming back would put both ends on a cycle,
inside the component.  Each stretch is a loop-free path of the state graph restricted to
that component's nodes and pushes, so

* it has at most ``L_C + 1`` states, ``L_C`` the most steps of such a path (0 for a single
  node: the FTG has no self-loops): the path has at most ``L_C + 1`` steps in C;
* two visits of a node v lie in one stretch of v's component; if no loop-free path inside
  it leaves v and comes back (in 2..L_C steps, with other counts), v is visited at most
  once;
* the path has at most K = max over paths of the condensation of sum (L_C + 1) - 1 steps.

Each of these is decided by CP-SAT (``build_within_model``: the same transitions and
state distinctness), by small models where the components are small (the corridors and
rooms of a staircase).  The threshold models get the first two as linear constraints:
where state distinctness alone leaves CP-SAT a pigeonhole refutation (84 steps, 83
nodes, robots counted apart), the LP relaxation counts.  A share of the budget
(:data:`RECURRENCE_SHARE`) that runs out gives ``None``: the threshold goes on without.
"""
from __future__ import annotations

import networkx as nx

from rearrange.budget import LimitReached
from rearrange.encodings.multirobot_induction import build_within_model
from rearrange.encodings.run import solve_cp_sat

#: The share of the time left for all the components' models together.
RECURRENCE_SHARE = 0.3
#: Components of more FTG nodes get the trivial bound (their states less one) and no
#: per-node caps: their models would be the whole threshold question again (a PRM
#: roadmap is mostly one component).
RECURRENCE_NODES = 16
#: CP-SAT's deterministic time one of these models may take.  Past it the component keeps
#: the trivial bound (its states less one, or the least length shown impossible, less
#: one) and a node no cap, both sound; the other components still get theirs.  Proving
#: that no loop-free path of k steps exists is itself a pigeonhole refutation where a
#: component has many states (three robots in a 10-node corner of a 4 x 6 world took more
#: than 30 s), the very thing the caps are for.  Deterministic, so that whether a cap is
#: found does not depend on the machine's load.
RECURRENCE_MODEL_WORK = 2.0
#: A component whose loop-free paths are longer than this many steps per node gets the
#: trivial bound too (and no per-node caps): the doubling would grow its models for
#: little (what is long within a component is long overall).
RECURRENCE_STEPS_PER_NODE = 2


def longest_within(ftg, component, n: int, cap: int, budget, seed: int = 0,
                   stats=None) -> int:
    """``L_C``: the most steps of a loop-free path of the state graph for ``n`` robots
    inside ``component``, at most ``cap`` (its states less one): doubling, then
    bisection; ``cap`` itself once the paths are longer than
    :data:`RECURRENCE_STEPS_PER_NODE` steps a node.  Raises ``LimitReached`` when
    ``budget`` ends first."""
    if len(component) < 2 or cap <= 0:
        return 0
    lo, hi = 0, 1  # a path of lo steps exists; is there one of hi?
    while hi <= cap:
        found = _exists(ftg, component, n, hi, budget, seed, stats)
        if found is None:
            return cap  # undecided: the trivial bound
        if not found:
            break
        lo, hi = hi, 2 * hi
        if lo > RECURRENCE_STEPS_PER_NODE * len(component):
            return cap  # too long to be worth bisecting: the trivial bound
    hi = min(hi, cap + 1)
    while hi - lo > 1:
        mid = (lo + hi) // 2
        found = _exists(ftg, component, n, mid, budget, seed, stats)
        if found is None:
            return hi - 1  # no path of hi steps, so none longer (a prefix would be one)
        if found:
            lo = mid
        else:
            hi = mid
    return lo


def _exists(ftg, component, n, k, budget, seed, stats, returns_to=None) -> bool | None:
    """Whether a loop-free path of ``k`` steps exists (``returns_to``: one that leaves
    that node and comes back); ``None`` when its model runs out of
    :data:`RECURRENCE_MODEL_WORK` (``budget`` running out raises)."""
    model, _ = build_within_model(ftg, component, n, k, returns_to=returns_to)
    if stats is not None:
        stats["cp_recurrence_models"] = stats.get("cp_recurrence_models", 0) + 1
    try:
        return solve_cp_sat(model, budget, seed=seed, work=RECURRENCE_MODEL_WORK).feasible
    except LimitReached as exc:
        if exc.what != "work":
            raise
        if stats is not None:
            stats["cp_recurrence_undecided"] = stats.get("cp_recurrence_undecided", 0) + 1
        return None


def visit_caps(ftg, nodes, start, goal, n: int, states, budget, seed: int = 0,
               stats=None):
    """``(caps, K)``: ``caps`` a list of (set of nodes, most steps of a loop-free path
    there), one per component of the FTG over ``nodes`` and one per node visited at most
    once; K the bound on the steps of a loop-free path from ``start`` to ``goal`` (module
    docstring).  ``states(nodes)`` counts the states of a set of nodes.  ``None`` when the
    share of the budget ran out first."""
    sub = ftg.subgraph(nodes)
    dag = nx.condensation(sub)
    rem = budget.remaining()
    share = budget if rem is None else budget.sub(RECURRENCE_SHARE * rem)
    caps, weight = [], {}
    try:
        # small components first: the large ones are the likely to run out
        for c in sorted(dag.nodes, key=lambda c: (len(dag.nodes[c]["members"]), c)):
            comp = frozenset(dag.nodes[c]["members"])
            if len(comp) > RECURRENCE_NODES:
                weight[c] = states(comp)
                continue
            L = longest_within(sub, comp, n, states(comp) - 1, share, seed, stats)
            weight[c] = L + 1
            caps.append((comp, L + 1))
            if L > RECURRENCE_STEPS_PER_NODE * len(comp):
                continue  # the trivial bound: no per-node caps either
            for v in sorted(comp):
                if sub.nodes[v]["ncomp"] <= 1 or L < 2:
                    caps.append((frozenset([v]), 1))  # one state, or no room to return
                elif not any(_exists(sub, comp, n, k, share, seed, stats, returns_to=v)
                             is not False for k in range(2, L + 1)):  # undecided: no cap
                    caps.append((frozenset([v]), 1))
    except LimitReached:
        if budget.expired():
            raise
        return None
    first, last = dag.graph["mapping"][start], dag.graph["mapping"][goal]
    best = {first: weight[first]}  # most states of a condensation path from ``first``
    for c in nx.topological_sort(dag):
        if c in best:
            for d in dag.successors(c):
                best[d] = max(best.get(d, 0), best[c] + weight[d])
    K = best[last] - 1 if last in best else 0
    if stats is not None:
        stats["cp_recurrence_bound"] = K
        stats["cp_visits_once"] = sum(1 for nodes, cap in caps if cap == 1 and
                                      len(nodes) == 1)
    return caps, K
