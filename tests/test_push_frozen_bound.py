"""The lower bound with frozen bodies as walls, against brute force.

Worlds are drawn as structure (the walled boards of ``test_push_deadlock``).  On every
reachable state the freeze test leaves alive with bodies frozen on goals, the smaller
problem's bound must say "dead" only when brute force finds no plan, and otherwise lie
between the open world's bound and the fewest pushes; A* with it stays push-optimal.
"""
from hypothesis import HealthCheck, given, settings, target
from oracles.push import min_pushes
from test_push_composite_astar import assert_astar_is_push_optimal
from test_push_deadlock import _at, _board, _flat, _reachable, sokoban_worlds

import rearrange
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance
from rearrange.solver.push.ccs_heuristic import PushLowerBound
from rearrange.solver.push.deadlock import FreezeTest
from rearrange.solver.push.frozen import FrozenBounds

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _frozen_states(w):
    """The world's lower bound, freeze test and frozen bounds, and each reachable state
    (its world, anchors, robot cell, open-world terms and frozen set) that the freeze test
    leaves alive with bodies frozen on goals."""
    h = PushLowerBound(w)
    freeze = FreezeTest(w, h)
    bounds = FrozenBounds(w, h)
    for c in _reachable(w, limit=1500):
        wc = _at(w, c)
        anchors, robot = _flat(wc)
        open_terms = h.terms(anchors, robot)
        if open_terms is None:
            continue
        dead, frozen = freeze.dead(anchors, range(w.n), 0, robot)
        if not dead and frozen:
            yield (h, freeze, bounds), (c, wc, anchors, robot, open_terms, frozen)


@FAST
@given(sokoban_worlds(max_bodies=4))
def test_the_frozen_bound_is_sound_and_admissible(w):
    checked = 0
    for (h, _, bounds), (c, wc, anchors, robot, open_terms, frozen) in _frozen_states(w):
        if checked >= 5:
            break
        checked += 1
        terms = bounds.get(anchors, frozen).terms(anchors, robot)
        truth = min_pushes(wc)
        if terms is None:
            assert truth is None, c
        else:
            assert h.bound(terms) >= h.bound(open_terms)
            assert truth is None or h.bound(terms) <= truth, c
    target(float(checked))  # steer the drawing towards worlds with frozen bodies


@FAST
@given(sokoban_worlds(max_bodies=4))
def test_the_freeze_test_with_the_frozen_worlds_dead_placements_is_sound(w):
    """Run again with the placements dead once the frozen bodies are walls, the freeze
    test may find more frozen bodies; a state it then calls dead has no plan."""
    checked = 0
    for (_, freeze, bounds), (c, wc, anchors, robot, _, frozen) in _frozen_states(w):
        if bounds.get(anchors, frozen).terms(anchors, robot) is None:
            continue
        live = bounds.live(anchors, frozen)
        assert all(anchors[j] in live[j] for j in range(w.n))
        dead2, frozen2 = freeze.dead(anchors, range(w.n), frozen, robot, live)
        assert frozen2 & frozen == frozen
        if dead2 and checked < 5:
            checked += 1
            assert min_pushes(wc) is None, c
    target(float(checked))


@FAST
@given(sokoban_worlds(max_bodies=4))
def test_astar_with_the_frozen_bound_stays_push_optimal(w):
    assert_astar_is_push_optimal(w)


def test_a_body_frozen_on_a_goal_walls_the_robot_out():
    # B is frozen on its goal (a wall to its right, dead corners above and below); A can
    # reach the goal on its left only if the robot gets behind it, through B's cell
    w = _board(["######", "#@ A #", "#   B#", "#    #", "##  ##", "######"],
               ["######", "# A  #", "#   B#", "#    #", "##  ##", "######"])
    h = PushLowerBound(w)
    anchors, robot = _flat(w)
    assert h.terms(anchors, robot) is not None  # the open world's bound does not see it
    dead, frozen = FreezeTest(w, h).dead(anchors, range(w.n), 0, robot)
    assert not dead and frozen == 0b10
    assert FrozenBounds(w, h).get(anchors, frozen).terms(anchors, robot) is None
    assert min_pushes(w) is None
    res = rearrange.solve(w, "astar")
    assert res.status == rearrange.Status.INFEASIBLE
    assert res.stats["deadlocks_frozen_bound"] == 1  # cut at the start, before any push
    assert res.stats["dead_ends"] == 1


def test_the_frozen_bound_cuts_during_a_search_and_the_plan_replays():
    # the robot must not push B onto its goal before A is home: that freezes B and walls
    # the robot out of the corner behind A
    w = _board(["######", "#@ A #", "#  B #", "#    #", "##  ##", "######"],
               ["######", "# A  #", "#   B#", "#    #", "##  ##", "######"])
    truth = min_pushes(w)
    assert truth is not None  # A first, then B: the cut must not cost the plan
    for weight in (1.0, "novelty"):
        res = rearrange.solve(w, "astar", weight=weight)
        assert res.status in (rearrange.Status.OPTIMAL, rearrange.Status.SOLVED)
        assert rearrange.check(w, res)
        assert res.stats["deadlocks_frozen_bound"] > 0  # B pushed home too soon was cut
        if weight == 1.0:
            assert res.plan["n_pushes"] == truth


def test_dead_placements_of_the_frozen_world_freeze_more_bodies():
    # the box on the goal in the bottom-left corner is frozen; with it a wall, the cell
    # right of it is a dead corner, so the box on the bottom-right goal (dead cells on both
    # sides, the wall below) freezes too, and with it the box above it, off every goal
    rows = ["######", "#@  .#", "#$   #", "#.#$ #", "#* * #", "######"]
    w = load_grid_push(level_to_instance(rows, "frozen"), "frozen")
    h = PushLowerBound(w)
    freeze, bounds = FreezeTest(w, h), FrozenBounds(w, h)
    anchors, robot = _flat(w)
    dead, frozen = freeze.dead(anchors, range(w.n), 0, robot)
    assert not dead and frozen
    assert bounds.get(anchors, frozen).terms(anchors, robot) is not None
    dead, more = freeze.dead(anchors, range(w.n), frozen, robot, bounds.live(anchors, frozen))
    assert dead and more & frozen == frozen and more != frozen
    assert min_pushes(w) is None
    res = rearrange.solve(w, "astar")
    assert res.status == rearrange.Status.INFEASIBLE
    assert res.stats["expanded"] == 0 and res.stats["deadlocks_frozen_bound"] == 1
