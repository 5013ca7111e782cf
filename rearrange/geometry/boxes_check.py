"""Independent replay of a multirobot box-world plan (``rearrange check``).

Shares nothing with the planner but the instance: it re-derives every collision with
shapely in world coordinates.  Semantics (Lindzey et al. 2014, Sec. 7): closed boxes,
contact and sliding allowed, no interior overlap (up to the instance's tolerance); a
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


def check_plan(world, plan: dict, source=None) -> CheckReport:
    """Replay ``plan``'s steps in ``world``: valid, or the first illegal step.  A plan that
    is not well formed raises :class:`~rearrange.errors.PlanError` (see
    :func:`rearrange.io.multirobot.parse_plan`)."""
    from rearrange.io.multirobot import parse_plan

    robots, steps = parse_plan(plan, source)
    tol = world.tolerance * 10
    chosen = plan.get("placement") == "chosen"  # P1/P3 plans pick the robots' starts
    if world.robot_starts is not None and not chosen:
        if len(robots) != len(world.robot_starts) or any(
                abs(a[0] - b[0]) > tol or abs(a[1] - b[1]) > tol
                for a, b in zip(robots, world.robot_starts)):
            return CheckReport(False, None, "robots_start differs from the instance's starts")
    elif world.robot_count is not None and len(robots) != world.robot_count and \
            plan.get("question") in ("P1", "P2"):
        return CheckReport(False, None, f"instance has {world.robot_count} robots, plan "
                                        f"{len(robots)}")
    wr, hr = world.robot_size
    wm, hm = world.object_size
    x0, y0, x1, y1 = world.workspace
    walls = [box(x0 - 1e3, y0 - 1e3, x0, y1 + 1e3), box(x1, y0 - 1e3, x1 + 1e3, y1 + 1e3),
             box(x0 - 1e3, y0 - 1e3, x1 + 1e3, y0), box(x0 - 1e3, y1, x1 + 1e3, y1 + 1e3)]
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
        report = _step(st, n, robots, q, world, tol, clear, rbox, obox)
        if isinstance(report, CheckReport):
            return report
        q = report
    goal = world.object_goal
    if goal is not None and max(abs(q[0] - goal[0]), abs(q[1] - goal[1])) > tol:
        return CheckReport(False, len(steps), f"object ends at {list(q)}, not at the goal")
    return CheckReport(True)


def _step(st, n, robots, q, world, tol, clear, rbox, obox):
    """Replay one parsed step in place; returns the object's new position or a failing
    report."""
    kind, r, arg = st
    if kind == "transit":
        path = arg
        if max(abs(path[0][0] - robots[r][0]),
                           abs(path[0][1] - robots[r][1])) > tol:
            return CheckReport(False, n, f"robot {r}'s path does not start where it is")
        for a, b in zip(path, path[1:]):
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
