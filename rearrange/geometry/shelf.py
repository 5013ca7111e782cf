"""The shelf world (``kind: "pebble-shelf"``): a shelf open at the front, static obstacles,
identical discs on stable poses, and a planar arm standing in front (Krontiris et al. 2014,
Sec. III, seen from above).

:class:`ShelfWorld` is the immutable instance; it is also the *manipulation model* the
roadmap builder needs (see :mod:`rearrange.solver.pebble.model`): grasping configurations of a
pose, static validity of configurations with and without a held disc, and which stable poses a
configuration would hit.  The planner checks with geometry inflated by ``margin`` and samples
edges so that no point of the arm moves more than ``margin`` between samples; hence the exact
geometry, replayed as densely as one likes by the checker, never collides.
"""
from __future__ import annotations

import hashlib
import json
import math
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Sequence, cast

import numpy as np
import numpy.typing as npt

from rearrange.geometry.arm import PlanarArm
from rearrange.geometry.shelf_geom import PolygonSet, box_polygon, capsule_disc_hits

if TYPE_CHECKING:
    from rearrange.budget import Budget


@dataclass(frozen=True)
class Shelf:
    """Interior ``[xmin, ymin, xmax, ymax]`` (the front, open side is ``y = ymin``), wall
    thickness; ``sides=False`` is a platform with a back wall only."""

    interior: tuple[float, ...]
    wall: float = 0.02
    sides: bool = True

    def walls(self) -> list[np.ndarray]:
        x0, y0, x1, y1 = self.interior
        t = self.wall
        walls = [box_polygon([x0 - t, y1, x1 + t, y1 + t])]
        if self.sides:
            walls += [box_polygon([x0 - t, y0, x0, y1]), box_polygon([x1, y0, x1 + t, y1])]
        return walls


@dataclass(frozen=True, eq=False)
class ShelfWorld:
    kind = "pebble-shelf"

    shelf: Shelf
    obstacles: tuple            # polygons, each a tuple of (x, y)
    radius: float
    arm: PlanarArm
    safe: tuple                 # q_s
    poses: tuple                # stable poses (x, y); start and goal poses are among them
    start: tuple                # indices into poses
    goal: tuple
    approach_angles: tuple      # radians
    retract: float              # how far the gripper backs off along the approach
    margin: float = 0.004
    retract_levels: int = 2     # retraction states per grasp (a straight way out, Sec. VI)
    roadmap: dict[str, Any] = field(default_factory=dict)   # PRM* parameters
    source: str | None = None
    data: dict[str, Any] = field(default_factory=dict, repr=False)

    @property
    def k(self) -> int:
        return len(self.start)

    @cached_property
    def key(self) -> str:
        """Hash of everything that determines the roadmap (the cache key): the geometry, the
        arm, the roadmap parameters and the final list of stable poses; not which of them are
        the start and goal, so that queries on one pose set share a roadmap."""
        d = {k: v for k, v in self.data.items()
             if k not in ("name", "comment", "solver", "start", "goal", "poses")}
        d["stable_poses"] = [list(p) for p in self.poses]
        return hashlib.sha256(json.dumps(d, sort_keys=True).encode()).hexdigest()[:16]

    @cached_property
    def pose_array(self) -> np.ndarray:
        return np.asarray(self.poses, dtype=float).reshape(-1, 2)

    @cached_property
    def static(self) -> PolygonSet:
        return PolygonSet(self.shelf.walls() + [np.asarray(p) for p in self.obstacles])

    @cached_property
    def pose_overlap(self) -> np.ndarray:
        """``(P, P)`` bool: the discs on two poses would collide, counting the planner's margin
        (a pumped arrangement may not hold both)."""
        d = np.linalg.norm(self.pose_array[:, None] - self.pose_array[None], axis=-1)
        over = d < 2 * self.radius + self.margin + 1e-9
        np.fill_diagonal(over, False)
        return over

    # ---------------------------------------------------------------- discs
    def disc_problem(self, point: Sequence[float] | np.ndarray,
                     margin: float = 0.0) -> str | None:
        """Why a disc cannot rest at ``point`` (outside the shelf, in an obstacle), or None."""
        x, y = point
        x0, y0, x1, y1 = self.shelf.interior
        # touching is allowed for the exact geometry (Sec. III); with a margin the planner's own
        # strict test (distance < radius + margin) must pass, so keep a hair more clearance
        r = self.radius + margin + (1e-9 if margin > 0 else -1e-9)
        if not (x0 + r <= x <= x1 - r and y0 + r <= y <= y1 - r):
            return "disc not inside the shelf"
        p = np.asarray(point, dtype=float)
        if self.static.capsule_hits(p, p, np.asarray(r)):
            return "disc overlaps an obstacle"
        return None

    # ---------------------------------------------------------------- arm (manipulation model)
    def arm_capsules(self, q: npt.ArrayLike, held: bool
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        a, b, rad = self.arm.capsules(q)
        if held:
            g = self.arm.grasp_point(q)[..., None, :]
            a = np.concatenate([a, g], axis=-2)
            b = np.concatenate([b, g], axis=-2)
            rad = np.concatenate([rad, [self.radius]])
        return a, b, rad

    def config_free(self, q: npt.ArrayLike, held: bool,
                    margin: float | None = None) -> np.ndarray | np.bool_:
        """Static validity of configurations ``q (..., n)``: within joint limits and clear of
        the shelf walls and obstacles (the held disc too)."""
        m = self.margin if margin is None else margin
        a, b, rad = self.arm_capsules(q, held)
        hit = self.static.capsule_hits(a, b, rad + m).any(axis=-1)
        return ~hit & self.arm.within_limits(q)

    def pose_hits(self, q: npt.ArrayLike, held: bool, margin: float | None = None) -> np.ndarray:
        """``(..., P)`` bool: which stable poses' discs the arm (and held disc) would hit."""
        m = self.margin if margin is None else margin
        a, b, rad = self.arm_capsules(q, held)
        hits = capsule_disc_hits(a, b, rad + m, self.pose_array, self.radius)
        return cast(np.ndarray, hits.any(axis=-2))  # the pose axis remains: never a scalar

    def steps(self, q0: npt.ArrayLike, q1: npt.ArrayLike, held: bool,
              step: float | None = None) -> int:
        """Samples needed so no point moves more than ``step`` (default ``margin``) between
        consecutive samples of the straight joint-space edge ``q0-q1``."""
        step = self.margin if step is None else step
        move = float(np.abs(np.asarray(q1) - np.asarray(q0)) @ self.arm.sweep_bound(held))
        return max(1, int(math.ceil(move / step)))

    def grasps(self, point: npt.ArrayLike, levels: int | None = None
               ) -> list[tuple[np.ndarray, list[np.ndarray]]]:
        """Transition states of a pose (Sec. VI, Fig. 6): ``(q_grasp, [q_retract, ...])``, one
        per approach angle and IK branch, with every configuration collision-free (the disc at
        ``point`` included).  The retractions back the gripper off by ``retract``, ``2 retract``,
        ... along the approach (``levels`` of them, at least the first), so that the roadmap
        can leave deep, narrow places along a straight line."""
        centre = np.asarray(point, dtype=float)
        levels = self.retract_levels if levels is None else levels
        out: list[tuple[np.ndarray, list[np.ndarray]]] = []
        for phi in self.approach_angles:
            u = np.array([math.cos(phi), math.sin(phi)])
            for q in self.arm.ik_grasp(centre, phi):
                if not self._grasp_free(q, centre):
                    continue
                chain: list[np.ndarray] = []
                prev = q
                for level in range(1, levels + 1):
                    back = centre - level * self.retract * u
                    rets = [r for r in self.arm.ik_grasp(back, phi) if self._grasp_free(r, centre)]
                    if not rets:
                        break
                    prev = min(rets, key=lambda r: float(np.abs(r - prev).sum()))
                    chain.append(prev)
                if chain:
                    out.append((q, chain))
        return out

    def _grasp_free(self, q: np.ndarray, point: np.ndarray) -> bool:
        if not self.config_free(q, held=False):
            return False
        a, b, rad = self.arm.capsules(q)
        return not capsule_disc_hits(a, b, rad + self.margin, point[None], self.radius).any()

    # ---------------------------------------------------------------- roadmap sampling
    def sample_configs(self, rng: np.random.Generator, count: int, held: bool,
                       budget: Budget | None = None) -> np.ndarray:
        """Free configurations for PRM* (Sec. VI): grasping configurations of discs at random
        places in and in front of the shelf ("the object is no longer required to be in a
        stable pose") and, for the transit subset, uniform joint-space samples too."""
        x0, y0, x1, y1 = self.shelf.interior
        lo_phi, hi_phi = min(self.approach_angles), max(self.approach_angles)
        out: list[np.ndarray] = []
        tries = 0
        while len(out) < count and tries < 50 * count + 100:
            tries += 1
            if budget is not None:
                budget.tick("roadmap: samples", 16)
            if not held and rng.random() < 0.3:
                q = self.arm.sample(rng, 1)[0]
            else:
                p = (rng.uniform(x0 - 0.1, x1 + 0.1), rng.uniform(y0 - 0.25, y1))
                sols = self.arm.ik_grasp(p, rng.uniform(lo_phi, hi_phi))
                if not sols:
                    continue
                q = sols[int(rng.integers(len(sols)))]
            if self.config_free(q, held):
                out.append(q)
        return np.asarray(out, dtype=float).reshape(-1, self.arm.dof)
