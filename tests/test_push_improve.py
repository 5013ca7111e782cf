"""Fewer pushes for a plan found (:mod:`rearrange.solver.push.improve`), against brute force.

What must always hold: A* below a bound finds a plan exactly when one with fewer pushes
exists, and then one of the fewest; ELPLAN's improved plan replays in the checker and, when
its status is optimal, has the fewest pushes brute force finds; a plan never gets longer in
pushes than ELPLAN's first.
"""
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracles import WORLDS
from oracles.push import min_pushes, random_world

import rearrange
from rearrange.budget import Budget
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance
from rearrange.result import Status
from rearrange.solver.push.ccs_heuristic import PushLowerBound
from rearrange.solver.push.composite import composite_search
from rearrange.solver.push.improve import IMPROVE_STATES
from rearrange.solver.push.planners import auto_improve

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _world(seed, groups):
    return random_world(seed, size=6, max_bodies=3, groups=groups)


@FAST
@given(WORLDS, st.booleans(), st.integers(0, 3))
def test_search_below_a_bound_finds_a_plan_exactly_when_one_is_shorter(seed, groups, slack):
    w = _world(seed, groups)
    truth = min_pushes(w)
    if truth is None:
        return
    bound = truth + slack  # slack 0: nothing below the fewest pushes
    status, segments, _ = composite_search(w, Budget(60), None, heuristic=PushLowerBound(w),
                                           weight=1, bound=bound, packing=False,
                                           tunnels=False)
    if slack == 0:
        assert status == Status.INFEASIBLE
    else:
        assert status == Status.OPTIMAL
        assert sum(ch.isupper() for s in segments for ch in s.moves) == truth


@FAST
@given(WORLDS, st.booleans())
def test_elplan_improved_plans_have_the_fewest_pushes_when_optimal(seed, groups):
    w = _world(seed, groups)
    truth = min_pushes(w)
    first = rearrange.solve(w, "elplan", improve=0)
    res = rearrange.solve(w, "elplan", improve=IMPROVE_STATES)
    if truth is None:
        assert res.status in (Status.INFEASIBLE, Status.UNKNOWN, Status.LIMIT)
        return
    if not first:  # only solved results are truthy
        assert not res
        return
    assert rearrange.check(w, res)
    assert res.plan["n_pushes"] <= first.plan["n_pushes"]
    if res.status == Status.OPTIMAL:
        assert res.plan["n_pushes"] == truth
    else:  # the improvement ran out of states: the first plan stands
        assert res.plan["moves"] == first.plan["moves"]
        assert res.stats["improve_result"].startswith("limit")


@FAST
@given(WORLDS, st.booleans())
def test_auto_improves_sokoban_like_problems_only(seed, groups):
    w = _world(seed, groups)
    grouped = w.n > 0 and all(g is not None for g in w.group_of)  # stated again, not imported
    assert auto_improve(w) == (IMPROVE_STATES if grouped else 0)
    res = rearrange.solve(w, "elplan")
    if res.status.value in ("solved", "optimal"):
        assert ("improve_result" in res.stats) == grouped
        assert rearrange.check(w, res)


def test_a_bound_needs_a_search_that_is_optimal():
    w = _world(0, False)
    try:
        composite_search(w, Budget(10), None, heuristic=None, weight=1, bound=3)
    except ValueError as exc:
        assert "weight 1" in str(exc)
    else:
        raise AssertionError("a breadth-first search with a bound was accepted")


#: Microban I (David W. Skinner) #3 and #29: ELPLAN's own plans push 15 and 28 times,
#: brute force says 13 and 22.
MICROBAN = {3: ["  ####   ", "###  ####", "#     $ #", "# #  #$ #", "# . .#@ #", "#########"],
            29: ["     ##### ", "     #   ##", "     #    #", " ######   #", "##     #. #",
                 "# $ $ @  ##", "# ######.# ", "#        # ", "########## "]}


@pytest.mark.parametrize("level", sorted(MICROBAN))
def test_microban_plans_elplan_makes_long_come_out_with_the_fewest_pushes(level):
    w = load_grid_push(level_to_instance(MICROBAN[level], str(level)))
    truth = min_pushes(w)
    first = rearrange.solve(w, "elplan", improve=0)
    res = rearrange.solve(w, "elplan")
    assert first.plan["n_pushes"] > truth
    assert res.status == Status.OPTIMAL and res.plan["n_pushes"] == truth
    assert res.stats["improve_result"] == "fewer pushes"
    assert rearrange.check(w, first) and rearrange.check(w, res)
