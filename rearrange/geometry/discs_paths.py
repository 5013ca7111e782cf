"""Transit paths for a disc robot inside one component of its free space (Sec. 7.2: "each
transit is a motion planning problem that can be solved easily by a standard" planner).

The free region is a polygon of robot *centres*.  Paths are found on a grid of pitch ``h``
whose points keep a clearance of ``h`` inside the region, so that the straight segment
between 8-neighbours stays inside (its midpoint is within h/sqrt(2) of a grid point), then
shortened by replacing runs of vertices with a straight segment wherever the region
contains it.  The pitch is halved (a few times) when a narrow passage defeats the grid.
"""
from __future__ import annotations

import heapq
import math

import numpy as np
import shapely
from shapely.geometry import LineString, Point
from shapely.prepared import prep


def _grid_path(region, pr, a, b, h, budget=None):
    inner = region.buffer(-h)
    if inner.is_empty:
        return None
    x0, y0, x1, y1 = inner.bounds
    nx_, ny_ = int((x1 - x0) / h) + 2, int((y1 - y0) / h) + 2
    if nx_ * ny_ > 400_000:
        return None
    xs = x0 + h * np.arange(nx_)
    ys = y0 + h * np.arange(ny_)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    ok = shapely.contains_xy(inner, gx, gy)
    cells = np.argwhere(ok)
    if not len(cells):
        return None

    def attach(p):
        # the nearest grid points seen straight from p
        d = (gx[ok] - p[0]) ** 2 + (gy[ok] - p[1]) ** 2
        for k in np.argsort(d, kind="stable")[:24]:
            i, j = cells[k]
            if pr.contains(LineString([p, (gx[i, j], gy[i, j])])):
                return int(i), int(j)
        return None

    sa, sb = attach(a), attach(b)
    if sa is None or sb is None:
        return None
    dist = {sa: 0.0}
    parent = {sa: None}
    heap = [(math.dist((gx[sa], gy[sa]), b), 0.0, sa)]
    steps = [(di, dj) for di in (-1, 0, 1) for dj in (-1, 0, 1) if di or dj]
    while heap:
        _, d, c = heapq.heappop(heap)
        if c == sb:
            break
        if d > dist[c]:
            continue
        if budget is not None:
            budget.tick("transit path", 8)
        for di, dj in steps:
            n = (c[0] + di, c[1] + dj)
            if not (0 <= n[0] < nx_ and 0 <= n[1] < ny_) or not ok[n]:
                continue
            nd = d + h * math.hypot(di, dj)
            if nd < dist.get(n, math.inf):
                dist[n] = nd
                parent[n] = c
                heapq.heappush(heap, (nd + math.dist((gx[n], gy[n]), b), nd, n))
    if sb not in parent:
        return None
    cells_path = []
    c = sb
    while c is not None:
        cells_path.append((float(gx[c]), float(gy[c])))
        c = parent[c]
    return [tuple(a)] + cells_path[::-1] + [tuple(b)]


def shorten(pts, pr):
    """Greedy shortcutting: from each kept vertex jump to the farthest one in sight."""
    out = [pts[0]]
    i = 0
    while i < len(pts) - 1:
        j = len(pts) - 1
        while j > i + 1 and not pr.contains(LineString([pts[i], pts[j]])):
            j -= 1
        out.append(pts[j])
        i = j
    return out


def transit_path(region, a, b, h, budget=None, refinements=3):
    """A polyline from ``a`` to ``b`` inside ``region`` (``None`` when none is found)."""
    a, b = tuple(map(float, a)), tuple(map(float, b))
    if a == b:
        return [a]
    pr = prep(region)
    if pr.contains(LineString([a, b])):
        return [a, b]
    if not (region.covers(Point(a)) and region.covers(Point(b))):
        return None
    for k in range(refinements + 1):
        pts = _grid_path(region, pr, a, b, h / 2 ** k, budget)
        if pts is not None:
            return shorten(pts, pr)
    return None
