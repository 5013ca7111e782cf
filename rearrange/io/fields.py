"""The field checks the hand-written instance parsers share.

Each check names the file and the field in the one-line error it raises; ``error`` is the
class to raise, so the same checks serve instance files (:class:`InstanceError`) and plan
files (:class:`PlanError`).
"""
from __future__ import annotations

import math
from numbers import Real

from rearrange.errors import InstanceError


def short(v) -> str:
    """``repr(v)``, cut to 40 characters so that an error stays one readable line."""
    text = repr(v)
    return text if len(text) <= 40 else text[:37] + "..."


def item(where: str, i: int) -> str:
    """The place of item ``i`` of ``where``: ``field 'a[0]'`` -> ``field 'a[0][1]'``."""
    return f"{where[:-1]}[{i}]'" if where.endswith("'") else f"{where}[{i}]"


def number(source, where, v, error=InstanceError, limit: float | None = None) -> float:
    """A finite real number (never a bool) as a float, of magnitude at most ``limit``."""
    if isinstance(v, bool) or not isinstance(v, Real):
        raise error(source, where, f"expected a number, got {short(v)}")
    try:
        f = float(v)
    except OverflowError:
        raise error(source, where, "number too large") from None
    if not math.isfinite(f):
        raise error(source, where, f"{f!r} is not a finite number")
    if limit is not None and abs(f) > limit:
        raise error(source, where, f"magnitude above the limit {limit:g}: {f!r}")
    return f


def vector(source, where, v, n: int, error=InstanceError,
           limit: float | None = None) -> tuple[float, ...]:
    """A list of ``n`` numbers as a float tuple."""
    if not isinstance(v, (list, tuple)) or len(v) != n:
        raise error(source, where, f"expected a list of {n} numbers, got {short(v)}")
    return tuple(number(source, item(where, i), x, error, limit) for i, x in enumerate(v))


def section(source, name: str, d, allowed: set[str], required=()) -> dict:
    """The object ``name`` of the file: a dict with only ``allowed`` keys and every
    ``required`` one."""
    if not isinstance(d, dict):
        raise InstanceError(source, f"field {name!r}", "expected an object")
    bad = sorted(set(d) - allowed)
    if bad:
        raise InstanceError(source, f"field '{name}.{bad[0]}'", "unknown field")
    for f in required:
        if f not in d:
            raise InstanceError(source, f"field {name!r}", f"missing field {f!r}")
    return d


def listed(source, name: str, v, parse_one, what: str) -> list:
    """The list field ``name``, each item read by ``parse_one(source, where, item)``."""
    if not isinstance(v, list):
        raise InstanceError(source, f"field {name!r}", f"expected a list of {what}")
    return [parse_one(source, f"field '{name}[{i}]'", x) for i, x in enumerate(v)]


def team(source, rob: dict, position, limit: int) -> tuple[int | None, tuple | None]:
    """The robots' ``count`` and ``start`` positions (each ``position(source, where, v)``):
    at most ``limit`` robots, and a count that agrees with the starts when both are given."""
    count = rob.get("count")
    if count is not None and (isinstance(count, bool) or not isinstance(count, int)
                              or not 0 <= count <= limit):
        raise InstanceError(source, "field 'robots.count'",
                            f"expected a whole number in [0, {limit}]")
    starts = None
    if rob.get("start") is not None:
        if not isinstance(rob["start"], list) or len(rob["start"]) > limit:
            raise InstanceError(source, "field 'robots.start'",
                                f"expected a list of at most {limit} positions")
        starts = tuple(position(source, f"field 'robots.start[{i}]'", p)
                       for i, p in enumerate(rob["start"]))
        if count is not None and count != len(starts):
            raise InstanceError(source, "field 'robots.count'",
                                f"count {count} but {len(starts)} start positions")
        count = len(starts)
    return count, starts


def world_dict(world, workspace, obstacles, obj: dict, rob: dict) -> dict:
    """The instance-file form of a multirobot world (box or disc): ``obj`` and ``rob`` hold
    the object's and the robots' own fields; the goal, the team and the optional fields
    (tolerance when not the default, name, note) are the same for both kinds."""
    if world.object_goal is not None:
        obj["goal"] = list(world.object_goal)
    if world.robot_count is not None:
        rob["count"] = world.robot_count
    if world.robot_starts is not None:
        rob["start"] = [list(p) for p in world.robot_starts]
    out = {"kind": world.kind, "workspace": workspace, "obstacles": obstacles,
           "object": obj, "robots": rob}
    if world.tolerance != 1e-6:
        out["tolerance"] = world.tolerance
    for f in ("name", "note"):
        if getattr(world, f):
            out[f] = getattr(world, f)
    return out
