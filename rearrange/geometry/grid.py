"""The grid pushing world (``kind: "grid-push"``) and its reference semantics.

The discretized floor of Ben-Shahar & Rivlin (1998), Sec. II and VIII-A: walls, one robot
occupying one cell, movable rigid bodies of any polyomino shape, translation-only pushes
(2 DOF each).  A configuration ``Q = (q_R, q_M1, ..., q_Mn)`` is the robot's cell and one
*anchor* per body (the top-left corner of the body's bounding box).

This module holds the world and the one reference definition of a legal move
(:func:`apply_move`), which the independent checker replays.  The planners in
:mod:`rearrange.solver.push` use their own fast representations; they never call this
module's stepping code on their hot paths, so the checker stays an outside witness.
"""
from __future__ import annotations

import re
from dataclasses import dataclass, field
from functools import cached_property
from typing import TYPE_CHECKING, Any, Iterable, Sequence

if TYPE_CHECKING:
    import numpy as np

    from rearrange.budget import Budget
    from rearrange.result import CheckReport

#: Sokoban letters: step direction (d_row, d_col); upper case pushes.
DIRECTIONS: dict[str, tuple[int, int]] = {"l": (0, -1), "u": (-1, 0), "r": (0, 1), "d": (1, 0)}
LETTER: dict[tuple[int, int], str] = {v: k for k, v in DIRECTIONS.items()}

Cell = tuple[int, int]

#: ``bytes.translate`` table that swaps 0 and 1: the free cells of a blocked grid.
_INVERT = bytes([1, 0] + [0] * 254)


class BoolGrid:
    """An immutable H x W grid of booleans, kept as flat bytes (1 = True, row-major, cell
    ``(r, c)`` at ``r * W + c``).

    Why not a numpy array, as before: a small pushing problem's whole solve takes less time
    than importing numpy (``benchmarks/startup.py``), and the search reads single cells,
    where indexing bytes is several times faster than indexing an array.  Code that works
    on whole grids converts with ``np.asarray(grid)`` (the array protocol, computed once and
    kept read-only).

    >>> g = BoolGrid.from_rows(["#.#", "..#"])
    >>> g.shape, g[0, 0], g[1, 0], g.flat
    ((2, 3), True, False, b'\\x01\\x00\\x01\\x00\\x00\\x01')
    >>> g.inverted().flat
    b'\\x00\\x01\\x00\\x01\\x01\\x00'
    """

    __slots__ = ("H", "W", "flat", "_array")

    def __init__(self, H: int, W: int, flat: bytes | bytearray) -> None:
        if len(flat) != H * W:
            raise ValueError(f"{len(flat)} cells for a {H} x {W} grid")
        self.H, self.W = H, W
        self.flat = bytes(flat)
        self._array: Any = None

    @classmethod
    def from_rows(cls, rows: Sequence[str], true: str = "#") -> "BoolGrid":
        """The grid of a map's text rows: True where the character is in ``true``."""
        W = len(rows[0]) if rows else 0
        return cls(len(rows), W, bytes(ch in true for row in rows for ch in row))

    @classmethod
    def of(cls, grid: Any) -> "BoolGrid":
        """A BoolGrid of a 2-D boolean array or nested sequence (itself if it is one)."""
        if isinstance(grid, BoolGrid):
            return grid
        if hasattr(grid, "tobytes") and hasattr(grid, "shape"):   # a numpy array
            H, W = grid.shape
            return cls(H, W, grid.astype(bool).tobytes())
        rows = [list(row) for row in grid]
        return cls(len(rows), len(rows[0]) if rows else 0,
                   bytes(bool(x) for row in rows for x in row))

    @property
    def shape(self) -> tuple[int, int]:
        return (self.H, self.W)

    @property
    def size(self) -> int:
        return self.H * self.W

    def __getitem__(self, cell: tuple[int, int]) -> bool:
        r, c = cell
        if not (0 <= r < self.H and 0 <= c < self.W):
            raise IndexError(f"cell {cell} is outside the {self.H} x {self.W} grid")
        return self.flat[r * self.W + c] == 1

    def cells(self) -> Iterable[tuple[int, int]]:
        """The True cells, in row-major order."""
        W = self.W
        return (divmod(p, W) for p, x in enumerate(self.flat) if x)

    def inverted(self) -> "BoolGrid":
        return BoolGrid(self.H, self.W, self.flat.translate(_INVERT))

    def with_cells(self, cells: Iterable[tuple[int, int]], value: bool = True) -> "BoolGrid":
        """A copy with ``cells`` set to ``value``."""
        out = bytearray(self.flat)
        for r, c in cells:
            out[r * self.W + c] = value
        return BoolGrid(self.H, self.W, out)

    def __array__(self, dtype: Any = None, copy: Any = None) -> "np.ndarray":
        if self._array is None:
            import numpy as np

            a = np.frombuffer(self.flat, dtype=np.uint8).astype(bool).reshape(self.H, self.W)
            a.setflags(write=False)
            self._array = a
        a = self._array
        if dtype is not None and dtype is not bool:
            return a.astype(dtype)
        return a.copy() if copy else a

    def __eq__(self, other: object) -> bool:
        return isinstance(other, BoolGrid) and (self.H, self.W, self.flat) == \
            (other.H, other.W, other.flat)

    def __hash__(self) -> int:
        return hash((self.H, self.W, self.flat))

    def __repr__(self) -> str:
        return f"BoolGrid({self.H}, {self.W}, {self.flat!r})"


@dataclass(frozen=True)
class Body:
    """A movable rigid body M_i.

    ``shape`` are the cell offsets from the anchor (normalized: min row and col are 0);
    ``start`` and ``goal`` are anchors.  ``contact`` is ``"any"`` (the robot may push from
    any adjacent cell) or ``"cof"``: the pushing line must pass within half a cell of the
    centre of friction ``cof`` (an offset from the anchor, in cells).
    """

    name: str
    shape: tuple[Cell, ...]
    start: Cell
    goal: Cell
    contact: str = "any"
    cof: tuple[float, float] = (0.0, 0.0)

    def cells(self, anchor: Cell) -> list[Cell]:
        r, c = anchor
        return [(r + dr, c + dc) for dr, dc in self.shape]

    def allows(self, robot: Cell, anchor: Cell, direction: tuple[int, int]) -> bool:
        """The contact rule: may the robot at ``robot`` push this body (at ``anchor``) in
        ``direction``?  Adjacency is not checked here."""
        if self.contact == "any":
            return True
        if direction[0] == 0:  # a push along a row: the robot's row must hit the centre
            return abs((robot[0] - anchor[0]) - self.cof[0]) <= 0.5
        return abs((robot[1] - anchor[1]) - self.cof[1]) <= 0.5


@dataclass(frozen=True)
class GridWorld:
    """An immutable grid-push instance.

    ``walls`` is a :class:`BoolGrid` (a numpy array or nested lists given here are
    converted); ``bodies`` a tuple of :class:`Body`;
    ``groups`` tuples of body indices that are interchangeable (similar parts): a group is
    solved when its bodies occupy the group's goal anchors in any assignment.
    """

    walls: BoolGrid
    bodies: tuple[Body, ...]
    robot: Cell
    robot_goal: Cell | None = None
    max_chain: int = 1
    groups: tuple[tuple[int, ...], ...] = ()
    source: str | None = None
    note: str = ""
    name: str = ""
    kind: str = field(default="grid-push", init=False)

    def __post_init__(self) -> None:
        if not isinstance(self.walls, BoolGrid):
            object.__setattr__(self, "walls", BoolGrid.of(self.walls))

    @property
    def shape(self) -> tuple[int, int]:
        return self.walls.shape

    @property
    def n(self) -> int:
        return len(self.bodies)

    @cached_property
    def index(self) -> dict[str, int]:
        return {b.name: i for i, b in enumerate(self.bodies)}

    @cached_property
    def group_of(self) -> tuple[int | None, ...]:
        g: list[int | None] = [None] * self.n
        for gi, members in enumerate(self.groups):
            for i in members:
                g[i] = gi
        return tuple(g)

    def goal_anchors(self, i: int) -> tuple[Cell, ...]:
        """Goal anchors body ``i`` may end on: its own, or any of its group's."""
        gi = self.group_of[i]
        if gi is None:
            return (self.bodies[i].goal,)
        return tuple(sorted({self.bodies[j].goal for j in self.groups[gi]}))

    @property
    def start(self) -> "Config":
        return Config(self.robot, tuple(b.start for b in self.bodies))

    @property
    def goal_config(self) -> "Config":
        return Config(self.robot_goal, tuple(b.goal for b in self.bodies))

    def in_bounds(self, cell: Cell) -> bool:
        return 0 <= cell[0] < self.walls.H and 0 <= cell[1] < self.walls.W

    def is_free_static(self, cell: Cell) -> bool:
        return self.in_bounds(cell) and not self.walls[cell]


@dataclass(frozen=True)
class Config:
    """A composite configuration Q: the robot's cell and every body's anchor."""

    robot: Cell | None
    anchors: tuple[Cell, ...]

    def with_body(self, i: int, anchor: Cell, robot: Cell | None = None) -> "Config":
        anchors = list(self.anchors)
        anchors[i] = anchor
        return Config(self.robot if robot is None else robot, tuple(anchors))


class IllegalMove(Exception):
    """A move that the world's semantics forbid (raised by :func:`apply_move`)."""


def occupancy(world: GridWorld, anchors: Sequence[Cell]) -> dict[Cell, int]:
    """Map cell -> index of the body covering it."""
    occ: dict[Cell, int] = {}
    for i, (b, a) in enumerate(zip(world.bodies, anchors)):
        for cell in b.cells(a):
            occ[cell] = i
    return occ


def apply_move(world: GridWorld, config: Config, letter: str) -> Config:
    """The reference semantics of one Sokoban-letter step (DESIGN.md, grid-push).

    A lower-case letter walks into a free cell.  An upper-case letter steps into a body's
    cell and pushes it one cell; the pushed line of touching bodies may hold at most
    ``max_chain`` bodies, every destination cell must be free (the robot's own cell counts
    as free, since it advances with the push), and the first body's contact rule must
    allow the push.  Raises :class:`IllegalMove` with the reason.
    """
    if letter.lower() not in DIRECTIONS:
        raise IllegalMove(f"unknown move letter {letter!r}")
    d = DIRECTIONS[letter.lower()]
    r0 = config.robot
    assert r0 is not None, "a configuration a move is applied to has the robot on the grid"
    target = (r0[0] + d[0], r0[1] + d[1])
    if not world.is_free_static(target):
        raise IllegalMove(f"robot steps into a wall at {target}")
    occ = occupancy(world, config.anchors)
    if letter.islower():
        if target in occ:
            raise IllegalMove(f"walk '{letter}' runs into body {world.bodies[occ[target]].name}"
                              f" at {target} (a push is written in upper case)")
        return Config(target, config.anchors)
    if target not in occ:
        raise IllegalMove(f"push '{letter}' at {target} touches no body")
    first = occ[target]
    if not world.bodies[first].allows(r0, config.anchors[first], d):
        raise IllegalMove(f"contact rule of body {world.bodies[first].name} forbids pushing "
                          f"'{letter}' from {r0}")
    chain = [first]
    frontier = [first]
    while frontier:  # gather every body the moving line runs into
        nxt = []
        for i in frontier:
            for cell in world.bodies[i].cells(config.anchors[i]):
                dest = (cell[0] + d[0], cell[1] + d[1])
                if not world.is_free_static(dest):
                    raise IllegalMove(f"body {world.bodies[i].name} would enter a wall at {dest}")
                j = occ.get(dest)
                if j is not None and j not in chain:
                    chain.append(j)
                    nxt.append(j)
        frontier = nxt
    if len(chain) > world.max_chain:
        names = ", ".join(world.bodies[i].name for i in chain)
        raise IllegalMove(f"push moves {len(chain)} bodies ({names}); max_chain is "
                          f"{world.max_chain}")
    anchors = list(config.anchors)
    for i in chain:
        a = anchors[i]
        anchors[i] = (a[0] + d[0], a[1] + d[1])
    return Config(target, tuple(anchors))


def is_goal(world: GridWorld, config: Config) -> bool:
    """Every body on its goal (a group on its goal anchors in any assignment) and, when
    the goal names one, the robot on its goal cell."""
    if world.robot_goal is not None and config.robot != world.robot_goal:
        return False
    for i, b in enumerate(world.bodies):
        if world.group_of[i] is None and config.anchors[i] != b.goal:
            return False
    for members in world.groups:
        want = sorted(world.bodies[j].goal for j in members)
        have = sorted(config.anchors[j] for j in members)
        if want != have:
            return False
    return True


#: Longest plan the checker replays, in steps after run-length expansion (a bound on the
#: memory a plan file can ask for: ``{"moves": "2000000000r"}`` is refused, not expanded).
MAX_MOVES = 1_000_000

_NOT_A_MOVE = re.compile(r"[^lurdLURD0-9\s]")
_DANGLING = re.compile(r"[0-9]+(?![0-9lurdLURD])")
_RUN = re.compile(r"([0-9]+)([lurdLURD])")
_SPACE = re.compile(r"\s+")
_DIGIT = re.compile(r"[0-9]")
_STEP = re.compile(r"([0-9]*)([lurdLURD])")


def natural_key(name: str) -> list:
    """Sort key of body names that puts B2 before B10: the order the loader lists bodies
    in, and the order searches look at them in, so that a plan does not depend on the
    order a caller listed the bodies in."""
    return [(0, int(t), "") if t.isdigit() else (1, 0, t) for t in re.split(r"(\d+)", name) if t]


def parse_moves(moves: str, limit: int = MAX_MOVES) -> str:
    """Expand run-length encoded LURD (``3l2U`` -> ``lllUU``); whitespace is ignored.
    Raises ``ValueError`` for a letter that is not a move, a count with no letter, or more
    than ``limit`` steps in all (counted before anything is expanded).  Whole-string
    regular expressions, not a token loop: a million-letter plan parses in milliseconds.

    >>> parse_moves("3l2U")
    'lllUU'
    >>> parse_moves("2000000000r")
    Traceback (most recent call last):
    ...
    ValueError: run of 2000000000 steps: more than the limit of 1000000 steps
    """
    # the first problem in the text wins, as a reader scanning it would find it
    bad, dangling = _NOT_A_MOVE.search(moves), _DANGLING.search(moves)
    if bad is not None and (dangling is None or bad.start() < dangling.start()):
        raise ValueError(f"unknown move letter {bad.group()!r} at character {bad.start()}")
    if dangling is not None:
        raise ValueError("a repeat count not followed by a move letter")
    letters = _SPACE.sub("", moves)
    total = len(letters)
    for count, _letter in _RUN.findall(letters):
        if len(count.lstrip("0")) > len(str(limit)):
            raise ValueError(f"run of {count[:12]}{'...' if len(count) > 12 else ''} steps: "
                             f"more than the limit of {limit} steps")
        n = int(count)
        if n > limit:
            raise ValueError(f"run of {n} steps: more than the limit of {limit} steps")
        total += n - 1 - len(count)  # the run's letter counted once already, its digits not
    if total > limit:
        raise ValueError(f"{total}+ steps: more than the limit of {limit} steps")
    if not _DIGIT.search(letters):
        return letters
    return "".join(letter * int(count or 1) for count, letter in _STEP.findall(letters))


def replay(world: GridWorld, moves: str) -> CheckReport:
    """The independent checker: replay a move string from the start configuration.

    Returns a :class:`~rearrange.result.CheckReport`: valid when every step is legal and
    the final configuration is a goal; otherwise the first illegal step (0-based) and why.
    """
    from rearrange.result import CheckReport

    try:
        letters = parse_moves(moves)
    except ValueError as exc:
        return CheckReport(False, None, str(exc))
    return replay_letters(world, letters)


def replay_letters(world: GridWorld, letters: str, budget: Budget | None = None) -> CheckReport:
    """:func:`replay` of moves already expanded (by :func:`rearrange.io.grid_push.parse_moves`);
    ``budget`` (a :class:`~rearrange.budget.Budget`) is ticked once a step."""
    from rearrange.result import CheckReport

    config = world.start
    for k, letter in enumerate(letters):
        if budget is not None:
            budget.tick("check")
        try:
            config = apply_move(world, config, letter)
        except IllegalMove as exc:
            return CheckReport(False, k, f"'{letter}': {exc}")
    if not is_goal(world, config):
        wrong = [b.name for i, b in enumerate(world.bodies)
                 if world.group_of[i] is None and config.anchors[i] != b.goal]
        for members in world.groups:
            if sorted(config.anchors[j] for j in members) != \
                    sorted(world.bodies[j].goal for j in members):
                wrong.append("group " + "/".join(world.bodies[j].name for j in members))
        what = ", ".join(wrong) if wrong else f"robot at {config.robot}, goal {world.robot_goal}"
        return CheckReport(False, len(letters), f"plan ends off the goal: {what}")
    return CheckReport(True)
