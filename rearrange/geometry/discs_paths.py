"""Transit paths for a disc robot inside one component of its free space (Sec. 7.2: "each
transit is a motion planning problem that can be solved easily by a standard" planner).

The free region is a polygon of robot *centres*.  Paths are found on a grid of pitch ``h``
whose points keep a clearance of ``h`` inside the region, so that the straight segment
between 8-neighbours stays inside (its midpoint is within h/sqrt(2) of a grid point), then
shortened by replacing runs of vertices with a straight segment wherever the region
contains it.  The pitch is halved once when a narrow passage defeats the grid.

The grid is fast but needs clearance: a passage narrower than about the pitch, which the
planner's components count as open (a passage of the workspace just over a robot's
width leaves a sliver of F_R), has no grid points.  So when the grid fails, the exact
finder :func:`visibility_path` decides: a shortest path in a closed polygonal domain is a
polygonal chain whose inner vertices are reflex vertices of the domain (Lee & Preparata,
*Euclidean shortest paths in the presence of rectilinear barriers*, Networks 1984; the
visibility-graph argument), so A* over the reflex vertices, with an edge wherever the
region *covers* the segment, finds a path exactly when ``a`` and ``b`` lie in one
component of the region.  The executor therefore fails to connect two points only where
the planner's own polygons separate them: planner and executor share one clearance
semantics (that of the inflated radii, see ``geometry.discs``).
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


def reflex_vertices(region) -> list:
    """The vertices of ``region``'s rings where its interior angle is 180 degrees or more
    (nearly straight ones included: keeping a vertex too many never loses a path)."""
    out = []
    for poly in getattr(region, "geoms", [region]):
        if poly.is_empty or poly.geom_type != "Polygon":
            continue
        for k, ring in enumerate([poly.exterior, *poly.interiors]):
            pts = list(ring.coords)[:-1]
            # the interior is left of a ccw exterior and right of a ccw hole
            left = ring.is_ccw if k == 0 else not ring.is_ccw
            for i, q in enumerate(pts):
                p, r = pts[i - 1], pts[(i + 1) % len(pts)]
                u = (q[0] - p[0], q[1] - p[1])
                v = (r[0] - q[0], r[1] - q[1])
                cross = u[0] * v[1] - u[1] * v[0]
                turn = cross if left else -cross  # > 0: a convex vertex
                if turn <= 1e-9 * math.hypot(*u) * math.hypot(*v):
                    out.append((float(q[0]), float(q[1])))
    return sorted(set(out))


def part_with(region, a):
    """The polygon of ``region`` that covers ``a`` (the first in the canonical order of
    :func:`rearrange.geometry.discs.parts` where two touch there), or ``None``.  Paths
    stay in it: two polygons of a multipolygon that touch at a corner are one closed set,
    but a path through that point has no clearance at all, and the planner counts them
    as two components."""
    from rearrange.geometry.discs import parts

    pt = Point(a)
    return next((p for p in parts(region) if p.covers(pt)), None)


def visibility_path(region, a, b, budget=None):
    """A shortest polyline from ``a`` to ``b`` in the closed ``region`` (``None`` exactly
    when they are not in one component of it, one polygon of :func:`part_with`): A* over
    the reflex vertices, visibility tested lazily, a vectorised ``covers`` per expanded
    vertex."""
    a, b = (float(a[0]), float(a[1])), (float(b[0]), float(b[1]))
    region = part_with(region, a)
    if region is None or not region.covers(Point(b)):
        return None
    pts = [a, b] + [p for p in reflex_vertices(region) if p != a and p != b]
    shapely.prepare(region)
    xy = np.array(pts)
    dist = {0: 0.0}
    parent: dict = {0: None}
    done = set()
    heap = [(math.dist(a, b), 0.0, 0)]
    while heap:
        _, d, i = heapq.heappop(heap)
        if i in done:
            continue
        done.add(i)
        if i == 1:
            out = []
            while i is not None:
                out.append(pts[i])
                i = parent[i]
            return out[::-1]
        if budget is not None:
            budget.tick("visibility path", 4)
        rest = np.array([j for j in range(len(pts)) if j not in done])
        segs = shapely.linestrings(np.stack([np.broadcast_to(xy[i], (len(rest), 2)),
                                             xy[rest]], axis=1))
        seen = rest[shapely.covers(region, segs)]
        for j in seen.tolist():
            nd = d + math.dist(pts[i], pts[j])
            if nd < dist.get(j, math.inf):
                dist[j] = nd
                parent[j] = i
                heapq.heappush(heap, (nd + math.dist(pts[j], b), nd, j))
    return None


def transit_path(region, a, b, h, budget=None, refinements=1):
    """A polyline from ``a`` to ``b`` inside ``region``: the grid's (pitch ``h``, halved
    ``refinements`` times), else the exact :func:`visibility_path` (``None`` exactly when
    ``a`` and ``b`` are not in one component of ``region``)."""
    a, b = tuple(map(float, a)), tuple(map(float, b))
    if a == b:
        return [a]
    region = part_with(region, a)
    if region is None or not region.covers(Point(b)):
        return None
    pr = prep(region)
    if pr.contains(LineString([a, b])):
        return [a, b]
    for k in range(refinements + 1):
        pts = _grid_path(region, pr, a, b, h / 2 ** k, budget)
        if pts is not None:
            return shorten(pts, pr)
    return visibility_path(region, a, b, budget)
