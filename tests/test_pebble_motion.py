"""Unlabelled pebble motion against breadth-first search on small random graphs."""
from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.solver.pebble.pebble_motion import (PebbleError, apply_moves, components_agree,
                                                   min_moves_bfs, unlabelled_moves)


@st.composite
def instances(draw, tree=False):
    n = draw(st.integers(2, 8))
    if tree:
        g = nx.Graph()
        g.add_node(0)
        for v in range(1, n):
            g.add_edge(v, draw(st.integers(0, v - 1)))
    else:
        g = nx.Graph()
        g.add_nodes_from(range(n))
        pairs = [(u, v) for u in range(n) for v in range(u + 1, n)]
        g.add_edges_from(draw(st.lists(st.sampled_from(pairs), max_size=2 * n)))
    k = draw(st.integers(0, n))
    s = draw(st.sets(st.integers(0, n - 1), min_size=k, max_size=k))
    t = draw(st.sets(st.integers(0, n - 1), min_size=k, max_size=k))
    return g, s, t


@settings(max_examples=300, deadline=None)
@given(instances(tree=True))
def test_tree_moves_are_optimal(inst):
    g, s, t = inst
    moves = unlabelled_moves(g, s, t)
    assert apply_moves(g, s, moves) == t
    assert len(moves) == min_moves_bfs(g, s, t)


@settings(max_examples=300, deadline=None)
@given(instances())
def test_graph_moves_match_bfs_feasibility(inst):
    g, s, t = inst
    best = min_moves_bfs(g, s, t)
    assert components_agree(g, s, t) == (best is not None)
    if best is None:
        with pytest.raises(PebbleError):
            unlabelled_moves(g, s, t)
    else:
        moves = unlabelled_moves(g, s, t)
        assert apply_moves(g, s, moves) == t and len(moves) >= best


def test_replay_rejects_illegal_moves():
    g = nx.path_graph(3)
    with pytest.raises(PebbleError):
        apply_moves(g, {0, 1}, [[0, 1, 2]])


@st.composite
def labelled_instances(draw):
    g, _, _ = draw(instances())
    n = g.number_of_nodes()
    k = draw(st.integers(0, n))
    s = draw(st.permutations(range(n)))[:k]
    t = draw(st.permutations(range(n)))[:k]
    return g, dict(enumerate(s)), dict(enumerate(t))


@st.composite
def biconnected_instances(draw):
    """Cycles with chords (2-connected), to exercise the closed-form cases."""
    n = draw(st.integers(3, 7))
    g = nx.cycle_graph(n)
    chords = [(u, v) for u in range(n) for v in range(u + 2, n) if (u, v) != (0, n - 1)]
    if chords:
        g.add_edges_from(draw(st.lists(st.sampled_from(chords), max_size=3)))
    k = draw(st.integers(0, n))
    s = draw(st.permutations(range(n)))[:k]
    t = draw(st.permutations(range(n)))[:k]
    return g, dict(enumerate(s)), dict(enumerate(t))


def _truth(g, s, t):
    """Breadth-first search over labelled configurations of the whole graph."""
    from rearrange.solver.pebble.pebble_motion import _bfs_labelled

    return _bfs_labelled(g, s, t, 10 ** 7)


@st.composite
def labelled_trees(draw):
    g, _, _ = draw(instances(tree=True))
    n = g.number_of_nodes()
    k = draw(st.integers(0, n))
    s = draw(st.permutations(range(n)))[:k]
    t = draw(st.permutations(range(n)))[:k]
    return g, dict(enumerate(s)), dict(enumerate(t))


@settings(max_examples=400, deadline=None)
@given(st.one_of(labelled_instances(), biconnected_instances(), labelled_trees()))
def test_labelled_feasibility_matches_bfs(inst):
    from rearrange.solver.pebble.pebble_motion import labelled_feasible

    g, s, t = inst
    assert labelled_feasible(g, s, t) == _truth(g, s, t)
