"""Vectorized 2-D collision primitives for the shelf world (numpy, no shapely).

Everything the arm and the objects are made of is a *capsule*: a segment ``a-b`` swept by a
disc of radius ``rad`` (a link, a finger, the palm; a disc is a capsule of zero length).
Static obstacles are simple polygons.  The tests compare every function here against
shapely's exact ``distance`` on random inputs.

All functions broadcast over leading axes, so one call tests thousands of configurations of
the arm (each with several capsules) against all polygons or all stable poses.

>>> import numpy as np
>>> float(point_segment_distance(np.array([0., 1.]), np.array([-1., 0.]), np.array([1., 0.])))
1.0
"""
from __future__ import annotations

from typing import Iterable

import numpy as np
import numpy.typing as npt


def point_segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance from points ``p`` to segments ``a-b`` (arrays ``(..., 2)``, broadcast)."""
    abx, aby = b[..., 0] - a[..., 0], b[..., 1] - a[..., 1]
    apx, apy = p[..., 0] - a[..., 0], p[..., 1] - a[..., 1]
    den = abx * abx + aby * aby
    t = np.clip((apx * abx + apy * aby) / np.where(den > 0, den, 1.0), 0.0, 1.0)
    dx, dy = apx - t * abx, apy - t * aby
    return np.sqrt(dx * dx + dy * dy)


def _cross(o: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    return (a[..., 0] - o[..., 0]) * (b[..., 1] - o[..., 1]) \
        - (a[..., 1] - o[..., 1]) * (b[..., 0] - o[..., 0])


def segments_intersect(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray,
                       q1: np.ndarray) -> np.ndarray:
    """Whether segments ``p0-p1`` and ``q0-q1`` cross (proper crossings; touching and
    collinear overlaps are caught by the distance terms of :func:`segment_distance`)."""
    d1 = _cross(q0, q1, p0)
    d2 = _cross(q0, q1, p1)
    d3 = _cross(p0, p1, q0)
    d4 = _cross(p0, p1, q1)
    return (d1 * d2 < 0) & (d3 * d4 < 0)


def segment_distance(p0: np.ndarray, p1: np.ndarray, q0: np.ndarray,
                     q1: np.ndarray) -> np.ndarray:
    """Exact distance between segments (in 2-D: zero if they cross, otherwise the least of
    the four endpoint-to-segment distances)."""
    d = np.minimum(np.minimum(point_segment_distance(p0, q0, q1),
                              point_segment_distance(p1, q0, q1)),
                   np.minimum(point_segment_distance(q0, p0, p1),
                              point_segment_distance(q1, p0, p1)))
    return np.where(segments_intersect(p0, p1, q0, q1), 0.0, d)


class PolygonSet:
    """Static obstacles as one flat array of edges, for broadcasting.

    ``polygons``: list of ``(m_i, 2)`` vertex arrays (any orientation, simple).
    """

    def __init__(self, polygons: Iterable[npt.ArrayLike]) -> None:
        self.polygons = [np.asarray(p, dtype=float) for p in polygons]
        e0: list[np.ndarray] = []
        e1: list[np.ndarray] = []
        owner: list[int] = []
        for i, poly in enumerate(self.polygons):
            e0.append(poly)
            e1.append(np.roll(poly, -1, axis=0))
            owner.extend([i] * len(poly))
        self.e0 = np.concatenate(e0) if e0 else np.zeros((0, 2))
        self.e1 = np.concatenate(e1) if e1 else np.zeros((0, 2))
        self.owner = np.asarray(owner, dtype=int)
        K = max((len(p) for p in self.polygons), default=0)
        pad = [np.concatenate([p, np.repeat(p[-1:], K - len(p), axis=0)]) for p in self.polygons]
        self.padded_e0 = np.asarray(pad).reshape(-1, K, 2)
        self.padded_e1 = np.asarray([np.concatenate([np.roll(p, -1, axis=0),
                                                     np.repeat(p[-1:], K - len(p), axis=0)])
                                     for p in self.polygons]).reshape(-1, K, 2)
        self.box_lo = np.asarray([p.min(axis=0) for p in self.polygons]).reshape(-1, 2)
        self.box_hi = np.asarray([p.max(axis=0) for p in self.polygons]).reshape(-1, 2)

    def __len__(self) -> int:
        return len(self.polygons)

    def contains(self, pts: np.ndarray) -> np.ndarray | np.bool_:
        """Whether each point lies inside some polygon (even-odd rule, vectorized):
        ``pts (..., 2)`` -> ``(...)`` bool."""
        if not len(self.polygons):
            return np.zeros(pts.shape[:-1], dtype=bool)
        x = pts[..., 0][..., None]
        y = pts[..., 1][..., None]
        x0, y0 = self.e0[:, 0], self.e0[:, 1]
        x1, y1 = self.e1[:, 0], self.e1[:, 1]
        straddle = (y0 > y) != (y1 > y)
        with np.errstate(divide="ignore", invalid="ignore"):
            xc = x0 + (y - y0) * (x1 - x0) / (y1 - y0)
        crossing = straddle & (x < xc)
        inside = np.zeros(pts.shape[:-1] + (len(self.polygons),), dtype=bool)
        for i in range(len(self.polygons)):
            inside[..., i] = (crossing[..., self.owner == i].sum(axis=-1) % 2) == 1
        return inside.any(axis=-1)

    def capsule_hits(self, a: np.ndarray, b: np.ndarray, rad: npt.ArrayLike) -> np.ndarray:
        """Whether capsules ``a-b`` of radius ``rad`` (``(..., 2)``, ``(..., 2)``, ``(...)``)
        touch the interior of any polygon (distance < rad, or an end inside).  A bounding-box
        broad phase keeps the exact test to the few capsule-polygon pairs that are close."""
        shape = a.shape[:-1]
        if not len(self.polygons):
            return np.zeros(shape, dtype=bool)
        a2, b2 = a.reshape(-1, 2), b.reshape(-1, 2)
        r = np.broadcast_to(np.asarray(rad, dtype=float), shape).reshape(-1)
        lo = np.minimum(a2, b2) - r[:, None]
        hi = np.maximum(a2, b2) + r[:, None]
        near = (lo[:, None, :] <= self.box_hi[None]).all(-1) & \
            (hi[:, None, :] >= self.box_lo[None]).all(-1)
        ci, pi = np.nonzero(near)
        out = np.zeros(len(a2), dtype=bool)
        if len(ci):
            e0, e1 = self.padded_e0[pi], self.padded_e1[pi]          # (m, K, 2)
            d = segment_distance(a2[ci, None], b2[ci, None], e0, e1).min(axis=-1)
            hit = (d < r[ci]) | self._inside(a2[ci], pi) | self._inside(b2[ci], pi)
            np.logical_or.at(out, ci, hit)
        return out.reshape(shape)

    def _inside(self, pts: np.ndarray, pi: np.ndarray) -> np.ndarray:
        """Point ``pts[j]`` inside polygon ``pi[j]`` (even-odd rule over padded edges; the
        padding repeats a vertex, giving zero-length edges that never cross)."""
        e0, e1 = self.padded_e0[pi], self.padded_e1[pi]
        x, y = pts[:, 0:1], pts[:, 1:2]
        y0, y1 = e0[..., 1], e1[..., 1]
        straddle = (y0 > y) != (y1 > y)
        # off the straddling edges (where it is not used) the crossing may be inf or nan
        with np.errstate(divide="ignore", invalid="ignore", over="ignore"):
            xc = e0[..., 0] + (y - y0) * (e1[..., 0] - e0[..., 0]) / (y1 - y0)
        return ((straddle & (x < xc)).sum(axis=-1) % 2) == 1


def capsule_disc_hits(a: np.ndarray, b: np.ndarray, rad: npt.ArrayLike, centres: np.ndarray,
                      radius: float) -> np.ndarray:
    """Which discs each capsule touches: ``a, b (..., 2)``, ``rad (...)``, ``centres (P, 2)``
    -> ``(..., P)`` bool (distance between centre and segment < rad + radius)."""
    d = point_segment_distance(centres, a[..., None, :], b[..., None, :])
    return d < (np.asarray(rad)[..., None] + radius)


def box_polygon(box: Iterable[float]) -> np.ndarray:
    """``[xmin, ymin, xmax, ymax]`` -> ``(4, 2)`` counter-clockwise vertices."""
    x0, y0, x1, y1 = map(float, box)
    return np.array([[x0, y0], [x1, y0], [x1, y1], [x0, y1]])
