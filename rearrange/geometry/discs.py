"""Polygonal worlds with disc robots and a disc object (Lindzey et al. 2014, Sec. 7,
"Polygonal Obstacles").

Obstacles are closed polygons (holes allowed), the object M is a disc of radius R_M and the
robots are discs of radius R_R.  Contact among robots, or of a robot with an obstacle or the
object, is forbidden except the pushing contact; the workspace boundary is an obstacle.

Free spaces, computed with shapely:

* ``F``, the workspace minus the obstacles;
* Q_M^free = ``F`` eroded by R_M (``buffer(-R_M)``): the object centres that are free;
* F_R = ``F`` eroded by R_R, and Q_R^free(q_M) = F_R minus the disc of radius R_M + R_R at
  q_M: the robot centres free with the object at q_M.  Its connected components are the
  alpha_i of the paper.

Why radii are inflated.  Shapely approximates a circle by a polygon whose vertices lie on
the circle (``QUAD_SEGS`` segments a quarter), so an approximated disc is slightly smaller
than the disc.  Every region the planner uses is computed with radii divided by
cos(pi / (4 QUAD_SEGS)) and increased by the tolerance, so that the polygon contains the true
disc: a configuration the planner deems free is free in the exact geometry that the checker
(``discs_check``) measures with exact point-polygon distances.

>>> w = DiscWorld.make([[0, 0], [6, 0], [6, 3], [0, 3]], [[[3, 0], [4, 0], [4, 2], [3, 2]]],
...                    0.5, (1, 1.5), (5, 1.5), 0.25)
>>> len(robot_components(w, (1.0, 1.5)))   # the object splits nothing: one component
1
>>> len(robot_components(w, (3.5, 2.5)))   # above the wall: left and right separated
2
"""
from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field
from typing import Any

import shapely
from shapely.geometry import LineString, MultiPolygon, Point, Polygon
from shapely.prepared import prep

#: Segments a quarter circle in every buffer (shapely's default is 8).
QUAD_SEGS = 8
#: Factor making an inscribed polygonal circle of ``QUAD_SEGS`` contain the true circle.
ARC = 1.0 / math.cos(math.pi / (4 * QUAD_SEGS))


@dataclass(frozen=True)
class DiscWorld:
    """An immutable disc world (instance ``kind: "multirobot-discs"``).

    Polygons are stored as WKT strings (hashable, exact round trip); use :func:`geometry`
    for the shapely objects."""

    workspace: str
    obstacles: tuple
    object_radius: float
    object_start: tuple
    object_goal: tuple | None
    robot_radius: float
    robot_count: int | None = None
    robot_starts: tuple | None = None
    tolerance: float = 1e-6
    name: str = ""
    note: str = ""
    kind: str = "multirobot-discs"
    source: str | None = field(default=None, compare=False)

    @classmethod
    def make(cls, workspace, obstacles, object_radius, object_start, object_goal,
             robot_radius, **kw) -> "DiscWorld":
        """A world from vertex lists (or shapely polygons); for tests and generators."""
        ws = workspace if isinstance(workspace, Polygon) else Polygon(workspace)
        obs = tuple((o if isinstance(o, Polygon) else Polygon(o)).wkt for o in obstacles)
        goal = None if object_goal is None else tuple(map(float, object_goal))
        starts = kw.pop("robot_starts", None)
        if starts is not None:
            starts = tuple(tuple(map(float, p)) for p in starts)
            kw.setdefault("robot_count", len(starts))
        return cls(ws.wkt, obs, float(object_radius), tuple(map(float, object_start)), goal,
                   float(robot_radius), robot_starts=starts, **kw)

    @property
    def rm(self) -> float:
        """R_M as the planner uses it (inflated, see the module docstring)."""
        return self.object_radius * ARC + self.tolerance

    @property
    def rr(self) -> float:
        """R_R as the planner uses it (inflated)."""
        return self.robot_radius * ARC + self.tolerance


@dataclass(frozen=True)
class Spaces:
    """The static free spaces of a world, computed once (see :func:`spaces`)."""

    free: Polygon | MultiPolygon       # F
    object_free: Polygon | MultiPolygon  # Q_M^free
    robot_free: Polygon | MultiPolygon   # F_R
    robot_parts: tuple                   # components of F_R
    # shapely PreparedGeometry objects (shapely ships no stubs)
    object_prep: Any
    robot_prep: Any
    free_prep: Any


def geometry(world: DiscWorld):
    """(workspace polygon, list of obstacle polygons)."""
    return shapely.from_wkt(world.workspace), [shapely.from_wkt(o) for o in world.obstacles]


@functools.lru_cache(maxsize=16)
def spaces(world: DiscWorld) -> Spaces:
    ws, obs = geometry(world)
    free = ws.difference(shapely.union_all(obs)) if obs else ws
    free = shapely.set_precision(free, world.tolerance)
    qm = free.buffer(-world.rm, quad_segs=QUAD_SEGS)
    fr = free.buffer(-world.rr, quad_segs=QUAD_SEGS)
    shapely.prepare(qm)
    shapely.prepare(fr)
    return Spaces(free, qm, fr, tuple(parts(fr)), prep(qm), prep(fr), prep(free))


def parts(geom) -> list:
    """The polygons of a (multi)polygon, in a canonical order (by bounds, then area), so
    that component indices do not depend on how shapely happened to order them."""
    if geom.is_empty:
        return []
    polys = list(geom.geoms) if hasattr(geom, "geoms") else [geom]
    polys = [p for p in polys if isinstance(p, Polygon) and p.area > 0]
    return sorted(polys, key=lambda p: (tuple(round(b, 9) for b in p.bounds), p.area))


def object_disc(world: DiscWorld, q, extra: float = 0.0) -> Polygon:
    """The disc a robot centre must avoid with the object at ``q`` (radius R_M + R_R)."""
    return Point(q).buffer(world.rm + world.rr + extra, quad_segs=QUAD_SEGS)


def swept_object(world: DiscWorld, q1, q2) -> Polygon:
    """The robot centres the object's disc (radius R_M + R_R) covers moving q1 -> q2.  The
    radius is inflated once more (ARC), so that the polygon contains the object's disc
    polygon at every position: its polygonal caps and the disc's are rotated differently."""
    if q1 == q2:
        return object_disc(world, q1, (world.rm + world.rr) * (ARC - 1))
    return LineString([q1, q2]).buffer((world.rm + world.rr) * ARC, quad_segs=QUAD_SEGS)


def robot_components(world: DiscWorld, q) -> list:
    """The connected components of Q_R^free(q), canonically ordered."""
    return parts(spaces(world).robot_free.difference(object_disc(world, q)))


def object_free(world: DiscWorld, q) -> bool:
    return spaces(world).object_prep.contains(Point(q))


def segment_free(world: DiscWorld, a, b, who: str = "object") -> bool:
    """Is the straight motion of the object (or of a robot) from ``a`` to ``b`` free of
    obstacles?  (The eroded space is the C-space: a swept disc is free iff its centre's
    segment lies in it.)"""
    sp = spaces(world)
    pr = sp.object_prep if who == "object" else sp.robot_prep
    if a == b:
        return pr.contains(Point(a))
    return pr.contains(LineString([a, b]))


def component_of(comps: list, p) -> int | None:
    """The index of the component containing point ``p`` (``None``: in none)."""
    pt = Point(p)
    for k, c in enumerate(comps):
        if c.contains(pt):
            return k
    return None


def sweep_relation(world: DiscWorld, q1, q2, comps1=None, comps2=None) -> set:
    """Pairs (a, b): a robot of component a of Q_R^free(q1) can be in component b of
    Q_R^free(q2) after the object moves straight from q1 to q2, by waiting in a region that
    the moving object never covers (a component of F_R minus the swept stadium).  Sound for
    any step; complete for steps short against the geometry (see :func:`relation`)."""
    comps1 = robot_components(world, q1) if comps1 is None else comps1
    comps2 = robot_components(world, q2) if comps2 is None else comps2
    stadium = swept_object(world, q1, q2)
    out = set()
    for s in parts(spaces(world).robot_free.difference(stadium)):
        p = s.representative_point()
        a, b = component_of(comps1, p), component_of(comps2, p)
        if a is not None and b is not None:
            out.add((a, b))
    return out


def relation(world: DiscWorld, q1, q2, comps1=None, comps2=None, min_step=None,
             budget=None) -> set:
    """The component relation of the straight object motion q1 -> q2 (conservation of
    robots, Sec. 4.1): :func:`sweep_relation`, refined by halving the step wherever a
    component on either side is left without a partner, down to steps of ``min_step``
    (default R_R / 4), below which an unmatched component is taken to vanish (or appear)."""
    comps1 = robot_components(world, q1) if comps1 is None else comps1
    comps2 = robot_components(world, q2) if comps2 is None else comps2
    if len(comps1) == len(comps2) == 1 and _sweep_leaves_room(world, q1, q2):
        return {(0, 0)}  # any point the sweep leaves free is in the one component of each
    rel = sweep_relation(world, q1, q2, comps1, comps2)
    min_step = world.robot_radius / 4 if min_step is None else min_step
    if budget is not None:
        budget.tick("disc relation")
    matched1 = {a for a, _ in rel}
    matched2 = {b for _, b in rel}
    if len(matched1) == len(comps1) and len(matched2) == len(comps2):
        return rel
    if math.dist(q1, q2) <= min_step:
        return rel
    m = ((q1[0] + q2[0]) / 2, (q1[1] + q2[1]) / 2)
    if not object_free(world, m):
        return rel
    cm = robot_components(world, m)
    r1 = relation(world, q1, m, comps1, cm, min_step, budget)
    r2 = relation(world, m, q2, cm, comps2, min_step, budget)
    return rel | {(a, c) for a, b in r1 for b2, c in r2 if b == b2}


def _sweep_leaves_room(world, q1, q2) -> bool:
    """Is some of F_R outside the stadium swept by the object's disc?  (By area: the
    stadium is smaller than F_R.)"""
    d = world.rm + world.rr
    stadium = math.pi * d * d + 2 * d * math.dist(q1, q2)
    return spaces(world).robot_free.area > stadium


def is_bijection(rel: set, n1: int, n2: int) -> bool:
    """Does ``rel`` match the components one to one (no split, merge, appearance or
    disappearance)?"""
    if n1 != n2 or len(rel) != n1:
        return False
    return len({a for a, _ in rel}) == n1 and len({b for _, b in rel}) == n2
