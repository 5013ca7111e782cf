"""Multirobot disc-world files (``kind: "multirobot-discs"``): parse and validate.

Schema (``rearrange/io/schemas/multirobot-discs.json``; y up, one length unit)::

    {
      "kind": "multirobot-discs",
      "workspace": [[x, y], ...] | "POLYGON ((...))",   # its boundary is an obstacle
      "obstacles": [[[x, y], ...] | "POLYGON (...)", ...],  # optional; WKT may have holes
      "object": {"radius": r, "start": [x, y], "goal": [x, y]},        # goal optional
      "robots": {"radius": r, "count": k, "start": [[x, y], ...]},     # count, start optional
      "tolerance": 1e-6,          # optional, in [1e-9, 1e-3] and below 1% of either radius
      "name": "...", "note": "..."
    }

Limits: at most :data:`MAX_VERTICES` vertices in all polygons together, coordinates and
radii finite with magnitude at most :data:`MAX_COORD`, at most :data:`MAX_ROBOTS` robots.
Every problem is one :class:`InstanceError` line naming the file and the field.

A plan (``plan-multirobot-discs.json``) is ``{"status", "robots_start": [[x, y], ...],
"steps": [{"object": [x, y], "robots": [[x, y], ...]}, ...], ...}``: positions after each
step.  :func:`parse_plan` refuses a plan that is not well formed, or that chooses what the
instance fixes (robot starts, robot count).
"""
from __future__ import annotations

import math

import shapely
from shapely.geometry import Point, Polygon
from shapely.validation import explain_validity

from rearrange.errors import InstanceError, PlanError
from rearrange.geometry.discs import DiscWorld
from rearrange.io.fields import item as _item
from rearrange.io.fields import listed, number, section, team, vector, world_dict
from rearrange.io.files import check_top_level

KNOWN = {"kind", "workspace", "obstacles", "object", "robots", "tolerance", "name", "note"}
MAX_VERTICES = 20_000
MAX_COORD = 1e6
MAX_ROBOTS = 64


def _num(source, where, v, error=InstanceError):
    return number(source, where, v, error, MAX_COORD)


def _vec(source, where, v, error=InstanceError):
    return vector(source, where, v, 2, error, MAX_COORD)


def _polygon(source, where, v) -> Polygon:
    if isinstance(v, str):
        try:
            g = shapely.from_wkt(v)
        except Exception as exc:  # shapely's message is one line and says where
            raise InstanceError(source, where, f"bad WKT: {str(exc).splitlines()[0]}") \
                from None
        if g.geom_type != "Polygon":
            raise InstanceError(source, where, f"expected a POLYGON, got {g.geom_type}")
        coords = [c for r in [g.exterior, *g.interiors] for c in r.coords]
        for i, c in enumerate(coords):
            _vec(source, where, c)
    else:
        if not isinstance(v, list) or len(v) < 3:
            raise InstanceError(source, where, "expected a list of at least 3 [x, y] "
                                               "vertices or a WKT string")
        pts = [_vec(source, _item(where, i), p) for i, p in enumerate(v)]
        g = Polygon(pts)
    if not g.is_valid:
        raise InstanceError(source, where, f"invalid polygon ({explain_validity(g)})")
    if g.area <= 0:
        raise InstanceError(source, where, "polygon has no area")
    return g


def _radius(source, where, v):
    r = _num(source, where, v)
    if r <= 0:
        raise InstanceError(source, where, f"radius must be positive, got {v!r}")
    return r


def parse(data: dict, source: str | None = None) -> DiscWorld:
    """A JSON dict -> :class:`DiscWorld` (validated)."""
    check_top_level(data, source, "multirobot-discs", KNOWN, ("workspace", "object", "robots"))
    ws = _polygon(source, "field 'workspace'", data["workspace"])
    obs = listed(source, "obstacles", data.get("obstacles", []), _polygon, "polygons")
    nv = sum(len(r.coords) for g in [ws, *obs] for r in [g.exterior, *g.interiors])
    if nv > MAX_VERTICES:
        raise InstanceError(source, "field 'obstacles'",
                            f"{nv} vertices, above the limit {MAX_VERTICES}")
    obj = section(source, "object", data["object"], {"radius", "start", "goal"},
                  ("radius", "start"))
    rob = section(source, "robots", data["robots"], {"radius", "count", "start"}, ("radius",))
    rm = _radius(source, "field 'object.radius'", obj["radius"])
    rr = _radius(source, "field 'robots.radius'", rob["radius"])
    tol = _num(source, "field 'tolerance'", data.get("tolerance", 1e-6))
    if not 1e-9 <= tol <= 1e-3 or tol > 0.01 * min(rm, rr):
        raise InstanceError(source, "field 'tolerance'",
                            "must be in [1e-9, 1e-3] and below 1% of either radius")
    start = _vec(source, "field 'object.start'", obj["start"])
    goal = _vec(source, "field 'object.goal'", obj["goal"]) \
        if obj.get("goal") is not None else None
    count, starts = team(source, rob, _vec, MAX_ROBOTS)
    for f in ("name", "note"):
        if f in data and not isinstance(data[f], str):
            raise InstanceError(source, f"field {f!r}", "expected a string")
    world = DiscWorld(ws.wkt, tuple(o.wkt for o in obs), rm, start, goal, rr, count, starts,
                      tol, data.get("name", ""), data.get("note", ""), source=source)
    _validate(world, ws, obs, source)
    return world


def _validate(world, ws, obs, source):
    free = ws.difference(shapely.union_all(obs)) if obs else ws
    walls = free.boundary
    tol = world.tolerance

    def free_disc(p, r):
        return free.covers(Point(p)) and Point(p).distance(walls) >= r - tol

    for f, p in (("start", world.object_start), ("goal", world.object_goal)):
        if p is not None and not free_disc(p, world.object_radius):
            raise InstanceError(source, f"field 'object.{f}'", "the object disc overlaps an "
                                                               "obstacle or leaves the workspace")
    q = world.object_start
    starts = world.robot_starts or ()
    for i, p in enumerate(starts):
        where = f"field 'robots.start[{i}]'"
        if not free_disc(p, world.robot_radius):
            raise InstanceError(source, where, "the robot disc overlaps an obstacle or leaves "
                                               "the workspace")
        if math.dist(p, q) < world.object_radius + world.robot_radius - tol:
            raise InstanceError(source, where, "the robot disc overlaps the object")
        for j in range(i):
            if math.dist(p, starts[j]) < 2 * world.robot_radius - tol:
                raise InstanceError(source, where, f"the robot overlaps robot {j}")


def parse_plan(world: DiscWorld, plan: dict, source: str | None = None):
    """A plan dict -> ``(robots_start, steps)`` with steps ``[(object, robots), ...]``."""
    for f in ("robots_start", "steps"):
        if f not in plan:
            raise PlanError(source, "top level", f"missing field {f!r}")
        if not isinstance(plan[f], list):
            raise PlanError(source, f"field {f!r}", f"expected a list, got {plan[f]!r}")
    if len(plan["robots_start"]) > MAX_ROBOTS:
        raise PlanError(source, "field 'robots_start'", f"more than {MAX_ROBOTS} robots")
    starts = [_vec(source, f"field 'robots_start[{i}]'", p, PlanError)
              for i, p in enumerate(plan["robots_start"])]
    if world.robot_starts is not None and \
            [tuple(p) for p in world.robot_starts] != starts:
        raise PlanError(source, "field 'robots_start'",
                        "differs from the instance's robot starts (the plan may not move "
                        "what the instance fixes)")
    if world.robot_count is not None and world.robot_count != len(starts):
        raise PlanError(source, "field 'robots_start'",
                        f"{len(starts)} robots, but the instance has {world.robot_count}")
    steps = []
    for n, st in enumerate(plan["steps"]):
        where = f"steps[{n}]"
        if not isinstance(st, dict) or set(st) != {"object", "robots"}:
            raise PlanError(source, f"field {where!r}",
                            "expected {\"object\": [x, y], \"robots\": [[x, y], ...]}")
        q = _vec(source, f"field '{where}.object'", st["object"], PlanError)
        rs = st["robots"]
        if not isinstance(rs, list) or len(rs) != len(starts):
            raise PlanError(source, f"field '{where}.robots'",
                            f"expected {len(starts)} robot positions")
        steps.append((q, [_vec(source, f"field '{where}.robots[{i}]'", p, PlanError)
                          for i, p in enumerate(rs)]))
    return starts, steps


def to_dict(world: DiscWorld) -> dict:
    """The instance-file form of a world (inverse of :func:`parse`), WKT polygons."""
    return world_dict(world, world.workspace, list(world.obstacles),
                      {"radius": world.object_radius, "start": list(world.object_start)},
                      {"radius": world.robot_radius})
