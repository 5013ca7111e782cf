"""Exact cell decomposition of Q_M^free into tiles and equivalence classes (Sec. 7.1).

Candidate EC boundaries.  With the object at ``q`` the robots' C-obstacles have the fixed
x-coordinates ``f`` (obstacle sides grown by the robot, the workspace's robot range) and the
object's own ``q.x - w_R`` and ``q.x + w_M``.  The order of these, hence the topology of
Q_R^free(q), changes only where ``q.x = f + w_R`` or ``q.x = f - w_M``: the obstacles
extended by the robot's and the object's size (the paper's "R_R + 2R_M").  Adding the
boundaries of Q_M^free gives the critical coordinates; the lines through them cut Q_M^free
into open rectangles (*tiles*), open boundary segments and vertices, together the *strata*.
On a stratum the coordinate order is constant, so N(q_M), the components and the pushes
available are constant: the stratum's representative (centroid, mid-point, vertex) speaks
for all of it.  Lines through extra points (start and goal, Sec. 7.3) may be added.

Tracking components across a boundary.  For a lower stratum ``L`` on the boundary of ``S``
we label one grid holding the object at ``q_L`` and at ``q_L + eps * e`` (``e`` pointing
into ``S``; one unit, below any gap between coordinates) and relate component ``a`` of ``L``
to component ``b`` of ``S`` when some robot position is free in both.  The relation's
groups are the conservation-of-robots constraints: identity (1-1), merge (k-1), split
(1-k), a component that disappears (1-0, m = 0) or appears (0-1, m = 0).

Equivalence classes are unions of strata joined across boundaries whose relation is a
bijection (the same component structure, tracked), found by union-find on
(stratum, component) pairs.
"""
from __future__ import annotations

from collections import OrderedDict
from dataclasses import dataclass, field

from networkx.utils import UnionFind

from rearrange.budget import LimitReached
from rearrange.geometry.boxes import critical_coordinates
from rearrange.geometry.boxes_arrangement import (
    locate,
    midpoint,
    refine_map,
    robot_grid,
)

DIRECTIONS = ((1, 0), (-1, 0), (0, 1), (0, -1))
#: Bytes of robot grids a decomposition keeps (see :meth:`Decomposition.grid`).
GRID_CACHE_BYTES = 256 * 2**20


@dataclass
class Stratum:
    """One cell of the decomposition: ``index`` in the doubled q-grid, ``dim`` 0/1/2,
    ``rep`` the representative object position (units), ``ncomp`` = N(q_M)."""

    sid: int
    index: tuple
    dim: int
    rep: tuple
    ncomp: int
    ec: int = -1
    ec_comp: tuple = ()   # component k (0-based) -> index of the EC's component


@dataclass
class Incidence:
    """``low`` lies on the boundary of ``high``; ``e`` points from ``low`` into ``high``.

    ``relation``: pairs (component of low, component of high) that share free robot
    positions.  ``pushers[d]`` for d in (e, -e): pairs (start component, end component) of
    a robot able to push the object from one stratum into the other in direction ``d``
    (for d = e from low into high, for d = -e from high onto low).
    """

    low: int
    high: int
    e: tuple
    relation: frozenset
    pushers: dict = field(default_factory=dict)

    @property
    def bijective(self) -> bool:
        lefts = [a for a, _ in self.relation]
        rights = [b for _, b in self.relation]
        return len(set(lefts)) == len(lefts) and len(set(rights)) == len(rights)


class Decomposition:
    """Strata of Q_M^free, their components, the incidences between them and the ECs.

    ``budget`` (anything with ``expired()``) is polled once per column of strata."""

    def __init__(self, uw, extra_points=(), budget=None):
        self.uw = uw
        self.qx = critical_coordinates(uw, 0, [p[0] for p in extra_points])
        self.qy = critical_coordinates(uw, 1, [p[1] for p in extra_points])
        self.strata: list[Stratum] = []
        self.by_index: dict = {}
        self._grids: OrderedDict = OrderedDict()  # most recently used last
        self._grid_bytes = 0
        nx, ny = 2 * len(self.qx) - 1, 2 * len(self.qy) - 1
        for i in range(nx):
            if budget is not None and budget.expired():
                raise LimitReached("time", "decomposing Q_M^free")
            for j in range(ny):
                rep = (_mid(self.qx, i), _mid(self.qy, j))
                if not uw.object_free(rep):
                    continue
                grid = self.grid(rep)
                s = Stratum(len(self.strata), (i, j), (i % 2) + (j % 2), rep, grid.count(0))
                self.strata.append(s)
                self.by_index[(i, j)] = s.sid
        self.incidences: list[Incidence] = []
        for s in self.strata:
            if budget is not None and s.sid % 64 == 0 and budget.expired():
                raise LimitReached("time", "tracking components")
            i, j = s.index
            if i % 2:
                for di in (-1, 1):
                    self._incidence(s, (i + di, j), (-di, 0))
            if j % 2:
                for dj in (-1, 1):
                    self._incidence(s, (i, j + dj), (0, -dj))
        self._equivalence_classes()

    # --- helpers ----------------------------------------------------------------------
    def grid(self, q):
        """The robot grid with the object at ``q``, remembered within
        :data:`GRID_CACHE_BYTES` (least recently used out): a world of many float
        coordinates has hundreds of thousands of strata, and kept, their grids took 18 GB."""
        q = tuple(q)
        g = self._grids.get(q)
        if g is not None:
            self._grids.move_to_end(q)
            return g
        g = self._grids[q] = robot_grid(self.uw, [q])
        self._grid_bytes += g.base.size * 5  # the mask and its int32 labels
        while self._grid_bytes > GRID_CACHE_BYTES and len(self._grids) > 1:
            _, old = self._grids.popitem(last=False)
            self._grid_bytes -= old.base.size * 5
        return g

    def locate(self, q) -> int | None:
        """The stratum containing object position ``q`` (units), or None if not free."""
        i, j = locate(self.qx, q[0]), locate(self.qy, q[1])
        return self.by_index.get((i, j))

    def candidate_boundaries(self):
        """The candidate EC boundaries as shapely lines in world coordinates (Fig. 6a):
        every critical coordinate, across the object's position range."""
        from shapely.geometry import LineString

        x0, y0, x1, y1 = self.uw.object_range()
        w = self.uw.world
        return ([LineString([w((x, y0)), w((x, y1))]) for x in self.qx] +
                [LineString([w((x0, y)), w((x1, y))]) for y in self.qy])

    @property
    def tiles(self) -> list:
        return [s for s in self.strata if s.dim == 2]

    def _incidence(self, high: Stratum, low_index, e):
        if low_index not in self.by_index:
            return
        low = self.strata[self.by_index[low_index]]
        q_low = low.rep
        q_side = (q_low[0] + e[0], q_low[1] + e[1])  # eps-inside ``high``
        both = robot_grid(self.uw, [q_low, q_side])
        lab_low = canonical_labels(both, 0, self.grid(q_low))
        lab_high = canonical_labels(both, 1, robot_grid(self.uw, [q_side]))
        free = (lab_low > 0) & (lab_high > 0)
        relation = set(zip((lab_low[free] - 1).tolist(), (lab_high[free] - 1).tolist()))
        inc = Incidence(low.sid, high.sid, e, frozenset())
        for d, sign in ((e, 1), ((-e[0], -e[1]), -1)):
            pairs = set()
            for cell in both.contact_cells(1, d):
                # the pusher's cell with the object at q_low: the low side's trailing line
                other = both.on_trailing_line(cell, q_low, d)
                a, b = int(lab_high[cell]) - 1, int(lab_low[other]) - 1
                if b < 0:
                    continue
                pairs.add((b, a) if sign > 0 else (a, b))
                relation.add((b, a))
            if pairs:
                inc.pushers[d] = frozenset(pairs)
        inc.relation = frozenset(relation)
        self.incidences.append(inc)

    def _equivalence_classes(self):
        comps = UnionFind()   # (stratum, component) pairs that are one EC component
        members = {}          # a class of comps -> {sid: comp}: at most one comp a stratum
        for s in self.strata:
            for k in range(s.ncomp):
                members[comps[(s.sid, k)]] = {s.sid: k}
        strata = UnionFind(range(len(self.strata)))
        for inc in self.incidences:
            lo, hi = self.strata[inc.low], self.strata[inc.high]
            if lo.ncomp != hi.ncomp or not inc.bijective or len(inc.relation) != lo.ncomp:
                continue
            roots = [(comps[(inc.low, a)], comps[(inc.high, b)])
                     for a, b in sorted(inc.relation)]
            # a merge that would join two components of one stratum (monodromy) is refused:
            # the boundary then stays an EG edge with a permuting conservation constraint
            if any(ra != rb and set(members[ra]) & set(members[rb]) for ra, rb in roots):
                continue
            for a, b in sorted(inc.relation):
                ra, rb = comps[(inc.low, a)], comps[(inc.high, b)]
                if ra != rb:
                    merged = {**members.pop(ra), **members.pop(rb)}
                    comps.union(ra, rb)
                    members[comps[ra]] = merged
            strata.union(inc.low, inc.high)
        groups = {}
        for s in self.strata:
            groups.setdefault(strata[s.sid], []).append(s.sid)
        self.ecs = sorted(groups.values(), key=min)
        self.ec_components = []
        for e, sids in enumerate(self.ecs):
            # an EC's components are numbered by their first (stratum, component) member,
            # so the numbering does not depend on which member the union-find keeps as root
            first = {}
            for sid in sids:
                for k in range(self.strata[sid].ncomp):
                    r = comps[(sid, k)]
                    first[r] = min(first.get(r, (sid, k)), (sid, k))
            index = {r: n for n, r in enumerate(sorted(first, key=first.get))}
            self.ec_components.append(len(index))
            for sid in sids:
                s = self.strata[sid]
                s.ec = e
                s.ec_comp = tuple(index[comps[(sid, k)]] for k in range(s.ncomp))


def _mid(coords, i):
    return int(midpoint(coords, i))  # exact: critical coordinates are multiples of 4


def canonical_labels(both, k, single):
    """Labels of the combined grid's position ``k`` renumbered as in ``single``'s grid,
    which is canonical for the stratum (same coordinate order anywhere in it)."""
    lab = both.labels(k)
    mx = refine_map(both.xs, single.xs)
    my = refine_map(both.ys, single.ys)
    canon = single.labels(0)[mx[:, None], my[None, :]]
    return canon * (lab > 0)
