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
it.  Approach angles are yaw offsets of the horizontal approach from the bearing of the pose seen
from the arm's base (0: straight from the base's side).
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np


#: bump when grasps, retraction chains or edge checks change (part of the roadmap cache key)
MODEL_VERSION = 3


@dataclass(frozen=True)
class ShelfBoxes:
    board: tuple                # [xmin, ymin, xmax, ymax] of the board's free top
    z: float                    # height of the board's top
    clear: float                # free height above the board (the top's underside)
    wall: float = 0.02
    sides: bool = True
    top: bool = True
    cabinet: bool = False       # a solid block under the board (else a board slab on legs)

    def boxes(self) -> list:
        """The shelf as axis-aligned boxes ``(lo, hi)``: the board (a slab ``wall`` thick, or
        a cabinet down to the floor), back wall, side walls, top."""
        x0, y0, x1, y1 = self.board
        t, z, zt = self.wall, self.z, self.z + self.clear
        out = [((x0, y0 - t, 0.0 if self.cabinet else z - t), (x1 + t, y1 + t, z)),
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
    approach_angles: tuple      # radians, offsets from the bearing of the pose from the base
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
             if k not in ("name", "comment", "start", "goal", "poses", "grid")}
        d["stable_poses"] = [list(p) for p in self.poses]
        d["model_version"] = MODEL_VERSION
        # the URDF by its bytes, not by how the file names it (a path or a pybullet_data name)
        d["robot"] = {k: v for k, v in dict(d.get("robot", {})).items() if k != "urdf"}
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
        t = 0.0
        hits: set[int] = set()  # indices of the poses hit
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

    @cached_property
    def _ik_library(self) -> list:
        return []                      # (tool point, yaw, roll, q) of grasps found so far

    def ik_seeds_for(self, key, target=None) -> list:
        """q_s, the grasps already found nearest to ``target`` with the same roll (IK from a
        neighbour's solution converges where a far seed stalls at a joint limit), then
        deterministic random seeds drawn from ``key``."""
        sc = self.scene
        seeds = [np.asarray(self.safe)]
        if target is not None and self._ik_library:
            pos, phi, roll = target
            near = sorted((float(np.linalg.norm(p - pos)) + 0.2 * abs(a - phi), i)
                          for i, (p, a, r, _) in enumerate(self._ik_library) if r == roll)
            seeds += [self._ik_library[i][3] for _, i in near[:2]]
        rng = np.random.default_rng(abs(hash(tuple(np.round(key, 6)))) % (2 ** 32))
        return seeds + [sc.lo + (sc.hi - sc.lo) * rng.random(len(sc.lo))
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
        backs the open gripper off along the approach (:meth:`retract_offsets`); the raised
        chain lifts the held cylinder by ``lift`` and then draws it back the same way.  Every state is
        collision-free (the retraction states also clear of the cylinder on ``point``)."""
        point = np.asarray(point, dtype=float)
        c = np.asarray(self.pose_xyz(point))
        c[2] = self.shelf.z + self.grasp_height
        up = np.array([0.0, 0.0, 1.0])
        out = []
        for offset in self.approach_angles:
            phi = self.bearing(point) + offset
            u = np.array([math.cos(phi), math.sin(phi), 0.0])
            for roll in (0, 1):
                R = self.grasp_rotation(phi, roll)
                seeds = self._approach_seed(c, phi, roll) + self.ik_seeds_for(
                    (*point, phi, roll), (c, phi, roll))
                sols = self.scene.ik(c, R, seeds, rest=self.safe)
                self._ik_library.extend((c, phi, roll, q) for q in sols[:1])
                for q in sols:
                    if not self._open_free(q, point):
                        continue
                    back = self.retract_offsets()
                    transit = self._chain(q, [c - d * u for d in back],
                                          R, lambda r: self._open_free(r, point))
                    raised = self._chain(q, [c + self.lift * up - d * u for d in [0.0] + back[:-1]],
                                         R, lambda r: bool(self.config_free(r, True)))
                    if transit and raised:
                        out.append((q, transit, raised))
                        if len(out) >= self.max_grasps:
                            return out
        return out

    def bearing(self, point) -> float:
        """Yaw of the direction from the arm's base to ``point``: approach angles are offsets
        from it (a side grasp comes roughly from the base's side)."""
        bx, by = self.robot.base[0], self.robot.base[1]
        return math.atan2(point[1] - by, point[0] - bx)

    def _approach_seed(self, c, phi, roll, step: float = 0.06) -> list:
        """An IK seed by continuation: from q_s, slide the tool in ``step`` increments along
        a straight line to a point in front of the shelf on the approach line (turning its
        yaw to the approach's), then in to ``c``, each IK solved from the last solution; the
        arm then enters the shelf the way the approach does, where a far seed lands on a
        branch whose elbow or forearm crosses the board, or stalls at a joint limit."""
        sc = self.scene
        q = np.asarray(self.safe, dtype=float).copy()
        p_s, R_s = sc.tool_pose(q)
        if (1 if R_s[2, 0] > 0 else 0) != roll:          # the other roll: turn the wrist
            q[-1] += -math.pi if q[-1] > 0 else math.pi
            if not sc.within_limits(q):
                return []
        u = np.array([math.cos(phi), math.sin(phi), 0.0])
        x0 = self.shelf.board[0]
        depth = (float(c[0] - x0) / u[0] if u[0] > 0.1 else 0.0) + 0.06
        front = c - depth * u
        yaw_s = math.atan2(R_s[1, 2], R_s[0, 2])
        legs = []
        n1 = max(1, int(math.ceil(np.linalg.norm(front - p_s) / step)))
        legs += [(p_s + (front - p_s) * i / n1, yaw_s + (phi - yaw_s) * i / n1)
                 for i in range(1, n1 + 1)]
        n2 = max(1, int(math.ceil(depth / step)))
        legs += [(front + (c - front) * i / n2, phi) for i in range(1, n2 + 1)]
        for target, yaw in legs:
            sols = sc.ik(target, self.grasp_rotation(yaw, roll), [q])
            if not sols:
                return []
            q = sols[0]
        return [q]

    def retract_offsets(self) -> list:
        """How far each retraction state backs off: the first steps short (a straight joint
        line between IK solutions bows sideways, by about the square of its length, and the
        open fingers clear the cylinder by little), then ``retract`` apart."""
        r, n = self.retract, self.retract_levels
        out = [r / 4, r / 2][:n]
        return out + [r * i for i in range(1, n - len(out) + 1)]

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

    #: the share of :meth:`sample_configs` drawn uniformly in the joint limits
    UNIFORM_SHARE = 0.3

    def sample_configs(self, rng, count: int, held: bool, budget=None) -> np.ndarray:
        """Free configurations for PRM* (Sec. VI): grasping configurations of a cylinder held
        anywhere in and in front of the shelf, "no longer required to be in a stable pose",
        at heights from the grasp height to the top of the free space, and a share
        (:attr:`UNIFORM_SHARE`) of free configurations drawn uniformly in the joint limits."""
        x0, y0, x1, y1 = self.shelf.board
        lo_phi, hi_phi = min(self.approach_angles), max(self.approach_angles)
        z0 = self.shelf.z + self.grasp_height + (self.lift if held else 0.0)
        z1 = self.shelf.z + self.shelf.clear - (self.height - self.grasp_height) - self.margin
        z1 = max(z0, z1)
        out: list[np.ndarray] = []
        sc = self.scene
        # a share of uniform joint-space samples: the grasp-like ones all hold the hand level
        # in and in front of the shelf, and a straight edge between two of them on different
        # branches of the arm's self-motion (a wrist turned over) swings the hand into the
        # shelf; free configurations away from it join those branches, as in plain PRM*
        uniform = int(round(self.UNIFORM_SHARE * count))
        tries = 0
        while len(out) < uniform and tries < 50 * uniform + 50:
            tries += 1
            if budget is not None:  # a physics query a try: the clock is cheap beside it
                budget.check("roadmap: samples")
            q = sc.lo + (sc.hi - sc.lo) * rng.random(len(sc.lo))
            if self.config_free(q, held):
                out.append(q)
        tries = 0
        while len(out) < count and tries < 20 * count + 50:
            tries += 1
            if budget is not None:  # an IK solve a try
                budget.check("roadmap: samples")
            t = np.array([rng.uniform(x0 - 0.25, x1 - self.radius),
                          rng.uniform(y0, y1), rng.uniform(z0, max(z0, z1))])
            phi = self.bearing(t) + rng.uniform(lo_phi, hi_phi)
            roll = int(rng.integers(2))
            # seeds: the roadmap's grasps nearest to the sample (continuation from them)
            seeds = [q for _, q in sorted(
                ((float(np.linalg.norm(np.asarray(lib[0]) - t)), i), lib[3]) for i, lib in
                enumerate(self._ik_library) if lib[2] == roll)[:2]] or [np.asarray(self.safe)]
            sols = self.scene.ik(t, self.grasp_rotation(phi, roll), seeds, rest=self.safe)
            if sols and self.config_free(sols[0], held):
                out.append(sols[0])
        return np.asarray(out, dtype=float).reshape(-1, self.dof)
