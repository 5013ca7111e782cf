"""Goal macros along a packing order (solver/push/packing.py), against brute force.

Boards are drawn as structure (a walled board, lists of wall, body, goal and robot cells:
``sokoban_worlds`` of the deadlock tests).  The macros only add successors, so the search
with them finds a plan exactly when brute force does, every plan replays in the checker,
weighted A* stays within its weight of the fewest pushes, and A* at weight 1 runs without
them.
"""
import numpy as np
from hypothesis import HealthCheck, given, settings, target
from oracles.push import min_pushes
from test_push_deadlock import sokoban_worlds

import rearrange
from rearrange.geometry.grid import Body, GridWorld
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance
from rearrange.solver.push.packing import PackingMacros, packing_order, reachable_cells

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


@FAST
@given(sokoban_worlds(max_bodies=3))
def test_with_goal_macros_a_plan_is_found_iff_one_exists(w):
    truth = min_pushes(w)
    for weight in ("novelty", 2.0):
        res = rearrange.solve(w, "astar", weight=weight)
        if truth is None:
            assert res.status == rearrange.Status.INFEASIBLE
            continue
        assert res.status == rearrange.Status.SOLVED, res.plan["evidence"]
        assert rearrange.check(w, res)
        target(float(res.stats["goal_macros"]), label=f"macros at {weight}")
        if weight == 2.0:
            assert res.plan["n_pushes"] <= 2 * truth


@FAST
@given(sokoban_worlds(max_bodies=3))
def test_a_star_at_weight_one_runs_without_goal_macros(w):
    res = rearrange.solve(w, "astar")
    assert res.stats.get("goal_macros", 0) == 0
    if res.status == rearrange.Status.OPTIMAL:
        assert res.plan["n_pushes"] == min_pushes(w) and rearrange.check(w, res)


@FAST
@given(sokoban_worlds(max_bodies=4))
def test_each_goal_of_the_order_can_be_pulled_off_with_the_earlier_ones_filled(w):
    """The order's defining property, checked by brute force: with goals 1..j-1 filled
    (as walls) and the rest empty, a lone body can be pushed onto goal j from a cell off
    the goals that bodies can reach from their starts, by some robot cell: the reverse
    of the retrograde step."""
    p = PackingMacros(w)
    if not p.applies:
        return
    H, W = w.shape
    goals = set(p.order)
    live = reachable_cells(p.walls, H, W, [b.start[0] * W + b.start[1] for b in w.bodies])
    for j, g in enumerate(p.order):
        walls = np.array(w.walls, dtype=bool)
        for f in p.order[:j]:
            walls[divmod(f, W)] = True
        ok = False
        for c in range(H * W):
            if walls.flat[c] or c in goals or c not in live:
                continue
            for r in range(H * W):
                if r == c or walls.flat[r]:
                    continue
                body = Body("A", ((0, 0),), divmod(c, W), divmod(g, W))
                lone = GridWorld(walls, (body,), divmod(r, W), None, 1, ())
                if min_pushes(lone) is not None:
                    ok = True
                    break
            if ok:
                break
        assert ok, (j, divmod(g, W))


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(sokoban_worlds(max_bodies=2))
def test_the_reachable_cells_are_those_brute_force_can_push_a_lone_body_to(w):
    H, W = w.shape
    walls = np.asarray(w.walls, dtype=bool)
    free = [c for c in range(H * W) if not walls.flat[c]]
    starts = [b.start[0] * W + b.start[1] for b in w.bodies]
    got = reachable_cells(walls.ravel(), H, W, starts)

    def pushable(s, c):
        return any(min_pushes(GridWorld(walls, (Body("A", ((0, 0),), divmod(s, W),
                                                     divmod(c, W)),), divmod(r, W),
                                        None, 1, ())) is not None
                   for r in free if r != s)

    assert got == {c for c in free if any(pushable(s, c) for s in starts)}


def test_a_dead_end_corridor_of_goals_is_packed_from_its_far_end():
    board = ["#######",
             "#     #",
             "# $$$ #",
             "#  @  #",
             "###.###",
             "###.###",
             "###.###",
             "#######"]
    w = load_grid_push(level_to_instance(board, "corridor", labelled=False), "corridor")
    W = w.shape[1]
    assert [divmod(g, W) for g in PackingMacros(w).order] == [(6, 3), (5, 3), (4, 3)]
    res = rearrange.solve(w, "astar", weight="novelty")
    assert res.status == rearrange.Status.SOLVED and rearrange.check(w, res)
    assert res.stats["goal_macros"] > 0


def test_the_order_is_none_when_no_goal_can_be_emptied():
    walls = np.ones((3, 3), dtype=bool)
    walls[1, 1] = False  # one goal cell walled in: no body can ever be pulled off it
    assert packing_order(walls.ravel(), 3, 3, [4]) is None


@FAST
@given(sokoban_worlds(max_bodies=3))
def test_a_remembered_failed_macro_search_answers_as_a_fresh_one(w):
    """The memo of exhausted macro searches changes no answer: every reachable state and
    body asked of one PackingMacros, in turn, gets the answer of a new one."""
    from test_push_deadlock import _reachable

    from rearrange.geometry.label import label4

    shared = PackingMacros(w)
    if not shared.applies:
        return
    W = w.shape[1]
    asked = 0
    for c in _reachable(w, limit=300):
        anchors = tuple(a[0] * W + a[1] for a in c.anchors)
        target_goal = shared.next_goal(anchors)
        if target_goal is None:
            continue
        free = ~np.asarray(w.walls, dtype=bool)
        for r, cc in c.anchors:
            free[r, cc] = False
        lab = label4(free)[0].ravel().tolist()
        k = lab[c.robot[0] * W + c.robot[1]]
        for i in range(w.n):
            got = shared.macro(anchors, lab, k, i, target_goal)
            assert got == PackingMacros(w).macro(anchors, lab, k, i, target_goal)
            asked += 1
    target(float(asked))
