"""Random maze-like pushing worlds of rooms and corridors (Sec. IX, Fig. 18).

Rooms come from recursive division: a region is split by a wall with one or two doors
(one cell wide: the narrow passages) until it is small enough.  Bodies get polyomino
shapes; their initial and goal placements are drawn at random with cells in and beside
narrow passages weighted ``narrow_weight`` times higher, as the paper does "in order to
reduce the number of trivial problems".  Pure geometry: the filter that keeps only
non-trivial problems lives in :mod:`rearrange.solver.push.generate`.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any, Callable, Sequence

import numpy as np

from rearrange.geometry.grid import Body, BoolGrid, Cell, GridWorld

SHAPES: dict[str, tuple[Cell, ...]] = {
    "1": ((0, 0),),
    "2h": ((0, 0), (0, 1)),
    "2v": ((0, 0), (1, 0)),
    "L": ((0, 0), (1, 0), (1, 1)),
    "sq": ((0, 0), (0, 1), (1, 0), (1, 1)),
}


@dataclass(frozen=True)
class MazeSpec:
    """Parameters of the generator; the defaults make problems like the paper's."""

    rows: int = 16
    cols: int = 24
    movables: int = 5
    min_room: int = 4          # a region narrower than 2 * min_room + 1 is not split
    narrow_weight: float = 6.0
    shapes: tuple[tuple[str, float], ...] = (("1", 0.5), ("2h", 0.15), ("2v", 0.15), ("L", 0.1),
                                             ("sq", 0.1))
    cof: bool = True           # pushes through the centre of friction (as the paper's PPP)
    extra_doors: float = 0.5   # chance of a second door in a dividing wall
    # (cells, probability)
    door_widths: tuple[tuple[int, float], ...] = ((1, 0.5), (2, 0.35), (3, 0.15))


#: named parameter sets of :class:`MazeSpec` (the benchmarks' ``--family``)
FAMILIES: dict[str, dict[str, Any]] = {
    # the experiment's mazes: narrow doors, mixed polyominoes, cof contacts
    "maze": {},
    # rooms with wide doors and unit bodies, placed uniformly: mostly linear problems
    "open": {"shapes": (("1", 1.0),), "cof": False, "narrow_weight": 1.0,
             "door_widths": ((2, 0.5), (3, 0.5))},
}


def _door(rng: np.random.Generator, lo: int, hi: int, spec: MazeSpec) -> range:
    """Cells of one door of random width in the span lo..hi."""
    widths, probs = zip(*spec.door_widths)
    wdt = int(widths[int(rng.choice(len(widths), p=np.array(probs) / sum(probs)))])
    start = int(rng.integers(lo, max(lo, hi - wdt + 1) + 1))
    return range(start, min(hi, start + wdt - 1) + 1)


def _divide(walls: np.ndarray, r0: int, c0: int, r1: int, c1: int, rng: np.random.Generator,
            spec: MazeSpec) -> None:
    """Recursive division of the open box rows r0..r1, cols c0..c1 (inclusive)."""
    h, w = r1 - r0 + 1, c1 - c0 + 1
    can_h = h >= 2 * spec.min_room + 1
    can_v = w >= 2 * spec.min_room + 1
    if not (can_h or can_v):
        return
    horizontal = can_h and (not can_v or (h > w if h != w else rng.random() < 0.5))
    if horizontal:
        r = int(rng.integers(r0 + spec.min_room, r1 - spec.min_room + 1))
        walls[r, c0:c1 + 1] = True
        for _ in range(1 + (rng.random() < spec.extra_doors)):
            for c in _door(rng, c0, c1, spec):
                walls[r, c] = False
        _divide(walls, r0, c0, r - 1, c1, rng, spec)
        _divide(walls, r + 1, c0, r1, c1, rng, spec)
    else:
        c = int(rng.integers(c0 + spec.min_room, c1 - spec.min_room + 1))
        walls[r0:r1 + 1, c] = True
        for _ in range(1 + (rng.random() < spec.extra_doors)):
            for r in _door(rng, r0, r1, spec):
                walls[r, c] = False
        _divide(walls, r0, c0, r1, c - 1, rng, spec)
        _divide(walls, r0, c + 1, r1, c1, rng, spec)


def maze_walls(spec: MazeSpec, rng: np.random.Generator) -> np.ndarray:
    walls = np.zeros((spec.rows, spec.cols), dtype=bool)
    walls[0, :] = walls[-1, :] = walls[:, 0] = walls[:, -1] = True
    _divide(walls, 1, 1, spec.rows - 2, spec.cols - 2, rng, spec)
    return walls


def narrowness(walls: np.ndarray) -> np.ndarray:
    """1 for ordinary floor; for cells of narrow passages (walls on both sides along one
    axis) and their neighbours, the cell counts as narrow (value 2 and 1.5)."""
    free = ~walls
    H, W = walls.shape
    narrow = np.zeros((H, W), dtype=bool)
    up, down = np.roll(walls, 1, 0), np.roll(walls, -1, 0)
    left, right = np.roll(walls, 1, 1), np.roll(walls, -1, 1)
    narrow |= free & up & down
    narrow |= free & left & right
    near = np.zeros_like(narrow)
    near[1:, :] |= narrow[:-1, :]
    near[:-1, :] |= narrow[1:, :]
    near[:, 1:] |= narrow[:, :-1]
    near[:, :-1] |= narrow[:, 1:]
    out = np.ones((H, W))
    out[free & near] = 1.5
    out[narrow] = 2.0
    out[walls] = 0.0
    return out


def _weights(walls: np.ndarray, spec: MazeSpec) -> np.ndarray:
    n = narrowness(walls)
    return np.where(n >= 1.5, spec.narrow_weight, 1.0) * (n > 0)


def _place(shape: Sequence[Cell], walls: np.ndarray, taken: set[Cell], weights: np.ndarray,
           rng: np.random.Generator, tries: int = 200
           ) -> tuple[Cell, list[Cell]] | tuple[None, None]:
    H, W = walls.shape
    flat_w = weights.ravel()
    p = flat_w / flat_w.sum()
    for _ in range(tries):
        cell = int(rng.choice(H * W, p=p))
        r, c = divmod(cell, W)
        # the weighted cell is one of the body's cells: shift by a random shape offset
        dr, dc = shape[int(rng.integers(len(shape)))]
        a = (r - dr, c - dc)
        cells = [(a[0] + sr, a[1] + sc) for sr, sc in shape]
        if all(0 <= x < H and 0 <= y < W and not walls[x, y] and (x, y) not in taken
               for x, y in cells):
            return a, cells
    return None, None


def random_maze_world(spec: MazeSpec, seed: int | Sequence[int] | None,
                      movable: Callable[[np.ndarray, Body], bool] | None = None
                      ) -> GridWorld | None:
    """One random world (or None when the bodies do not fit).

    ``movable(walls, body) -> bool`` (optional) vets each body: its goal is redrawn until
    the body can reach it (the caller decides how to test that; geometry does no search).
    """
    rng = np.random.default_rng(seed)
    walls = maze_walls(spec, rng)
    weights = _weights(walls, spec)
    names, probs = zip(*spec.shapes)
    probs = np.array(probs, dtype=float) / sum(probs)
    taken: set[Cell] = set()
    gtaken: set[Cell] = set()
    bodies: list[Body] = []
    width = len(str(spec.movables))
    for k in range(spec.movables):
        shape = SHAPES[names[int(rng.choice(len(names), p=probs))]]
        centre = (float(np.mean([r for r, _ in shape])), float(np.mean([c for _, c in shape])))
        # letters as in the paper's figures while they last, then M01, M02, ...
        name = chr(ord("A") + k) if spec.movables <= 26 else f"M{k + 1:0{width}d}"
        # a shape that cannot get home through the doors of its region is redrawn, and
        # after 20 draws replaced by a single cell (a 2x2 block cannot pass a 1-cell door)
        for attempt in range(40):
            if attempt == 20:
                shape = SHAPES["1"]
                centre = (0.0, 0.0)
            start, cells = _place(shape, walls, taken, weights, rng)
            goal, gcells = _place(shape, walls, gtaken, weights, rng)
            if start is None or goal is None:
                return None
            assert cells is not None and gcells is not None  # placed with their anchors
            body = Body(name, tuple(sorted(shape)), start, goal, "cof" if spec.cof else "any",
                        centre)
            if movable is None or movable(walls, body):
                break
        else:
            return None
        taken |= set(cells)
        gtaken |= set(gcells)
        bodies.append(body)
    free = [tuple(x) for x in np.argwhere(~walls) if tuple(x) not in taken]
    robot = free[int(rng.integers(len(free)))]
    return GridWorld(BoolGrid.of(walls), tuple(bodies), robot, None, 1, (),
                     note=f"random maze (Sec. IX), seed {seed!r}")
