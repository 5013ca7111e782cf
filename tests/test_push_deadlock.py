"""Deadlock tests and the packed, memory-bounded composite search, against brute force.

Worlds are drawn as structure: a walled board, a list of interior wall cells, cells of
one-cell bodies and of their goals (labelled, or one interchangeable group), and the robot's
cell.  A state the freeze test calls dead must have no plan (brute force over robot moves
and pushes, :func:`oracles.push.min_pushes`); A* with the tests on stays push-optimal.
"""
import dataclasses
from collections import deque

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings, target
from hypothesis import strategies as st
from oracles import WORLDS
from oracles.push import _moves, min_pushes, random_world
from test_push_composite_astar import assert_astar_is_push_optimal

import rearrange
from rearrange.budget import Budget
from rearrange.geometry.grid import Body, GridWorld
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance
from rearrange.solver.push.ccs_heuristic import PushLowerBound
from rearrange.solver.push.composite import composite_search
from rearrange.solver.push.deadlock import FreezeTest

FAST = settings(max_examples=80, deadline=None, suppress_health_check=[HealthCheck.too_slow])
SIZE = 6
INTERIOR = [(r, c) for r in range(1, SIZE - 1) for c in range(1, SIZE - 1)]


@st.composite
def sokoban_worlds(draw, max_bodies=3):
    """A walled 6 x 6 board, drawn as lists of distinct interior cells."""
    cells = draw(st.permutations(INTERIOR))
    n_walls = draw(st.integers(0, 4))
    n = draw(st.integers(1, max_bodies))
    walls_at, rest = cells[:n_walls], cells[n_walls:]
    starts, robot = rest[:n], rest[n]
    free = [c for c in INTERIOR if c not in walls_at]
    goals = draw(st.lists(st.sampled_from(free), min_size=n, max_size=n, unique=True))
    grouped = draw(st.booleans())
    walls = np.zeros((SIZE, SIZE), dtype=bool)
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True
    for c in walls_at:
        walls[c] = True
    walls.setflags(write=False)
    bodies = tuple(Body(chr(ord("A") + k), ((0, 0),), s, g)
                   for k, (s, g) in enumerate(zip(starts, goals)))
    groups = (tuple(range(n)),) if grouped and n > 1 else ()
    return GridWorld(walls, bodies, robot, None, 1, groups)


def _flat(w):
    W = w.shape[1]
    return tuple(a[0] * W + a[1] for a in w.start.anchors), w.robot[0] * W + w.robot[1]


def _at(w, config):
    """The world started from ``config`` (the same goals)."""
    bodies = tuple(dataclasses.replace(b, start=a) for b, a in zip(w.bodies, config.anchors))
    return dataclasses.replace(w, bodies=bodies, robot=config.robot)


def _reachable(w, limit=4000):
    seen, dq = {w.start}, deque([w.start])
    while dq and len(seen) < limit:
        c = dq.popleft()
        for _, n in _moves(w, c):
            if n not in seen:
                seen.add(n)
                dq.append(n)
    return sorted(seen, key=lambda c: (c.anchors, c.robot))


@FAST
@given(sokoban_worlds(max_bodies=4))
def test_a_freeze_deadlock_has_no_plan(w):
    """Every state reachable from the start that the test calls dead (and the bound does
    not already cut) has no plan, by brute force; a frozen body off its goals is dead."""
    h = PushLowerBound(w)
    test = FreezeTest(w, h)
    assert test.applies
    checked = 0
    for c in _reachable(w):
        wc = _at(w, c)
        anchors, robot = _flat(wc)
        if h.terms(anchors, robot) is None:
            continue
        dead, frozen = test.dead(anchors, range(w.n), 0, robot)
        for i in range(w.n):
            if frozen >> i & 1 and anchors[i] not in test.goals[i]:
                assert dead
        if dead and checked < 6:
            checked += 1
            assert min_pushes(wc) is None, c
    target(float(checked))  # steer the drawing towards worlds with deadlocks to check


@FAST
@given(sokoban_worlds())
def test_astar_with_deadlock_tests_stays_push_optimal(w):
    assert_astar_is_push_optimal(w)


def _board(rows, goal_rows):
    return load_grid_push({"kind": "grid-push", "map": rows, "goal": goal_rows}, "board")


def test_two_bodies_frozen_against_each_other_and_a_wall():
    # A and B side by side under the top wall: neither can move up or down (wall above),
    # and neither sideways (the other body on one side, a wall on the other) -- B off its
    # goal, which it could reach alone along the wall
    w = _board(["######", "#AB  #", "#    #", "#  @ #", "######"],
               ["######", "#A  B#", "#    #", "#    #", "######"])
    h = PushLowerBound(w)
    anchors, robot = _flat(w)
    assert h.terms(anchors, robot) is not None  # the bound alone does not see it
    test = FreezeTest(w, h)
    dead, frozen = test.dead(anchors, range(w.n), 0, robot)
    assert dead and frozen == 0b11
    assert min_pushes(w) is None
    res = rearrange.solve(w, "astar")
    assert res.status == rearrange.Status.INFEASIBLE


def test_a_frozen_body_on_a_goal_is_not_a_deadlock():
    w = _board(["######", "#A   #", "#  B #", "# @  #", "######"],
               ["######", "#A   #", "# B  #", "#    #", "######"])
    h = PushLowerBound(w)
    anchors, robot = _flat(w)
    dead, frozen = FreezeTest(w, h).dead(anchors, range(w.n), 0, robot)
    assert not dead and frozen == 0b01
    res = rearrange.solve(w, "astar")
    assert res.status == rearrange.Status.OPTIMAL and rearrange.check(w, res)


def test_the_freeze_test_stays_off_where_it_is_not_sound():
    # a domino may slide along a wall that blocks one of its cells' axes: no freeze test
    w = _board(["######", "#AA  #", "#    #", "#  @ #", "######"],
               ["######", "#    #", "#  AA#", "#    #", "######"])
    assert not FreezeTest(w, PushLowerBound(w)).applies


def test_the_memory_budget_stops_the_search_as_a_limit():
    from rearrange.solver.push.composite import rss_mb

    w = _board(["########", "#      #", "# A B  #", "#  C @ #", "#      #", "########"],
               ["########", "#      #", "#  BA  #", "#   C  #", "#      #", "########"])
    status, _, stats = composite_search(w, Budget(30), None, heuristic=PushLowerBound(w),
                                        max_memory=rss_mb() / 2)
    # the process already holds more than the budget: the first check stops the search
    assert status == rearrange.Status.LIMIT and stats["limit"] == "memory"
    status, segs, _ = composite_search(w, Budget(30), None, heuristic=PushLowerBound(w),
                                       max_memory=rss_mb() + 4096)
    assert status == rearrange.Status.OPTIMAL and segs


@pytest.mark.parametrize("weight", [1.0, "novelty"])
@pytest.mark.parametrize("labelled", [False, True])
def test_the_packed_search_is_deterministic(weight, labelled):
    rows = ["#######", "#     #", "# $$$ #", "#.. .@#", "#     #", "#######"]
    w = load_grid_push(level_to_instance(rows, "three", labelled=labelled), "three")
    a = rearrange.solve(w, "astar", weight=weight)
    b = rearrange.solve(w, "astar", weight=weight)
    assert a.status == b.status and a.plan["moves"] == b.plan["moves"]
    assert a and rearrange.check(w, a)


def _pushes_of(w, c, allowed):
    """The successors of config c by the pushes ``allowed`` ((body, direction) pairs),
    from every robot cell the robot can walk to (brute force, the reference semantics)."""
    from rearrange.geometry.grid import DIRECTIONS, IllegalMove, apply_move, occupancy

    out = set()
    occ = occupancy(w, c.anchors)
    for x in _walkable(w, c):
        for i, name in sorted(allowed):
            d = DIRECTIONS[name]
            if occ.get((x.robot[0] + d[0], x.robot[1] + d[1])) == i:
                try:
                    out.add(apply_move(w, x, name.upper()))
                except IllegalMove:
                    pass
    return sorted(out, key=lambda n: (n.anchors, n.robot))


def _walkable(w, c):
    seen, dq = {c}, deque([c])
    while dq:
        x = dq.popleft()
        for L, n in _moves(w, x):
            if L.islower() and n not in seen:
                seen.add(n)
                dq.append(n)
    return sorted(seen, key=lambda x: x.robot)


def _check_corral_pruning(w, states=4):
    """For reachable states with an unsettled PI-corral: the pushes it keeps hold a plan of
    the fewest pushes (brute force from each successor), and none is kept only when no
    plan exists (a corral deadlock).  Returns how many states were checked."""
    from rearrange.solver.push.composite import _CCS
    from rearrange.solver.push.corral import CorralPruning

    ccs = _CCS(w)
    prune = CorralPruning(w, ccs.contacts)
    assert prune.applies
    checked = 0
    for c in _reachable(w, limit=1500):
        if checked >= states:
            break
        wc = _at(w, c)
        anchors, robot = _flat(wc)
        lab = ccs.labels(anchors)
        k = int(lab[robot])
        allowed = prune.restrict(anchors, ccs.occupancy(anchors), lab.tolist(), k)
        if allowed is None:
            continue
        checked += 1
        truth = min_pushes(wc)
        kept = [min_pushes(_at(w, n)) for n in _pushes_of(w, c, allowed)]
        kept = [1 + x for x in kept if x is not None]
        if truth is None:
            assert not kept
        else:
            assert kept and min(kept) == truth, (c, allowed)
    return checked


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sokoban_worlds(max_bodies=4))
def test_pi_corral_pruning_keeps_a_plan_of_the_fewest_pushes(w):
    target(float(_check_corral_pruning(w)))


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(WORLDS, st.booleans())
def test_pi_corral_pruning_with_polyominoes_and_contact_rules(seed, cof):
    # dominoes, cof contacts and robot goals: the general form of the corral test
    w = random_world(seed, size=6, max_bodies=3, cof=cof)
    target(float(_check_corral_pruning(w)))
