"""The FTG planner against an independent brute-force search (hypothesis).

On integer worlds (unit robots as the issue asks, and other integer robot sizes too) the
oracle searches (object cell, multiset of robot cells) by unit moves and pushes (``solver.multirobot.bruteforce`` documents why that is the
same question as the continuous model of Sec. 7).  P1 (for a given team and for the best
placement), P2 (from given starts) and P3 (minimum robots) must agree, and every plan the
FTG planner returns must replay in the independent checker.
"""
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

import rearrange

from rearrange.geometry.boxes import BoxWorld
from rearrange.result import Status
from rearrange.solver.multirobot.bruteforce import Oracle
from rearrange.solver.multirobot.optimize import min_robots
from rearrange.solver.multirobot.planner import exist, synthesize

CAP = 3


@st.composite
def integer_worlds(draw, with_starts=False):
    w, h = draw(st.integers(4, 7)), draw(st.integers(3, 6))
    size = draw(st.sampled_from([(1, 1), (1, 1), (2, 1), (1, 2), (2, 2)]))
    robot = draw(st.sampled_from([(1, 1), (1, 1), (1, 1), (2, 1), (1, 2), (2, 2)]))
    obs = []
    for _ in range(draw(st.integers(0, 4))):
        x, y = draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1))
        obs.append((x, y, x + draw(st.integers(1, 2)), y + draw(st.integers(1, 2))))
    base = BoxWorld((0, 0, w, h), tuple(obs), size, (0, 0), None, robot)
    spots = sorted(Oracle(base).objects)
    if len(spots) < 2:
        spots = spots * 2 or [(0, 0), (0, 0)]
    start = draw(st.sampled_from(spots))
    goal = draw(st.sampled_from([g for g in spots if g != start] or spots))
    starts = None
    if with_starts:
        o = Oracle(BoxWorld((0, 0, w, h), tuple(obs), size, start, goal, robot))
        cells = sorted(o.free(start)) if spots[0] in o.objects else []
        n = draw(st.integers(1, 2))
        starts = tuple(draw(st.sampled_from(cells)) for _ in range(n)) if cells else None
    return BoxWorld((0, 0, w, h), tuple(obs), size, start, goal, robot,
                    robot_count=len(starts) if starts else None, robot_starts=starts)


@st.composite
def corridor_worlds(draw, with_starts=False):
    """Mazes of unit corridors carved by a random walk: turning a corner in a corridor
    needs a robot already waiting in the other branch, so these need several robots."""
    w, h = draw(st.integers(4, 6)), draw(st.integers(4, 6))
    cell = (draw(st.integers(0, w - 1)), draw(st.integers(0, h - 1)))
    carved = {cell}
    for _ in range(draw(st.integers(1, 3))):  # several walks from carved cells: loops
        cell = draw(st.sampled_from(sorted(carved)))
        for d in draw(st.lists(st.sampled_from([(1, 0), (-1, 0), (0, 1), (0, -1)]),
                               min_size=3, max_size=14)):
            nxt = (cell[0] + d[0], cell[1] + d[1])
            if 0 <= nxt[0] < w and 0 <= nxt[1] < h:
                cell = nxt
                carved.add(cell)
    obs = tuple((x, y, x + 1, y + 1) for x in range(w) for y in range(h)
                if (x, y) not in carved)
    spots = sorted(carved)
    start = draw(st.sampled_from(spots))
    goal = draw(st.sampled_from([g for g in spots if g != start] or spots))
    starts = None
    cells = [c for c in spots if c != start]
    if with_starts and cells:
        starts = tuple(draw(st.lists(st.sampled_from(cells), min_size=1, max_size=3)))
    return BoxWorld((0, 0, w, h), obs, (1, 1), start, goal, (1, 1),
                    robot_count=len(starts) if starts else None, robot_starts=starts)


def _usable(world):
    o = Oracle(world)
    return tuple(world.object_start) in o.objects and tuple(world.object_goal) in o.objects


SETTINGS = dict(max_examples=40, deadline=None,
                suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def check_min_robots(world):
    if not _usable(world):
        return
    expected = Oracle(world).min_robots(CAP)
    result = min_robots(world)
    got = result.plan["min_robots"] if result.plan else None
    if expected == "more":
        assert got is None or got > CAP
    else:
        assert got == expected
        assert rearrange.check(world, result)


@settings(**dict(SETTINGS, max_examples=25))
@given(st.one_of(integer_worlds(), corridor_worlds()))
def test_min_robots_matches_brute_force(world):
    check_min_robots(world)


@pytest.mark.slow
@settings(**dict(SETTINGS, max_examples=400))
@given(st.one_of(integer_worlds(), corridor_worlds()))
def test_min_robots_matches_brute_force_many(world):
    check_min_robots(world)


@settings(**SETTINGS)
@given(st.one_of(integer_worlds(), corridor_worlds()), st.integers(1, 3))
def test_existence_for_a_team_matches_brute_force(world, n):
    if not _usable(world):
        return
    expected = Oracle(world).reachable(n)
    result = exist(world, robots=n)
    assert bool(result) == expected
    assert result.status in (Status.SOLVED, Status.INFEASIBLE)
    if result:
        assert result.plan["robot_count"] == n
        assert rearrange.check(world, result)


@settings(**SETTINGS)
@given(st.one_of(integer_worlds(with_starts=True), corridor_worlds(with_starts=True)))
def test_synthesis_from_given_starts_matches_brute_force(world):
    if not _usable(world) or world.robot_starts is None:
        return
    expected = Oracle(world).reachable(len(world.robot_starts), world.robot_starts)
    result = synthesize(world)
    assert bool(result) == expected
    if result:
        report = rearrange.check(world, result)
        assert report, report


@settings(**dict(SETTINGS, max_examples=8))
@given(st.one_of(integer_worlds(), corridor_worlds()))
def test_msr_over_lattice_pairs_matches_brute_force(world):
    check_msr(world, 10)


@pytest.mark.slow
@settings(**dict(SETTINGS, max_examples=100))
@given(st.one_of(integer_worlds(), corridor_worlds()))
def test_msr_over_lattice_pairs_matches_brute_force_many(world):
    check_msr(world, 16)


def check_msr(world, most):
    """P4 against the maximum over all lattice (start, goal) pairs of the oracle's minimum.
    Restricted to lattice positions: the FTG's default MSR also counts positions between
    lattice points, and those can need more robots (a goal half-way along a slot must be
    reached and left by pushes from both sides), which the lattice oracle cannot see."""
    import dataclasses

    from rearrange.solver.multirobot.msr import minimum_sufficient_robots

    spots = sorted(Oracle(world).objects)
    if len(spots) > most:
        return
    best = 0
    for s in spots:
        for g in spots:
            if s != g:
                m = Oracle(dataclasses.replace(world, object_start=s, object_goal=g)) \
                    .min_robots(CAP, max_states=50000)
                assert m is not None
                best = max(best, m) if m != "more" else best
    got = minimum_sufficient_robots(world, points=spots).plan["msr"]
    assert got == best
