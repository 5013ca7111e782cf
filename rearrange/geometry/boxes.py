"""Axis-aligned box worlds of Lindzey et al. 2014, Sec. 7 ("Axis-Aligned Box Obstacles").

Obstacles, the object M and the robots R are closed axis-aligned rectangles; contact and
sliding are allowed, interior overlap is not.  Positions are lower-left corners in a y-up
frame and the workspace boundary is an obstacle.

Exactness.  Every coordinate is snapped to a grid of pitch ``tolerance`` and held as an
integer number of *units* (``SCALE`` units a tolerance step), so the decomposition compares
integers only: two coordinates closer than the tolerance are the same coordinate.  ``SCALE``
is 4 so that midpoints of critical coordinates (tile centroids) and points one unit beside a
critical coordinate (``q + eps``, used to look across a tile boundary) are integers too.

>>> w = BoxWorld(workspace=(0, 0, 6, 3), obstacles=((3, 1, 4, 3),), object_size=(1, 1),
...              object_start=(0, 0), object_goal=(5, 0), robot_size=(1, 1))
>>> round(object_free_space(w).area, 6)
6.0
>>> len(robot_free_space(w, (0, 0)).geoms)   # left and right of the obstacle
2
"""
from __future__ import annotations

from dataclasses import dataclass, field

SCALE = 4


@dataclass(frozen=True)
class BoxWorld:
    """An immutable multirobot box world (instance ``kind: "multirobot-boxes"``)."""

    workspace: tuple
    obstacles: tuple
    object_size: tuple
    object_start: tuple
    object_goal: tuple | None
    robot_size: tuple
    robot_count: int | None = None
    robot_starts: tuple | None = None
    tolerance: float = 1e-6
    name: str = ""
    note: str = ""
    kind: str = "multirobot-boxes"
    source: str | None = field(default=None, compare=False)  # the file it came from

    @property
    def units(self) -> "UnitWorld":
        return unit_world(self)


def to_units(value: float, tolerance: float) -> int:
    """A world coordinate in integer units (snapped to the tolerance grid)."""
    return int(round(float(value) / tolerance)) * SCALE


def from_units(value, tolerance: float) -> float:
    return float(value) * tolerance / SCALE


@dataclass(frozen=True)
class UnitWorld:
    """The world in integer units: what the exact decomposition works on.

    ``ws`` is the workspace, ``obs`` the obstacle boxes, ``wm, hm`` the object's size and
    ``wr, hr`` the robots' size.
    """

    ws: tuple
    obs: tuple
    wm: int
    hm: int
    wr: int
    hr: int
    tolerance: float

    def u(self, value: float) -> int:
        return to_units(value, self.tolerance)

    def point(self, p) -> tuple:
        return (self.u(p[0]), self.u(p[1]))

    def world(self, p) -> list:
        return [from_units(p[0], self.tolerance), from_units(p[1], self.tolerance)]

    # --- C-space boxes (Minkowski sums); an open box is (xmin, ymin, xmax, ymax) -------
    def robot_cbox(self, box) -> tuple:
        """The robots' C-obstacle of a box: positions whose robot overlaps its interior."""
        return (box[0] - self.wr, box[1] - self.hr, box[2], box[3])

    def object_cbox_for_robot(self, q) -> tuple:
        """The robots' C-obstacle of the object placed at ``q``."""
        return (q[0] - self.wr, q[1] - self.hr, q[0] + self.wm, q[1] + self.hm)

    def robot_range(self) -> tuple:
        """Closed box of robot positions inside the workspace."""
        x0, y0, x1, y1 = self.ws
        return (x0, y0, x1 - self.wr, y1 - self.hr)

    def object_range(self) -> tuple:
        x0, y0, x1, y1 = self.ws
        return (x0, y0, x1 - self.wm, y1 - self.hm)

    def object_free(self, q) -> bool:
        """Is ``q`` in Q_M^free (object inside the workspace, no interior overlap)?"""
        x0, y0, x1, y1 = self.object_range()
        if not (x0 <= q[0] <= x1 and y0 <= q[1] <= y1):
            return False
        return not any(_open_overlap((q[0], q[1], q[0] + self.wm, q[1] + self.hm), o)
                       for o in self.obs)

    def robot_free(self, p, q) -> bool:
        """Is robot position ``p`` in Q_R^free(q)?"""
        x0, y0, x1, y1 = self.robot_range()
        if not (x0 <= p[0] <= x1 and y0 <= p[1] <= y1):
            return False
        box = (p[0], p[1], p[0] + self.wr, p[1] + self.hr)
        obj = (q[0], q[1], q[0] + self.wm, q[1] + self.hm)
        return not (_open_overlap(box, obj) or any(_open_overlap(box, o) for o in self.obs))


def _open_overlap(a, b) -> bool:
    return a[0] < b[2] and b[0] < a[2] and a[1] < b[3] and b[1] < a[3]


def unit_world(world: BoxWorld) -> UnitWorld:
    t = world.tolerance
    return UnitWorld(ws=tuple(to_units(v, t) for v in world.workspace),
                     obs=tuple(tuple(to_units(v, t) for v in o) for o in world.obstacles),
                     wm=to_units(world.object_size[0], t), hm=to_units(world.object_size[1], t),
                     wr=to_units(world.robot_size[0], t), hr=to_units(world.robot_size[1], t),
                     tolerance=t)


# --- shapely views (rendering, cross-checks); the decomposition itself is combinatorial ---
def _box(b):
    from shapely.geometry import box

    return box(*b)


def minkowski_box(obstacle, size) -> tuple:
    """C-obstacle of ``obstacle`` for a box of ``size`` positioned by its lower-left corner:
    the Minkowski sum of the obstacle with the reflected body."""
    return (obstacle[0] - size[0], obstacle[1] - size[1], obstacle[2], obstacle[3])


def object_free_space(world: BoxWorld, grid_size: float | None = None):
    """Q_M^free as a shapely geometry: the object's position range minus the C-obstacles.

    Zero-width corridors (the object fitting exactly) have no area and drop out of this
    polygon; the exact decomposition keeps them (see ``boxes_arrangement``).
    """
    from shapely.ops import unary_union

    x0, y0, x1, y1 = world.workspace
    w, h = world.object_size
    rng = _box((x0, y0, x1 - w, y1 - h))
    cobs = unary_union([_box(minkowski_box(o, (w, h))) for o in world.obstacles])
    return rng.difference(cobs, grid_size=grid_size or world.tolerance)


def robot_free_space(world: BoxWorld, q_m, grid_size: float | None = None):
    """Q_R^free(q_M) as a shapely MultiPolygon (one polygon per connected component of
    positive area)."""
    from shapely.geometry import MultiPolygon, Polygon
    from shapely.ops import unary_union

    x0, y0, x1, y1 = world.workspace
    w, h = world.robot_size
    mw, mh = world.object_size
    rng = _box((x0, y0, x1 - w, y1 - h))
    boxes = [minkowski_box(o, (w, h)) for o in world.obstacles]
    boxes.append(minkowski_box((q_m[0], q_m[1], q_m[0] + mw, q_m[1] + mh), (w, h)))
    free = rng.difference(unary_union([_box(b) for b in boxes]),
                          grid_size=grid_size or world.tolerance)
    if isinstance(free, Polygon):
        return MultiPolygon([free]) if not free.is_empty else MultiPolygon()
    polys = [g for g in getattr(free, "geoms", []) if isinstance(g, Polygon) and g.area > 0]
    return MultiPolygon(polys)


def critical_coordinates(uw, axis: int, extra=()) -> list:
    """Critical object coordinates along ``axis`` (0: x, 1: y) inside the object's range."""
    size_r = uw.wr if axis == 0 else uw.hr
    size_m = uw.wm if axis == 0 else uw.hm
    lo, hi = uw.object_range()[axis], uw.object_range()[axis + 2]
    fixed = {uw.robot_range()[axis], uw.robot_range()[axis + 2]}
    for o in uw.obs:
        cb = uw.robot_cbox(o)
        fixed.update((cb[axis], cb[axis + 2]))
    out = {lo, hi}
    for f in fixed:
        out.update((f + size_r, f - size_m))
    for o in uw.obs:  # boundaries of Q_M^free
        out.update((o[axis] - size_m, o[axis + 2]))
    out.update(extra)
    return sorted(c for c in out if lo <= c <= hi)


#: The most grid cells a decomposition may label: object positions (strata, counted on
#: the critical-coordinate grid) times the cells of one robot grid (docs/input_limits.md).
MAX_DECOMPOSITION_CELLS = 10**9


def decomposition_size(uw: UnitWorld, extra=()) -> tuple[int, int]:
    """``(strata, cells)``: an upper bound on the strata of the exact decomposition and the
    cells of each robot grid it labels, counted from the critical coordinates alone, before
    any work: their product is the work (and, kept, the memory) the decomposition costs."""
    strata = 1
    cells = 1
    for axis in (0, 1):
        n = len(critical_coordinates(uw, axis, [p[axis] for p in extra]))
        strata *= max(1, 2 * n - 1)
        r = uw.robot_range()
        lines = {r[axis], r[axis + 2]}
        for o in uw.obs:
            cb = uw.robot_cbox(o)
            lines.update((cb[axis], cb[axis + 2]))
        cells *= 2 * (len(lines) + 2) - 1  # and the object's two sides
    return strata, cells
