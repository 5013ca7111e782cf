"""Crowded shelves: CONNECT_NODE's flow test, RPGs that fit fewer than ``k + b`` poses, the
planner giving up where no RPG can move an object, and the ``auto`` method against the
complete search (every plan replayed by the checker)."""
from __future__ import annotations

import dataclasses
import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from test_pebble_fixtures import pebble_cache, tiny_roadmap, tiny_search, tiny_world  # noqa: F401
from rearrange.solver.pebble.signatures import generate_signatures, signature_of


@settings(max_examples=300, deadline=None)
@given(st.data())
def test_connect_flow_matches_brute_force_and_cp_sat(data):
    """The transportation flow finds k common poses with both signatures exactly when brute
    force over k-subsets does (and the CP-SAT model agrees), and its arrangement has them."""
    from ortools.sat.python import cp_model

    from rearrange.encodings.pebble_connect import build_connect_node
    from rearrange.solver.pebble.connect import CommonPoses

    n = data.draw(st.integers(1, 8))
    common = set(range(n))
    ca = {p: data.draw(st.integers(0, 3)) for p in range(n + data.draw(st.integers(0, 2)))}
    cb = {p: data.draw(st.integers(0, 3))
          for p in list(range(n)) + list(range(10, 10 + data.draw(st.integers(0, 2))))}
    k = data.draw(st.integers(0, n))
    comps_a = [frozenset(p for p in ca if ca[p] == c) for c in range(4)]
    comps_b = [frozenset(p for p in cb if cb[p] == c) for c in range(4)]
    sig_a = data.draw(st.sampled_from(generate_signatures([len(c) for c in comps_a], k)))
    sig_b = data.draw(st.sampled_from(generate_signatures([len(c) for c in comps_b], k)))
    brute = [a for a in itertools.combinations(sorted(common), k)
             if signature_of(comps_a, a) == sig_a and signature_of(comps_b, a) == sig_b]
    got = CommonPoses(common, comps_a, comps_b).arrangement(sig_a, sig_b, k)
    assert (got is not None) == bool(brute)
    if got is not None:
        assert got in brute
    model, _ = build_connect_node(common, ca, sig_a, cb, sig_b, k)
    status = cp_model.CpSolver().solve(model)
    assert (status in (cp_model.OPTIMAL, cp_model.FEASIBLE)) == bool(brute)


@settings(max_examples=100, deadline=None)
@given(st.lists(st.tuples(st.floats(0, 1), st.floats(0, 1)), min_size=1, max_size=12),
       st.integers(1, 8), st.data())
def test_pumped_arrangement_takes_what_fits(points, n, data):
    """Discs at ``points`` (radius 0.1): the sampled set never overlaps, holds the seed, is
    full size when brute force says ``n`` fit beside the seed, else (with ``least``) as many
    as a maximal extension gives."""
    from rearrange.solver.pebble.rpg import sample_pumped_arrangement

    pts = np.asarray(points)
    overlap = np.hypot(*(pts[:, None, :] - pts[None, :, :]).transpose(2, 0, 1)) < 0.2
    np.fill_diagonal(overlap, False)
    P = len(pts)
    seed = (0,)
    prefer = set(data.draw(st.lists(st.integers(0, P - 1), max_size=3)))
    fits = any(all(not overlap[a, b] for a, b in itertools.combinations(c, 2))
               for c in itertools.combinations(range(P), n) if 0 in c) if n <= P else False
    got = sample_pumped_arrangement(overlap, n, np.random.default_rng(0), seed=seed,
                                    prefer=prefer, least=1)
    assert got is not None and 0 in got
    assert all(not overlap[a, b] for a, b in itertools.combinations(got, 2))
    if not fits:
        assert len(got) < n
        # maximal: nothing else fits beside it (or it reached n)
        assert all(any(overlap[p, q] for q in got) for p in range(P) if p not in got)


def _subset(world, k, data):
    """Up to ``k`` poses no two of which overlap, each drawn among those that still fit
    (drawn, not filtered: rejecting overlapping draws threw most of them away on the
    crowded shelf and tripped hypothesis's health check)."""
    chosen: list = []
    for _ in range(k):
        fits = [p for p in range(len(world.poses)) if p not in chosen
                and not any(world.pose_overlap[p, q] for q in chosen)]
        if not fits:
            break
        chosen.append(data.draw(st.sampled_from(fits)))
    return tuple(sorted(chosen))


def _with(world, start, goal):
    return dataclasses.replace(world, start=tuple(start), goal=tuple(goal))


@settings(max_examples=10, deadline=None)
@given(st.data())
def test_auto_agrees_with_complete_search(tiny_world, tiny_roadmap, data):
    """Random starts and goals on the tiny shelf, up to the most objects it holds (jammed
    shelves included): ``auto`` solves exactly the instances the complete search solves,
    proves infeasible the others, and its plans replay."""
    import rearrange
    from rearrange.result import Status
    from rearrange.solver.pebble.choose import most_objects

    top = most_objects(tiny_world.pose_overlap, range(len(tiny_world.poses)))
    k = data.draw(st.integers(2, top))
    start, goal = _subset(tiny_world, k, data), _subset(tiny_world, k, data)
    k = min(len(start), len(goal))  # a greedy draw may stop short on a jammed shelf
    w = _with(tiny_world, start[:k], goal[:k])
    base = rearrange.solve(w, "search", roadmap=tiny_roadmap)
    auto = rearrange.solve(w, "auto", time_limit=30, roadmap=tiny_roadmap, seed=1,
                           search_queries=data.draw(st.sampled_from([0, 50, 1000])))
    if base:
        assert auto and rearrange.check(w, auto) and rearrange.check(w, base)
    else:
        assert base.status is Status.INFEASIBLE
        assert not auto
        if auto.stats.get("chosen") == "search":
            assert auto.status is Status.INFEASIBLE


def test_rpg_gives_up_at_once_on_a_jammed_start(tiny_world, tiny_roadmap):
    """A start holding the most objects the shelf can: no pose is free beside it, so no RPG
    can move an object; the RPG planner says UNKNOWN without spending its budget, and auto
    runs the complete search, which decides it (replayed when solved)."""
    import rearrange
    from rearrange.solver.pebble.choose import room_beside
    from rearrange.solver.pebble.rpg import sample_pumped_arrangement

    ov = tiny_world.pose_overlap
    top = sample_pumped_arrangement(ov, len(tiny_world.poses), np.random.default_rng(0),
                                    least=1)
    assert not room_beside(ov, top, range(len(tiny_world.poses)))
    goal = next(c for c in itertools.combinations(range(len(tiny_world.poses)), len(top))
                if c != tuple(top) and all(not ov[a, b] for a, b in itertools.combinations(c, 2)))
    w = _with(tiny_world, top, goal)
    r = rearrange.solve(w, "rpg", time_limit=60, roadmap=tiny_roadmap)
    # it gives up (a status of its own), not at the time limit
    assert not r and r.stats.get("gave_up") and r.status is not rearrange.Status.LIMIT
    auto = rearrange.solve(w, "auto", time_limit=60, roadmap=tiny_roadmap)
    base = rearrange.solve(w, "search", time_limit=60, roadmap=tiny_roadmap)
    assert auto.status == base.status
    if auto:
        assert rearrange.check(w, auto)


def test_too_many_blanks_use_what_fits(tiny_world, tiny_roadmap):
    """b larger than the shelf can hold beside k objects: RPGs of the poses that fit (b_used),
    and the plan replays."""
    import rearrange
    from rearrange.solver.pebble.choose import most_objects

    r = rearrange.solve(tiny_world, "rpg", b=20, time_limit=60, roadmap=tiny_roadmap)
    top = most_objects(tiny_world.pose_overlap, range(len(tiny_world.poses)))
    assert r.stats["b_used"] == top - tiny_world.k and r.stats["b"] == 20
    assert r and rearrange.check(tiny_world, r)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_memoised_free_paths_match_dijkstra(tiny_world, tiny_search, data):
    """Asked in any order, the memoised free_path answers exactly when a fresh Dijkstra call
    on the layered graph finds a path, and what it returns hits nothing occupied."""
    P = len(tiny_world.poses)
    for _ in range(6):
        p, p2 = data.draw(st.lists(st.integers(0, P - 1), min_size=2, max_size=2, unique=True))
        occupied = set(data.draw(st.lists(st.integers(0, P - 1), max_size=P)))
        fresh = tiny_search._dijkstra(p, p2, occupied, penalty=None)
        got = tiny_search.free_path(p, p2, occupied)
        assert (got is None) == (fresh is None)
        if got is not None:
            assert (got.pick, got.place) == (p, p2)
            assert not tiny_search._touched(got) & sum(1 << o for o in occupied - {p, p2})


def test_auto_is_deterministic(tiny_world, tiny_roadmap):
    """Same instance, seed and options: the same plan (the probe counts queries, not time)."""
    import rearrange

    plans = []
    for _ in range(2):
        r = rearrange.solve(tiny_world, "auto", seed=2, roadmap=tiny_roadmap, search_queries=5)
        assert r and rearrange.check(tiny_world, r)
        plans.append((r.stats["chosen"], r.plan["actions"]))
    assert plans[0] == plans[1]


def test_rpg_gives_up_on_a_start_pose_no_path_leaves(tiny_world, tiny_roadmap, monkeypatch):
    """Sec. V's assumption broken: an object stands on a pose that no roadmap path leaves
    (here the roadmap's reachable poses, less one start pose off the goal).  The RPG planner
    says UNKNOWN at once and names the pose, instead of growing until the budget ends."""
    import rearrange
    from rearrange.solver.pebble import reach

    lone = min(set(tiny_world.start) - set(tiny_world.goal))
    real = reach.reachable_poses
    monkeypatch.setattr(reach, "reachable_poses",
                        lambda search: [p for p in real(search) if p != lone])
    r = rearrange.solve(tiny_world, "rpg", time_limit=60, roadmap=tiny_roadmap)
    assert r.status is rearrange.Status.UNKNOWN and f"pose {lone}" in r.stats["gave_up"]
    monkeypatch.undo()
    solved = rearrange.solve(tiny_world, "rpg", time_limit=60, roadmap=tiny_roadmap)
    assert solved and rearrange.check(tiny_world, solved)


def test_rpg_gives_up_where_no_first_move_is_free(tiny_world, tiny_roadmap, tiny_search):
    """A start with room beside it but no conflict-free move of any object (found by brute
    force on the tiny shelf): the roadmap holds no plan, which the complete search proves;
    the RPG planner gives up at once instead of growing until the budget ends."""
    import rearrange
    from rearrange.solver.pebble.choose import room_beside

    ov, P = tiny_world.pose_overlap, len(tiny_world.poses)
    stuck = None
    for arr in itertools.combinations(range(P), 3):
        if any(ov[a, b] for a, b in itertools.combinations(arr, 2)):
            continue
        if room_beside(ov, arr, range(P)) and not any(
                tiny_search.free_path_exists(p, z, set(arr) - {p}) for p in arr
                for z in range(P) if z not in arr and not any(ov[z, q] for q in arr if q != p)):
            stuck = arr
            break
    assert stuck is not None
    goal = next(c for c in itertools.combinations(range(P), 3)
                if c != stuck and all(not ov[a, b] for a, b in itertools.combinations(c, 2)))
    w = _with(tiny_world, stuck, goal)
    r = rearrange.solve(w, "rpg", time_limit=60, roadmap=tiny_roadmap)
    assert r.status is rearrange.Status.UNKNOWN and "start" in r.stats["gave_up"]
    assert rearrange.solve(w, "search", time_limit=60,
                           roadmap=tiny_roadmap).status is rearrange.Status.INFEASIBLE
