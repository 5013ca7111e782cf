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
Plan files (``rearrange solve --out``) are read by :func:`parse_plan`, which raises
:class:`PlanError` the same way for a plan that is not well formed.
"""
from __future__ import annotations

from typing import Any

from rearrange.errors import InstanceError, PlanError
from rearrange.geometry.boxes import BoxWorld, unit_world
from rearrange.io.fields import listed, section, team, vector, world_dict
from rearrange.io.fields import number as _num
from rearrange.io.files import check_top_level

#: The tolerance's range (docs/input_limits.md).
MIN_TOLERANCE, MAX_TOLERANCE = 1e-9, 0.1
#: Every size (object, robots, workspace, obstacle sides) is at least this many tolerances.
MIN_SIZE_TOLERANCES = 10
#: Coordinates stay within this many tolerances of the origin (exact integer units).
MAX_UNITS = 1e12
#: Robots in a team (docs/input_limits.md).
MAX_ROBOTS = 100
#: Points in all the transit paths of one plan together.
MAX_PLAN_POINTS = 1_000_000

KNOWN = {"kind", "workspace", "obstacles", "object", "robots", "tolerance", "name", "note"}


def _vec(source, where, v, n, error=InstanceError):
    return vector(source, where, v, n, error)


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


def parse(data: dict, source: str | None = None) -> BoxWorld:
    """A JSON dict -> :class:`BoxWorld` (validated)."""
    check_top_level(data, source, "multirobot-boxes", KNOWN, ("workspace", "object", "robots"))
    ws = _box(source, "field 'workspace'", data["workspace"])
    obs = tuple(listed(source, "obstacles", data.get("obstacles", []), _box, "boxes"))
    obj = section(source, "object", data["object"], {"size", "start", "goal"},
                  ("size", "start"))
    rob = section(source, "robots", data["robots"], {"size", "count", "start"}, ("size",))
    tol = _num(source, "field 'tolerance'", data.get("tolerance", 1e-6))
    if not MIN_TOLERANCE <= tol <= MAX_TOLERANCE:
        raise InstanceError(source, "field 'tolerance'",
                            f"must be in [{MIN_TOLERANCE:g}, {MAX_TOLERANCE:g}]")
    msize = _size(source, "field 'object.size'", obj["size"])
    rsize = _size(source, "field 'robots.size'", rob["size"])
    start = _vec(source, "field 'object.start'", obj["start"], 2)
    goal = _vec(source, "field 'object.goal'", obj["goal"], 2) if obj.get("goal") is not None \
        else None
    count, starts = team(source, rob, lambda src, w, v: _vec(src, w, v, 2), MAX_ROBOTS)
    for f in ("name", "note"):
        if f in data and not isinstance(data[f], str):
            raise InstanceError(source, f"field {f!r}", "expected a string")
    _sizes(source, ws, obs, msize, rsize, tol)
    world = BoxWorld(workspace=ws, obstacles=obs, object_size=msize, object_start=start,
                     object_goal=goal, robot_size=rsize, robot_count=count,
                     robot_starts=starts, tolerance=tol, name=data.get("name", ""),
                     note=data.get("note", ""), source=source)
    _validate(world, source)
    return world


def _sizes(source, ws, obs, msize, rsize, tol):
    """One tolerance semantics for planner and checker (docs/input_limits.md): coordinates
    are snapped to a grid of pitch ``tolerance``, so a size the grid cannot hold is refused
    (at least :data:`MIN_SIZE_TOLERANCES` tolerances), and so is a world too wide for exact
    integer units (at most :data:`MAX_UNITS` tolerances across)."""
    least = MIN_SIZE_TOLERANCES * tol
    named = [("field 'object.size'", msize), ("field 'robots.size'", rsize),
             ("field 'workspace'", (ws[2] - ws[0], ws[3] - ws[1]))]
    named += [(f"field 'obstacles[{i}]'", (o[2] - o[0], o[3] - o[1])) for i, o in enumerate(obs)]
    for where, (w, h) in named:
        if min(w, h) < least:
            raise InstanceError(source, where, f"a side of {min(w, h):g} is below "
                                f"{MIN_SIZE_TOLERANCES} tolerances ({least:g}): too small for "
                                "the tolerance grid")
    extent = max(abs(v) for b in (ws, *obs) for v in b)
    if extent / tol > MAX_UNITS:
        raise InstanceError(source, "field 'tolerance'", f"coordinates up to {extent:g} are "
                            f"more than {MAX_UNITS:.0e} tolerances from the origin")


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


STEP_FIELDS = {"transit": ("path",), "push": ("object_to",)}


def parse_plan(plan: dict, source: str | None = None):
    """A plan's replayable part -> ``(robots_start, steps)``.

    ``robots_start`` is a list of ``(x, y)``; each step is ``("transit", robot, path)``
    with ``path`` a non-empty list of ``(x, y)``, or ``("push", robot, object_to)``.
    Anything not well formed raises :class:`PlanError` naming the file, the field (a JSON
    path such as ``steps[2].path[0]``) and the problem, so that ``rearrange check`` says
    *invalid* only for a plan it could replay.  Whether the plan is legal in the world
    (its starts, collisions, contacts, the goal) is the checker's business, not this one's.

    >>> parse_plan({"robots_start": [[0, 1]],
    ...             "steps": [{"type": "push", "robot": 0, "object_to": [2, 1]}]})
    ([(0.0, 1.0)], [('push', 0, (2.0, 1.0))])
    >>> parse_plan({"robots_start": [[0, 1]],
    ...             "steps": [{"type": "push", "robot": 1, "object_to": [2, 1]}]}, "p.json")
    Traceback (most recent call last):
    ...
    rearrange.errors.PlanError: p.json: field 'steps[0].robot': unknown robot 1 (robots_start lists 1)
    """
    for f in ("placement", "question"):
        if f in plan and not isinstance(plan[f], str):
            raise PlanError(source, f"field {f!r}", f"expected a string, got {plan[f]!r}")
    for f in ("robots_start", "steps"):
        if f not in plan:
            raise PlanError(source, "top level", f"missing field {f!r}")
        if not isinstance(plan[f], list):
            raise PlanError(source, f"field {f!r}", f"expected a list, got {plan[f]!r}")
    starts = [_vec(source, f"field 'robots_start[{i}]'", p, 2, PlanError)
              for i, p in enumerate(plan["robots_start"])]
    points = sum(len(st.get("path") or ()) for st in plan["steps"] if isinstance(st, dict)
                 and isinstance(st.get("path"), list))
    if points > MAX_PLAN_POINTS:
        raise PlanError(source, "field 'steps'", f"{points} transit points: more than the "
                                                 f"limit of {MAX_PLAN_POINTS}")
    return starts, [_step(source, f"steps[{n}]", st, len(starts))
                    for n, st in enumerate(plan["steps"])]


def _step(source, where, st, robots):
    if not isinstance(st, dict):
        raise PlanError(source, f"field {where!r}", f"expected an object, got {st!r}")
    kind = st.get("type")
    if kind not in STEP_FIELDS:
        raise PlanError(source, f"field '{where}.type'",
                        f"expected 'transit' or 'push', got {kind!r}")
    extra = sorted(set(st) - {"type", "robot", *STEP_FIELDS[kind]})
    if extra:
        raise PlanError(source, f"field '{where}.{extra[0]}'", f"unknown field of a {kind}")
    for f in ("robot", *STEP_FIELDS[kind]):
        if f not in st:
            raise PlanError(source, f"field {where!r}", f"a {kind} needs field {f!r}")
    r = st["robot"]
    if isinstance(r, bool) or not isinstance(r, int):
        raise PlanError(source, f"field '{where}.robot'", f"expected a robot index, got {r!r}")
    if not 0 <= r < robots:
        raise PlanError(source, f"field '{where}.robot'",
                        f"unknown robot {r} (robots_start lists {robots})")
    if kind == "push":
        return kind, r, _vec(source, f"field '{where}.object_to'", st["object_to"], 2,
                             PlanError)
    path = st["path"]
    if not isinstance(path, list) or not path:
        raise PlanError(source, f"field '{where}.path'",
                        f"expected a non-empty list of [x, y] points, got {path!r}")
    return kind, r, [_vec(source, f"field '{where}.path[{i}]'", p, 2, PlanError)
                     for i, p in enumerate(path)]


def to_dict(world: BoxWorld) -> dict:
    """The instance-file form of a world (inverse of :func:`parse`)."""
    return world_dict(world, list(world.workspace), [list(o) for o in world.obstacles],
                      {"size": list(world.object_size), "start": list(world.object_start)},
                      {"size": list(world.robot_size)})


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
    merged: list[list] = []
    for b in sorted(obstacles, key=lambda b: (b[0], b[2], b[1])):
        if merged and merged[-1][0] == b[0] and merged[-1][2] == b[2] and merged[-1][3] == b[1]:
            merged[-1][3] = b[3]
        else:
            merged.append(list(b))
    out: dict[str, Any] = {"kind": "multirobot-boxes", "workspace": [0, 0, w, h],
                           "obstacles": merged,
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
