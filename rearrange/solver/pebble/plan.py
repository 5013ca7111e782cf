"""Plans as pick-and-place actions with the arm's joint trajectories (the form ``check``
replays; see :mod:`rearrange.geometry.shelf_check`)."""
from __future__ import annotations

import numpy as np


def action_from_path(world, rm, path) -> dict:
    """A :class:`~rearrange.solver.pebble.mcp.ConflictPath` as a plan action."""
    return {"pick": list(world.poses[path.pick]), "place": list(world.poses[path.place]),
            "pick_pose": int(path.pick), "place_pose": int(path.place),
            "reach": rm.q[list(path.reach)].tolist(),
            "transfer": rm.q[list(path.transfer)].tolist(),
            "retract": rm.q[list(path.retract)].tolist()}


def polyline_length(seg) -> float:
    seg = np.asarray(seg, dtype=float)
    return float(np.linalg.norm(np.diff(seg, axis=0), axis=1).sum()) if len(seg) > 1 else 0.0


def plan_length(actions) -> float:
    """Joint-space length of the whole trajectory (radians, summed over segments)."""
    return sum(polyline_length(a[s]) for a in actions for s in ("reach", "transfer", "retract"))
