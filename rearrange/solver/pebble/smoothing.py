"""Smoothing of solution trajectories (Krontiris et al. 2014, Sec. IV-F, Fig. 5).

The plan is a list of pick-and-place actions (reach, transfer, retract polylines).

Phase 1, consecutive identical grasps: when an object is placed and at once picked again with
the same grasp, the retract and reach between are dropped and the two transfers joined; then
symmetric back-and-forth states (``a, b, a``) are removed from every polyline.

Phase 2, standard smoothing: every reach, transfer and retract polyline is shortcut greedily
(from each state, the farthest later state joined by a free straight edge).

Phase 3, intermediate placements: ``o_a: i -> i+1, (others), o_a: i+1 -> i+2`` becomes
``o_a: i -> i+2, (others)`` when the roadmap has a conflict-free path ``i -> i+2`` and the other
actions are free with ``o_a`` on ``i+2`` instead of ``i+1``.

The phases are repeated while they shorten the plan (at most ``rounds`` times), and Phase 2
runs once more at the end.  Smoothing only improves a plan that is valid already, so when
the solve's budget runs out it stops where it is (between two actions' shortcuts, or two
placements' removals) and returns the plan as far as it got, valid at every point.
Every check uses the planner's margin and resolution (the world's
``config_free``, ``pose_hits``, ``steps``) against the objects where they stand.
"""
from __future__ import annotations

from typing import Any

import numpy as np

from rearrange.solver.pebble.plan import action_from_path, plan_length

SEGMENTS = ("reach", "transfer", "retract")


def smooth_plan(world, search, actions, rounds: int = 3, budget=None) -> list:
    actions = [dict(a) for a in actions]
    for _ in range(rounds):
        before = plan_length(actions)
        actions = merge_consecutive_grasps(actions)
        actions = shortcut_segments(world, actions, budget)
        actions = remove_intermediate_placements(world, search, actions, budget)
        actions = merge_consecutive_grasps(actions)
        if plan_length(actions) >= before - 1e-9 or _out_of_time(budget):
            break
    return shortcut_segments(world, actions, budget)


def _out_of_time(budget) -> bool:
    return budget is not None and budget.expired()


def arrangements(world, actions) -> list:
    """The occupied poses before each action (and after the last)."""
    occ = set(world.start)
    out = [frozenset(occ)]
    for a in actions:
        occ = (occ - {a["pick_pose"]}) | {a["place_pose"]}
        out.append(frozenset(occ))
    return out


# ---------------------------------------------------------------------- phase 1
def merge_consecutive_grasps(actions) -> list:
    out: list[dict[str, Any]] = []
    for a in actions:
        prev = out[-1] if out else None
        if prev is not None and prev["place_pose"] == a["pick_pose"] \
                and np.allclose(prev["transfer"][-1], a["transfer"][0]):
            merged = dict(prev)
            merged["transfer"] = prev["transfer"] + a["transfer"][1:]
            merged["retract"] = a["retract"]
            merged["place"], merged["place_pose"] = a["place"], a["place_pose"]
            out[-1] = merged
        else:
            out.append(dict(a))
    for a in out:
        for s in SEGMENTS:
            a[s] = drop_back_and_forth(a[s])
    # a merged move that puts the object back where it was is no move at all
    return [a for a in out if a["pick_pose"] != a["place_pose"]
            or not np.allclose(a["reach"][0], a["retract"][-1])]


def drop_back_and_forth(seg) -> list:
    """Remove symmetric sequences: ``.., a, b, a, ..`` -> ``.., a, ..`` (and repeats)."""
    out = []
    for q in seg:
        out.append(q)
        while len(out) >= 3 and np.allclose(out[-1], out[-3]):
            del out[-2:]
        while len(out) >= 2 and np.allclose(out[-1], out[-2]):
            out.pop()
    return out


# ---------------------------------------------------------------------- phase 2
def edge_free(world, q0, q1, held: bool, occupied) -> bool:
    """A straight joint-space edge is free of the shelf, obstacles and the objects on
    ``occupied`` poses (the planner's margin and resolution)."""
    q0, q1 = np.asarray(q0, float), np.asarray(q1, float)
    n = world.steps(q0, q1, held)
    Q = q0 + np.linspace(0.0, 1.0, n + 1)[:, None] * (q1 - q0)
    if not world.config_free(Q, held).all():
        return False
    occ = sorted(occupied)
    return not occ or not world.pose_hits(Q, held)[:, occ].any()


def shortcut(world, seg, held, occupied) -> list:
    seg = [np.asarray(q, float) for q in seg]
    out, i = [seg[0]], 0
    while i < len(seg) - 1:
        j = len(seg) - 1
        while j > i + 1 and not edge_free(world, seg[i], seg[j], held, occupied):
            j -= 1
        out.append(seg[j])
        i = j
    return [q.tolist() for q in out]


def shortcut_segments(world, actions, budget=None) -> list:
    arr = arrangements(world, actions)
    out = []
    for a, occ in zip(actions, arr):
        a = dict(a)
        if _out_of_time(budget):  # the rest as they are
            out.append(a)
            continue
        p, p2 = a["pick_pose"], a["place_pose"]
        a["reach"] = shortcut(world, a["reach"], False, occ)
        a["transfer"] = shortcut(world, a["transfer"], True, occ - {p, p2})
        a["retract"] = shortcut(world, a["retract"], False, (occ - {p}) | {p2})
        out.append(a)
    return out


# ---------------------------------------------------------------------- phase 3
def _hits_pose(world, a, pose) -> bool:
    """Whether an action's trajectories would hit an object standing on ``pose``."""
    for s, held in (("reach", False), ("transfer", True), ("retract", False)):
        seg = np.asarray(a[s], float)
        pts = [seg[:1]]
        for q0, q1 in zip(seg[:-1], seg[1:]):
            n = world.steps(q0, q1, held)
            pts.append(q0 + np.linspace(0.0, 1.0, n + 1)[1:, None] * (q1 - q0))
        if world.pose_hits(np.concatenate(pts), held)[:, pose].any():
            return True
    return False


def remove_intermediate_placements(world, search, actions, budget=None) -> list:
    actions = list(actions)
    i = 0
    while i < len(actions) and not _out_of_time(budget):
        x = actions[i]
        j = next((j for j in range(i + 1, len(actions))
                  if actions[j]["pick_pose"] == x["place_pose"]), None)
        if j is None:
            i += 1
            continue
        y = actions[j]
        arr = arrangements(world, actions)
        target = y["place_pose"]
        between = actions[i + 1:j]
        clash = any(target in (b["pick_pose"], b["place_pose"]) for b in between) or any(
            any(world.pose_overlap[target, o] for o in arr[m] - {x["place_pose"], x["pick_pose"]})
            for m in range(i + 1, j + 1))
        if clash or any(_hits_pose(world, b, target) for b in between):
            i += 1
            continue
        replace = []
        if target != x["pick_pose"]:
            path = search.free_path(x["pick_pose"], target, arr[i] - {x["pick_pose"]})
            if path is None:
                i += 1
                continue
            replace = [action_from_path(world, search.rm, path)]
        actions = actions[:i] + replace + between + actions[j + 1:]
    return actions
