"""The 3-D shelf world (``kind: "pebble-arm"``): a URDF arm (e.g. the 7-DOF Franka Panda of
``pybullet_data``) in front of a shelf made of boxes, identical upright cylinders on stable
poses of the shelf board, side grasps (Krontiris et al. 2014, Sec. VI-VII).

:class:`ArmWorld` is the immutable instance and the *manipulation model* of
:mod:`rearrange.solver.pebble.model`: grasping configurations of a pose with their transit
*retraction* chain (the open gripper backed off along the approach) and transfer *raised*
chain (the object lifted off the board, then drawn back), static validity of configurations,
which stable poses a configuration hits, the number of samples an edge needs at the world's
resolution, and samples for PRM*.  The planner checks with ``margin`` and samples edges so
that no point of the arm moves more than ``resolution`` (<= ``margin``) between samples, so
the exact geometry never collides between samples.

The shelf opens towards ``-x``: its board is ``[xmin, ymin, xmax, ymax]`` at height ``z``,
with a back wall at ``xmax``, side walls, a top ``clear`` above the board and a cabinet below
it.  Approach angles are yaw angles of the horizontal approach direction (0 = along ``+x``).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


@dataclass(frozen=True)
class ShelfBoxes:
    board: tuple                # [xmin, ymin, xmax, ymax] of the board's free top
    z: float                    # height of the board's top
    clear: float                # free height above the board (the top's underside)
    wall: float = 0.02
    sides: bool = True
    top: bool = True

    def boxes(self) -> list:
        """The shelf as axis-aligned boxes ``(lo, hi)``: board-and-cabinet, back wall, side
        walls, top."""
        x0, y0, x1, y1 = self.board
        t, z, zt = self.wall, self.z, self.z + self.clear
        out = [((x0, y0 - t, 0.0), (x1 + t, y1 + t, z)),
               ((x1, y0 - t, z), (x1 + t, y1 + t, zt + t))]
        if self.sides:
            out += [((x0, y0 - t, z), (x1, y0, zt)), ((x0, y1, z), (x1, y1 + t, zt))]
        if self.top:
            out.append(((x0, y0 - t, zt), (x1 + t, y1 + t, zt + t)))
        return out


@dataclass(frozen=True)
class Robot:
    urdf: str                   # resolved path
    base: tuple
    base_yaw: float             # radians
    joints: tuple | None        # arm joint names (None: the URDF's revolute joints)
    tool_link: str
    fingers: tuple              # ((joint name, open position), ...)


@dataclass(frozen=True, eq=False)
class ArmWorld:
    kind = "pebble-arm"

    robot: Robot
    shelf: ShelfBoxes
    obstacles: tuple            # boxes ((lo), (hi))
    radius: float
    height: float
    safe: tuple                 # q_s (radians)
    poses: tuple                # stable poses (x, y) on the board
    start: tuple
    goal: tuple
    approach_angles: tuple      # radians
    grasp_height: float         # tool point above the board
    retract: float
    retract_levels: int
    lift: float
    margin: float
    resolution: float
    ik_seeds: int
    max_grasps: int = 4          # transition states kept per pose (the first found)
    roadmap: dict = field(default_factory=dict)
    source: str | None = None
    data: dict = field(default_factory=dict, repr=False)

    @property
    def k(self) -> int:
        return len(self.start)

    @cached_property
    def key(self) -> str:
        """Hash of everything the roadmap depends on (not the start and goal), the URDF's
        bytes included."""
        d = {k: v for k, v in self.data.items()
             if k not in ("name", "comment", "start", "goal", "poses")}
        d["stable_poses"] = [list(p) for p in self.poses]
        with open(self.robot.urdf, "rb") as f:
            d["urdf_sha"] = hashlib.sha256(f.read()).hexdigest()
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    # ---------------------------------------------------------------- geometry
    @cached_property
    def pose_array(self) -> np.ndarray:
        return np.asarray(self.poses, dtype=float).reshape(-1, 2)

    def pose_xyz(self, point) -> tuple:
        """Centre of a cylinder standing at ``point`` on the board."""
        return (float(point[0]), float(point[1]), self.shelf.z + self.height / 2)

    @cached_property
    def pose_overlap(self) -> np.ndarray:
        d = np.linalg.norm(self.pose_array[:, None] - self.pose_array[None], axis=-1)
        over = d < 2 * self.radius + self.margin + 1e-9
        np.fill_diagonal(over, False)
        return over

    @cached_property
    def static_boxes(self) -> list:
        return self.shelf.boxes() + [tuple(map(tuple, b)) for b in self.obstacles]

    def scene_for(self, pose_points, visual=False):
        from rearrange.geometry.arm_scene import ArmScene

        r = self.robot
        return ArmScene(r.urdf, r.base, r.base_yaw, r.joints, r.tool_link, dict(r.fingers),
                        self.static_boxes, [self.pose_xyz(p) for p in pose_points],
                        self.radius, self.height, visual=visual)

    @cached_property
    def scene(self):
        """The planner's PyBullet world: the shelf and a cylinder on every stable pose."""
        return self.scene_for(self.poses)

    @property
    def dof(self) -> int:
        return len(self.scene.joints)

    def disc_problem(self, point, margin: float = 0.0) -> str | None:
        """Why a cylinder cannot stand at ``point`` (off the board, in an obstacle), or None."""
        x, y = point
        x0, y0, x1, y1 = self.shelf.board
        r = self.radius + margin + (1e-9 if margin > 0 else -1e-9)
        if not (x0 + r <= x <= x1 - r and y0 + r <= y <= y1 - r):
            return "cylinder not on the shelf board"
        zc = self.shelf.z + self.height / 2
        for lo, hi in self.obstacles:
            dx = max(lo[0] - x, 0, x - hi[0])
            dy = max(lo[1] - y, 0, y - hi[1])
            if math.hypot(dx, dy) < r and lo[2] < zc + self.height / 2 and hi[2] > self.shelf.z:
                return "cylinder overlaps an obstacle"
        if self.shelf.clear < self.height + margin:
            return "cylinder taller than the shelf's clear height"
        return None

    # ---------------------------------------------------------------- manipulation model
    def config_free(self, q, held: bool, margin: float | None = None) -> np.ndarray:
        m = self.margin if margin is None else margin
        q = np.asarray(q, dtype=float)
        flat = q.reshape(-1, q.shape[-1])
        sc = self.scene
        out = np.array([sc.within_limits(c) and not sc.hits_static(c, held, m) for c in flat],
                       dtype=bool)
        return out.reshape(q.shape[:-1])

    def pose_hits(self, q, held: bool, margin: float | None = None) -> np.ndarray:
        m = self.margin if margin is None else margin
        q = np.asarray(q, dtype=float)
        flat = q.reshape(-1, q.shape[-1])
        out = np.zeros((len(flat), len(self.poses)), dtype=bool)
        for i, c in enumerate(flat):
            hit = self.scene.pose_hits(c, held, m)
            if hit:
                out[i, sorted(hit)] = True
        return out.reshape(q.shape[:-1] + (len(self.poses),))

    @cached_property
    def _sweep(self) -> dict:
        return {h: self.scene.sweep_bound(self.safe, h) for h in (False, True)}

    def steps(self, q0, q1, held: bool, step: float | None = None) -> int:
        step = self.resolution if step is None else step
        move = float(np.abs(np.asarray(q1) - np.asarray(q0)) @ self._sweep[bool(held)])
        return max(1, int(math.ceil(move / step)))

    #: how far :meth:`check_edge` looks for clearance (metres): larger steps in free space
    PROBE = 0.05

    def check_edge(self, q0, q1, held: bool, budget=None):
        """Collision-check the straight edge ``q0-q1`` and compute its conflict set:
        ``(ok, hits)``.  Samples advance by the arm's clearance (conservative advancement: no
        point moves farther than the distance to the nearest static body or not-yet-hit pose,
        less the margin) but never by less than ``resolution``, as in fixed-step checking;
        the walk stops at the first collision with the static geometry."""
        sc, m = self.scene, self.margin
        q0, q1 = np.asarray(q0, dtype=float), np.asarray(q1, dtype=float)
        total = float(np.abs(q1 - q0) @ self._sweep[bool(held)])
        t, hits = 0.0, set()
        while True:
            q = q0 + t * (q1 - q0)
            if not sc.within_limits(q):
                return False, hits
            free = sc.clearance_static(q, held, self.PROBE)
            if free <= m:
                return False, hits
            near = sc.pose_distances(q, held, self.PROBE)
            hits |= {p for p, d in near.items() if d <= m}
            free = min([free] + [d for p, d in near.items() if p not in hits])
            if t >= 1.0 or total <= 0:
                return True, hits
            t = min(1.0, t + max(self.resolution, free - m) / total)

    def grasp_rotation(self, phi: float, roll: int) -> np.ndarray:
        """Tool rotation of a side grasp: approach (tool z) horizontal at yaw ``phi``, fingers
        (tool y) horizontal across it, tool x vertical (down for ``roll`` 0, up for 1)."""
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        n = np.array([-math.sin(phi), math.cos(phi), 0.0]) * (1 if roll == 0 else -1)
        return np.column_stack([np.cross(n, u), n, u])

    def ik_seeds_for(self, key) -> list:
        """q_s first, then deterministic random seeds drawn from ``key``."""
        sc = self.scene
        rng = np.random.default_rng(abs(hash(tuple(np.round(key, 6)))) % (2 ** 32))
        return [np.asarray(self.safe)] + [sc.lo + (sc.hi - sc.lo) * rng.random(len(sc.lo))
                                          for _ in range(max(0, self.ik_seeds - 1))]

    @cached_property
    def _grasp_memo(self) -> dict:
        return {}

    def grasps(self, point) -> list:
        key = (round(float(point[0]), 9), round(float(point[1]), 9))
        if key not in self._grasp_memo:
            self._grasp_memo[key] = self._grasps(point)
        return self._grasp_memo[key]

    def _grasps(self, point) -> list:
        """Transition states of a pose (Sec. VI, Fig. 6): ``(q_grasp, retraction chain,
        raised chain)`` per approach angle, hand roll and IK solution.  The retraction chain
        backs the open gripper off by ``retract``, ``2 retract``, ...; the raised chain lifts
        the held cylinder by ``lift`` and then draws it back the same way.  Every state is
        collision-free (the retraction states also clear of the cylinder on ``point``)."""
        point = np.asarray(point, dtype=float)
        c = np.asarray(self.pose_xyz(point))
        c[2] = self.shelf.z + self.grasp_height
        up = np.array([0.0, 0.0, 1.0])
        out = []
        for phi in self.approach_angles:
            u = np.array([math.cos(phi), math.sin(phi), 0.0])
            for roll in (0, 1):
                R = self.grasp_rotation(phi, roll)
                sols = self.scene.ik(c, R, self.ik_seeds_for((*point, phi, roll)))
                for q in sols:
                    if not self._open_free(q, point):
                        continue
                    transit = self._chain(q, [c - lv * self.retract * u
                                              for lv in range(1, self.retract_levels + 1)],
                                          R, lambda r: self._open_free(r, point))
                    raised = self._chain(q, [c + self.lift * up - lv * self.retract * u
                                             for lv in range(self.retract_levels)],
                                         R, lambda r: bool(self.config_free(r, True)))
                    if transit and raised:
                        out.append((q, transit, raised))
                        if len(out) >= self.max_grasps:
                            return out
        return out

    def _chain(self, q, targets, R, ok) -> list:
        chain, prev = [], q
        for t in targets:
            sols = [s for s in self.scene.ik(t, R, [prev]) if ok(s)]
            if not sols:
                break
            prev = sols[0]
            chain.append(prev)
        return chain

    def _open_free(self, q, point) -> bool:
        """Static validity with an empty hand, and the open gripper clear of the cylinder on
        ``point`` (by the margin)."""
        if not self.config_free(q, held=False):
            return False
        i = self._pose_index(point)
        if i is not None:
            return i not in self.scene.pose_hits(q, False, self.margin)
        sc = self.scene_for([point])
        sc.set_q(q)
        return not sc.pose_hits(q, False, self.margin)

    def _pose_index(self, point):
        for i, p in enumerate(self.poses):
            if abs(p[0] - point[0]) < 1e-9 and abs(p[1] - point[1]) < 1e-9:
                return i
        return None

    def sample_configs(self, rng, count: int, held: bool) -> np.ndarray:
        """Free configurations for PRM* (Sec. VI): grasping configurations of a cylinder held
        anywhere in and in front of the shelf, "no longer required to be in a stable pose",
        at heights from the grasp height to the top of the free space."""
        x0, y0, x1, y1 = self.shelf.board
        lo_phi, hi_phi = min(self.approach_angles), max(self.approach_angles)
        z0 = self.shelf.z + self.grasp_height + (self.lift if held else 0.0)
        z1 = self.shelf.z + self.shelf.clear - (self.height - self.grasp_height) - self.margin
        z1 = max(z0, z1)
        out, tries = [], 0
        while len(out) < count and tries < 20 * count + 50:
            tries += 1
            t = np.array([rng.uniform(x0 - 0.25, x1 - self.radius),
                          rng.uniform(y0, y1), rng.uniform(z0, max(z0, z1))])
            R = self.grasp_rotation(rng.uniform(lo_phi, hi_phi), int(rng.integers(2)))
            seeds = [np.asarray(self.safe)]
            sols = self.scene.ik(t, R, seeds)
            if sols and self.config_free(sols[0], held):
                out.append(sols[0])
        return np.asarray(out, dtype=float).reshape(-1, self.dof)
