"""The independent checker of pebble-arm plans: replays the joint trajectory densely in its own
PyBullet world with the exact geometry (no margin), the cylinders where they currently stand.

A plan is a list of pick-and-place actions, each three joint-space polylines (radians):
``reach`` (empty hand, ends grasping a cylinder), ``transfer`` (carrying it, ends placing it)
and ``retract`` (empty hand); each starts where the previous one ended, the first at q_s and
the last ends at q_s.  Checked, at samples no farther apart than half the instance's
resolution of arm motion:

- joint limits; no contact of the arm with the shelf, the obstacles or a standing cylinder;
  no contact of the palm with the base's links;
- a grasp: the tool point at a standing cylinder's centre, the approach horizontal and the
  fingers closing across its axis; from then on the cylinder moves rigidly with the tool
  frame (the transform measured at the grasp), touching neither the shelf nor another
  cylinder, its lowest point not below the board (resting contact within ``REST_TOL``);
- a placement: the carried cylinder upright on a stable pose of the instance, on the board
  and clear of the other cylinders;
- the final arrangement equals the goal as a set (the objects are unlabelled).
"""
from __future__ import annotations

import numpy as np

from rearrange.errors import PlanError
from rearrange.geometry.arm_scene import quat_matrix
from rearrange.result import CheckReport

TOL = 1e-3          # metres: tool point to cylinder centre, placed centre to stable pose
ANGLE_TOL = 1e-3    # radians: upright cylinder, horizontal approach


def parse_actions(world, plan: dict, source=None) -> list:
    actions = plan.get("actions")
    if not isinstance(actions, list):
        raise PlanError(source, "field 'actions'", "missing or not a list")
    n = world.dof
    out = []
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
            if not np.all(np.isfinite(arr)):
                raise PlanError(source, f"actions[{i}].{name}", "non-finite joint value")
            segs.append(arr)
        out.append(tuple(segs))
    return out


class _Replay:
    def __init__(self, world):
        self.world = world
        self.sc = world.scene_for([])
        self.bodies = self.sc.add_cylinders(world.k)
        self.objects = []            # [(body, centre (3,))] standing
        self.free_bodies = list(self.bodies)
        self.held = None             # (rel_pos, rel_orn) while carrying
        for i in world.start:
            self.stand(world.pose_xyz(world.poses[i]))

    def stand(self, centre):
        body = self.free_bodies.pop()
        self.sc.pb.resetBasePositionAndOrientation(body, list(centre), [0, 0, 0, 1],
                                                   physicsClientId=self.sc.cid)
        self.objects.append((body, np.asarray(centre, dtype=float)))

    def problem(self, q) -> str | None:
        sc = self.sc
        if not sc.within_limits(q):
            return "outside the joint limits"
        sc.set_q(q)
        if sc.touching(sc.robot, sc.static):
            return "the arm touches the shelf or an obstacle"
        for b in sc.base_links:
            if sc.touching(sc.robot, sc.robot, linkIndexA=sc.palm, linkIndexB=b):
                return "the hand touches the arm's base"
        for body, c in self.objects:
            if sc.touching(sc.robot, body):
                return f"the arm touches the cylinder at ({c[0]:.4f}, {c[1]:.4f})"
        if self.held is not None:
            pos, orn = sc.place_held(q, self.held[1], self.held[0])
            if any(p[4] != sc.board_link for p in sc.pb.getClosestPoints(
                    sc.held, sc.static, 0.0, physicsClientId=sc.cid)):
                return "the carried cylinder touches the shelf or an obstacle"
            if sc.below_board(pos, orn):
                return "the carried cylinder goes through the board"
            for body, c in self.objects:
                if sc.touching(sc.held, body):
                    return f"the carried cylinder touches the one at ({c[0]:.4f}, {c[1]:.4f})"
        return None

    def grasp(self, q) -> str | None:
        sc = self.sc
        tool, R = sc.tool_pose(q)
        if abs(R[2, 2]) > ANGLE_TOL:
            return "the approach is not horizontal"
        for j, (body, c) in enumerate(self.objects):
            if np.linalg.norm(tool - c) <= TOL:
                if abs(R[2, 0]) < 1 - ANGLE_TOL:
                    return "the fingers do not close across the cylinder's axis"
                inv_p, inv_o = sc.pb.invertTransform(tool.tolist(), _quat(sc, q))
                self.held = sc.pb.multiplyTransforms(inv_p, inv_o, c.tolist(), [0, 0, 0, 1])
                self.objects.pop(j)
                self.free_bodies.append(body)
                sc.pb.resetBasePositionAndOrientation(body, [0, 0, -10], [0, 0, 0, 1],
                                                      physicsClientId=sc.cid)
                return None
        return f"no cylinder between the fingers at ({tool[0]:.4f}, {tool[1]:.4f}, {tool[2]:.4f})"

    def place(self, q) -> str | None:
        w, sc = self.world, self.sc
        pos, orn = sc.place_held(q, self.held[1], self.held[0])
        pos = np.asarray(pos)
        if abs(quat_matrix(orn)[2, 2]) < 1 - ANGLE_TOL:
            return "the cylinder is not upright"
        target = [np.asarray(w.pose_xyz(p)) for p in w.poses]
        if not any(np.linalg.norm(pos - t) <= TOL for t in target):
            return f"({pos[0]:.4f}, {pos[1]:.4f}, {pos[2]:.4f}) is not a stable pose"
        why = w.disc_problem(pos[:2])
        if why:
            return why
        for _, c in self.objects:
            if np.hypot(*(c[:2] - pos[:2])) < 2 * w.radius - 1e-9:
                return f"overlaps the cylinder at ({c[0]:.4f}, {c[1]:.4f})"
        self.held = None
        self.stand(pos)
        return None


def _quat(sc, q):
    sc.set_q(q)
    return sc.pb.getLinkState(sc.robot, sc.tool, computeForwardKinematics=True,
                              physicsClientId=sc.cid)[5]


def check_plan(world, plan: dict, source=None, step: float | None = None,
               budget=None) -> CheckReport:
    """Replay the plan densely (steps of ``step``, default half the model's resolution);
    ``budget`` (a :class:`~rearrange.budget.Budget`) is checked at every configuration, a
    physics query each, and raises ``LimitReached`` when it runs out."""
    actions = parse_actions(world, plan, source)
    step = world.resolution / 2 if step is None else step
    rp = _Replay(world)
    q = np.asarray(world.safe, dtype=float)
    why = rp.problem(q)
    if why:
        return CheckReport(False, 0, f"the safe configuration: {why}")
    for i, (reach, transfer, retract) in enumerate(actions):
        for name, seg in (("reach", reach), ("transfer", transfer), ("retract", retract)):
            if np.abs(seg[0] - q).max() > 1e-6:
                return CheckReport(False, i, f"{name} does not start where the arm is")
            if name == "transfer":
                why = rp.grasp(seg[0])
                if why:
                    return CheckReport(False, i, f"grasp: {why}")
            if name == "retract":
                why = rp.place(seg[0])
                if why:
                    return CheckReport(False, i, f"placement: {why}")
            for a, b in zip(seg[:-1], seg[1:]):
                n = world.steps(a, b, name == "transfer", step=step)
                for t in np.linspace(0.0, 1.0, n + 1)[1:]:
                    if budget is not None:
                        budget.check("check")
                    why = rp.problem(a + t * (b - a))
                    if why:
                        return CheckReport(False, i, f"{name}: {why} at configuration "
                                                     f"{np.round(a + t * (b - a), 4).tolist()}")
            if len(seg) == 1:
                why = rp.problem(seg[0])
                if why:
                    return CheckReport(False, i, f"{name}: {why}")
            q = seg[-1]
    if np.abs(q - np.asarray(world.safe)).max() > 1e-6:
        return CheckReport(False, len(actions), "the arm does not end at the safe configuration")
    left = [c for _, c in rp.objects]
    for g in world.goal:
        t = np.asarray(world.pose_xyz(world.poses[g]))
        hit = [j for j, c in enumerate(left) if np.linalg.norm(c - t) <= TOL]
        if not hit:
            return CheckReport(False, len(actions),
                               f"final arrangement misses the goal pose ({t[0]:g}, {t[1]:g})")
        left.pop(hit[0])
    return CheckReport(True)
