"""Multirobot box-world instance files (``kind: "multirobot-boxes"``): parse and validate.

Schema (all lengths in one unit, y up, boxes ``[xmin, ymin, xmax, ymax]``, positions are
lower-left corners)::

    {
      "kind": "multirobot-boxes",
      "workspace": [x0, y0, x1, y1],          # its boundary is an obstacle
      "obstacles": [[xmin, ymin, xmax, ymax], ...],              # optional, default []
      "object": {"size": [w, h], "start": [x, y], "goal": [x, y]},   # goal optional
      "robots": {"size": [w, h], "count": k, "start": [[x, y], ...]}, # count, start optional
      "tolerance": 1e-6,                      # optional: coordinates closer are equal
      "name": "...", "note": "..."           # optional
    }

Every problem raises :class:`InstanceError` naming the file, the field and what is wrong.
"""
from __future__ import annotations

from numbers import Real

from rearrange.errors import InstanceError
from rearrange.geometry.boxes import BoxWorld, unit_world

KNOWN = {"kind", "workspace", "obstacles", "object", "robots", "tolerance", "name", "note"}


def _num(source, where, v):
    if isinstance(v, bool) or not isinstance(v, Real):
        raise InstanceError(source, where, f"expected a number, got {v!r}")
    return float(v)


def _vec(source, where, v, n):
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise InstanceError(source, where, f"expected a list of {n} numbers, got {v!r}")
    return tuple(_num(source, f"{where}[{i}]", x) for i, x in enumerate(v))


def _box(source, where, v):
    b = _vec(source, where, v, 4)
    if not (b[2] > b[0] and b[3] > b[1]):
        raise InstanceError(source, where, f"box {list(v)} needs xmax > xmin and ymax > ymin")
    return b


def _size(source, where, v):
    s = _vec(source, where, v, 2)
    if s[0] <= 0 or s[1] <= 0:
        raise InstanceError(source, where, f"sizes must be positive, got {list(v)}")
    return s


def _obj(source, where, v):
    if not isinstance(v, dict):
        raise InstanceError(source, where, "expected an object")
    return v


def parse(data: dict, source: str | None = None) -> BoxWorld:
    """A JSON dict -> :class:`BoxWorld` (validated)."""
    if data.get("kind") != "multirobot-boxes":
        raise InstanceError(source, "field 'kind'", "expected 'multirobot-boxes'")
    extra = sorted(set(data) - KNOWN)
    if extra:
        raise InstanceError(source, f"field {extra[0]!r}", "unknown field")
    for f in ("workspace", "object", "robots"):
        if f not in data:
            raise InstanceError(source, "top level", f"missing field {f!r}")
    ws = _box(source, "field 'workspace'", data["workspace"])
    obstacles = data.get("obstacles", [])
    if not isinstance(obstacles, list):
        raise InstanceError(source, "field 'obstacles'", "expected a list of boxes")
    obs = tuple(_box(source, f"field 'obstacles[{i}]'", o) for i, o in enumerate(obstacles))
    obj = _obj(source, "field 'object'", data["object"])
    rob = _obj(source, "field 'robots'", data["robots"])
    for name, d, allowed in (("object", obj, {"size", "start", "goal"}),
                             ("robots", rob, {"size", "count", "start"})):
        bad = sorted(set(d) - allowed)
        if bad:
            raise InstanceError(source, f"field '{name}.{bad[0]}'", "unknown field")
    for f in ("size", "start"):
        if f not in obj:
            raise InstanceError(source, "field 'object'", f"missing field {f!r}")
    if "size" not in rob:
        raise InstanceError(source, "field 'robots'", "missing field 'size'")
    tol = _num(source, "field 'tolerance'", data.get("tolerance", 1e-6))
    if not 0 < tol <= 0.1:
        raise InstanceError(source, "field 'tolerance'", "must be in (0, 0.1]")
    msize = _size(source, "field 'object.size'", obj["size"])
    rsize = _size(source, "field 'robots.size'", rob["size"])
    start = _vec(source, "field 'object.start'", obj["start"], 2)
    goal = _vec(source, "field 'object.goal'", obj["goal"], 2) if obj.get("goal") is not None \
        else None
    count = rob.get("count")
    if count is not None and (isinstance(count, bool) or not isinstance(count, int)
                              or count < 0):
        raise InstanceError(source, "field 'robots.count'", "expected a non-negative integer")
    starts = None
    if rob.get("start") is not None:
        if not isinstance(rob["start"], list):
            raise InstanceError(source, "field 'robots.start'", "expected a list of positions")
        starts = tuple(_vec(source, f"field 'robots.start[{i}]'", p, 2)
                       for i, p in enumerate(rob["start"]))
        if count is not None and count != len(starts):
            raise InstanceError(source, "field 'robots.count'",
                                f"count {count} but {len(starts)} start positions")
        count = len(starts)
    for f in ("name", "note"):
        if f in data and not isinstance(data[f], str):
            raise InstanceError(source, f"field {f!r}", "expected a string")
    world = BoxWorld(workspace=ws, obstacles=obs, object_size=msize, object_start=start,
                     object_goal=goal, robot_size=rsize, robot_count=count,
                     robot_starts=starts, tolerance=tol, name=data.get("name", ""),
                     note=data.get("note", ""), source=source)
    _validate(world, source)
    return world


def _validate(world: BoxWorld, source):
    uw = unit_world(world)
    x0, y0, x1, y1 = uw.robot_range()
    if x1 < x0 or y1 < y0:
        raise InstanceError(source, "field 'robots.size'", "robots do not fit the workspace")
    if not uw.object_free(uw.point(world.object_start)):
        raise InstanceError(source, "field 'object.start'",
                            "object overlaps an obstacle or leaves the workspace")
    if world.object_goal is not None and not uw.object_free(uw.point(world.object_goal)):
        raise InstanceError(source, "field 'object.goal'",
                            "object overlaps an obstacle or leaves the workspace")
    q = uw.point(world.object_start)
    for i, p in enumerate(world.robot_starts or ()):
        if not uw.robot_free(uw.point(p), q):
            raise InstanceError(source, f"field 'robots.start[{i}]'",
                                "robot overlaps an obstacle or the object, or leaves the "
                                "workspace")


def to_dict(world: BoxWorld) -> dict:
    """The instance-file form of a world (inverse of :func:`parse`)."""
    obj = {"size": list(world.object_size), "start": list(world.object_start)}
    if world.object_goal is not None:
        obj["goal"] = list(world.object_goal)
    rob = {"size": list(world.robot_size)}
    if world.robot_count is not None:
        rob["count"] = world.robot_count
    if world.robot_starts is not None:
        rob["start"] = [list(p) for p in world.robot_starts]
    out = {"kind": world.kind, "workspace": list(world.workspace),
           "obstacles": [list(o) for o in world.obstacles], "object": obj, "robots": rob}
    if world.tolerance != 1e-6:
        out["tolerance"] = world.tolerance
    for f in ("name", "note"):
        if getattr(world, f):
            out[f] = getattr(world, f)
    return out


def from_ascii(rows, name: str = "", note: str = "", object_size=(1, 1)) -> dict:
    """An instance dict from a character map of unit cells (row 0 at the top, y up):
    ``#`` obstacle, ``.`` or space free, ``S`` the object's start cell (lower-left),
    ``G`` its goal cell, ``r`` a robot start.  Runs of ``#`` in a row become one box.

    >>> d = from_ascii(["#####", "#S.G#", "#####"])
    >>> d["object"], len(d["obstacles"])
    ({'size': [1, 1], 'start': [1, 1], 'goal': [3, 1]}, 4)
    """
    h, w = len(rows), max(len(r) for r in rows)
    obstacles, start, goal, robots = [], None, None, []
    for r, row in enumerate(rows):
        y = h - 1 - r
        x = 0
        while x < w:
            ch = row[x] if x < len(row) else " "
            if ch == "#":
                x1 = x
                while x1 < w and (row[x1] if x1 < len(row) else " ") == "#":
                    x1 += 1
                obstacles.append([x, y, x1, y + 1])
                x = x1
                continue
            if ch == "S":
                start = [x, y]
            elif ch == "G":
                goal = [x, y]
            elif ch == "r":
                robots.append([x, y])
            x += 1
    # merge vertically stacked runs of the same extent (fewer, larger boxes)
    merged = []
    for b in sorted(obstacles, key=lambda b: (b[0], b[2], b[1])):
        if merged and merged[-1][0] == b[0] and merged[-1][2] == b[2] and merged[-1][3] == b[1]:
            merged[-1][3] = b[3]
        else:
            merged.append(list(b))
    out = {"kind": "multirobot-boxes", "workspace": [0, 0, w, h], "obstacles": merged,
           "object": {"size": list(object_size), "start": start}, "robots": {"size": [1, 1]}}
    if goal is not None:
        out["object"]["goal"] = goal
    if robots:
        out["robots"]["start"] = robots
    if name:
        out["name"] = name
    if note:
        out["note"] = note
    return out
