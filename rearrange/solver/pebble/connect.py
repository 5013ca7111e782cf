"""CONNECT_NODE's test as a transportation problem (Krontiris et al. 2014, Sec. IV-C, Fig. 3).

Two hyper-nodes ``(G_a, sigma_a)`` and ``(G_b, sigma_b)`` can be joined when some ``k`` of the
poses both RPGs hold carry both signatures.  A common pose lies in one component ``i`` of
``G_a`` and one component ``j`` of ``G_b``, so the poses fall into cells ``(i, j)`` and the
question is whether objects can be put in the cells, at most as many as each cell has poses,
so that row ``i`` holds ``sigma_a[i]`` and column ``j`` holds ``sigma_b[j]``: a maximum flow
source -> rows -> cells -> columns -> sink of value ``k``, found by augmenting paths.  That answers exactly what the CP-SAT
model of :mod:`rearrange.encodings.pebble_connect` answers (both are tested against brute
force) in polynomial time and without building a model per pair of nodes; on crowded shelves
CONNECT_NODE runs for tens of thousands of pairs, and building those models was most of the
planner's time.

:class:`CommonPoses` holds what is shared by every pair of signatures of one pair of RPGs (the
cells), so the flow for one pair of nodes is a few array operations.
"""
from __future__ import annotations


class CommonPoses:
    """The common poses of two RPGs sorted into cells (component in ``a``, component in
    ``b``).  ``comps_a``/``comps_b``: the RPGs' components (pose sets) in signature order."""

    def __init__(self, common, comps_a, comps_b):
        common = set(common)
        self.cells = {}                          # (i, j) -> sorted common poses of the cell
        for i, ca in enumerate(comps_a):
            for j, cb in enumerate(comps_b):
                cell = sorted(common & ca & cb)
                if cell:
                    self.cells[(i, j)] = cell
        self.na, self.nb = len(comps_a), len(comps_b)
        self.row_room = [0] * self.na            # common poses per component
        self.col_room = [0] * self.nb
        for (i, j), cell in self.cells.items():
            self.row_room[i] += len(cell)
            self.col_room[j] += len(cell)
        self.size = len(common)
        self._keys = sorted(self.cells)
        self._by_row = [[(j, len(self.cells[(i, j)])) for (r, j) in self._keys if r == i]
                        for i in range(self.na)]

    def fits_a(self, sig_a) -> bool:
        """Necessary: every component of ``a`` has room for its objects on common poses."""
        return all(c <= r for c, r in zip(sig_a, self.row_room))

    def fits_b(self, sig_b) -> bool:
        return all(c <= r for c, r in zip(sig_b, self.col_room))

    def arrangement(self, sig_a, sig_b, k: int) -> tuple | None:
        """``k`` common poses with signature ``sig_a`` on ``a`` and ``sig_b`` on ``b`` (in
        each cell the smallest poses), or None when there are none."""
        if sum(sig_a) != k or sum(sig_b) != k or self.size < k \
                or not self.fits_a(sig_a) or not self.fits_b(sig_b):
            return None
        if k == 0:
            return ()
        flow = _transport(self._by_row, list(sig_a), list(sig_b), self.nb)
        if flow is None:
            return None
        out = []
        for (i, j) in self._keys:
            out += self.cells[(i, j)][:flow.get((i, j), 0)]
        return tuple(sorted(out))


def _transport(by_row, supply, demand, nb):
    """Integral transportation with cell capacities by augmenting paths (Ford-Fulkerson, one
    breadth-first search per unit of flow): ``by_row[i]`` lists ``(j, capacity)``; returns
    ``{(i, j): flow}`` meeting every supply and demand, or None.  The graphs are tiny (a few
    components a side), where a library's per-call set-up costs more than the search."""
    flow: dict = {}
    supply, demand = list(supply), list(demand)
    na = len(supply)
    while True:
        sources = [i for i in range(na) if supply[i] > 0]
        if not sources:
            return flow
        # BFS over rows and columns in the residual graph: row i -> column j when the cell
        # has room; column j -> row i when the cell carries flow (to reroute it)
        prev_col, prev_row = {}, {i: None for i in sources}
        frontier, sink = sources, None
        while frontier and sink is None:
            nxt = []
            for i in frontier:
                for j, cap in by_row[i]:
                    if j in prev_col or flow.get((i, j), 0) >= cap:
                        continue
                    prev_col[j] = i
                    if demand[j] > 0:
                        sink = j
                        break
                    for i2 in range(na):
                        if i2 not in prev_row and flow.get((i2, j), 0) > 0:
                            prev_row[i2] = j
                            nxt.append(i2)
                if sink is not None:
                    break
            frontier = nxt
        if sink is None:
            return None
        j = sink
        demand[j] -= 1
        while True:
            i = prev_col[j]
            flow[(i, j)] = flow.get((i, j), 0) + 1
            back = prev_row[i]
            if back is None:
                supply[i] -= 1
                break
            flow[(i, back)] -= 1
            j = back
