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

from rearrange.errors import PlanError
from rearrange.geometry.shelf_geom import capsule_disc_hits
from rearrange.result import CheckReport

TOL = 1e-6


def parse_actions(world, plan: dict, source=None) -> list:
    """The plan's actions as ``[(reach, transfer, retract)]`` float arrays (PlanError if the
    file is malformed)."""
    actions = plan.get("actions")
    if not isinstance(actions, list):
        raise PlanError(source, "field 'actions'", "missing or not a list")
    out = []
    n = world.arm.dof
    for i, a in enumerate(actions):
        if not isinstance(a, dict):
            raise PlanError(source, f"actions[{i}]", "expected an object")
        segs = []
        for name in ("reach", "transfer", "retract"):
            try:
                arr = np.asarray(a.get(name), dtype=float)
            except (TypeError, ValueError):
                raise PlanError(source, f"actions[{i}].{name}", "expected a list of joint vectors")
            if arr.ndim != 2 or arr.shape[1] != n or len(arr) < 1:
                raise PlanError(source, f"actions[{i}].{name}",
                                f"expected a non-empty list of {n}-joint configurations")
            segs.append(arr)
        out.append(tuple(segs))
    return out


def check_plan(world, plan: dict, source=None, step: float | None = None) -> CheckReport:
    actions = parse_actions(world, plan, source)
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
            why = _replay(world, seg, held, discs, step)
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


def _replay(world, seg, held, discs, step) -> str | None:
    """Dense straight-line replay of a polyline with exact geometry."""
    pts = [seg[:1]]
    for a, b in zip(seg[:-1], seg[1:]):
        n = world.steps(a, b, held, step=step)
        t = np.linspace(0.0, 1.0, n + 1)[1:, None]
        pts.append(a + t * (b - a))
    Q = np.concatenate(pts)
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
