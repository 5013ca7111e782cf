"""Tunnel macros and the learned deadlock table of the composite search, against brute force.

Worlds are drawn as structure: a walled board crossed by a one-wide corridor (its row or
column, its extent; the cells beside it walls), a list of further wall cells, the cells of
one-cell bodies and of their goals (labelled, or one interchangeable group) and the robot's
cell.  The claims checked by breadth-first search over robot moves and pushes
(:func:`oracles.push.min_pushes`): a state a push puts on a tunnel run has a plan iff the
end of the run has one, the run keeps a plan of the fewest pushes, and a pattern the table
calls dead has no plan from any robot cell; the searches with both find a plan exactly when
one exists, every plan replayed by the checker.
"""
import dataclasses

import numpy as np
import pytest
from hypothesis import HealthCheck, event, given, settings, target
from hypothesis import strategies as st
from oracles.push import min_pushes
from test_push_deadlock import _at, _reachable

import rearrange
from rearrange.budget import Budget
from rearrange.geometry.grid import DIRECTIONS, Body, Config, GridWorld
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance
from rearrange.solver.push.ccs_heuristic import PushLowerBound
from rearrange.solver.push.deadlock import FreezeTest
from rearrange.solver.push.learned import DeadlockTable
from rearrange.solver.push.planners import solve_astar
from rearrange.solver.push.tunnel import TunnelMacros

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
H, W = 6, 8


@st.composite
def tunnel_worlds(draw, max_bodies=3):
    """A walled 6 x 8 board with a one-wide corridor of 3 or more cells, drawn as lists of
    cells."""
    walls = np.zeros((H, W), dtype=bool)
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True
    if draw(st.booleans()):  # a corridor along a row: walls above and below it
        r = draw(st.integers(2, H - 3))
        c0 = draw(st.integers(1, W - 4))
        c1 = draw(st.integers(c0 + 2, W - 2))
        walls[r - 1, c0:c1 + 1] = walls[r + 1, c0:c1 + 1] = True
    else:  # along a column: walls left and right of it
        c = draw(st.integers(2, W - 3))
        r0 = draw(st.integers(1, H - 4))
        r1 = draw(st.integers(r0 + 2, H - 2))
        walls[r0:r1 + 1, c - 1] = walls[r0:r1 + 1, c + 1] = True
    interior = [(r, c) for r in range(1, H - 1) for c in range(1, W - 1) if not walls[r, c]]
    cells = draw(st.permutations(interior))
    n_walls = draw(st.integers(0, 2))
    n = draw(st.integers(1, max_bodies))
    for x in cells[:n_walls]:
        walls[x] = True
    rest = cells[n_walls:]
    starts, robot = rest[:n], rest[n]
    goals = draw(st.lists(st.sampled_from(rest), min_size=n, max_size=n, unique=True))
    grouped = draw(st.booleans())
    walls.setflags(write=False)
    bodies = tuple(Body(chr(ord("A") + k), ((0, 0),), s, g)
                   for k, (s, g) in enumerate(zip(starts, goals)))
    groups = (tuple(range(n)),) if grouped and n > 1 else ()
    return GridWorld(walls, bodies, robot, None, 1, groups)


def _runs(w, limit=8):
    """``(S, S1, S_end, pushes of the run)`` for pushes of reachable states that start a
    tunnel run: S the state before the push (robot behind the body), S1 after it."""
    tm = TunnelMacros(w)
    out = []
    for c in _reachable(w, limit=3000):
        occ = [-1] * (H * W)
        for j, a in enumerate(c.anchors):
            occ[a[0] * W + a[1]] = j
        for i, a in enumerate(c.anchors):
            for name, (dr, dc) in DIRECTIONS.items():
                if c.robot != (a[0] - dr, a[1] - dc):
                    continue
                b = (a[0] + dr, a[1] + dc)
                if w.walls[b] or occ[b[0] * W + b[1]] >= 0:
                    continue
                run = tm.run(occ, i, b[0] * W + b[1], name)
                if not run:
                    continue
                end = divmod(run[-1], W)
                behind = (end[0] - dr, end[1] - dc)
                s1 = Config(a, c.anchors[:i] + (b,) + c.anchors[i + 1:])
                s_end = Config(behind, c.anchors[:i] + (end,) + c.anchors[i + 1:])
                out.append((c, s1, s_end, len(run)))
                if len(out) >= limit:
                    return out
    return out


@FAST
@given(tunnel_worlds())
def test_a_tunnel_run_keeps_a_plan_and_a_plan_of_the_fewest_pushes(w):
    """After a push that starts a run, the state has a plan iff the run's end has one; when
    the push is the first of a plan of the fewest pushes, so is the whole run."""
    checked = 0
    for s, s1, s_end, m in _runs(w, limit=4):
        d, d1, d_end = (min_pushes(_at(w, x)) for x in (s, s1, s_end))
        assert (d1 is None) == (d_end is None), (s1, s_end)
        if d is not None and d1 is not None and d == d1 + 1:
            assert d_end == d1 - m, (s, s1, s_end)
        checked += 1
    event(f"runs checked: {min(checked, 2)}")
    target(float(checked))


@FAST
@given(tunnel_worlds())
def test_the_searches_with_tunnels_and_learned_deadlocks_are_complete(w):
    """Novelty and greedy search with both on: a plan (replayed valid) exactly when brute
    force finds one, and infeasible otherwise; A* at weight 1 (learned deadlocks on, no
    tunnels) stays optimal in pushes."""
    truth = min_pushes(w)
    for weight in ("novelty", None):
        res = solve_astar(w, budget=Budget(60), weight=weight, learned=True)
        if truth is None:
            assert res.status == rearrange.Status.INFEASIBLE
        else:
            assert res.status == rearrange.Status.SOLVED, res.plan["evidence"]
            assert rearrange.check(w, res)
    res = solve_astar(w, budget=Budget(60), weight=1.0, learned=True)
    if truth is not None:
        assert res.status == rearrange.Status.OPTIMAL and res.plan["n_pushes"] == truth
        assert rearrange.check(w, res)


def _robot_cells(w, anchors):
    taken = set(anchors)
    H, W = w.shape
    return [(r, c) for r in range(H) for c in range(W)
            if not w.walls[r, c] and (r, c) not in taken]


@FAST
@given(tunnel_worlds(max_bodies=3))
def test_a_learned_dead_pattern_has_no_plan_from_any_robot_cell(w):
    table = DeadlockTable(w)
    assert table.applies
    checked = 0
    for c in _reachable(w, limit=600):
        flat = tuple(a[0] * W + a[1] for a in c.anchors)
        for i in range(w.n):
            # as the search asks: the occupancy before body i came (here: from nowhere)
            occ = [-1] * (H * W)
            for j, a in enumerate(flat):
                if j != i:
                    occ[a] = j
            assert table.dead(flat, i, occ, -1) == table.dead(flat, i)
            if table.dead(flat, i) and checked < 3:
                checked += 1
                for robot in _robot_cells(w, c.anchors)[:6]:
                    assert min_pushes(_at(w, Config(robot, c.anchors))) is None, (c, robot)
    event(f"dead patterns checked: {min(checked, 2)}")
    target(float(checked))


def test_a_pattern_the_bound_and_the_freeze_test_miss_is_learned():
    """A box on a goal and one diagonal to it, between walls: no dead square, neither box
    frozen, the matching fine -- yet no plan; the sub-search proves the pair dead, and the
    search cuts the start."""
    board = ["#######",
             "#     #",
             "##*  ##",
             "#@#$  #",
             "#   .##",
             "#######"]
    w = load_grid_push(level_to_instance(board, "pair", labelled=False))
    Wd = w.shape[1]
    flat = tuple(a[0] * Wd + a[1] for a in w.start.anchors)
    robot = w.robot[0] * Wd + w.robot[1]
    h = PushLowerBound(w)
    assert h.terms(flat, robot) is not None
    assert not FreezeTest(w, h).dead(flat, range(w.n), 0, robot)[0]
    assert min_pushes(w) is None
    table = DeadlockTable(w)
    assert table.dead(flat, 1) and table.dead(flat, 0)
    for cell in _robot_cells(w, w.start.anchors):
        assert min_pushes(_at(w, Config(cell, w.start.anchors))) is None
    res = solve_astar(w, budget=Budget(60), weight="novelty", packing=False, learned=True)
    assert res.status == rearrange.Status.INFEASIBLE


def test_tunnel_macros_shorten_the_search_on_a_corridor_level():
    """A box pushed down a one-wide corridor: the run is one step of the search, and the
    plan (replayed) has as few pushes as A*'s."""
    board = ["#####",
             "#@  #",
             "# $ #",
             "## ##",
             "## ##",
             "## ##",
             "## ##",
             "# . #",
             "#####"]
    w = load_grid_push(level_to_instance(board, "corridor", labelled=False))
    on = solve_astar(w, budget=Budget(60), weight="novelty", packing=False)
    off = solve_astar(w, budget=Budget(60), weight="novelty", packing=False, tunnels=False)
    best = solve_astar(w, budget=Budget(60), weight=1.0)
    assert on.stats["tunnel_macros"] > 0 and off.stats["tunnel_macros"] == 0
    assert on.stats["generated"] < off.stats["generated"]
    assert rearrange.check(w, on) and rearrange.check(w, off)
    assert on.plan["n_pushes"] == best.plan["n_pushes"]


@pytest.mark.parametrize("options", [{}, {"learned": True},
                                     {"tunnels": False, "learned": False}])
def test_the_search_with_both_is_deterministic(options):
    board = ["#########",
             "#@ $  . #",
             "### ##  #",
             "#   $ . #",
             "#########"]
    w = load_grid_push(level_to_instance(board, "two", labelled=False))
    plans = [rearrange.solve(w, "astar", weight="novelty", **options).plan["moves"]
             for _ in range(2)]
    assert plans[0] == plans[1] and plans[0]
    assert dataclasses.replace(w) == w
