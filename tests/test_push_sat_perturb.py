"""Minimum feedback vertex sets (perturbation choice) and exact linearity, against
brute force."""
from __future__ import annotations

import itertools

import networkx as nx
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.geometry.grid import replay
from rearrange.solver.push.digraph import Digraph
from rearrange.solver.push.perturb_choice import min_feedback_vertex_set
from rearrange.solver.push.classify import decide_linear

from oracles import WORLDS
from oracles.push import linear_orders, random_world


def _brute_fvs(g, weights, forbidden):
    nodes = sorted(g.nodes)
    best = None
    for r in range(len(nodes) + 1):
        for sub in itertools.combinations([v for v in nodes if v not in forbidden], r):
            if nx.is_directed_acyclic_graph(g.subgraph(set(nodes) - set(sub))):
                w = sum(weights[v] for v in sub)
                best = w if best is None else min(best, w)
    return best


@settings(max_examples=60, deadline=None)
@given(st.integers(1, 6), st.data())
def test_min_fvs_is_minimum(n, data):
    nodes = [chr(65 + i) for i in range(n)]
    pairs = [(u, v) for u in nodes for v in nodes]  # self-loops too
    edges = data.draw(st.lists(st.sampled_from(pairs), max_size=10))
    weights = {v: data.draw(st.integers(1, 3)) for v in nodes}
    forbidden = set(data.draw(st.lists(st.sampled_from(nodes), max_size=2)))
    g = nx.DiGraph()
    g.add_nodes_from(nodes)
    g.add_edges_from(edges)
    ours = Digraph()  # the planners' graph type; networkx's g is the oracle's
    ours.add_nodes_from(nodes)
    ours.add_edges_from(edges)
    got = min_feedback_vertex_set(ours, weights, forbidden)
    assert got == min_feedback_vertex_set(g, weights, forbidden)
    truth = _brute_fvs(g, weights, forbidden)
    if truth is None:
        assert got is None
        return
    assert got is not None
    assert nx.is_directed_acyclic_graph(g.subgraph(set(nodes) - set(got)))
    assert not set(got) & forbidden
    assert sum(weights[v] for v in got) == truth


@settings(max_examples=30, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(WORLDS)
def test_decide_linear_is_exact(seed):
    w = random_world(seed, max_bodies=3)
    linear, why = decide_linear(w)
    assert linear == bool(linear_orders(w)), why


def test_fvs_choice_solves_the_eps_linear_instances():
    for name in ("p4_eps_linear", "p5_eps_linear", "eps_linear_two_perturbations"):
        w = rearrange.load(f"instances/push/{name}.json")
        res = rearrange.solve(w, "elplan", perturb_choice="fvs")
        assert res and res.plan["class"] == "ε-linear", name
        assert replay(w, res.plan["moves"])
        again = rearrange.solve(w, "elplan", perturb_choice="fvs")
        assert again.plan["moves"] == res.plan["moves"]  # deterministic


def test_elplan_with_sat_after_perturbation():
    w = rearrange.load("instances/push/p6_eps_linear.json")
    res = rearrange.solve(w, "elplan", linear="sat")
    assert res, res.plan["evidence"]
    assert res.stats["solver_calls"] >= 1
    assert replay(w, res.plan["moves"])


def test_docs_python_example_runs(monkeypatch):
    import re
    from pathlib import Path

    root = Path(__file__).resolve().parents[1]
    block = re.search(r"```python\n(.*?)```", (root / "docs" / "push_sat.md").read_text(),
                      re.S).group(1)
    monkeypatch.chdir(root)
    exec(compile(block, "docs/push_sat.md", "exec"), {})


@settings(max_examples=15, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(WORLDS)
def test_linearity_does_not_depend_on_the_listing_order(seed):
    import dataclasses

    w = random_world(seed, max_bodies=3)
    flipped = dataclasses.replace(w, bodies=tuple(reversed(w.bodies)))
    assert decide_linear(w)[0] == decide_linear(flipped)[0]


def test_degenerate_worlds():
    from rearrange.io.grid_push import load_grid_push

    empty = load_grid_push({"kind": "grid-push", "map": ["#####", "#@  #", "#####"],
                            "goal": ["#####", "#  @#", "#####"]})
    res = rearrange.solve(empty, "sat-linear")
    assert res and replay(empty, res.plan["moves"])
    home = load_grid_push({"kind": "grid-push", "map": ["######", "#@A  #", "######"],
                           "goal": ["######", "# A  #", "######"]})
    res = rearrange.solve(home, "sat-linear")
    assert res and res.plan["n_pushes"] == 0
