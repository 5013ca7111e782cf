"""Push planner core against brute force: PushCPath optimality, IsPushable, precedence
soundness, LPLAN completeness on linear problems, composite search optimality."""
from __future__ import annotations

import dataclasses

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.geometry.grid import GridWorld, replay
from rearrange.io.grid_push import load_grid_push
from rearrange.solver.push.precedence import maximal_precedence_graph
from rearrange.solver.push.pushing import is_pushable, push_c_path

from oracles import WORLDS
from oracles.push import linear_orders, min_pushes, random_world, single_body_costs

SEEDS = WORLDS
FAST = settings(max_examples=60, deadline=None,
                suppress_health_check=[HealthCheck.too_slow])


def world_from(rows, goal, **extra):
    return load_grid_push({"kind": "grid-push", "map": rows, "goal": goal, **extra})


@FAST
@given(SEEDS)
def test_push_c_path_is_lexicographically_optimal(seed):
    """PushCPath's (pushes, moves) equals Dijkstra over (robot, anchor) with the reference
    semantics, and its moves replay to the goal."""
    w = random_world(seed, max_bodies=2, cof=True)
    if w.n == 0:
        return
    i = 0
    ends = single_body_costs(w, i, w.start, w.bodies[i].goal)
    path = push_c_path(w, i, (w.robot, w.bodies[i].start), w.bodies[i].goal)
    if not ends:
        assert path is None
        return
    best = min(ends.values())
    assert path is not None
    assert (path.pushes, len(path.moves)) == best
    single = dataclasses.replace(w, bodies=(w.bodies[0],), robot_goal=None, groups=())
    others = [b for b in w.bodies[1:]]
    # replay with the others as walls: they never move in a single-body path
    walls = w.walls.with_cells(cell for b in others for cell in b.cells(b.start))
    single = dataclasses.replace(single, walls=walls)
    assert replay(single, path.moves), path.moves


@FAST
@given(SEEDS)
def test_is_pushable_matches_brute_force(seed):
    """IsPushable ignores the robot's start: true iff some robot cell can push it home."""
    w = random_world(seed, max_bodies=2, cof=True)
    if w.n == 0:
        return
    b = w.bodies[0]
    H, W = w.shape
    occupied = set()
    for other in w.bodies:
        occupied |= set(other.cells(other.start))
    brute = False
    for r in range(H):
        for c in range(W):
            if w.walls[r, c] or (r, c) in occupied:
                continue
            cfg = dataclasses.replace(w.start, robot=(r, c))
            if single_body_costs(w, 0, cfg, b.goal):
                brute = True
                break
        if brute:
            break
    assert is_pushable(w, 0, b.start, b.goal) == brute


@FAST
@given(SEEDS)
def test_lplan_complete_and_mpg_sound_on_tiny_worlds(seed):
    """Whenever brute force over all permutations and contact choices finds a linear plan,
    LPLAN finds one; no MPG edge contradicts a brute-force linear order."""
    w = random_world(seed, size=6, max_bodies=3)
    orders = linear_orders(w)
    mpg = maximal_precedence_graph(w)
    for order in orders:
        pos = {name: k for k, name in enumerate(order)}
        for u, v in mpg.edges:
            assert pos[u] < pos[v], (order, u, v, mpg[u][v])
    res = rearrange.solve(w, "lplan")
    if orders:
        assert res, (orders, res.plan["evidence"])
        assert tuple(res.plan["order"]) in orders
    if res:
        assert replay(w, res.plan["moves"])


@FAST
@given(SEEDS)
def test_composite_search_is_push_optimal(seed):
    w = random_world(seed, size=5, max_bodies=2)
    truth = min_pushes(w)
    res = rearrange.solve(w, "basic")
    if truth is None:
        assert res.status == rearrange.Status.INFEASIBLE
    else:
        assert res.status == rearrange.Status.OPTIMAL
        assert res.plan["n_pushes"] == truth
        assert replay(w, res.plan["moves"])


@FAST
@given(SEEDS)
def test_every_returned_plan_replays(seed):
    """Any plan any method returns replays legally and reaches the goal; a claimed proof
    of infeasibility agrees with brute force."""
    w = random_world(seed, size=6, max_bodies=3, cof=True)
    res = rearrange.solve(w, "elplan", time_limit=20)
    if res:
        assert rearrange.check(w, res), res.plan["moves"]
    if res.status == rearrange.Status.INFEASIBLE:
        assert min_pushes(w) is None


@settings(max_examples=30, deadline=None)
@given(SEEDS, st.permutations(range(3)))
def test_results_do_not_depend_on_listing_order(seed, perm):
    w = random_world(seed, size=6, max_bodies=3, cof=True)
    if w.n < 3:
        return
    permuted = GridWorld(w.walls, tuple(w.bodies[k] for k in perm), w.robot, w.robot_goal,
                         w.max_chain, ())
    a = rearrange.solve(w, "elplan")
    b = rearrange.solve(permuted, "elplan")
    assert a.status == b.status
    assert a.plan["moves"] == b.plan["moves"]
    assert a.plan["class"] == b.plan["class"]
    if a:
        assert rearrange.check(w, a) and rearrange.check(permuted, b)


def test_interchangeable_group_takes_any_free_goal():
    w = world_from(["#######", "#@A B #", "#     #", "#######"],
                   ["#######", "#   BA#", "#     #", "#######"],
                   interchangeable=[["A", "B"]])
    res = rearrange.solve(w)
    assert res and rearrange.check(w, res)
    # swapping is pointless for similar parts: A takes the nearer goal, then B the other
    assert res.plan["n_pushes"] == 3


def test_mpg_reasons_and_precedence_from_a_dead_end():
    # a dead-end corridor: B's goal lies beyond A's goal, so B must be home first
    w = world_from(["##########", "#    #####", "#@A B    #", "#    #####", "##########"],
                   ["##########", "#    #####", "#      AB#", "#    #####", "##########"])
    mpg = maximal_precedence_graph(w)
    assert mpg.has_edge("B", "A")
    assert any(r["test"] == "goal" for r in mpg["B"]["A"]["reasons"])
    res = rearrange.solve(w)
    assert res and res.plan["order"] == ["B", "A"]
    assert rearrange.check(w, res)


def test_static_trap_is_proved_infeasible():
    # A sits in a corner: it can never leave it
    w = world_from(["######", "#A  @#", "#    #", "######"],
                   ["######", "#    #", "#  A #", "######"])
    res = rearrange.solve(w)
    assert res.status == rearrange.Status.INFEASIBLE
    assert "even with no other body" in res.plan["evidence"][0]
    assert rearrange.solve(w, "basic").status == rearrange.Status.INFEASIBLE


def test_budget_returns_a_status():
    w = random_world(7, size=6, max_bodies=3)
    res = rearrange.solve(w, "lplan", time_limit=0)
    assert res.status == rearrange.Status.LIMIT and res.stats["limit"] == "time"
    assert not res
    with pytest.raises(rearrange.OptionError, match="'max_plan_calls': must be at least 1"):
        rearrange.solve(w, "lplan", max_plan_calls=0)


def test_start_already_at_goal_and_no_bodies():
    w = world_from(["#####", "#@A #", "#####"], ["#####", "#@A #", "#####"])
    res = rearrange.solve(w)
    assert res and res.plan["moves"] == ""
    assert rearrange.check(w, res)
    w = world_from(["#####", "#@  #", "#####"], ["#####", "#  @#", "#####"])
    res = rearrange.solve(w)
    assert res and res.plan["moves"] == "rr"


def test_same_seed_same_plan():
    w = random_world(11, size=6, max_bodies=3, cof=True)
    a = rearrange.solve(w, seed=3)
    b = rearrange.solve(w, seed=3)
    assert a.plan == {**b.plan, "stats": a.plan["stats"]}
    if a:
        assert rearrange.check(w, a)


@pytest.mark.parametrize("jobs", [2])
def test_parallel_mpg_equals_serial(jobs):
    w = random_world(5, size=6, max_bodies=3)
    a = maximal_precedence_graph(w)
    b = maximal_precedence_graph(w, jobs=jobs)
    assert sorted(a.edges) == sorted(b.edges)


@FAST
@given(SEEDS)
def test_flat_class_agrees_with_brute_force(seed):
    """'flat' is claimed only when every permutation works (Def. 2), checked by brute force."""
    import math

    w = random_world(seed, size=6 + seed.randint(0, 1), max_bodies=3)
    res = rearrange.solve(w, "elplan")
    orders = linear_orders(w)
    if res.plan["class"] == "flat":
        assert len(orders) == math.factorial(w.n)
    if res.plan["class"] in ("linear", "flat"):
        assert orders


@FAST
@given(SEEDS)
def test_astar_pushability_equals_bfs(seed):
    """IsPushable by A* with the static heuristic answers exactly as the plain BFS."""
    from rearrange.solver.push.pushing import push_heuristic, pushable_in
    from rearrange.solver.push.space import PushSpace, frozen_blocked

    w = random_world(seed, size=7, max_bodies=3, cof=True)
    for j in range(w.n):
        static = PushSpace(frozen_blocked(w, [None] * w.n, j), w.bodies[j])
        goals = [static.flat(w.bodies[j].goal)]
        h = push_heuristic(static, goals)
        sp = PushSpace(frozen_blocked(w, w.start.anchors, j), w.bodies[j])
        a0 = sp.flat(w.bodies[j].start)
        assert pushable_in(sp, a0, goals, h) == pushable_in(sp, a0, goals)


@FAST
@given(SEEDS)
def test_relaxed_infeasibility_is_sound(seed):
    """A proof from the delete relaxation is never wrong: brute force finds no plan."""
    from rearrange.solver.push.relaxed import relaxed_infeasibility

    w = random_world(seed, size=5 + seed.randint(0, 1), max_bodies=3, cof=True,
                     movable=seed.randint(0, 2) != 0)
    if relaxed_infeasibility(w):
        assert min_pushes(w) is None


@FAST
@given(SEEDS)
def test_relaxed_reach_equals_the_fixpoint_on_sets(seed):
    """The flat relaxed reachability reaches exactly the facts of the set-based oracle."""
    from oracles.push import relaxed_reach_sets

    from rearrange.solver.push.relaxed import relaxed_reach

    w = random_world(seed, size=5 + seed.randint(0, 2), max_bodies=3, cof=True,
                     movable=seed.randint(0, 2) != 0)
    assert relaxed_reach(w) == relaxed_reach_sets(w)


def test_relaxed_world_sees_bodies_walling_each_other_in():
    # A and B nose to tail in a one-cell corridor: each alone could be pushed right, but
    # together neither can move (max_chain 1) and the robot never gets between them
    from rearrange.solver.push.planners import static_infeasibility
    from rearrange.solver.push.relaxed import relaxed_infeasibility

    w = world_from(["#########", "#@ AB   #", "#########"],
                   ["#########", "#    AB #", "#########"])
    assert rearrange.solve(w, "basic").status == rearrange.Status.INFEASIBLE
    assert relaxed_infeasibility(w)
    assert "relaxed" in static_infeasibility(w)
    assert rearrange.solve(w).status == rearrange.Status.INFEASIBLE
