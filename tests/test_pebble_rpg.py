"""Signatures, CONNECT_NODE's model, CONNECT_SIBLINGS and the whole planner (every plan replayed
by the checker)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st

from test_pebble_fixtures import TINY, pebble_cache, tiny_roadmap, tiny_search, tiny_world  # noqa: F401
from rearrange.solver.pebble.signatures import (arrangement_with, brute_force_signatures,
                                                generate_signatures, signature_of)


@st.composite
def partitions(draw):
    n = draw(st.integers(1, 8))
    labels = draw(st.lists(st.integers(0, 3), min_size=n, max_size=n))
    comps = [frozenset(i for i in range(n) if labels[i] == c) for c in sorted(set(labels))]
    return comps, draw(st.integers(0, n))


@settings(max_examples=200, deadline=None)
@given(partitions())
def test_signatures_match_brute_force(part):
    comps, k = part
    assert generate_signatures([len(c) for c in comps], k) == brute_force_signatures(comps, k)
    for sig in generate_signatures([len(c) for c in comps], k):
        arr = arrangement_with(comps, sig, rng=np.random.default_rng(k))
        assert signature_of(comps, arr) == sig and len(arr) == k


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_connect_node_model_matches_brute_force(data):
    """The CP-SAT model is feasible exactly when some k-subset of the common poses has both
    signatures, and the decoded arrangement has them."""
    from ortools.sat.python import cp_model

    from rearrange.encodings.pebble_connect import build_connect_node, decode_connect_node

    n = data.draw(st.integers(1, 7))
    common = set(range(n))
    extra_a, extra_b = data.draw(st.integers(0, 2)), data.draw(st.integers(0, 2))
    ca = {p: data.draw(st.integers(0, 2)) for p in range(n + extra_a)}
    cb = {p: data.draw(st.integers(0, 2)) for p in list(range(n)) + list(range(10, 10 + extra_b))}
    k = data.draw(st.integers(0, n))
    comps_a = [frozenset(p for p in ca if ca[p] == c) for c in range(3)]
    comps_b = [frozenset(p for p in cb if cb[p] == c) for c in range(3)]
    sig_a = data.draw(st.sampled_from(generate_signatures([len(c) for c in comps_a], k)))
    sig_b = data.draw(st.sampled_from(generate_signatures([len(c) for c in comps_b], k)))
    brute = [a for a in itertools.combinations(sorted(common), k)
             if signature_of(comps_a, a) == sig_a and signature_of(comps_b, a) == sig_b]
    model, varmap = build_connect_node(common, ca, sig_a, cb, sig_b, k)
    solver = cp_model.CpSolver()
    status = solver.solve(model)
    assert (status in (cp_model.OPTIMAL, cp_model.FEASIBLE)) == bool(brute)
    if brute:
        assert decode_connect_node(solver, varmap) in brute


def test_rpg_edges_are_free_and_constraints_exact(tiny_world, tiny_search):
    from rearrange.solver.pebble.rpg import create_rpg, sample_pumped_arrangement

    rng = np.random.default_rng(1)
    poses = sample_pumped_arrangement(tiny_world.pose_overlap, 4, rng)
    rpg = create_rpg(tiny_search, poses)
    for (p, p2), path in rpg.edges.items():
        assert not path.conflicts
        assert tiny_search.free_path(p, p2, set(poses)) is not None
    for path in rpg.constrained:
        assert path.conflicts and path.conflicts <= set(poses) - {path.pick, path.place}
        # emptying the conflicts frees the edge
        assert tiny_search.free_path(path.pick, path.place, set(poses) - path.conflicts)


@pytest.mark.parametrize("blanks", [1, 2, 3, 4])
def test_rpg_blank_bound_drops_only_unusable_constrained_edges(tiny_world, tiny_search, blanks):
    """CREATE_RPG with ``k`` searches conflict sets only below the RPG's blank count: every
    constrained edge it leaves out has at least that many conflicts, and CONNECT_SIBLINGS
    could not use it under any signature; every edge it keeps has the least conflict count."""
    from rearrange.solver.pebble.rpg import create_rpg, sample_pumped_arrangement
    from rearrange.solver.pebble.signatures import arrangement_with

    k = 2
    for s in range(6):
        poses = sample_pumped_arrangement(tiny_world.pose_overlap, k + blanks,
                                          np.random.default_rng(s))
        if poses is None:
            continue
        full, bounded = create_rpg(tiny_search, poses), create_rpg(tiny_search, poses, k=k)
        kept = {(c.pick, c.place): c for c in bounded.constrained}
        for c in full.constrained:
            if (c.pick, c.place) in kept:
                assert len(kept[(c.pick, c.place)].conflicts) == len(c.conflicts)
                continue
            assert len(c.conflicts) >= blanks
            for sig in full.signatures(k):
                for path in (c, c.reversed()):
                    assert arrangement_with(full.components, sig, must={path.pick},
                                            avoid=set(path.conflicts) | {path.place}) is None
        assert all(len(c.conflicts) < blanks for c in bounded.constrained)


def test_connect_siblings_edges_are_legal(tiny_world, tiny_search):
    """Every sibling edge's move is free once its pre-arrangement stands, and changes the
    signature as recorded."""
    from rearrange.solver.pebble.hypergraph import HyperGraph
    from rearrange.solver.pebble.rpg import create_rpg, sample_pumped_arrangement

    hg = HyperGraph(tiny_search, tiny_world.pose_overlap, tiny_world.k)
    seen = 0
    for s in range(8):
        poses = sample_pumped_arrangement(tiny_world.pose_overlap, 5, np.random.default_rng(s))
        hg.create_hypernodes(create_rpg(tiny_search, poses))
    for u, v, data in hg.graph.edges(data="data"):
        if data[0] != "sibling":
            continue
        seen += 1
        pre, path, post = data[1], data[2], data[3]
        rpg = hg.rpgs[hg.nodes[u].rpg]
        assert hg.nodes[u].rpg == hg.nodes[v].rpg
        assert signature_of(rpg.components, pre) == hg.nodes[u].signature
        assert signature_of(rpg.components, post) == hg.nodes[v].signature
        assert path.pick in pre and path.place not in pre
        assert tiny_search.free_path(path.pick, path.place, set(pre)) is not None
    assert seen > 0          # the tiny shelf does have signature-changing edges


@pytest.mark.parametrize("seed", [0, 1, 2])
@pytest.mark.parametrize("b", [1, 2])
def test_rpg_plans_replay(tiny_world, tiny_roadmap, seed, b):
    import rearrange

    r = rearrange.solve(tiny_world, "rpg", time_limit=60, seed=seed, b=b, roadmap=tiny_roadmap)
    assert r, r.stats
    assert rearrange.check(tiny_world, r)
    assert r.stats["length"] <= r.stats["length_before_smoothing"] + 1e-9
    unsmoothed = rearrange.solve(tiny_world, "rpg", time_limit=60, seed=seed, b=b,
                                 roadmap=tiny_roadmap, smooth=False)
    assert rearrange.check(tiny_world, unsmoothed)


def test_rpg_is_deterministic(tiny_world, tiny_roadmap):
    import rearrange

    a = rearrange.solve(tiny_world, "rpg", seed=3, roadmap=tiny_roadmap)
    b = rearrange.solve(tiny_world, "rpg", seed=3, roadmap=tiny_roadmap)
    assert a.plan == b.plan
    if a:
        assert rearrange.check(tiny_world, a)


def test_budget_gives_limit(tiny_world, tiny_roadmap):
    import rearrange
    from rearrange.result import Status

    r = rearrange.solve(tiny_world, "rpg", time_limit=0.0, roadmap=tiny_roadmap)
    assert r.status is Status.LIMIT and not r


def test_start_equals_goal(tiny_world, tiny_roadmap):
    import dataclasses

    import rearrange

    w = dataclasses.replace(tiny_world, goal=tiny_world.start)
    for method in ("rpg", "search"):
        r = rearrange.solve(w, method, roadmap=tiny_roadmap)
        assert r and r.plan["actions"] == [] and rearrange.check(w, r)


@pytest.mark.slow
@pytest.mark.parametrize("path", sorted(TINY.parent.glob("*.json")), ids=lambda p: p.stem)
def test_bundled_instances_solve(path):
    """Every instance file is solved by the planner and the baseline, and both plans replay."""
    import rearrange

    w = rearrange.load(path)
    for method in ("rpg", "search"):
        r = rearrange.solve(w, method, time_limit=300)
        assert r and rearrange.check(w, r), method


@settings(max_examples=8, deadline=None)
@given(st.data())
def test_rpg_agrees_with_complete_baseline(tiny_world, tiny_roadmap, data):
    """Random start and goal on the tiny shelf: when the complete search finds a plan the RPG
    planner finds one too, when it proves none the RPG planner claims none; plans replay."""
    import dataclasses

    import rearrange
    from rearrange.result import Status

    P = len(tiny_world.poses)

    def arrangement():
        a = data.draw(st.lists(st.integers(0, P - 1), min_size=2, max_size=2, unique=True))
        return tuple(sorted(a))
    start, goal = arrangement(), arrangement()
    assume(not tiny_world.pose_overlap[start[0], start[1]])
    assume(not tiny_world.pose_overlap[goal[0], goal[1]])
    w = dataclasses.replace(tiny_world, start=start, goal=goal)
    base = rearrange.solve(w, "search", roadmap=tiny_roadmap)
    rpg = rearrange.solve(w, "rpg", time_limit=20, roadmap=tiny_roadmap, seed=1)
    if base:
        assert rpg and rearrange.check(w, base) and rearrange.check(w, rpg)
        assert rpg.stats["actions"] >= base.stats["actions"]
    else:
        assert base.status is Status.INFEASIBLE and not rpg
