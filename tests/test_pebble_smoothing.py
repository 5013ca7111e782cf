"""Smoothing (Sec. IV-F): each phase keeps the plan valid and does what it says."""
from __future__ import annotations

import dataclasses

import numpy as np

from test_pebble_fixtures import pebble_cache, tiny_roadmap, tiny_search, tiny_world  # noqa: F401
from rearrange.solver.pebble.plan import action_from_path, plan_length
from rearrange.solver.pebble.smoothing import (drop_back_and_forth, merge_consecutive_grasps,
                                               remove_intermediate_placements, smooth_plan)


def test_drop_back_and_forth():
    seg = [[0.0], [1.0], [2.0], [1.0], [3.0], [3.0]]
    assert drop_back_and_forth(seg) == [[0.0], [1.0], [3.0]]


def _detour_plan(world, search):
    """One object goes x -> q -> gx in two actions with the other's move y -> gy between."""
    (a, b), (ga, gb) = world.start, world.goal
    for x, y, gx, gy in ((a, b, ga, gb), (a, b, gb, ga), (b, a, ga, gb), (b, a, gb, ga)):
        for q in range(len(world.poses)):
            if q in (a, b, ga, gb) or world.pose_overlap[q, [y, gy]].any():
                continue
            m1 = search.free_path(x, q, {y})
            m2 = search.free_path(y, gy, {q})
            m3 = search.free_path(q, gx, {gy})
            if m1 and m2 and m3:
                return [action_from_path(world, search.rm, m) for m in (m1, m2, m3)]
    return None


def test_phase3_removes_the_intermediate_placement(tiny_world, tiny_search):
    import rearrange

    actions = _detour_plan(tiny_world, tiny_search)
    assert actions is not None
    assert rearrange.check(tiny_world, {"status": "solved", "actions": actions})
    fewer = remove_intermediate_placements(tiny_world, tiny_search, actions)
    assert len(fewer) == 2 and rearrange.check(tiny_world, {"status": "solved", "actions": fewer})
    smooth = smooth_plan(tiny_world, tiny_search, actions)
    assert rearrange.check(tiny_world, {"status": "solved", "actions": smooth})
    assert plan_length(smooth) < plan_length(actions)


def test_phase1_merges_a_regrasp_with_the_same_grasp(tiny_world, tiny_search):
    """Place and immediately re-pick with one grasp: the retract and reach between vanish."""
    import rearrange

    a, b = tiny_world.start
    ga, _ = tiny_world.goal
    w = dataclasses.replace(tiny_world, goal=tuple(sorted((ga, b))))
    first = tiny_search.free_path(a, ga, {b})
    assert first is not None
    act = action_from_path(w, tiny_search.rm, first)
    # "place" on ga, pick again with the same grasp and put it back on ga
    again = dict(act, pick=act["place"], pick_pose=act["place_pose"],
                 reach=act["retract"][::-1], transfer=[act["transfer"][-1]],
                 retract=act["retract"])
    plan = [act, again]
    assert rearrange.check(w, {"status": "solved", "actions": plan})
    merged = merge_consecutive_grasps(plan)
    assert len(merged) == 1 and rearrange.check(w, {"status": "solved", "actions": merged})
    assert np.allclose(merged[0]["retract"], act["retract"])


def test_smoothing_out_of_time_returns_the_plan_it_has(tiny_world, tiny_search):
    """A spent budget stops the shortcuts and removals: the plan comes back valid and no
    longer (phase 1's merges cost nothing and still run)."""
    import rearrange
    from rearrange.budget import Budget

    actions = _detour_plan(tiny_world, tiny_search)
    spent = Budget(1e-9)
    while not spent.expired():
        pass
    smooth = smooth_plan(tiny_world, tiny_search, actions, budget=spent)
    assert rearrange.check(tiny_world, {"status": "solved", "actions": smooth})
    assert len(smooth) == len(actions) and plan_length(smooth) <= plan_length(actions) + 1e-9
    assert plan_length(smooth_plan(tiny_world, tiny_search, actions)) < plan_length(smooth)
