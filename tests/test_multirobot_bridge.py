"""P4's composition of walks (``solver.multirobot.msr_model``): the reachability kept over
the walks found, and the bridge model that joins a start to them, against explicit
search of the state graph (``solver.multirobot.search.step``) on drawn FTGs."""
from collections import deque

import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from rearrange.budget import Budget
from rearrange.encodings.multirobot_walk import build_bridge_model, decode_walk, distances
from rearrange.encodings.run import solve_cp_sat
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.ftg import FTGEdge
from rearrange.solver.multirobot.msr_model import WalkGraph

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow])


@st.composite
def ftgs(draw):
    """A small FTG: nodes of 1-2 components, edges with drawn relations and pusher teams
    of one or two robots."""
    k = draw(st.integers(2, 4))
    nc = [draw(st.integers(1, 2)) for _ in range(k)]
    g = nx.DiGraph()
    for v in range(k):
        g.add_node(v, ncomp=nc[v])
    arcs = draw(st.lists(st.tuples(st.integers(0, k - 1), st.integers(0, k - 1))
                         .filter(lambda e: e[0] != e[1]), unique=True, min_size=1,
                         max_size=8))
    for u, v in arcs:
        pairs = [(a, b) for a in range(nc[u]) for b in range(nc[v])]
        relation = draw(st.lists(st.sampled_from(pairs), unique=True))
        teams = draw(st.lists(st.lists(st.sampled_from(pairs), min_size=1, max_size=2),
                              min_size=1, max_size=2))
        g.add_edge(u, v, edge=FTGEdge(u, v, (1, 0), tuple(tuple(t) for t in teams),
                                      tuple(sorted(relation)), 1))
    return g


def _states(g, allowed, n):
    """The states a {node: counts list or None} map allows."""
    out = set()
    for v, cs in allowed.items():
        every = S.initial_assignments(g.nodes[v]["ncomp"], n)
        out |= {(v, c) for c in (every if cs is None else cs)}
    return out


@st.composite
def state_sets(draw, g, n):
    nodes = sorted(g.nodes)
    out = {}
    for v in draw(st.lists(st.sampled_from(nodes), unique=True, min_size=1, max_size=3)):
        every = S.initial_assignments(g.nodes[v]["ncomp"], n)
        out[v] = draw(st.one_of(st.none(), st.lists(st.sampled_from(every), unique=True,
                                                    min_size=1)))
    return out


def _multi(g, nodes, reverse):
    """Fewest FTG edges from the nearest of ``nodes`` (to it, when ``reverse``)."""
    best: dict = {}
    for v in nodes:
        for u, d in distances(g, v, reverse=reverse).items():
            best[u] = min(d, best.get(u, d))
    return best


@settings(max_examples=80, **SETTINGS)
@given(st.data(), ftgs(), st.integers(1, 3), st.integers(1, 4))
def test_a_bridge_exists_exactly_when_the_state_graph_has_a_short_walk(data, g, n, T):
    sources = data.draw(state_sets(g, n))
    targets = data.draw(state_sets(g, n))
    starts, ends = _states(g, sources, n), _states(g, targets, n)
    # explicit search: a target state within T pushes (waits at target nodes included,
    # so a walk of fewer pushes than T counts)
    depth = {x: 0 for x in starts}
    queue = deque(starts)
    while queue:
        x = queue.popleft()
        if depth[x] < T:
            for _, y, _, _ in S.step(g, x, n):
                if y not in depth:
                    depth[y] = depth[x] + 1
                    queue.append(y)
    # (a start that is already an end: the walk waits at its node)
    expected = any(x in ends for x in depth)
    model, vm = build_bridge_model(g, sources, targets, T, n, _multi(g, sources, False),
                                   _multi(g, targets, True))
    out = solve_cp_sat(model, Budget(20))
    assert out.feasible == expected
    if out.feasible:
        steps = decode_walk(out.solver, vm)["steps"]
        states = [(v, c) for v, c, _ in steps]
        assert states[0] in starts and states[-1] in ends
        for a, b in zip(states, states[1:]):  # every push a transition of the state graph
            assert b in {y for _, y, _, _ in S.step(g, a, n)}


@settings(max_examples=60, **SETTINGS)
@given(st.lists(st.lists(st.tuples(st.integers(0, 5), st.integers(0, 2)), min_size=1,
                         max_size=6), max_size=6))
def test_the_kept_reachability_is_the_composed_walks_descendants(paths):
    """The bitsets kept as walks are added equal a search of the union of the walks."""
    row = {v: v for v in range(6)}
    walks = WalkGraph(row)
    union = nx.DiGraph()
    for path in paths:
        states = [(v, (c,)) for v, c in path]
        walks.add_path(states)
        union.add_nodes_from(states)
        nx.add_path(union, states)
        for x in union:
            want = {x[0]} | {v for v, _ in nx.descendants(union, x)}
            got = {v for v in range(6) if walks.bits[x] >> v & 1}
            assert got == want
        src = states[0]
        assert walks.states_from([src]) == {src} | nx.descendants(union, src)
        g = states[-1][0]
        assert set(walks.states_to(g)) == {x for x in union if x[0] == g or any(
            y[0] == g for y in nx.descendants(union, x))}
