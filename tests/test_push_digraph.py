"""The precedence graphs' own digraph type against networkx, on graphs hypothesis draws:
the same nodes, edges, degrees and attributes after the same operations, the same cycle
from ``find_cycle`` (the planners' choices depend on it), the same answer to "acyclic?"."""
from __future__ import annotations

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.solver.push.digraph import (Digraph, NoCycle, add_path, as_networkx,
                                           find_cycle, is_directed_acyclic_graph,
                                           topological_sort)

NAMES = st.sampled_from(list("ABCDEFG"))
EDGES = st.lists(st.tuples(NAMES, NAMES), max_size=20)
NODES = st.lists(NAMES, max_size=7, unique=True)


def _both(nodes, edges):
    ours, theirs = Digraph(), nx.DiGraph()
    for g in (ours, theirs):
        g.add_nodes_from(nodes)
        for k, (u, v) in enumerate(edges):
            g.add_edge(u, v, reasons=[k])
    return ours, theirs


def _same(ours, theirs):
    assert list(ours.nodes) == list(theirs.nodes)
    assert list(ours.edges) == list(theirs.edges)
    assert list(ours.edges(data=True)) == list(theirs.edges(data=True))
    assert list(ours.edges(data="reasons")) == list(theirs.edges(data="reasons"))
    assert list(ours.edges(data="none", default=0)) == list(theirs.edges(data="none", default=0))
    assert ours.number_of_edges() == theirs.number_of_edges()
    assert ours.number_of_nodes() == theirs.number_of_nodes()
    for n in theirs.nodes:
        assert ours.in_degree(n) == theirs.in_degree(n)
        assert ours.out_degree(n) == theirs.out_degree(n)
        assert list(ours.successors(n)) == list(theirs.successors(n))
        assert sorted(ours.predecessors(n)) == sorted(theirs.predecessors(n))
        assert sorted(ours.in_edges(n)) == sorted(theirs.in_edges(n))
        assert list(ours.out_edges(n)) == list(theirs.out_edges(n))
        assert dict(ours[n]) == dict(theirs[n])


def _cycle_or_none(find, g):
    try:
        return list(find(g))
    except (NoCycle, nx.NetworkXNoCycle):
        return None


@settings(max_examples=300, deadline=None)
@given(NODES, EDGES)
def test_find_cycle_and_acyclicity_agree_with_networkx(nodes, edges):
    ours, theirs = _both(nodes, edges)
    _same(ours, theirs)
    got = _cycle_or_none(find_cycle, ours)
    assert got == _cycle_or_none(nx.find_cycle, theirs)
    # the functions take networkx's graphs too (tests and callers may hand one in)
    assert _cycle_or_none(find_cycle, theirs) == got
    assert is_directed_acyclic_graph(ours) == nx.is_directed_acyclic_graph(theirs)
    if got is not None:  # a real cycle: consecutive edges of the graph, closed
        assert all(ours.has_edge(u, v) for u, v in got)
        assert all(got[k][1] == got[(k + 1) % len(got)][0] for k in range(len(got)))


@settings(max_examples=200, deadline=None)
@given(NODES, EDGES)
def test_topological_sort_is_an_order_exactly_on_dags(nodes, edges):
    ours, theirs = _both(nodes, edges)
    if not nx.is_directed_acyclic_graph(theirs):
        with pytest.raises(ValueError):
            list(topological_sort(ours))
        return
    order = list(topological_sort(ours))
    assert sorted(order) == sorted(theirs.nodes)
    pos = {v: k for k, v in enumerate(order)}
    assert all(pos[u] < pos[v] for u, v in theirs.edges)


@settings(max_examples=200, deadline=None)
@given(NODES, EDGES, st.lists(st.tuples(st.sampled_from(["remove_edge", "remove_node",
                                                         "copy", "add_path"]),
                                        NAMES, NAMES), max_size=8))
def test_operations_keep_both_graphs_equal(nodes, edges, ops):
    ours, theirs = _both(nodes, edges)
    for op, u, v in ops:
        if op == "remove_edge":
            if not theirs.has_edge(u, v):
                assert not ours.has_edge(u, v)
                continue
            ours.remove_edge(u, v)
            theirs.remove_edge(u, v)
        elif op == "remove_node":
            if u not in theirs:
                assert u not in ours
                continue
            ours.remove_node(u)
            theirs.remove_node(u)
        elif op == "copy":
            ours, theirs = ours.copy(), theirs.copy()
        else:
            add_path(ours, [u, v])
            nx.add_path(theirs, [u, v])
        _same(ours, theirs)
        assert _cycle_or_none(find_cycle, ours) == _cycle_or_none(nx.find_cycle, theirs)


@settings(max_examples=200, deadline=None)
@given(NODES, EDGES, NODES)
def test_subgraph_is_networkx_induced_subgraph_in_node_order(nodes, edges, keep):
    ours, theirs = _both(nodes, edges)
    sub, ref = ours.subgraph(keep), theirs.subgraph(keep)
    assert list(sub.nodes) == [n for n in theirs.nodes if n in set(keep)]
    assert set(sub.edges) == set(ref.edges)
    assert is_directed_acyclic_graph(sub) == nx.is_directed_acyclic_graph(ref)
    h = as_networkx(ours)
    assert list(h.nodes) == list(theirs.nodes) and list(h.edges(data=True)) == \
        list(theirs.edges(data=True))


def test_copy_shares_attribute_values_as_networkx_does():
    ours, theirs = _both(["A", "B"], [("A", "B")])
    for g in (ours, theirs):
        h = g.copy()
        h["A"]["B"]["reasons"].append("more")
        h["A"]["B"]["new"] = 1
        assert g["A"]["B"] == {"reasons": [0, "more"]}
