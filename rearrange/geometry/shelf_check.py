"""The independent checker of pebble-shelf plans: replays the arm's joint trajectories densely
with the exact geometry (no margin) against the shelf, the obstacles and the discs where they
currently stand, and checks every grasp and placement and the final arrangement.

A plan is a list of pick-and-place *actions*, each three joint-space polylines (radians):
``reach`` (empty hand, ends grasping a disc), ``transfer`` (carrying it, ends placing it on a
stable pose), ``retract`` (empty hand).  Each polyline starts where the previous one ended; the
plan starts and ends at the safe configuration q_s.  Straight joint-space motion between the
listed configurations is replayed with no point of the arm moving more than ``step`` between
checks.  The final arrangement must equal the goal as a set (the objects are unlabelled).
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.shelf_geom import capsule_disc_hits
from rearrange.result import CheckReport

TOL = 1e-6


#: Configurations replayed at once: memory stays bounded however long an edge is.
CHUNK = 4096


def replay(world, actions, budget=None, step: float | None = None) -> CheckReport:
    """Replay parsed ``actions`` (:func:`rearrange.io.pebble.parse_actions`: a list of
    ``(reach, transfer, retract)`` float arrays) from the safe configuration."""
    step = world.margin / 4 if step is None else step
    discs = [tuple(world.poses[i]) for i in world.start]
    q = np.asarray(world.safe, dtype=float)
    for i, (reach, transfer, retract) in enumerate(actions):
        for name, seg, held in (("reach", reach, False), ("transfer", transfer, True),
                                ("retract", retract, False)):
            if np.abs(seg[0] - q).max() > TOL:
                return CheckReport(False, i, f"{name} does not start where the arm is")
            if name == "transfer":
                g = world.arm.grasp_point(seg[0])
                near = [j for j, c in enumerate(discs) if np.hypot(*(np.asarray(c) - g)) <= TOL]
                if not near:
                    return CheckReport(False, i, "grasp: no disc between the fingers at "
                                                 f"({g[0]:.4f}, {g[1]:.4f})")
                discs.pop(near[0])
            if name == "retract":
                g = world.arm.grasp_point(seg[0])
                why = _placement_problem(world, g, discs)
                if why:
                    return CheckReport(False, i, f"placement at ({g[0]:.4f}, {g[1]:.4f}): {why}")
                discs.append(tuple(float(v) for v in g))
            why = _replay(world, seg, held, discs, step, budget)
            if why:
                return CheckReport(False, i, f"{name}: {why}")
            q = seg[-1]
    if np.abs(q - np.asarray(world.safe)).max() > TOL:
        return CheckReport(False, len(actions), "the arm does not end at the safe configuration")
    goal = [np.asarray(world.poses[i]) for i in world.goal]
    left = list(discs)
    for gp in goal:
        hit = [j for j, c in enumerate(left) if np.hypot(*(np.asarray(c) - gp)) <= TOL]
        if not hit:
            return CheckReport(False, len(actions),
                               f"final arrangement misses the goal pose ({gp[0]:g}, {gp[1]:g})")
        left.pop(hit[0])
    return CheckReport(True)


def _placement_problem(world, g, discs) -> str | None:
    if not any(np.hypot(*(np.asarray(p) - g)) <= TOL for p in world.poses):
        return "not a stable pose of the instance"
    why = world.disc_problem(g)
    if why:
        return why
    for c in discs:
        if np.hypot(*(np.asarray(c) - g)) < 2 * world.radius - 1e-9:
            return f"overlaps the disc at ({c[0]:.4f}, {c[1]:.4f})"
    return None


def _replay(world, seg, held, discs, step, budget=None) -> str | None:
    """Dense straight-line replay of a polyline with exact geometry, :data:`CHUNK`
    configurations at a time."""
    why = _replay_points(world, seg[:1], held, discs)
    if why:
        return why
    for a, b in zip(seg[:-1], seg[1:]):
        n = world.steps(a, b, held, step=step)
        for lo in range(1, n + 1, CHUNK):
            if budget is not None:
                budget.check("check")
            t = (np.arange(lo, min(lo + CHUNK, n + 1), dtype=float) / n)[:, None]
            why = _replay_points(world, a + t * (b - a), held, discs)
            if why:
                return why
    return None


def _replay_points(world, Q, held, discs) -> str | None:
    free = world.config_free(Q, held, margin=0.0)
    if not free.all():
        j = int(np.argmin(free))
        what = "a joint limit" if not world.arm.within_limits(Q[j]) else "the shelf or an obstacle"
        return f"hits {what} at configuration {np.round(Q[j], 4).tolist()}"
    if discs:
        a, b, rad = world.arm_capsules(Q, held)
        hit = capsule_disc_hits(a, b, rad, np.asarray(discs, dtype=float), world.radius).any(axis=-2)
        if hit.any():
            j, d = np.argwhere(hit)[0]
            c = discs[int(d)]
            return (f"hits the disc at ({c[0]:.4f}, {c[1]:.4f}) at configuration "
                    f"{np.round(Q[j], 4).tolist()}")
    return None
