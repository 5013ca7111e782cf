"""The completeness threshold of the walk model, by loop-free paths of the state graph
(bounded model checking with k-induction: Sheeran, Singh & Stalmarck, *Checking Safety
Properties Using Induction and a SAT-Solver*, FMCAD 2000, Sec. 3-4), for the FTG walks of
Lindzey et al. 2014, Sec. 5-6.

The state graph: a state is (FTG node, robots per component of Q_R^free there) for a team
of ``n``; its transitions are the walk model's steps (``encodings.multirobot_walk``:
conservation of robots, manipulation constraints).  ``I`` are the start states (every
assignment of n robots at the start node for P1, the given counts for P2), ``G`` the
states at the goal node.  Take a *shortest* walk s_0 .. s_l from I to G.  It visits no
state twice; no state after s_0 is in I and none before s_l is in G (else a shorter walk
exists).  Hence, for any k <= l,

* (forward) its prefix s_0 .. s_k is a *loop-free* path of k steps from I that stays out
  of I after s_0 and out of G before s_k;
* (backward) its suffix s_{l-k} .. s_l is a loop-free path of k steps into G that stays
  out of G before its end and out of I after its start.

So if either kind of path of k steps does not exist, every shortest walk has fewer than k
steps: a walk model of horizon k - 1 without a walk then *proves* that no walk of any
length exists.  This is complete: the state graph is finite, so loop-free paths of more
steps than it has states do not exist, and some k always closes the argument (the least
such k is the recurrence diameter; usually far smaller than the number of states).  Both
conditions only shrink as k grows, so k can be doubled with the horizon.

Both models are the walk model's layers (a node at step t only when the FTG distance
allows it: dist(start, v) <= t forward, dist(v, goal) <= k - t backward; only nodes on
some start-to-goal FTG walk, where shortest walks run) with *state distinctness*:
for steps t < t' at one node, some component's count differs (a node of at most one
component is visited at most once, its state being unique).

>>> import networkx as nx
>>> from rearrange.encodings.run import solve_cp_sat
>>> from rearrange.solver.multirobot.ftg import FTGEdge
>>> g = nx.DiGraph(); g.add_node(0, ncomp=1); g.add_node(1, ncomp=1)
>>> g.add_edge(0, 1, edge=FTGEdge(0, 1, (1, 0), (((0, 0), (0, 0)),), ((0, 0),), 1))
>>> m, _ = build_loop_free_model(g, 0, 1, 2, 1, backward=False)
>>> solve_cp_sat(m, seed=0).feasible   # the push itself
True
>>> m, _ = build_loop_free_model(g, 0, 1, 2, 2, backward=False)
>>> solve_cp_sat(m, seed=0).feasible   # nothing longer: shortest walks have < 2 steps
False
"""
from __future__ import annotations

from ortools.sat.python import cp_model

from rearrange.encodings.multirobot_walk import WalkVars, add_path, distances, fix_counts


def build_loop_free_model(ftg, start: int, goal: int, n: int, k: int, *, backward: bool,
                          start_counts=None, dist_from=None, dist_to=None, visits=()):
    """(model, WalkVars): a loop-free path of ``k`` steps of the state graph for ``n``
    robots, from the start states (``backward=False``) or into the goal states
    (``backward=True``), as the module docstring says.  Infeasible: every shortest walk
    from start to goal has fewer than ``k`` steps.

    ``visits``: (set of FTG nodes, most steps) pairs that every loop-free path of the
    state graph satisfies (``solver.multirobot.recurrence.visit_caps``): implied
    constraints, linear, that let the LP relaxation count where state distinctness alone
    leaves CP-SAT a pigeonhole refutation."""
    ds = dist_from if dist_from is not None else distances(ftg, start)
    dg = dist_to if dist_to is not None else distances(ftg, goal, reverse=True)
    nodes = [v for v in sorted(ds) if v in dg]
    init = {start} if start_counts is None else set()  # nodes all of whose states are in I
    layers = []
    for t in range(k + 1):
        if backward:
            layer = [v for v in nodes if dg[v] <= k - t]
        else:
            layer = [v for v in nodes if ds[v] <= t]
        if t < k:
            layer = [v for v in layer if v != goal]  # out of G before the end
        if t > 0:
            layer = [v for v in layer if v not in init]  # out of I after the start
        layers.append(layer)
    if not backward:
        layers[0] = [start] if start in layers[0] else []
    else:
        layers[k] = [goal] if goal in layers[k] else []
    model = cp_model.CpModel()
    if any(not layer for layer in layers):
        model.add_bool_or([])  # no such path at all
        vm = WalkVars(k, layers, goal=goal)
        vm.team = model.new_constant(n)
        return model, vm
    vm = add_path(model, ftg, layers, n, team=n)
    if start_counts is not None:
        ones = {(t, v): x for (t, v), x in vm.at.items() if v == start}
        if not backward:
            fix_counts(model, vm, 0, start_counts)
        else:  # the given start state is in I: not after the first step
            for t in range(1, k + 1):
                if (t, start) in ones:
                    _differs(model, vm, t, start, start_counts)
    _distinct(model, vm)
    _cap_visits(model, vm, visits)
    return model, vm


def build_within_model(ftg, component, n: int, k: int, returns_to=None):
    """(model, WalkVars): a loop-free path of ``k`` steps of the state graph for ``n``
    robots that stays inside ``component`` (a set of FTG nodes, only the pushes among
    them), from any state; with ``returns_to`` a node v, one that starts and ends at v
    (with other counts, by distinctness).  A loop-free path of the whole state graph
    visits each strongly connected component of the FTG in one stretch (a walk that left
    one could not come back), and two visits of v lie in one stretch of v's component;
    so these models bound its visits (``solver.multirobot.recurrence``).

    >>> import networkx as nx
    >>> from rearrange.encodings.run import solve_cp_sat
    >>> from rearrange.solver.multirobot.ftg import FTGEdge
    >>> g = nx.DiGraph(); g.add_node(0, ncomp=1); g.add_node(1, ncomp=1)
    >>> g.add_edge(0, 1, edge=FTGEdge(0, 1, (1, 0), (((0, 0), (0, 0)),), ((0, 0),), 1))
    >>> g.add_edge(1, 0, edge=FTGEdge(1, 0, (-1, 0), (((0, 0), (0, 0)),), ((0, 0),), 1))
    >>> [solve_cp_sat(build_within_model(g, {0, 1}, 2, k)[0]).feasible for k in (1, 2)]
    [True, False]
    """
    model = cp_model.CpModel()
    vm = add_path(model, ftg, [sorted(component)] * (k + 1), n, team=n)
    _distinct(model, vm)
    if returns_to is not None:
        model.add(vm.at[0, returns_to] == 1)
        model.add(vm.at[k, returns_to] == 1)
    return model, vm


def _cap_visits(model, vm: WalkVars, visits):
    """At most ``cap`` steps of the path at the nodes of each (nodes, cap) pair."""
    for nodes, cap in visits:
        xs = [x for (t, v), x in sorted(vm.at.items()) if v in nodes]
        if len(xs) <= cap:
            continue
        if cap == 1:
            model.add_at_most_one(xs)
        else:
            model.add(sum(xs) <= cap)


def _differs(model, vm, t, v, counts):
    """At step t, node v's counts are not ``counts`` (or the object is elsewhere)."""
    lits = [vm.at[t, v].Not()]
    for c, m in enumerate(counts):
        d = model.new_bool_var(f"ne[{t},{v},{c}]")
        model.add(vm.m[t, c] != m).only_enforce_if(d)
        lits.append(d)
    model.add_bool_or(lits)


def _distinct(model, vm: WalkVars):
    """No state twice: for t < t' both at node v, some component's count differs."""
    T = vm.horizon
    at = vm.at
    for v in sorted(vm.ncomp):
        steps = [t for t in range(T + 1) if (t, v) in at]
        if len(steps) > 1 and vm.ncomp[v] <= 1:  # one state only: one visit
            model.add_at_most_one(at[t, v] for t in steps)
    diff: dict = {}
    for v in sorted(vm.ncomp):
        kv = vm.ncomp[v]
        if kv <= 1:
            continue
        steps = [t for t in range(T + 1) if (t, v) in at]
        for i, t in enumerate(steps):
            for t2 in steps[i + 1:]:
                lits = [at[t, v].Not(), at[t2, v].Not()]
                for c in range(kv):
                    if (t, t2, c) not in diff:
                        d = model.new_bool_var(f"d[{t},{t2},{c}]")
                        model.add(vm.m[t, c] != vm.m[t2, c]).only_enforce_if(d)
                        diff[t, t2, c] = d
                    lits.append(diff[t, t2, c])
                model.add_bool_or(lits)
