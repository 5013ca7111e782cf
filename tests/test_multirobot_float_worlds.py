"""Plans on worlds with arbitrary (non-lattice) coordinates and sizes replay in the
independent checker: the execution model and the exact decomposition agree off the grid."""
import dataclasses

from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.budget import Budget
from rearrange.geometry.boxes import BoxWorld, unit_world
from rearrange.result import Status
from rearrange.solver.multirobot.optimize import min_robots, shortest_path
from rearrange.solver.multirobot.planner import synthesize

tenth = st.integers(0, 90).map(lambda v: v / 10)


@st.composite
def float_worlds(draw):
    w, h = draw(st.integers(40, 90)) / 10, draw(st.integers(30, 70)) / 10
    m = (draw(st.integers(5, 18)) / 10, draw(st.integers(5, 18)) / 10)
    r = (draw(st.integers(4, 12)) / 10, draw(st.integers(4, 12)) / 10)
    obs = []
    for _ in range(draw(st.integers(0, 4))):
        x, y = draw(tenth) % w, draw(tenth) % h
        x1 = min(w, x + draw(st.integers(3, 25)) / 10)
        y1 = min(h, y + draw(st.integers(3, 25)) / 10)
        if x1 > x and y1 > y:
            obs.append((x, y, x1, y1))
    uw = unit_world(BoxWorld((0, 0, w, h), tuple(obs), m, (0, 0), None, r))
    spots = [(x / 10, y / 10) for x in range(0, int((w - m[0]) * 10) + 1, 3)
             for y in range(0, int((h - m[1]) * 10) + 1, 3)
             if uw.object_free(uw.point((x / 10, y / 10)))]
    if len(spots) < 2:
        return None
    s = draw(st.sampled_from(spots))
    g = draw(st.sampled_from([p for p in spots if p != s]))
    cells = [(x / 10, y / 10) for x in range(0, int((w - r[0]) * 10) + 1, 3)
             for y in range(0, int((h - r[1]) * 10) + 1, 3)
             if uw.robot_free(uw.point((x / 10, y / 10)), uw.point(s))]
    starts = tuple(draw(st.lists(st.sampled_from(cells), min_size=1, max_size=3))) \
        if cells else None
    return BoxWorld((0, 0, w, h), tuple(obs), m, s, g, r,
                    robot_count=len(starts) if starts else None, robot_starts=starts)


@settings(max_examples=10, deadline=None,
          suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])
@given(float_worlds())
def test_plans_replay_off_the_lattice(world):
    if world is None:
        return
    results = [synthesize(world, budget=Budget(30)), min_robots(world, budget=Budget(30)),
               shortest_path(world, budget=Budget(30))]
    # P3 places its robots itself: its plans are plans for the world without fixed starts
    free = dataclasses.replace(world, robot_starts=None, robot_count=None)
    for r, w in zip(results, (world, free, free)):
        assert r.status in (Status.SOLVED, Status.OPTIMAL, Status.INFEASIBLE)
        if r:
            report = rearrange.check(w, r)
            assert report, report
    # P3 is never worse than the team P2 was given, and never needs more than P2 used
    if results[0] and results[1]:
        assert results[1].plan["min_robots"] <= len(world.robot_starts)
    assert bool(results[1]) == bool(results[2])
