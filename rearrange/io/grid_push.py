"""Parse and write ``grid-push`` instance files (schema in DESIGN.md and the README).

Every problem is reported as :class:`~rearrange.errors.InstanceError` naming the file,
the place (``map row 3 col 7``, ``field 'contacts'``) and what is wrong.
"""
from __future__ import annotations

from typing import Any

from rearrange.errors import InstanceError
from rearrange.geometry.grid import Body, BoolGrid, GridWorld, natural_key

FLOOR = set(" .-_")
KNOWN_FIELDS = {"kind", "map", "goal", "contacts", "cof", "max_chain", "interchangeable",
                "bodies", "goal_bodies", "note", "name"}


def _grid(data, key, source):
    rows = data.get(key)
    if rows is None:
        raise InstanceError(source, f"field '{key}'", "missing")
    if not isinstance(rows, list) or not rows or not all(isinstance(r, str) for r in rows):
        raise InstanceError(source, f"field '{key}'", "expected a non-empty list of strings")
    width = len(rows[0])
    for r, row in enumerate(rows):
        if len(row) != width:
            raise InstanceError(source, f"{key} row {r}",
                                f"has {len(row)} columns, row 0 has {width}")
    return rows


def _scan(rows, key, source):
    """Walls, robot cells and body cells (by character) of one grid."""
    walls = BoolGrid.from_rows(rows)
    robots, cells = [], {}
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch == "#" or ch in FLOOR:
                continue
            if ch == "@":
                robots.append((r, c))
            else:
                cells.setdefault(ch, []).append((r, c))
    return walls, robots, cells


def _explicit(data, key, source, shape, walls):
    out = {}
    spec = data.get(key, {})
    if not isinstance(spec, dict):
        raise InstanceError(source, f"field '{key}'", "expected an object {name: [[row, col], ...]}")
    for name, cl in spec.items():
        if not isinstance(cl, list) or not cl:
            raise InstanceError(source, f"{key}.{name}", "expected a non-empty list of [row, col]")
        cells = []
        for k, cell in enumerate(cl):
            if (not isinstance(cell, list) or len(cell) != 2
                    or not all(isinstance(v, int) and not isinstance(v, bool) for v in cell)):
                raise InstanceError(source, f"{key}.{name}[{k}]", "expected [row, col] integers")
            if not (0 <= cell[0] < shape[0] and 0 <= cell[1] < shape[1]):
                raise InstanceError(source, f"{key}.{name}[{k}]", f"cell {cell} is outside the map")
            if walls[cell[0], cell[1]]:
                raise InstanceError(source, f"{key}.{name}[{k}]", f"cell {cell} is a wall")
            cells.append((cell[0], cell[1]))
        out[str(name)] = cells
    return out


def _normalize(cells):
    r0 = min(r for r, _ in cells)
    c0 = min(c for _, c in cells)
    return (r0, c0), tuple(sorted((r - r0, c - c0) for r, c in cells))


def _check_disjoint(bodies: dict, robot, what, source):
    seen: dict = {}
    for name, cells in bodies.items():
        for cell in cells:
            if cell in seen:
                raise InstanceError(source, f"{what} cell {list(cell)}",
                                    f"bodies {seen[cell]} and {name} overlap")
            seen[cell] = name
            if robot is not None and cell == robot:
                raise InstanceError(source, f"{what} cell {list(cell)}",
                                    f"body {name} overlaps the robot")


def load_grid_push(data: dict, source: str | None = None) -> GridWorld:
    """A parsed JSON dict -> :class:`GridWorld`, validated."""
    unknown = set(data) - KNOWN_FIELDS
    if unknown:
        raise InstanceError(source, f"field '{sorted(unknown)[0]}'",
                            f"unknown field (known: {', '.join(sorted(KNOWN_FIELDS))})")
    rows = _grid(data, "map", source)
    grows = _grid(data, "goal", source)
    if (len(grows), len(grows[0])) != (len(rows), len(rows[0])):
        raise InstanceError(source, "field 'goal'",
                            f"is {len(grows)}x{len(grows[0])}, map is {len(rows)}x{len(rows[0])}")
    walls, robots, cells = _scan(rows, "map", source)
    gwalls, grobots, gcells = _scan(grows, "goal", source)
    mismatch = next((p for p, (a, b) in enumerate(zip(walls.flat, gwalls.flat)) if a != b),
                    None)
    if mismatch is not None:
        r, c = divmod(mismatch, walls.W)
        raise InstanceError(source, f"goal row {r} col {c}",
                            "wall does not match the map" if walls[r, c] else
                            "wall that the map does not have")
    if len(robots) != 1:
        where = f"map row {robots[1][0]} col {robots[1][1]}" if robots else "field 'map'"
        raise InstanceError(source, where,
                            "no robot '@'" if not robots else "two robots '@' (exactly one)")
    if len(grobots) > 1:
        raise InstanceError(source, f"goal row {grobots[1][0]} col {grobots[1][1]}",
                            "two robot goals '@' (at most one)")
    robot = robots[0]
    robot_goal = grobots[0] if grobots else None
    for key, target in (("bodies", cells), ("goal_bodies", gcells)):
        for name, cl in _explicit(data, key, source, walls.shape, walls).items():
            if name in target:
                raise InstanceError(source, f"{key}.{name}", "body is also drawn in the grid")
            target[name] = cl
    _check_disjoint(cells, robot, "map", source)
    _check_disjoint(gcells, robot_goal, "goal", source)
    for name in gcells:
        if name not in cells:
            raise InstanceError(source, f"goal body {name}", "has no initial placement in the map")
    contacts = data.get("contacts", {})
    cof = data.get("cof", {})
    for key, spec in (("contacts", contacts), ("cof", cof)):
        if not isinstance(spec, dict):
            raise InstanceError(source, f"field '{key}'", "expected an object keyed by body name")
        for name in spec:
            if name not in cells:
                raise InstanceError(source, f"{key}.{name}", "unknown body name")
    bodies = []
    for name in sorted(cells, key=natural_key):
        if name not in gcells:
            raise InstanceError(source, f"body {name}", "has no goal placement in 'goal'")
        start, shape = _normalize(cells[name])
        goal, gshape = _normalize(gcells[name])
        if shape != gshape:
            raise InstanceError(source, f"goal body {name}",
                                "is not a translation of the body's shape in the map")
        mode = contacts.get(name, "any")
        if mode not in ("any", "cof"):
            raise InstanceError(source, f"contacts.{name}", f"unknown contact mode {mode!r} "
                                "(known: any, cof)")
        centre = cof.get(name)
        if centre is None:
            centre = (sum(r for r, _ in cells[name]) / len(cells[name]),
                      sum(c for _, c in cells[name]) / len(cells[name]))
        elif (not isinstance(centre, list) or len(centre) != 2
              or not all(isinstance(v, (int, float)) for v in centre)):
            raise InstanceError(source, f"cof.{name}", "expected [row, col] numbers")
        bodies.append(Body(name, shape, start, goal, mode,
                           (float(centre[0]) - start[0], float(centre[1]) - start[1])))
    max_chain = data.get("max_chain", 1)
    if not isinstance(max_chain, int) or isinstance(max_chain, bool) or max_chain < 1:
        raise InstanceError(source, "field 'max_chain'", "expected an integer >= 1")
    index = {b.name: i for i, b in enumerate(bodies)}
    groups = []
    spec = data.get("interchangeable", [])
    if not isinstance(spec, list):
        raise InstanceError(source, "field 'interchangeable'", "expected a list of lists of names")
    seen = set()
    for g, members in enumerate(spec):
        if not isinstance(members, list) or not members:
            raise InstanceError(source, f"interchangeable[{g}]", "expected a list of body names")
        for name in members:
            if name not in index:
                raise InstanceError(source, f"interchangeable[{g}]", f"unknown body name {name!r}")
            if name in seen:
                raise InstanceError(source, f"interchangeable[{g}]", f"body {name} is in two groups")
            seen.add(name)
            if bodies[index[name]].shape != bodies[index[members[0]]].shape:
                raise InstanceError(source, f"interchangeable[{g}]",
                                    f"bodies {members[0]} and {name} differ in shape")
        groups.append(tuple(sorted(index[name] for name in members)))
    return GridWorld(walls, tuple(bodies), robot, robot_goal, max_chain, tuple(groups),
                     source, str(data.get("note", "")), str(data.get("name", "")))


def parse_moves(moves, source=None) -> str:
    """A plan's ``moves`` field -> the expanded letters the checker replays; a count beyond
    :data:`~rearrange.geometry.grid.MAX_MOVES` is a :class:`PlanError`, refused before
    anything is allocated."""
    from rearrange.errors import PlanError
    from rearrange.geometry.grid import parse_moves as expand

    if not isinstance(moves, str):
        raise PlanError(source, "field 'moves'", "expected a string of l u r d / L U R D")
    try:
        return expand(moves)
    except ValueError as exc:
        raise PlanError(source, "field 'moves'", str(exc)) from None


def to_dict(world: GridWorld) -> dict:
    """The instance file form of a world (bodies with one-character names are drawn in the
    grids, others listed under ``bodies``/``goal_bodies``)."""
    h, w = world.shape
    grid = [["#" if world.walls[r, c] else " " for c in range(w)] for r in range(h)]
    goal = [row[:] for row in grid]
    extra, gextra = {}, {}
    for b in world.bodies:
        if len(b.name) == 1 and b.name not in "#@ .-_":
            for r, c in b.cells(b.start):
                grid[r][c] = b.name
            for r, c in b.cells(b.goal):
                goal[r][c] = b.name
        else:
            extra[b.name] = [list(x) for x in b.cells(b.start)]
            gextra[b.name] = [list(x) for x in b.cells(b.goal)]
    grid[world.robot[0]][world.robot[1]] = "@"
    if world.robot_goal is not None:
        goal[world.robot_goal[0]][world.robot_goal[1]] = "@"
    out: dict[str, Any] = {"kind": "grid-push", "map": ["".join(r) for r in grid],
           "goal": ["".join(r) for r in goal]}
    if extra:
        out["bodies"], out["goal_bodies"] = extra, gextra
    contacts = {b.name: b.contact for b in world.bodies if b.contact != "any"}
    if contacts:
        out["contacts"] = contacts
        out["cof"] = {b.name: [b.cof[0] + b.start[0], b.cof[1] + b.start[1]]
                      for b in world.bodies if b.contact != "any"}
    if world.max_chain != 1:
        out["max_chain"] = world.max_chain
    if world.groups:
        out["interchangeable"] = [[world.bodies[i].name for i in g] for g in world.groups]
    if world.note:
        out["note"] = world.note
    if world.name:
        out["name"] = world.name
    return out
