"""A walk of the Feasible Transition Graph with symbolic robot counts, as a CP-SAT model
(Lindzey et al. 2014, Sec. 5-6: conservation of robots, manipulation constraints, the
team size as "a constrained integer minimization problem with bounded variables").

The object's walk has ``T`` steps; step ``t`` either pushes along one FTG edge or, once the
goal is reached, waits there.  Variables, all named:

* ``at[t,v]`` (bool): the object is at FTG node v after t steps;
* ``e[t,j]`` (bool): step t pushes along edge j; ``w[t,goal]`` (bool): step t waits at
  the goal (a walk that has arrived stays: shorter walks are padded at the end only);
* ``y[t,j,i]`` (bool): step t uses pusher team i of edge j (exactly one when ``e[t,j]``);
* ``m[t,k]`` (int): robots in component k of the node at step t (0 beyond its ncomp);
* ``f[t,a,b]`` (int >= 0): robots other than the pushers moving from component a at step t
  to component b at step t+1, allowed only when the chosen edge relates a and b (a wait
  relates every component to itself);
* ``N`` (int): the team size, ``sum_k m[0,k]``.

Constraints, linear over these: one position and one move per step, the move joins the
positions; *conservation* ``m[t,a] = sum_b f[t,a,b] + P[t,a]`` and ``m[t+1,b] = sum_a
f[t,a,b] + P'[t,b]``, where ``P``/``P'`` count the chosen team's pushers leaving a / ending
in b (so a component with no counterpart must hold only pushers, the paper's ``m = 0``);
the *manipulation constraint* is the lower bound ``m[t,a] >= P[t,a]`` these imply (f >= 0):
a team of two from one component needs two robots there.  ``N`` is fixed (P1/P2 with a
given team), free, or minimised (P3).  The same transition is enumerated explicitly by
``solver.multirobot.search.successors``; the two must agree.

Positions are restricted to the nodes that can lie on a start-to-goal walk of at most
``T`` steps at that step (``dist(start, v) <= t`` and ``dist(v, goal) <= T - t``), which
keeps short horizons small without losing any walk of length <= T.

>>> import networkx as nx
>>> from rearrange.encodings.run import solve_cp_sat
>>> from rearrange.solver.multirobot.ftg import FTGEdge
>>> g = nx.DiGraph(); g.add_node(0, ncomp=1); g.add_node(1, ncomp=1)
>>> g.add_edge(0, 1, edge=FTGEdge(0, 1, (1, 0), (((0, 0), (0, 0)),), ((0, 0),), 1))
>>> model, vm = build_walk_model(g, 0, 1, 1, team_max=4, minimize_team=True)
>>> out = solve_cp_sat(model, seed=0); decode_walk(out.solver, vm)["team"]
2
"""
from __future__ import annotations

from collections import deque
from dataclasses import dataclass, field
from typing import Any

from ortools.sat.python import cp_model


def distances(ftg, source, reverse: bool = False) -> dict:
    """Fewest FTG edges from ``source`` (to it, when ``reverse``)."""
    nbrs = ftg.predecessors if reverse else ftg.successors
    dist = {source: 0}
    queue = deque([source])
    while queue:
        u = queue.popleft()
        for v in nbrs(u):
            if v not in dist:
                dist[v] = dist[u] + 1
                queue.append(v)
    return dist


@dataclass
class WalkVars:
    """The varmap of a walk model."""

    horizon: int
    nodes: list                       # nodes[t]: the nodes allowed after t steps
    goal: int = -1
    at: dict = field(default_factory=dict)      # (t, v) -> bool var
    moves: dict = field(default_factory=dict)   # t -> [(var, kind, payload)]
    teams: dict = field(default_factory=dict)   # (t, u, v) -> [(var, team)]
    m: dict = field(default_factory=dict)       # (t, k) -> int var
    f: dict = field(default_factory=dict)       # (t, a, b) -> int var
    team: Any = None  # the CP-SAT variable N (or a constant)
    ncomp: dict = field(default_factory=dict)   # node -> number of components
    edges: dict = field(default_factory=dict)   # (u, v) -> FTGEdge
    waits: frozenset = frozenset()              # nodes with optional waits


def build_walk_model(ftg, start: int, goal: int, horizon: int, *, team: int | None = None,
                     team_max: int | None = None, minimize_team: bool = False,
                     start_counts=None, dist_from=None, dist_to=None):
    """The walk model of ``horizon`` steps from ``start`` to ``goal``: (model, WalkVars).

    ``team`` fixes N; otherwise N ranges over 1..``team_max`` (0 when start == goal),
    minimised when ``minimize_team``.  ``start_counts`` fixes the assignment at the start
    node (P2).  ``dist_from``/``dist_to`` may pass precomputed :func:`distances`."""
    T = int(horizon)
    ds = dist_from if dist_from is not None else distances(ftg, start)
    dg = dist_to if dist_to is not None else distances(ftg, goal, reverse=True)
    nmax = int(team if team is not None else (team_max if team_max is not None else 1))
    model = cp_model.CpModel()
    # only nodes on some walk of at most T steps (the others would be tested per layer)
    near = sorted(v for v, d in ds.items() if d + dg.get(v, T + 1) <= T)
    layers = [[v for v in near if ds[v] <= t and dg[v] <= T - t] for t in range(T + 1)]
    if not layers[0] or not layers[T]:
        vm = WalkVars(T, layers, goal=goal)
        model.add_bool_or([])  # no walk of at most T steps: infeasible
        vm.team = model.new_constant(0)
        return model, vm
    lo = 0 if start == goal else 1
    vm = add_path(model, ftg, layers, nmax, team=team, least=lo, goal=goal)
    model.add(vm.at[0, start] == 1)
    model.add(vm.at[T, goal] == 1)
    if start_counts is not None:
        fix_counts(model, vm, 0, start_counts)
    if minimize_team:
        model.minimize(vm.team)
    return model, vm


def build_bridge_model(ftg, sources: dict, targets: dict, horizon: int, team: int,
                       dist_from: dict, dist_to: dict):
    """A walk of ``team`` robots and at most ``horizon`` steps from a state of
    ``sources`` to a state of ``targets``: (model, WalkVars).  Each maps a node to the
    robot counts allowed there (a list of tuples), or to ``None`` for every assignment;
    ``dist_from``/``dist_to`` are the FTG distances from the nearest source node and to
    the nearest target node.  The walk model's variables and constraints, with the first
    and last layers restricted to those nodes and states; the walk may wait at a target
    node (waits change nothing, and shorter walks end early).  Used by P4 to join a start
    to walks already found, instead of a walk of its own to every goal."""
    T = int(horizon)
    model = cp_model.CpModel()
    near = sorted(v for v, d in dist_from.items() if d + dist_to.get(v, T + 1) <= T)
    layers = [[v for v in near if dist_from[v] <= t and dist_to[v] <= T - t]
              for t in range(T + 1)]
    layers[0] = [v for v in layers[0] if v in sources]
    layers[T] = [v for v in layers[T] if v in targets]
    if not layers[0] or not layers[T]:
        vm = WalkVars(T, layers)
        model.add_bool_or([])  # no walk of at most T steps: infeasible
        vm.team = model.new_constant(0)
        return model, vm
    vm = add_path(model, ftg, layers, team, team=team, least=team, waits=set(targets))
    for t, allowed in ((0, sources), (T, targets)):
        for v in layers[t]:
            if allowed[v] is None:
                continue
            picks = []
            for i, counts in enumerate(allowed[v]):
                z = model.new_bool_var(f"state[{t},{v},{i}]")
                picks.append(z)
                for k, c in enumerate(counts):
                    model.add(vm.m[t, k] == c).only_enforce_if(z)
            model.add(sum(picks) == vm.at[t, v])
    return model, vm


def fix_counts(model, vm: WalkVars, t: int, counts) -> None:
    """The assignment after ``t`` steps is ``counts`` (zero beyond its length)."""
    k = 0
    while (t, k) in vm.m:
        model.add(vm.m[t, k] == (counts[k] if k < len(counts) else 0))
        k += 1


def add_path(model, ftg, layers, nmax: int, *, team: int | None = None, least: int = 1,
             goal: int = -1, waits=frozenset()) -> WalkVars:
    """The variables and constraints of a walk through ``layers`` (``layers[t]``: the
    nodes allowed after t steps), shared by the walk model and the loop-free paths of
    ``encodings.multirobot_induction``: positions, moves, counts and flows, the team size
    ``N`` (fixed to ``team``, else in ``least``..``nmax``).  Waits exist only at ``goal``
    (none when it is -1), where the walk stays once it arrives, and, optional, at the
    nodes ``waits``."""
    T = len(layers) - 1
    vm = WalkVars(T, layers, goal=goal)
    vm.waits = frozenset(waits)
    ncomp = {v: ftg.nodes[v]["ncomp"] for layer in layers for v in layer}
    vm.ncomp = ncomp
    width = [max([ncomp[v] for v in layer] + [0]) for layer in layers]
    N = model.new_int_var(nmax if team is not None else least, nmax, "N")
    vm.team = N
    for t, layer in enumerate(layers):
        for v in layer:
            vm.at[t, v] = model.new_bool_var(f"at[{t},{v}]")
        model.add_exactly_one(vm.at[t, v] for v in layer)
        for k in range(width[t]):
            vm.m[t, k] = model.new_int_var(0, nmax, f"m[{t},{k}]")
            wide = [vm.at[t, v] for v in layer if ncomp[v] > k]
            # a component the node does not have holds no robot
            model.add(vm.m[t, k] <= nmax * sum(wide))
        model.add(sum(vm.m[t, k] for k in range(width[t])) == N)
    for t in range(T):
        _step(model, vm, ftg, t, ncomp, width, nmax)
    return vm


def _step(model, vm, ftg, t, ncomp, width, nmax):
    here, there = set(vm.nodes[t]), set(vm.nodes[t + 1])
    moves, out_of, into = [], {}, {}
    related: dict = {}   # (a, b) -> move vars relating them
    leaving: dict = {}   # a -> [(count, team var)] pushers leaving component a
    ending: dict = {}    # b -> [(count, team var)] pushers ending in component b
    for u in sorted(here):
        for v in sorted(ftg.successors(u)):
            if v not in there:
                continue
            edge = ftg.edges[u, v]["edge"]
            vm.edges[u, v] = edge
            x = model.new_bool_var(f"e[{t},{u}>{v}]")
            moves.append((x, "push", (u, v)))
            out_of.setdefault(u, []).append(x)
            into.setdefault(v, []).append(x)
            for a, b in edge.relation:
                related.setdefault((a, b), []).append(x)
            opts = []
            for i, team in enumerate(edge.pushers):
                y = x if len(edge.pushers) == 1 else model.new_bool_var(f"y[{t},{u}>{v},{i}]")
                opts.append((y, team))
                for a, b in team:
                    leaving.setdefault(a, []).append(y)
                    ending.setdefault(b, []).append(y)
            if len(opts) > 1:
                model.add(sum(y for y, _ in opts) == x)
            vm.teams[t, u, v] = opts
    for goal in sorted({vm.goal} | vm.waits):
        if goal not in here or goal not in there:
            continue
        x = model.new_bool_var(f"w[{t},{goal}]")
        moves.append((x, "wait", goal))
        out_of.setdefault(goal, []).append(x)
        into.setdefault(goal, []).append(x)
        for a in range(ncomp[goal]):
            related.setdefault((a, a), []).append(x)
        if goal == vm.goal:
            # waiting is only needed once the goal is reached (elsewhere it changes
            # nothing), and the walk stops there: no waits to place anywhere else, no
            # symmetric models
            model.add_implication(vm.at[t, goal], x)
    vm.moves[t] = moves
    model.add_exactly_one(x for x, _, _ in moves)
    for u in here:
        model.add(vm.at[t, u] == sum(out_of.get(u, [])))
    for v in there:
        model.add(vm.at[t + 1, v] == sum(into.get(v, [])))
    flows_out: dict = {}
    flows_in: dict = {}
    for (a, b), xs in sorted(related.items()):
        if a >= width[t] or b >= width[t + 1]:
            continue
        fv = model.new_int_var(0, nmax, f"f[{t},{a},{b}]")
        vm.f[t, a, b] = fv
        model.add(fv <= nmax * sum(xs))  # robots move only between related components
        flows_out.setdefault(a, []).append(fv)
        flows_in.setdefault(b, []).append(fv)
    for a in range(width[t]):  # conservation, leaving step t (the pushers included)
        model.add(vm.m[t, a] == sum(flows_out.get(a, [])) + sum(leaving.get(a, [])))
    for b in range(width[t + 1]):  # conservation, arriving at step t + 1
        model.add(vm.m[t + 1, b] == sum(flows_in.get(b, [])) + sum(ending.get(b, [])))


def decode_walk(solver, vm: WalkVars) -> dict:
    """``{"team": N, "steps": [(node, counts, move)]}``: the node and assignment after each
    step, and the move made from there: ``("push", (u, v), team, flow)`` with ``flow`` a
    tuple of (a, b, robots) for the non-pushers, or ``None`` at the end.  Waits are
    dropped (they change nothing)."""
    T = vm.horizon
    nodes = [next(v for v in vm.nodes[t] if solver.value(vm.at[t, v])) for t in range(T + 1)]
    counts = []
    for t, v in enumerate(nodes):
        k = 0
        row = []
        while (t, k) in vm.m:
            row.append(int(solver.value(vm.m[t, k])))
            k += 1
        counts.append(tuple(row[:vm.ncomp[v]]))
    # (node, counts, move), the move ``None`` at the end
    steps: list[tuple[Any, tuple[int, ...], tuple[str, Any, Any, tuple] | None]] = []
    for t in range(T):
        x, kind, payload = next(mv for mv in vm.moves[t] if solver.value(mv[0]))
        if kind == "wait":
            continue
        team = next(tm for y, tm in vm.teams[(t,) + payload] if solver.value(y))
        flow = tuple((a, b, int(solver.value(fv))) for (s, a, b), fv in sorted(vm.f.items())
                     if s == t and solver.value(fv))
        steps.append((nodes[t], counts[t], ("push", payload, team, flow)))
    steps.append((nodes[T], counts[T], None))
    return {"team": int(solver.value(vm.team)), "steps": steps}

