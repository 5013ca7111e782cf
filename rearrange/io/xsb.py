"""Sokoban ``.xsb`` levels as grid-push instances (DESIGN.md: "Sokoban .xsb levels import
as grid-push instances with unlabelled goals").

Sokoban is the paper's world with one-cell bodies and similar parts: Ben-Shahar & Rivlin
(1998, Sec. I) cite it as the PSPACE-complete special case of their problem.  Board
characters: ``#`` wall, space/``-``/``_`` floor, ``@`` player, ``+`` player on a goal,
``$`` box, ``*`` box on a goal, ``.`` goal.

The reader is the robust one of ``shared/data/sokoban/README.md``: a level is a maximal
run of lines made only of board characters and holding at least one ``#``; every other
line is metadata or a separator.  A level's title is the last ``; N`` comment or
``Title:`` line before it.

>>> rows = ["#####", "#@$.#", "#####"]
>>> d = level_to_instance(rows, "tiny")
>>> d["map"], d["bodies"], d["goal_bodies"], d["interchangeable"]
(['#####', '#@  #', '#####'], {'B1': [[1, 2]]}, {'B1': [[1, 3]]}, [['B1']])
"""
from __future__ import annotations

from collections import deque
from pathlib import Path
from typing import TYPE_CHECKING, Any, Sequence

from rearrange.errors import InstanceError

if TYPE_CHECKING:
    from rearrange.io.files import StrPath

BOARD = set("# @+$*.-_")
#: collections whose header does not name the author (shared/data/sokoban/README.md)
KNOWN_AUTHORS = {"microban": "David W. Skinner", "boxoban": "DeepMind (boxoban-levels, "
                 "Apache-2.0; Racanière et al. 2017, Guez et al. 2018)"}


def _is_board(line: str) -> bool:
    return bool(line.strip()) and "#" in line and set(line) <= BOARD


def read_collection(path: StrPath) -> tuple[str, list[tuple[str, list[str]]]]:
    """``(credit, levels)`` of a level file: the credit line (collection and author, from
    the header comments) and every level as ``(title, rows)``, rows padded to one width
    with floor (:func:`level_to_instance` walls in whatever lies outside)."""
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8", errors="replace")
    except OSError as exc:
        raise InstanceError(str(path), None, f"cannot read: {exc}") from None
    levels: list[tuple[str, list[str]]] = []
    run: list[str] = []
    title: str | None = None
    header: list[str] = []
    for raw in text.split("\n") + [""]:
        line = raw.rstrip("\r")
        if _is_board(line):
            run.append(line.rstrip())
            continue
        if run:
            if not levels and header and header[-1] == title:
                header.pop()  # the first level's title comment is not part of the header
            width = max(len(r) for r in run)
            levels.append((title or str(len(levels) + 1), [r.ljust(width) for r in run]))
            run, title = [], None
        s = line.strip()
        if s.startswith(";"):
            title = s[1:].strip() or title
            if not levels:
                header.append(s[1:].strip())
        elif s.lower().startswith("title:"):
            title = s[6:].strip() or title
        elif not levels and s:
            header.append(s)
    return _credit(path, header), levels


def read_levels(path: StrPath) -> list[tuple[str, list[str]]]:
    """Every level of an ``.xsb`` file as ``(title, rows)``."""
    return read_collection(path)[1]


def _credit(path: Path, header: list[str]) -> str:
    """``"<collection line>, by <author>"`` from the header: its first line, and the
    author from a ``Copyright:``/``Author:`` line or the known collections."""
    header = [h for h in header if h]
    what = header[0] if header else path.stem
    author = None
    for h in header:
        for key in ("copyright:", "author:"):
            if h.lower().startswith(key):
                author = h[len(key):].strip()
    if author is None:
        key = f"{what} {path}".lower()
        author = next((a for k, a in KNOWN_AUTHORS.items() if k in key), None)
    return f"{what}, by {author}" if author else what


def _outside(rows: list[str], seeds: Sequence[tuple[int, int]]) -> set[tuple[int, int]]:
    """Cells not reachable through non-wall cells from the player, a box or a goal (the
    outside of the walled area, and sealed-off pockets); boxes do not stop the flood,
    since they stand inside."""
    H, W = len(rows), len(rows[0])
    seen = set(seeds)
    queue = deque(seeds)
    while queue:
        r, c = queue.popleft()
        for rr, cc in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if 0 <= rr < H and 0 <= cc < W and (rr, cc) not in seen and rows[rr][cc] != "#":
                seen.add((rr, cc))
                queue.append((rr, cc))
    return {(r, c) for r in range(H) for c in range(W)
            if rows[r][c] != "#" and (r, c) not in seen}


def level_to_instance(rows: list[str], title: str, *, labelled: bool = False,
                      note: str = "", source: str | None = None) -> dict[str, Any]:
    """One level -> a grid-push instance dict (for :func:`rearrange.io.grid_push.load_grid_push`).

    Boxes are bodies ``B1..Bn`` in row-major order, listed explicitly under ``bodies``;
    goal ``k`` in row-major order is box ``k``'s goal.  Unless ``labelled``, all boxes form
    one ``interchangeable`` group (a Sokoban level: any box on any goal); ``labelled``
    keeps the row-major assignment as a labelled problem.  Cells outside the walls become
    walls.  Raises :class:`InstanceError` for no player, two players, or a box count
    different from the goal count.
    """
    where = f"level {title}"
    width = max(len(r) for r in rows)
    rows = [r.ljust(width) for r in rows]
    players: list[tuple[int, int]] = []
    boxes: list[tuple[int, int]] = []
    goals: list[tuple[int, int]] = []
    for r, row in enumerate(rows):
        for c, ch in enumerate(row):
            if ch not in BOARD:
                raise InstanceError(source, f"{where} row {r} col {c}",
                                    f"unknown board character {ch!r}")
            if ch in "@+":
                players.append((r, c))
            if ch in "$*":
                boxes.append((r, c))
            if ch in ".+*":
                goals.append((r, c))
    if not players:
        raise InstanceError(source, where, "no player '@' or '+'")
    if len(players) > 1:
        raise InstanceError(source, where, f"two players, at row {players[0][0]} col "
                            f"{players[0][1]} and row {players[1][0]} col {players[1][1]}")
    if len(boxes) != len(goals):
        raise InstanceError(source, where, f"{len(boxes)} box(es) but {len(goals)} goal(s)")
    outside = _outside(rows, players + boxes + goals)
    grid = ["".join("#" if ch == "#" or (r, c) in outside else " " for c, ch in enumerate(row))
            for r, row in enumerate(rows)]
    start = [list(row) for row in grid]
    start[players[0][0]][players[0][1]] = "@"
    names = [f"B{k + 1}" for k in range(len(boxes))]
    data: dict[str, Any] = {"kind": "grid-push", "name": title, "map": ["".join(r) for r in start],
            "goal": grid}
    if boxes:
        data["bodies"] = {n: [list(b)] for n, b in zip(names, boxes)}
        data["goal_bodies"] = {n: [list(g)] for n, g in zip(names, goals)}
        if not labelled:
            data["interchangeable"] = [names]
    data["note"] = (f"{note}; " if note else "") + f"level {title}" + \
        (" (labelled: box k to goal k in row-major order)" if labelled else "")
    return data


def parse_level_ranges(spec: str, count: int, source: str | None = None) -> list[int]:
    """``"1-10,15"`` -> 0-based level indices (1-based, inclusive ranges in the spec).

    >>> parse_level_ranges("2-4,7", 10)
    [1, 2, 3, 6]
    """
    out: list[int] = []
    for part in spec.split(","):
        part = part.strip()
        lo, _, hi = part.partition("-")
        try:
            a, b = int(lo), int(hi or lo)
        except ValueError:
            raise InstanceError(source, "option --levels",
                                f"expected ranges like 1-10,15, got {part!r}") from None
        if not 1 <= a <= b <= count:
            raise InstanceError(source, "option --levels",
                                f"range {part!r} is outside 1-{count}")
        out.extend(k for k in range(a - 1, b) if k not in out)
    return out
