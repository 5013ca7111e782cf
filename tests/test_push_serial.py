"""The serial planner with parking (solver/push/serial.py), against brute force and the
checker.

It is incomplete and proves nothing, so what is checked is soundness: every plan it
returns replays in the independent checker, it never returns one where brute force
finds none, and ELPLAN uses it as a stage before the composite search only from
``SERIAL_MIN_N`` bodies on (the small mazes keep their plans)."""
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from oracles.push import min_pushes, random_world
from test_push_deadlock import sokoban_worlds

import rearrange
from rearrange.budget import Budget
from rearrange.geometry.maze import FAMILIES, MazeSpec
from rearrange.result import Result, Status
from rearrange.solver.push.generate import generate_maze
from rearrange.solver.push.pushing import body_space, pushable_in, relaxed_pushable
from rearrange.solver.push.serial import SERIAL_MIN_N, SerialPlanner

FAST = settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])


def _serial_result(w, **kw):
    """The serial planner's plan as a Result the checker replays, or None."""
    segs = SerialPlanner(w, Budget(30), **kw).solve()
    if segs is None:
        return None
    moves = "".join(s.moves for s in segs)
    return Result(Status.SOLVED, {"status": "solved", "moves": moves}, {})


@FAST
@given(sokoban_worlds(max_bodies=3))
def test_a_plan_of_one_cell_bodies_replays_and_exists_by_brute_force(w):
    if w.groups:
        assert not SerialPlanner(w, Budget(5)).applies
        return
    res = _serial_result(w)
    if res is not None:
        assert rearrange.check(w, res)
        assert min_pushes(w) is not None


@FAST
@given(st.randoms(use_true_random=False), st.booleans())
def test_a_plan_of_dominoes_with_contact_rules_replays(rng, reroute):
    w = random_world(rng, max_bodies=3, dominoes=True, cof=True)
    res = _serial_result(w, reroute=reroute)
    if res is not None:
        assert rearrange.check(w, res)
        assert min_pushes(w) is not None


def test_random_mazes_of_polyominoes_replay():
    """Generated mazes (Sec. IX's generator): the plans found replay, and some are found."""
    spec = MazeSpec(rows=12, cols=16, movables=6, **FAMILIES["maze"])
    found = 0
    for w in generate_maze(spec, 6, seed=3):
        res = _serial_result(w)
        if res is not None:
            found += 1
            assert rearrange.check(w, res)
    assert found >= 3


def test_elplan_plans_a_crowded_maze_serially_and_the_plan_replays():
    """The experiment's maze of 20 movables #1 (vs_classical: 16 x 24, seed 0): ELPLAN is
    not linear there (its MPG has cycles) and the composite search ran out of memory; the
    serial stage plans it in seconds."""
    spec = MazeSpec(rows=16, cols=24, movables=20, **FAMILIES["maze"])
    w = list(generate_maze(spec, 2, seed=0))[1]
    assert w.n >= SERIAL_MIN_N
    res = rearrange.solve(w, "elplan", time_limit=120)
    assert res.status == Status.SOLVED, res.plan["evidence"]
    assert res.plan["fallback"] == "serial"
    assert res.stats["serial_goal_pushes"] >= w.n
    assert rearrange.check(w, res)
    parks = [s for s in res.plan["segments"] if s["kind"] == "perturb"]
    assert len(res.plan["perturbations"]) == len(parks) > 0
    # home is reached by goal pushes only, which pass the forward check (a parking push
    # skips it): no perturbation of the replayed plan ends where its body belongs
    goals = {b.name: tuple(b.goal) for b in w.bodies}
    assert all(tuple(p["to"]) != goals[p["body"]] for p in res.plan["perturbations"])


def test_small_mazes_skip_the_serial_stage():
    spec = MazeSpec(rows=16, cols=24, movables=6, **FAMILIES["maze"])
    for w in generate_maze(spec, 3, seed=0):
        res = rearrange.solve(w, "elplan", time_limit=60)
        assert "serial_work" not in res.stats
        assert res.plan.get("fallback") != "serial"
        if res.plan.get("moves"):
            assert rearrange.check(w, res)


def test_serial_stage_can_be_switched_off():
    spec = MazeSpec(rows=16, cols=24, movables=20, **FAMILIES["maze"])
    w = list(generate_maze(spec, 2, seed=0))[1]
    res = rearrange.solve(w, "elplan", time_limit=3, serial=False)
    assert "serial_work" not in res.stats and res.plan.get("fallback") != "serial"
    if res:  # only solved results are truthy
        assert rearrange.check(w, res)


def test_same_plan_twice():
    # the crowded maze above: a world the serial planner does plan, so the comparison
    # is of two plans, not of two failures
    spec = MazeSpec(rows=16, cols=24, movables=20, **FAMILIES["maze"])
    w = list(generate_maze(spec, 2, seed=0))[1]
    a, b = _serial_result(w), _serial_result(w)
    assert a is not None and b is not None
    assert a.plan["moves"] == b.plan["moves"]
    assert rearrange.check(w, a)


@FAST
@given(st.randoms(use_true_random=False), st.booleans())
def test_the_relaxed_test_holds_wherever_a_body_is_pushable(rng, cof):
    """relaxed_pushable rules out only searches that fail: on tiny worlds (dominoes,
    contact rules), for every body with the others frozen and every anchor it fits at,
    IsPushable (brute force over its pushing space) implies the relaxation."""
    w = random_world(rng, max_bodies=3, dominoes=True, cof=cof, movable=False)
    W = w.shape[1]
    for i, b in enumerate(w.bodies):
        sp = body_space(w, i)
        goal = [b.goal[0] * W + b.goal[1]]
        for a in range(w.shape[0] * W):
            if sp.can_place(a) and pushable_in(sp, a, goal):
                assert relaxed_pushable(sp, a, goal)


def test_a_goal_in_the_only_doorway_seals_off_the_bodies_beyond_it():
    """_sealed_off: with A at home in the doorway and the robot on the left, B in the
    right room is walled off (walls and bodies at home only); with B on the robot's
    side, or A away from the doorway, it is not."""
    from rearrange.io.grid_push import load_grid_push

    w = load_grid_push({"kind": "grid-push",
                        "map": ["#########", "#...#...#", "#@A....B#", "#...#...#",
                                "#########"],
                        "goal": ["#########", "#...#...#", "#...AB..#", "#...#...#",
                                 "#########"]})
    p = SerialPlanner(w, Budget(5))
    W = w.shape[1]
    a_home, b_right, b_left = 2 * W + 4, 2 * W + 7, 1 * W + 1
    robot = 2 * W + 3
    assert p._sealed_off((a_home, b_right), robot, frozenset({0}))
    assert not p._sealed_off((a_home, b_left), robot, frozenset({0}))
    assert not p._sealed_off((2 * W + 2, b_right), robot, frozenset())


def test_every_body_home_and_the_robot_walled_off_its_goal_ends():
    """A world whose bodies start home but whose robot cannot reach its goal: no step
    exists, and the planner says so (it used to restart for ever)."""
    from rearrange.io.grid_push import load_grid_push

    rows = ["#######", "#@#A..#", "#######"]
    w = load_grid_push({"kind": "grid-push", "map": rows,
                        "goal": ["#######", "# #A.@#", "#######"]})
    assert SerialPlanner(w, Budget(5)).solve() is None


def test_the_stage_keeps_its_counters_when_the_time_runs_out(monkeypatch):
    """The time running out inside the serial stage is a LIMIT for the caller to report,
    with the stage's counters in the result's stats, as when the stage fails."""
    from rearrange.budget import LimitReached
    from rearrange.solver.push import serial

    spec = MazeSpec(rows=16, cols=24, movables=20, **FAMILIES["maze"])
    w = list(generate_maze(spec, 2, seed=0))[1]
    tick = serial.SerialPlanner._tick

    def tick_then_run_out(self, k=1):
        tick(self, k)
        if self.work > 5:
            raise LimitReached("time", "serial planner")

    monkeypatch.setattr(serial.SerialPlanner, "_tick", tick_then_run_out)
    res = Result(Status.UNKNOWN, {"evidence": []}, {})
    assert serial.serial_stage(w, Budget(60), res, 0.0) is None
    assert res.stats["serial_work"] > 5 and "time_serial" in res.stats
