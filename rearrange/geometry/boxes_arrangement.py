"""Exact connected components of Q_R^free(q_M) for box worlds (Lindzey et al. 2014, Sec. 7.1).

The robots' free space is a closed box minus a union of open boxes (the C-obstacles of the
obstacles and of the object).  Its topology depends only on the order of the boxes'
coordinates, so we cut the plane along every coordinate into a *doubled grid*: index ``2k``
is the line ``x = xs[k]``, index ``2k + 1`` the open interval ``(xs[k], xs[k + 1])``.  A
grid stratum (open cell, open edge or vertex) is either wholly free or wholly blocked, and
because the free set is closed, two free strata touch exactly when they are 4-neighbours in
the doubled grid.  Labelling that grid gives the components exactly, zero-width ones (a
robot fitting a slot exactly) included, which a polygon library would drop.

Components are numbered in raster order of the doubled grid.  For two object positions in
one stratum of the decomposition the coordinate order is the same, hence the grid and its
numbering are identical: the numbering is canonical per stratum.

>>> from rearrange.geometry.boxes import UnitWorld
>>> uw = UnitWorld(ws=(0, 0, 12, 4), obs=(), wm=4, hm=4, wr=4, hr=4, tolerance=1.0)
>>> robot_grid(uw, [(4, 0)]).count(0)
2
"""
from __future__ import annotations

import bisect

import numpy as np

_CROSS = np.array([[0, 1, 0], [1, 1, 1], [0, 1, 0]])


class RobotGrid:
    """Doubled grid of robot positions for one or several object positions.

    ``labels(k)`` labels the free space with the object at ``positions[k]`` (0: blocked,
    1..N: components).
    """

    def __init__(self, uw, positions, blocked_extra=()):
        self.uw = uw
        self.positions = [tuple(p) for p in positions]
        fixed = [uw.robot_cbox(o) for o in uw.obs]
        objs = [uw.object_cbox_for_robot(q) for q in self.positions]
        rx0, ry0, rx1, ry1 = uw.robot_range()
        xs = {rx0, rx1}
        ys = {ry0, ry1}
        for b in fixed + objs + list(blocked_extra):
            xs.update((b[0], b[2]))
            ys.update((b[1], b[3]))
        self.xs = sorted(xs)
        self.ys = sorted(ys)
        self._xpos = {v: k for k, v in enumerate(self.xs)}
        self._ypos = {v: k for k, v in enumerate(self.ys)}
        nx, ny = 2 * len(self.xs) - 1, 2 * len(self.ys) - 1
        base = np.zeros((nx, ny), dtype=bool)
        # outside the workspace's robot range is blocked (the boundary is an obstacle)
        base[:2 * self._xpos[rx0], :] = True
        base[2 * self._xpos[rx1] + 1:, :] = True
        base[:, :2 * self._ypos[ry0]] = True
        base[:, 2 * self._ypos[ry1] + 1:] = True
        for b in fixed:
            self._block(base, b)
        for b in blocked_extra:
            self._block(base, b)
        self.base = base
        self._objs = objs
        self._labels = {}

    def _block(self, mask, b):
        i0, i1 = 2 * self._xpos[b[0]] + 1, 2 * self._xpos[b[2]]
        j0, j1 = 2 * self._ypos[b[1]] + 1, 2 * self._ypos[b[3]]
        if i0 < i1 and j0 < j1:  # an open box of positive extent in both axes
            mask[i0:i1, j0:j1] = True

    def free(self, k: int) -> np.ndarray:
        mask = self.base.copy()
        self._block(mask, self._objs[k])
        return ~mask

    def labels(self, k: int = 0) -> np.ndarray:
        if k not in self._labels:
            from scipy.ndimage import label

            lab, _ = label(self.free(k), structure=_CROSS)
            self._labels[k] = lab
        return self._labels[k]

    def count(self, k: int = 0) -> int:
        return int(self.labels(k).max())

    # --- coordinates <-> doubled indices ----------------------------------------------
    def xi(self, x) -> int:
        return _locate(self.xs, x)

    def yi(self, y) -> int:
        return _locate(self.ys, y)

    def cell_of(self, p) -> tuple:
        return (self.xi(p[0]), self.yi(p[1]))

    def rep(self, i: int, j: int) -> tuple:
        """Representative point of a doubled-grid stratum (vertex, edge midpoint, centroid)."""
        return (_coord(self.xs, i), _coord(self.ys, j))

    def component_of(self, p, k: int = 0) -> int:
        i, j = self.cell_of(p)
        return int(self.labels(k)[i, j])

    def trailing_line(self, q, direction) -> int:
        """Doubled index of the line of robot positions touching the trailing face of the
        object at ``q`` for a push in ``direction`` (x index for x pushes, else y)."""
        uw = self.uw
        if direction[0]:
            return self.xi(q[0] - uw.wr if direction[0] > 0 else q[0] + uw.wm)
        return self.yi(q[1] - uw.hr if direction[1] > 0 else q[1] + uw.hm)

    def on_trailing_line(self, cell, q, direction) -> tuple:
        """``cell`` moved onto the trailing line of the object at ``q`` (same position
        across the push)."""
        line = self.trailing_line(q, direction)
        return (line, cell[1]) if direction[0] else (cell[0], line)

    def contact_cells(self, k: int, direction) -> list:
        """Free robot positions on the object's trailing face for a push in ``direction``
        whose faces overlap the object's with non-zero length (Sec. 7.2): the strata of
        the trailing line strictly inside the open overlap range.  A point stratum counts:
        a robot fitting a slot exactly still pushes face to face.  (Read literally, the
        paper measures the free part of the C-obstacle edge, which would make such exact
        fits unable to push; we follow the physical face-contact semantics instead.)
        Returns doubled-grid cells on the trailing line."""
        q = self.positions[k]
        uw = self.uw
        line = self.trailing_line(q, direction)
        if direction[0]:
            lo, hi = self.yi(q[1] - uw.hr), self.yi(q[1] + uw.hm)
            cells = [(line, j) for j in range(lo + 1, hi)]
        else:
            lo, hi = self.xi(q[0] - uw.wr), self.xi(q[0] + uw.wm)
            cells = [(i, line) for i in range(lo + 1, hi)]
        lab = self.labels(k)
        return [c for c in cells if 0 <= c[0] < lab.shape[0] and 0 <= c[1] < lab.shape[1]
                and lab[c] > 0]

    def path(self, k: int, start_cell, goal_cells) -> list | None:
        """Shortest 4-neighbour path of free strata (object at ``positions[k]``) from
        ``start_cell`` to the nearest of ``goal_cells``; the straight segments between
        consecutive representatives stay in the free set because each lies in the closure
        of one free stratum."""
        from collections import deque

        lab = self.labels(k)
        goals = set(goal_cells)
        if lab[start_cell] == 0:
            return None
        prev = {start_cell: None}
        queue = deque([start_cell])
        found = None
        while queue:
            c = queue.popleft()
            if c in goals:
                found = c
                break
            for n in ((c[0] + 1, c[1]), (c[0] - 1, c[1]), (c[0], c[1] + 1), (c[0], c[1] - 1)):
                if 0 <= n[0] < lab.shape[0] and 0 <= n[1] < lab.shape[1] and lab[n] \
                        and n not in prev:
                    prev[n] = c
                    queue.append(n)
        if found is None:
            return None
        out, c = [], found
        while c is not None:
            out.append(c)
            c = prev[c]
        return out[::-1]


def robot_grid(uw, positions, blocked_extra=()) -> RobotGrid:
    return RobotGrid(uw, positions, blocked_extra)


def locate(coords, v) -> int:
    """Doubled index of ``v`` among sorted ``coords`` (2k on coords[k], odd between)."""
    return _locate(coords, v)


def midpoint(coords, i):
    """Coordinate of doubled index ``i`` (the middle of an open interval)."""
    return _coord(coords, i)


def _locate(coords, v) -> int:
    k = bisect.bisect_left(coords, v)
    if k < len(coords) and coords[k] == v:
        return 2 * k
    return 2 * k - 1


def _coord(coords, i):
    if i % 2 == 0:
        return coords[i // 2]
    return (coords[i // 2] + coords[i // 2 + 1]) / 2


def refine_map(fine, coarse) -> np.ndarray:
    """Doubled index in ``coarse`` of every doubled index of ``fine`` (``coarse`` a subset
    of ``fine``): lets labels of one grid be read on a refinement of it."""
    f = np.asarray(fine, dtype=np.float64)
    c = np.asarray(coarse, dtype=np.float64)
    coords = np.empty(2 * len(f) - 1)
    coords[0::2] = f
    coords[1::2] = (f[:-1] + f[1:]) / 2
    k = np.searchsorted(c, coords, side="left")
    exact = (k < len(c)) & (c[np.minimum(k, len(c) - 1)] == coords)
    out = np.where(exact, 2 * k, 2 * k - 1)
    # beyond the coarse grid's ends lies only blocked space (outside the robots' range)
    return np.clip(out, 0, 2 * len(c) - 2)
