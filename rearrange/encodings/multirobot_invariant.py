"""A proof that a team of ``n`` robots cannot push the object to the goal, independent of
any walk horizon: an *inductive invariant* of the FTG's state graph, found by CP-SAT
(Lindzey et al. 2014, Sec. 5: conservation and manipulation constraints, read as the
transition relation of states (node, robot counts)).

The certificate is a set S of FTG nodes and, per node v and set of its components C (the
*template*: every non-empty set up to :data:`FULL_TEMPLATE` components, else the single
ones and all), integer bounds ``L[v,C] <= sum_{k in C} m_k <= U[v,C]`` such that

* the start node is in S and its bounds hold every start state (all assignments of ``n``
  robots for P1, the given counts for P2); all components together hold exactly n;
* the goal is not in S;
* *closure*: for every edge u -> v with u in S and every pusher team that may be usable
  from a state within u's bounds (the sets holding the team's sources can supply it, the
  sets of components with no counterpart may hold only pushers, no two complementary
  bounds contradict n), v is in S and v's bounds hold every successor.  With ``P`` the
  team's pushers leaving and ``P'`` those ending in a set, the robots of a set B of v are
  at most ``P'(B)`` plus the others in the components of u related to B, and at least
  ``P'(B)`` plus the others in the components of u related only into B, where "the
  others in X" is bounded from X's own bounds and from n minus the bounds of the rest
  (a component with no counterpart holds exactly its pushers in any state the push
  leaves from); B's complement at v bounds it from the other side.

By induction on a walk, every reachable state (v, m) has v in S and m within v's bounds
(every bound over-approximates the successors, usability is over-approximated too), so
the goal is never reached: the model being *feasible* proves the team too small, for
walks of any length, revisits with the robots redistributed included.  It is not
complete: a reachable set that the template's bounds cannot separate from the goal (a
staircase of several turns, whose robots are correlated across components) has no such
invariant, and the model, infeasible then, proves nothing.  Variables: ``s[v]`` (bool),
``L[v,C]``, ``U[v,C]`` (int in [0, n]), ``g[j,i]`` (bool: team i of edge j deemed
usable) and the derived bounds of each team, all named.

>>> import networkx as nx
>>> from rearrange.encodings.run import solve_cp_sat
>>> from rearrange.solver.multirobot.ftg import FTGEdge
>>> g = nx.DiGraph(); g.add_node(0, ncomp=1); g.add_node(1, ncomp=1)
>>> g.add_edge(0, 1, edge=FTGEdge(0, 1, (1, 0), (((0, 0), (0, 0)),), ((0, 0),), 1))
>>> solve_cp_sat(build_invariant_model(g, 0, 1, 1)[0], seed=0).feasible  # a tandem: 1 < 2
True
>>> solve_cp_sat(build_invariant_model(g, 0, 1, 2)[0], seed=0).feasible
False
"""
from __future__ import annotations

from dataclasses import dataclass, field
from typing import Any

from ortools.sat.python import cp_model


@dataclass
class InvariantVars:
    """The certificate's variables (see the module docstring)."""

    inside: dict = field(default_factory=dict)  # v -> s[v]
    low: dict = field(default_factory=dict)     # (v, k) -> L[v,k]
    high: dict = field(default_factory=dict)    # (v, k) -> U[v,k]
    nodes: list = field(default_factory=list)
    ncomp: dict = field(default_factory=dict)
    pair: dict = field(default_factory=dict)    # start -> (start[s], its goals), when chosen


def _need(team) -> tuple[dict, dict]:
    """({component: pushers leaving it}, {component: pushers ending in it})."""
    out: dict = {}
    end: dict = {}
    for b, c in team:
        out[b] = out.get(b, 0) + 1
        end[c] = end.get(c, 0) + 1
    return out, end


def subsets(k: int) -> list:
    """The component sets the invariant bounds at a node of ``k`` components, as sorted
    tuples: every non-empty subset up to :data:`FULL_TEMPLATE` components (robots are
    conserved jointly: a split bounds a sum, not each part), else the single components
    and all of them."""
    if k <= FULL_TEMPLATE:
        return [tuple(c for c in range(k) if mask >> c & 1) for mask in range(1, 1 << k)]
    return [(c,) for c in range(k)] + [tuple(range(k))]


#: Nodes with at most this many components get a bound for every set of components.
FULL_TEMPLATE = 4


def build_invariant_model(ftg, start: int | None, goal: int | None, n: int, *,
                          start_counts=None, nodes=None,
                          pairs=None) -> tuple[Any, InvariantVars]:
    """The CP-SAT model of an invariant for ``n`` robots over ``nodes`` (default: the
    whole FTG).  ``nodes`` must hold every node that lies on a start-to-goal walk; an
    edge into a node left out imposes nothing, as no walk reaches the goal from there.

    ``pairs`` (a list of (start, goal), with ``start`` and ``goal`` ``None``): the model
    chooses the pair too, ``start[s]`` (bool, exactly one): a feasible model is a pair of
    the list that ``n`` robots cannot join, from any placement (P4's question "does some
    pair need more than n robots?", one model for all pairs; ``vm.pair`` maps each start
    to its variable and goals, :func:`decode_pair` reads the pair)."""
    model = cp_model.CpModel()
    vm = InvariantVars()
    vm.nodes = sorted(ftg.nodes if nodes is None else nodes)
    keep = set(vm.nodes)
    sets = {}
    for v in vm.nodes:
        k = ftg.nodes[v]["ncomp"]
        vm.ncomp[v] = k
        sets[v] = subsets(k)
        vm.inside[v] = model.new_bool_var(f"s[{v}]")
        for S in sets[v]:
            vm.low[v, S] = model.new_int_var(0, n, f"L[{v},{S}]")
            vm.high[v, S] = model.new_int_var(0, n, f"U[{v},{S}]")
        if k:  # all components together always hold the n robots
            model.add(vm.low[v, sets[v][-1]] == n)
            model.add(vm.high[v, sets[v][-1]] == n)
    if pairs is not None:
        _choose_pair(model, vm, sets, keep, n, pairs)
    else:
        model.add(vm.inside[start] == 1)
        if goal in keep:
            model.add(vm.inside[goal] == 0)
    for S in sets[start][:-1] if pairs is None else ():  # (all components hold n already)
        if start_counts is None:  # every placement of the n robots
            model.add(vm.low[start, S] == 0)
            model.add(vm.high[start, S] == n)
        else:
            m = sum(start_counts[c] for c in S)
            model.add(vm.low[start, S] <= m)
            model.add(vm.high[start, S] >= m)
    for j, (u, v, data) in enumerate(sorted(ftg.edges(data=True), key=lambda e: e[:2])):
        if u not in keep:
            continue
        edge = data["edge"]
        for i, team in enumerate(edge.pushers):
            _team(model, vm, sets, keep, n, j, i, u, v, edge, team)
    return model, vm


def _choose_pair(model, vm, sets, keep, n, pairs):
    """Exactly one start of ``pairs`` (``start[s]``): in S with every placement of the
    ``n`` robots within its bounds, and some goal it is paired with out of S.  The goal
    is not a variable: any of the start's goals outside S is proved unreachable, and
    ``vm.pair`` maps each start to ``(start[s], its sorted goals)``.  (A boolean per
    pair, exactly one of them, was 58,000 literals on a 266-node roadmap, and CP-SAT's
    presolve spent most of a minute on them.)"""
    goals: dict = {}
    for s, g in pairs:  # (a set per start: sorting 600,000 tuples took a second)
        if s in keep:
            goals.setdefault(s, set()).add(g)
    goals = {s: sorted(gs) for s, gs in goals.items()}
    chosen = {s: model.new_bool_var(f"start[{s}]") for s in sorted(goals)}
    model.add_exactly_one(chosen.values())
    outside = {v: vm.inside[v].Not() for v in keep}  # one negation a node, not a pair
    for s, x in chosen.items():
        model.add_implication(x, vm.inside[s])
        for S in sets[s][:-1]:
            model.add(vm.low[s, S] == 0).only_enforce_if(x)
            model.add(vm.high[s, S] == n).only_enforce_if(x)
        outs = [g for g in goals[s] if g in keep]
        if len(outs) < len(goals[s]):  # a goal off the given nodes is never reached
            continue
        model.add_bool_or([outside[g] for g in outs]).only_enforce_if(x)
    vm.pair = {s: (chosen[s], gs) for s, gs in goals.items()}


def _team(model, vm, sets, keep, n, j, i, u, v, edge, team):
    """The closure constraints of pusher team ``i`` of edge ``j`` = (u, v)."""
    ku = vm.ncomp[u]
    rights = {a: set(bs) for a, bs in edge.rights.items() if a < ku}
    leave, end = _need(team)
    live = tuple(sorted(rights))  # components with a counterpart
    # in a state the push leaves from, a component with no counterpart holds exactly
    # its pushers (the paper's m = 0 for the others)
    fixed = sum(p for a, p in leave.items() if a not in rights)
    usable = model.new_bool_var(f"g[{j},{i}]")
    conds = [vm.inside[u]]
    for S in sets[u]:
        need = sum(leave.get(a, 0) for a in S)
        if need:  # the team's sources are covered
            conds.append(_ge(model, vm.high[u, S], need, f"cov[{j},{i},{S}]"))
        if all(a not in rights for a in S):
            conds.append(_le(model, vm.low[u, S], need, f"void[{j},{i},{S}]"))
        rest = tuple(c for c in range(ku) if c not in S)
        if not rest or (u, rest) in vm.low:  # the bounds admit a state of n robots
            lo_r = vm.low[u, rest] if rest else 0
            hi_r = vm.high[u, rest] if rest else 0
            conds.append(_le(model, vm.low[u, S] + lo_r, n, f"lo[{j},{i},{S}]"))
            conds.append(_ge(model, vm.high[u, S] + hi_r, n, f"hi[{j},{i},{S}]"))
    model.add_bool_or([c.Not() for c in conds] + [usable])
    if v not in keep:  # v cannot reach the goal: nothing to hold there
        return
    model.add_implication(usable, vm.inside[v])
    kv = vm.ncomp[v]
    cache: dict = {}

    def rest_bounds(X):
        """(lower, upper) bound on the robots other than pushers in components X of u,
        over the states the push leaves from."""
        if X not in cache:
            others = tuple(a for a in live if a not in X)
            need = sum(leave.get(a, 0) for a in X)
            lo = model.new_int_var(0, n, f"rl[{j},{i},{X}]")
            model.add_max_equality(lo, [_sum(vm.low, u, X) - need,
                                        n - fixed - _sum(vm.high, u, others) - need, 0])
            hi = model.new_int_var(-n, n, f"rh[{j},{i},{X}]")
            model.add_min_equality(hi, [_sum(vm.high, u, X) - need,
                                        n - fixed - _sum(vm.low, u, others) - need])
            cache[X] = (lo, hi)
        return cache[X]

    pushed = sum(end.values())
    rule: dict = {}
    for B in sets[v]:
        to = sum(end.get(b, 0) for b in B)
        src = tuple(a for a in live if rights[a] & set(B))
        only = tuple(a for a in live if rights[a] <= set(B))
        most = to + rest_bounds(src)[1] if src else to
        least = to + rest_bounds(only)[0] if only else to
        rule[B] = (least, most)
    for B in sets[v]:
        least, most = rule[B]
        rest = tuple(c for c in range(kv) if c not in B)
        if not rest:  # all of v's components hold all n robots
            continue
        cap = model.new_int_var(-2 * n, 2 * n, f"cap[{j},{i},{B}]")
        low = model.new_int_var(-2 * n, 2 * n, f"low[{j},{i},{B}]")
        if rest in rule:  # the other components' bounds bound B from the other side
            model.add_min_equality(cap, [most, n - rule[rest][0], n - pushed + to])
            model.add_max_equality(low, [least, n - rule[rest][1]])
        else:
            model.add_min_equality(cap, [most, n - pushed + to])
            model.add(low == least)
        model.add(vm.high[v, B] >= cap).only_enforce_if(usable)
        model.add(vm.low[v, B] <= low).only_enforce_if(usable)


def _sum(bounds, u, X):
    """The template's bound for components X of u (0 for none; a sum of single
    components when X is not in the template)."""
    if not X:
        return 0
    if (u, X) in bounds:
        return bounds[u, X]
    return sum(bounds[u, (a,)] for a in X)


def _ge(model, expr, value, name):
    """A bool that is true iff ``expr >= value``."""
    b = model.new_bool_var(name)
    model.add(expr >= value).only_enforce_if(b)
    model.add(expr <= value - 1).only_enforce_if(b.Not())
    return b


def _le(model, expr, value, name):
    """A bool that is true iff ``expr <= value``."""
    b = model.new_bool_var(name)
    model.add(expr <= value).only_enforce_if(b)
    model.add(expr >= value + 1).only_enforce_if(b.Not())
    return b


def decode_invariant(solver, vm: InvariantVars) -> dict:
    """{node: {component set: (L, U)}} for the nodes in S."""
    return {v: {S: (solver.value(vm.low[v, S]), solver.value(vm.high[v, S]))
                for S in subsets(vm.ncomp[v])}
            for v in vm.nodes if solver.value(vm.inside[v])}


def decode_pair(solver, vm: InvariantVars):
    """The first pair (start, goal) of a pair-choosing model's solution: its start
    chosen, its goal outside S (every such pair is proved out of reach)."""
    s = next(s for s, (x, _) in sorted(vm.pair.items()) if solver.value(x))
    return s, next(g for g in vm.pair[s][1]
                   if g not in vm.inside or not solver.value(vm.inside[g]))
