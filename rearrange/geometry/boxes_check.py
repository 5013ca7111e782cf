"""Independent replay of a multirobot box-world plan (``rearrange check``).

Shares nothing with the planner but the instance: it re-derives every collision with
shapely in world coordinates.  It receives a plan parsed by :mod:`rearrange.io` (every
number finite, every index in range) and holds the planner to the tolerance semantics of
:func:`contact_slack`.  Semantics (Lindzey et al. 2014, Sec. 7): closed boxes,
contact and sliding allowed, no interior overlap deeper than the instance's tolerance; a
*transit* step moves one robot along a polyline with the object still; a *push* step
translates the object along one axis together with one robot that touches the object's
trailing face, face to face with overlap of positive length, the object moving along its
inward contact normal.  Robots do not collide with one another (the paper's
interchangeable robots with packing density not limiting); they never overlap obstacles,
the workspace boundary or the object, and the object never overlaps a robot.
"""
from __future__ import annotations

from shapely.geometry import MultiPoint, box

from rearrange.result import CheckReport


def _swept(b, delta, shrink):
    """The region a box sweeps translating by ``delta`` (convex hull of both ends),
    shrunk by ``shrink`` so that contact is not overlap."""
    x0, y0, x1, y1 = b[0] + shrink, b[1] + shrink, b[2] - shrink, b[3] - shrink
    pts = []
    for dx, dy in ((0, 0), delta):
        pts += [(x0 + dx, y0 + dy), (x1 + dx, y0 + dy), (x0 + dx, y1 + dy), (x1 + dx, y1 + dy)]
    return MultiPoint(pts).convex_hull


def contact_slack(world) -> float:
    """How deep two boxes may overlap and still be in contact: one ``tolerance``.

    The planner snaps every coordinate to a grid of pitch ``tolerance`` (half a pitch at
    most each way), so a position it computes touches an obstacle up to one tolerance
    deep; the checker allows exactly that, and coordinates closer than it are equal.  The
    loader refuses sizes below ten tolerances, so the allowance never swallows a body
    (docs/input_limits.md).  The factor above 1 absorbs rounding in the last bit."""
    return world.tolerance * (1 + 1e-6)


def replay(world, robots_start, steps, budget=None) -> CheckReport:
    """Replay parsed ``steps`` (:func:`rearrange.io.multirobot.parse_plan`) from
    ``robots_start`` in ``world``: valid, or the first illegal step.

    What the instance fixes the plan cannot choose: with ``robots.start`` in the instance
    the plan starts there, whatever its ``placement`` says; with only ``robots.count`` the
    plan places at most that many robots (the others stay out of its way)."""
    robots = [tuple(p) for p in robots_start]
    tol = contact_slack(world)
    if world.robot_starts is not None:
        if len(robots) != len(world.robot_starts) or any(
                abs(a[0] - b[0]) > tol or abs(a[1] - b[1]) > tol
                for a, b in zip(robots, world.robot_starts)):
            return CheckReport(False, None, "robots_start differs from the instance's "
                                            "starts (the instance fixes them)")
    elif world.robot_count is not None and len(robots) > world.robot_count:
        return CheckReport(False, None, f"instance has {world.robot_count} robots, the plan "
                                        f"places {len(robots)}")
    wr, hr = world.robot_size
    wm, hm = world.object_size
    x0, y0, x1, y1 = world.workspace
    big = max(x1 - x0, y1 - y0) + 1.0
    walls = [box(x0 - big, y0 - big, x0, y1 + big), box(x1, y0 - big, x1 + big, y1 + big),
             box(x0 - big, y0 - big, x1 + big, y0), box(x0 - big, y1, x1 + big, y1 + big)]
    obstacles = [box(*o) for o in world.obstacles] + walls
    q = tuple(world.object_start)

    def rbox(p):
        return (p[0], p[1], p[0] + wr, p[1] + hr)

    def obox(p):
        return (p[0], p[1], p[0] + wm, p[1] + hm)

    def clear(region, also=()):
        return not any(region.intersects(o) for o in list(obstacles) + list(also))

    for r, p in enumerate(robots):
        if not clear(_swept(rbox(p), (0, 0), tol), [box(*obox(q))]):
            return CheckReport(False, None, f"robot {r} starts in collision")
    for n, st in enumerate(steps):
        if budget is not None:
            budget.check("check")
        report = _step(st, n, robots, q, world, tol, clear, rbox, obox,
                       budget.tick if budget is not None else None)
        if isinstance(report, CheckReport):
            return report
        q = report
    goal = world.object_goal
    if goal is not None and max(abs(q[0] - goal[0]), abs(q[1] - goal[1])) > tol:
        return CheckReport(False, len(steps), f"object ends at {list(q)}, not at the goal")
    return CheckReport(True)


def _step(st, n, robots, q, world, tol, clear, rbox, obox, budget_tick=None):
    """Replay one parsed step in place; returns the object's new position or a failing
    report."""
    kind, r, arg = st
    if kind == "transit":
        path = arg
        if max(abs(path[0][0] - robots[r][0]),
                           abs(path[0][1] - robots[r][1])) > tol:
            return CheckReport(False, n, f"robot {r}'s path does not start where it is")
        for a, b in zip(path, path[1:]):
            if budget_tick is not None:
                budget_tick("check")
            if not clear(_swept(rbox(a), (b[0] - a[0], b[1] - a[1]), tol),
                         [box(*obox(q))]):
                return CheckReport(False, n, f"robot {r} collides moving {a} -> {b}")
        robots[r] = path[-1]
        return q
    else:
        to = arg
        delta = (to[0] - q[0], to[1] - q[1])
        if (abs(delta[0]) > tol) == (abs(delta[1]) > tol):
            return CheckReport(False, n, "a push moves the object along exactly one axis")
        message = _contact(robots[r], q, delta, world, tol)
        if message:
            return CheckReport(False, n, f"robot {r} cannot push: {message}")
        others = [box(*rbox(p)).buffer(-tol, join_style=2)
                  for k, p in enumerate(robots) if k != r]
        if not clear(_swept(obox(q), delta, tol), [o for o in others if not o.is_empty]):
            return CheckReport(False, n, "the object collides while pushed")
        if not clear(_swept(rbox(robots[r]), delta, tol)):
            return CheckReport(False, n, f"pushing robot {r} collides")
        robots[r] = (robots[r][0] + delta[0], robots[r][1] + delta[1])
        return to


def _contact(p, q, delta, world, tol) -> str:
    """'' if a robot at ``p`` touches the trailing face of the object at ``q`` face to
    face with positive overlap, for a push by ``delta``."""
    wr, hr = world.robot_size
    wm, hm = world.object_size
    if abs(delta[0]) > tol:
        face = q[0] - wr if delta[0] > 0 else q[0] + wm
        if abs(p[0] - face) > tol:
            return "not on the trailing face"
        overlap = min(p[1] + hr, q[1] + hm) - max(p[1], q[1])
    else:
        face = q[1] - hr if delta[1] > 0 else q[1] + hm
        if abs(p[1] - face) > tol:
            return "not on the trailing face"
        overlap = min(p[0] + wr, q[0] + wm) - max(p[0], q[0])
    return "" if overlap > tol else "contact of zero length"
