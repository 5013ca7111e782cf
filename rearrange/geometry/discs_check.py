"""Independent replay of a disc-world plan (``rearrange check``), with exact distances.

The plan lists positions after each step; bodies move in straight lines between steps.
A step either moves robots alone (a *transit*) or moves the object together with exactly
two robots that translate with it (a *tandem push*, Sec. 7): both in contact with the
object (centre distance R_M + R_R within the tolerance) and the motion direction
a n1 + b n2 with 0 < a, b < 1 for their contact normals.  Throughout every step: no disc
overlaps an obstacle or leaves the workspace (distance from its swept centre segment to
the free space's boundary at least its radius), and no two discs overlap (the least
distance of two linearly moving centres, solved in closed form, at least the sum of
radii).  Touching is not overlapping; the tolerance is the instance's.  This module does
not use the planner's free-space polygons.
"""
from __future__ import annotations

import math

import shapely
from shapely.geometry import LineString, Point

from rearrange.result import CheckReport

#: Largest coordinate magnitude a plan may use (absurd sizes are refused).
MAX_COORD = 1e6


def _closest(a0, a1, b0, b1) -> float:
    """Least distance between points moving linearly a0 -> a1 and b0 -> b1 over [0, 1]."""
    d0 = (a0[0] - b0[0], a0[1] - b0[1])
    dv = (a1[0] - b1[0] - d0[0], a1[1] - b1[1] - d0[1])
    vv = dv[0] ** 2 + dv[1] ** 2
    t = 0.0 if vv == 0 else max(0.0, min(1.0, -(d0[0] * dv[0] + d0[1] * dv[1]) / vv))
    return math.hypot(d0[0] + t * dv[0], d0[1] + t * dv[1])


def check_plan(world, robots_start, steps, budget=None) -> CheckReport:
    """Replay ``steps`` (list of (object, robots)) from ``robots_start``; ``budget`` (a
    :class:`~rearrange.budget.Budget`) is checked at every step, each a few polygon
    queries, and raises ``LimitReached`` when it runs out."""
    from rearrange.geometry.discs import geometry

    ws, obs = geometry(world)
    free = ws.difference(shapely.union_all(obs)) if obs else ws
    walls = free.boundary
    tol = world.tolerance
    rm, rr = world.object_radius, world.robot_radius

    def clear(a, b, r):
        seg = Point(a) if a == b else LineString([a, b])
        return free.covers(seg) and seg.distance(walls) >= r - tol

    q = tuple(world.object_start)
    robots = [tuple(p) for p in robots_start]
    for i, p in enumerate(robots):
        if not clear(p, p, rr):
            return CheckReport(False, None, f"robot {i} starts overlapping an obstacle")
        if math.dist(p, q) < rm + rr - tol:
            return CheckReport(False, None, f"robot {i} starts overlapping the object")
        for j in range(i):
            if math.dist(p, robots[j]) < 2 * rr - tol:
                return CheckReport(False, None, f"robots {j} and {i} start overlapping")
    for n, (q2, robots2) in enumerate(steps):
        if budget is not None:
            budget.check("check")
        q2 = tuple(q2)
        robots2 = [tuple(p) for p in robots2]
        moved = [i for i in range(len(robots)) if robots[i] != robots2[i]]
        if q2 != q:
            if len(moved) != 2:
                return CheckReport(False, n, f"the object moves with {len(moved)} robots "
                                             "moving (a tandem push moves exactly two)")
            delta = (q2[0] - q[0], q2[1] - q[1])
            normals = []
            for i in moved:
                dd = (robots2[i][0] - robots[i][0], robots2[i][1] - robots[i][1])
                if math.dist(dd, delta) > tol:
                    return CheckReport(False, n, f"pusher {i} does not translate with the "
                                                 "object")
                dist = math.dist(q, robots[i])
                if abs(dist - (rm + rr)) > tol:
                    return CheckReport(False, n, f"pusher {i} is not in contact (centre "
                                                 f"distance {dist:.9g}, contact {rm + rr:g})")
                normals.append(((q[0] - robots[i][0]) / dist, (q[1] - robots[i][1]) / dist))
            length = math.hypot(*delta)
            v = (delta[0] / length, delta[1] / length)
            (a1, a2), (b1, b2) = normals
            det = a1 * b2 - a2 * b1
            if abs(det) < 1e-12:
                return CheckReport(False, n, "the pushers' contact normals are parallel")
            a = (v[0] * b2 - v[1] * b1) / det
            b = (a1 * v[1] - a2 * v[0]) / det
            if not (0 < a < 1 and 0 < b < 1):
                return CheckReport(False, n, f"not a tandem push: direction = {a:.4g} n1 + "
                                             f"{b:.4g} n2 needs 0 < a, b < 1")
            if not clear(q, q2, rm):
                return CheckReport(False, n, "the object collides with an obstacle")
        for i in moved:
            if not clear(robots[i], robots2[i], rr):
                return CheckReport(False, n, f"robot {i} collides with an obstacle")
        for i in range(len(robots)):
            if _closest(robots[i], robots2[i], q, q2) < rm + rr - tol:
                return CheckReport(False, n, f"robot {i} overlaps the object")
            for j in range(i):
                if (i in moved or j in moved) and \
                        _closest(robots[i], robots2[i], robots[j], robots2[j]) < 2 * rr - tol:
                    return CheckReport(False, n, f"robots {j} and {i} collide")
        q, robots = q2, robots2
    if world.object_goal is not None and math.dist(q, world.object_goal) > tol:
        return CheckReport(False, None, f"the object ends at {list(q)}, not at the goal "
                                        f"{list(world.object_goal)}")
    return CheckReport(True)
