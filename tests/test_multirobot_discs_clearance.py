"""One clearance semantics for the disc planner and its executor: a passage is open to a
robot exactly when the planner's Q_R^free (radii inflated, ``geometry.discs``) connects
through it, and then the executor's transits go through it too (the exact path finder of
``geometry.discs_paths``), so the plan replays valid."""
import math

import pytest
from hypothesis import example, given, settings, strategies as st
from shapely.geometry import LineString, Point, box
from shapely.ops import unary_union

import rearrange
from rearrange.geometry.discs import DiscWorld, spaces
from rearrange.geometry.discs_paths import transit_path, visibility_path

R_R = 0.3


def gap_world(width):
    """A room under a wall 0.2 thick with a gap of ``width`` at x = 4; robot 1 starts in
    the strip above the wall, so the tandem push in the room needs it to come through."""
    lo, hi = 4.0 - width / 2, 4.0 + width / 2
    walls = [[[0, 4], [lo, 4], [lo, 4.2], [0, 4.2]], [[hi, 4], [8, 4], [8, 4.2], [hi, 4.2]]]
    return DiscWorld.make([[0, 0], [8, 0], [8, 5], [0, 5]], walls, 0.5, (1.5, 2), (6.5, 2),
                          R_R, robot_starts=[(0.5, 0.5), (1.0, 4.6)], name="gap")


OPEN_AT = 2 * gap_world(1.0).rr  # the inflated diameter: the planner's threshold


@pytest.mark.parametrize("width", [2 * R_R - 1e-3, 2 * R_R, OPEN_AT + 2e-5,
                                   2 * R_R + 0.05])
def test_a_passage_one_robot_wide_is_open_to_planner_and_executor_alike(width):
    w = gap_world(width)
    open_ = len(spaces(w).robot_parts) == 1  # the planner's view of the gap
    assert open_ == (width > OPEN_AT)
    r = rearrange.solve(w, "ftg", time_limit=60)
    if not open_:  # the robot above is cut off: no tandem in the room
        assert r.status is rearrange.Status.INFEASIBLE
        return
    assert r.status is rearrange.Status.SOLVED, r.stats
    assert r.stats.get("exec_repairs", 0) == 0  # no walk had to be given up
    assert rearrange.check(w, r)
    assert min(s["robots"][1][1] for s in r.plan["steps"]) < 4  # it came through


boxes = st.lists(st.tuples(st.integers(0, 5), st.integers(0, 5), st.integers(1, 3),
                           st.integers(1, 3)), min_size=1, max_size=5)


@settings(max_examples=60, deadline=None)
@example([(0, 1, 1, 1), (1, 0, 1, 1)], 0.9, 0.75, 0.9, 0.75, 0.0)  # parts meeting at a corner
@example([(0, 1, 1, 1), (1, 0, 1, 1)], 0.1, 0.0, 0.1, 0.0, 0.0)  # ... and a path through it
@given(boxes, st.floats(0, 1), st.floats(0, 1), st.floats(0, 1), st.floats(0, 1),
       st.sampled_from([0.0, 1e-4, 0.3]))
def test_the_exact_path_finder_connects_exactly_the_points_of_one_component(
        cells, ax, ay, bx, by, shrink):
    """Unions of boxes, shrunk so that boxes meeting at an edge leave a neck from 0 to
    nearly a box wide: a path exists iff both points lie in one part, and it stays in."""
    region = unary_union([box(x, y, x + dx, y + dy) for x, y, dx, dy in cells])
    if shrink:
        region = region.buffer(-shrink / 2, join_style="mitre")
    parts = list(getattr(region, "geoms", [region]))
    parts = [p for p in parts if not p.is_empty and p.area > 0]
    if not parts:
        return
    first, last = parts[0], parts[-1]
    a = first.representative_point() if ax < 0.5 else first.exterior.interpolate(ay, normalized=True)
    b = last.representative_point() if bx < 0.5 else last.exterior.interpolate(by, normalized=True)
    if any(sum(p.distance(q) < 1e-9 for p in parts) > 1 for q in (a, b)):
        return  # a corner two parts share belongs to both: no "which part" to test
    path = visibility_path(region, (a.x, a.y), (b.x, b.y))
    same = first.equals(last)
    assert (path is not None) == same
    if path is not None:
        line = LineString(path) if len(path) > 1 else Point(path[0])
        assert region.buffer(1e-9).covers(line)
        assert path[0] == (a.x, a.y) and path[-1] == (b.x, b.y)
        grid = transit_path(region, (a.x, a.y), (b.x, b.y), 0.25)
        assert grid is not None and math.dist(grid[-1], path[-1]) == 0


#: coordinates in millimetres up to 3 m: degenerate floats (1e-221) say nothing of polygons
MM = st.integers(0, 3000).map(lambda v: v / 1000)


@settings(max_examples=200, deadline=None)
@given(st.lists(st.tuples(MM, MM), min_size=2, max_size=5), st.floats(0.05, 1.0),
       st.floats(0, 1), st.floats(0, 2 * math.pi), st.floats(0, 1))
def test_a_pusher_sweep_holds_every_point_the_disc_covers(points, radius, where, angle, depth):
    """The executor's sweep of a pusher (step in, push, step back), with the radius
    inflated as the planner inflates every radius (``DiscWorld.rr``: its polygons' chords
    then lie outside the true circle), contains every point within ``radius`` of the
    polyline, turns included: a robot parked outside it is clear."""
    from rearrange.geometry.discs import ARC
    from rearrange.solver.multirobot.discs_execute import _swept

    sweep = _swept(points, radius * ARC + 1e-9)
    k = min(int(where * (len(points) - 1)), len(points) - 2)
    a, b = points[k], points[k + 1]
    t = where * (len(points) - 1) - k
    on = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
    inside = Point(on[0] + depth * radius * math.cos(angle),
                   on[1] + depth * radius * math.sin(angle))
    assert LineString(points).distance(inside) <= radius + 1e-9
    assert sweep.covers(inside)


def test_a_robot_parked_by_the_pushers_turn_is_clear_of_them():
    """The two-pusher room with the object moved to the ends of the pair P4 names: the
    fewest-robots plan used to park a robot 0.2 mm inside a pusher's sweep (the polyline
    buffer's simplification), and the replay found them overlapping."""
    import os

    import dataclasses

    w = rearrange.load(os.path.join(os.path.dirname(__file__), "..", "instances",
                                    "multirobot", "discs_two_pushers.json"))
    w = dataclasses.replace(w, object_start=(2.487406, 0.808969),
                            object_goal=(1.012594, 3.191031), robot_starts=None,
                            robot_count=None)
    r = rearrange.solve(w, "min-robots", time_limit=240)
    assert r.status.value in ("solved", "optimal")
    report = rearrange.check(w, r)
    assert report, report


def test_a_robot_waits_in_the_pocket_a_pusher_leaves():
    """The wedge room with the object moved to the ends of the pair P4 names, from the
    instance's robot starts: the first push closes off a pocket in the lower left corner
    where robot 0, a pusher, stands, and robot 2 must wait there.  The executor used to
    find "no room for robot 2 to wait" (the pusher still stood there), and then robots
    left 2 R_R apart by a step back could not start a transit (the buffered discs
    circumscribe the robots)."""
    import dataclasses
    import os

    w = rearrange.load(os.path.join(os.path.dirname(__file__), "..", "instances",
                                    "multirobot", "discs_wedge_corner.json"))
    w = dataclasses.replace(w, object_start=(0.7047774841000212, 2.328892579154424),
                            object_goal=(1.012594, 2.691031))
    r = rearrange.solve(w, "ftg", time_limit=240)
    assert r.status.value == "solved", r.stats.get("execution_error")
    report = rearrange.check(w, r)
    assert report, report
    assert r.plan["robot_count"] == 3
