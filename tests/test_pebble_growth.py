"""The hyper-graph's growth (Sec. IV-D): the trees' union-find, the nearest pairs across the two
trees, the RPGs CONNECT_NODE is restricted to and the signatures reachable from a seed, each
against a brute-force count; plans of both signature modes replayed by the checker."""
from __future__ import annotations

import networkx as nx
import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from test_pebble_fixtures import pebble_cache, tiny_roadmap, tiny_search, tiny_world  # noqa: F401


@settings(max_examples=100, deadline=None)
@given(st.integers(1, 12).flatmap(lambda n: st.tuples(
    st.just(n), st.lists(st.tuples(st.integers(0, n - 1), st.integers(0, n - 1)), max_size=20))))
def test_trees_match_connected_components(case):
    from rearrange.solver.pebble.growth import Trees

    n, edges = case
    trees, g = Trees(), nx.Graph()
    for v in range(n):
        trees.add(v)
        g.add_node(v)
    for u, v in edges:
        trees.union(u, v)
        g.add_edge(u, v)
    comps = {frozenset(c) for c in nx.connected_components(g)}
    assert {frozenset(m) for m in trees.members.values()} == comps
    for c in comps:
        assert len({trees.find(v) for v in c}) == 1


arrangements = st.lists(st.frozensets(st.integers(0, 9), min_size=3, max_size=3), min_size=1,
                        max_size=12)


@settings(max_examples=100, deadline=None)
@given(arrangements, arrangements, st.lists(st.booleans(), max_size=24))
def test_frontier_keeps_nearest_matches(a, b, order):
    """Whatever the order the two trees' arrangements arrive in, each one's recorded match is
    an arrangement of the other tree with the most common poses."""
    from rearrange.solver.pebble.growth import Frontier

    f = Frontier(10)
    queues = [list(a), list(b)]
    for side in [int(x) for x in order] + [0] * len(a) + [1] * len(b):
        if queues[side]:
            f.add(side, len(f.arr[side]), queues[side].pop(0))
    for side in (0, 1):
        other = [set(x) for x in f.arr[1 - side]]
        for i, arr in enumerate(f.arr[side]):
            most = max(len(set(arr) & o) for o in other)
            assert f.best[side][i] == most
            assert len(set(arr) & set(f.arr[1 - side][f.match[side][i]])) == most
    node, target, own, tried = f.select(0, np.random.default_rng(0))
    assert tried == 0 and f.select(0, np.random.default_rng(0))[3] in (0, 1)
    assert len(set(own) & set(target)) == max(f.best[0][:f.n[0]])
    best = max(f.best[0][:f.n[0]])
    assert max(len(set(x) & set(target)) for x in f.arr[0]) == best



@settings(max_examples=60, deadline=None)
@given(st.lists(st.frozensets(st.integers(0, 9), min_size=3, max_size=3), min_size=2,
                max_size=10, unique=True), st.integers(0, 2 ** 16))
def test_frontier_counts_selections_per_gap(a, draw):
    """A pair reports itself as expanded before once it was, or once pairs with its gap (the
    poses to close on either side) were selected ``_GAP`` times and the gap is not marked
    stuck (no detour starts on it): the count the directed step starts a detour on.  Checked
    against a brute-force tally of the selections made."""
    from collections import Counter

    from rearrange.solver.pebble.growth import _GAP, Frontier

    f = Frontier(10)
    f.add(1, 0, (0, 1, 2))                    # the other tree: one arrangement
    for i, arr in enumerate(a):
        f.add(0, i, arr)
    rng = np.random.default_rng(draw)
    gaps, pairs = Counter(), Counter()
    live = {(frozenset(x) - {0, 1, 2}, frozenset({0, 1, 2}) - frozenset(x)) for x in a}
    for _ in range(3 * len(a) + _GAP):
        node, target, own, tried = f.select(0, rng)
        gap = (frozenset(own) - frozenset(target), frozenset(target) - frozenset(own))
        assert tried == max(pairs[own], int(gaps[gap] >= _GAP and gap in live))
        assert f.last_gap == (0, *gap)
        gaps[gap] += 1
        pairs[own] += 1
        if rng.random() < 0.2:                # no detour starts on this gap: pairs alone
            f.stuck.add(f.last_gap)
            live.discard(gap)

def _rpgs(world, search, n, count):
    from rearrange.solver.pebble.rpg import create_rpg, sample_pumped_arrangement

    out = []
    for s in range(count):
        poses = sample_pumped_arrangement(world.pose_overlap, n, np.random.default_rng(s))
        if poses is not None:
            out.append(create_rpg(search, poses, k=world.k))
    return out


@pytest.mark.parametrize("n", [4, 5])
def test_reachable_signatures_are_the_sibling_component(tiny_world, tiny_search, n):
    """The signatures made nodes from a seed are exactly those joined to the seed's node by
    CONNECT_SIBLINGS' edges when every signature is a node (Alg. 2 as written), and their
    sibling edges are the same."""
    from rearrange.solver.pebble.hypergraph import HyperGraph
    from rearrange.solver.pebble.signatures import arrangement_with

    k, checked = tiny_world.k, 0
    for rpg in _rpgs(tiny_world, tiny_search, n, 10):
        full = HyperGraph(tiny_search, tiny_world.pose_overlap, k, signatures="all")
        nodes = full.create_hypernodes(rpg)
        siblings = nx.Graph()
        siblings.add_nodes_from(nodes)
        siblings.add_edges_from((u, v) for u, v, d in full.graph.edges(data="data")
                                if d[0] == "sibling")
        for sig in rpg.signatures(k):
            seed = arrangement_with(rpg.components, sig)
            part = HyperGraph(tiny_search, tiny_world.pose_overlap, k)
            made = part.create_hypernodes(rpg, seed=seed)
            want = nx.node_connected_component(siblings, full.index[(0, sig)])
            assert {part.nodes[v].signature for v in made} == \
                {full.nodes[v].signature for v in want}
            sig_edges = lambda hg: {(hg.nodes[u].signature, hg.nodes[v].signature, d[2])
                                    for u, v, d in hg.graph.edges(data="data")}
            assert sig_edges(part) == {e for e in sig_edges(full) if e[0] in
                                       {full.nodes[v].signature for v in want}}
            checked += len(want) > 1
    assert checked      # some seed reaches another signature


def test_overlapping_rpgs_are_those_sharing_k_poses(tiny_world, tiny_search):
    from rearrange.solver.pebble.hypergraph import HyperGraph

    hg = HyperGraph(tiny_search, tiny_world.pose_overlap, tiny_world.k, signatures="all")
    for rpg in _rpgs(tiny_world, tiny_search, 4, 12):
        want = [r for r, other in enumerate(hg.rpgs)
                if len(set(other.poses) & set(rpg.poses)) >= tiny_world.k]
        assert hg._overlapping(rpg) == want
        hg.create_hypernodes(rpg)


@pytest.mark.parametrize("signatures", ["reachable", "all"])
@pytest.mark.parametrize("bias", [0.0, 0.5, 1.0])
def test_growth_modes_plan_and_replay(tiny_world, tiny_roadmap, signatures, bias):
    import rearrange

    for seed in (0, 1):
        r = rearrange.solve(tiny_world, "rpg", time_limit=60, seed=seed, b=2,
                            roadmap=tiny_roadmap, signatures=signatures, goal_bias=bias)
        assert r, r.stats
        assert rearrange.check(tiny_world, r)


@pytest.mark.parametrize("b", [1, 2, 3])
def test_reachable_blanks_against_brute_force(tiny_world, tiny_search, b):
    """The blank poses offered for an RPG around a seed are free beside it and reachable by
    one of its objects; when fewer than ``b`` are offered, no other pose is."""
    from rearrange.solver.pebble.growth import reachable_blanks
    from rearrange.solver.pebble.hypergraph import HyperGraph
    from rearrange.solver.pebble.rpg import sample_pumped_arrangement

    hg = HyperGraph(tiny_search, tiny_world.pose_overlap, tiny_world.k)
    P = len(tiny_world.poses)
    offered = 0
    for s in range(10):
        seed = sample_pumped_arrangement(tiny_world.pose_overlap, tiny_world.k,
                                         np.random.default_rng(s))
        if seed is None:
            continue
        taken = set(seed)

        def good(z):
            return z not in taken and not any(tiny_world.pose_overlap[z, q] for q in taken) \
                and any(tiny_search.free_path(p, z, taken - {p}) is not None for p in taken)

        got = reachable_blanks(hg, seed, range(P), b, np.random.default_rng(s))
        assert len(got) == len(set(got)) <= b and all(good(z) for z in got)
        if len(got) < b:
            assert {z for z in range(P) if good(z)} == set(got)
        offered += len(got)
    assert offered
