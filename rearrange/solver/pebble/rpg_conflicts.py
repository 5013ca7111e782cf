"""Smallest conflict sets for the pairs of one RPG, below a bound (Krontiris et al. 2014,
Alg. 1 line 4, Sec. VI).

CREATE_RPG asks, for every pair ``(p, p2)`` of an RPG's poses ``V_P`` joining two of its
components, for the minimum-conflict path with every other pose of ``V_P`` occupied.  Only a
conflict set smaller than the RPG's blank count can ever be used (CONNECT_SIBLINGS empties it
and ``p2``), so the question is bounded: the smallest set below ``bound``, or none.  Finding a
smallest set is a minimum-label path problem (label-setting over sets, exponential in their
size), and building its graph -- the three-layer roadmap with the conflict-free edges
contracted -- was most of the cost when done afresh per pair: ~0.1 s a pair, ~6 s an RPG of
16 poses.

All pairs of one RPG share most of that graph.  An edge's conflicts with ``V_P`` do not
depend on the pair, so this class contracts, once per RPG, every roadmap edge that hits no
pose of ``V_P`` (one component labelling per subset, transit and transfer) and keeps the other
edges as distinct ``(component, component, conflict mask)`` triples.  A pair's layered graph
is then read off these triples: the reach layer drops the edges hitting ``p`` (the object is
still there) and does not count ``p2``; the retract layer the other way round; the transfer
layer counts neither; mode switches at the grasps of ``p`` and ``p2`` join the layers.  Edges
with more conflicts than the bound allows never help and are dropped before the search.
"""
from __future__ import annotations

import heapq
from collections import defaultdict

import numpy as np


def fewest_conflicts(source, goal, steps, bound: int, budget=None) -> int | None:
    """The smallest conflict mask (a bit set) of a path from ``source`` to ``goal``, or
    None when every path's has ``bound`` bits or more: Dijkstra on the mask's size, a node
    settled under a mask only when no subset of it settled there before (a label-setting
    search with dominance).  ``steps(node)`` yields ``(next node, the edge's mask)``."""
    settled: defaultdict = defaultdict(list)
    heap = [(0, 0, source)]
    while heap:
        if budget is not None:
            budget.tick("minimum-conflict path")
        _, mask, node = heapq.heappop(heap)
        done = settled[node]
        if any(d & ~mask == 0 for d in done):
            continue
        done.append(mask)
        if node == goal:
            return mask
        for nxt, em in steps(node):
            nm = mask | em
            size = nm.bit_count()
            if size < bound and not any(d & ~nm == 0 for d in settled[nxt]):
                heapq.heappush(heap, (size, nm, nxt))
    return None


class RPGConflicts:
    """Contracted conflict graph of one RPG's pose set (see the module docstring)."""

    def __init__(self, search, poses):
        rm, V = search.rm, search.V
        self.search, self.V = search, V
        self.poses = tuple(sorted(int(p) for p in poses))
        n = len(self.poses)
        if n > 52:                      # masks go through float64 exactly up to 2**53
            raise ValueError("an RPG of more than 52 poses")
        self.bit = {p: 1 << i for i, p in enumerate(self.poses)}
        weights = np.zeros(rm.n_poses)
        weights[list(self.poses)] = 2.0 ** np.arange(n)
        m_t = np.rint(search.c_t @ weights).astype(np.int64)
        m_f = np.rint(search.c_f @ weights).astype(np.int64)
        self.ct = search._components(search._csr_t, m_t == 0)
        self.cf = search._components(search._csr_f, m_f == 0)
        self.t_edges = self._triples(rm.edges[search.transit_e], m_t, self.ct)
        self.f_edges = self._triples(rm.edges[search.transfer_e], m_f, self.cf)
        self.grasps = {p: [(int(self.ct[t]), int(self.cf[search.switch[t]]))
                           for t in search.grasps.get(p, [])] for p in self.poses}
        self.source = int(self.ct[rm.safe])
        self._adj = None

    @staticmethod
    def _triples(uv, masks, comp):
        """``(a, b, mask)`` arrays of the edges that hit a pose of ``V_P`` and join two
        different components (a hit edge inside a component adds nothing), keeping for each
        pair of components only the inclusion-minimal masks: a superset is never needed, for
        any pair of the RPG (dropping ``p``'s and ``p2``'s bits keeps the inclusion, and an
        edge excluded for hitting ``p`` has every superset excluded too)."""
        hit = masks != 0
        a, b, m = comp[uv[hit, 0]], comp[uv[hit, 1]], masks[hit]
        lo, hi = np.minimum(a, b), np.maximum(a, b)
        keep = lo != hi
        trip = np.unique(np.stack([lo[keep], hi[keep], m[keep]], axis=1), axis=0)
        if not len(trip):
            return np.zeros((0, 3), dtype=np.int64)
        order = np.lexsort((np.bitwise_count(trip[:, 2]), trip[:, 1], trip[:, 0]))
        out, group, kept = [], None, []
        for x, y, z in trip[order].tolist():
            if (x, y) != group:
                group, kept = (x, y), []
            if not any(k & ~z == 0 for k in kept):
                kept.append(z)
                out.append((x, y, z))
        return np.array(out, dtype=np.int64).reshape(-1, 3)

    def _adjacency(self):
        """Per subset, component -> [(component, mask)], built once per RPG on first use."""
        if self._adj is None:
            self._adj = []
            for rows in (self.t_edges, self.f_edges):
                adj = defaultdict(list)
                for x, y, m in rows.tolist():
                    adj[x].append((y, m))
                    adj[y].append((x, m))
                self._adj.append(adj)
        return self._adj

    def smallest(self, p: int, p2: int, bound: int, budget=None):
        """The smallest set of poses of ``V_P`` (less ``p``, ``p2``) that a three-segment path
        from ``p`` to ``p2`` must find empty, if it has fewer than ``bound`` poses; else None.
        Label-setting over sets in order of size with subset dominance, on the layers
        ``(0, c)`` reach, ``(1, c)`` transfer, ``(2, c)`` retract."""
        bp, bq = self.bit[p], self.bit[p2]
        adj_t, adj_f = self._adjacency()
        # per layer: the bit an edge must not have (the object standing there) and the bits
        # that do not count (the pair's own poses)
        rule = ((adj_t, bp, bp | bq), (adj_f, 0, bp | bq), (adj_t, bq, bp | bq))
        up = {(0, t): (1, f) for t, f in self.grasps[p]}         # pick up at p
        up.update({(1, f): (2, t) for t, f in self.grasps[p2]})  # put down at p2
        down: dict = defaultdict(list)
        for x, y in up.items():
            down[x].append(y)
            down[y].append(x)
        source, goal = (0, self.source), (2, self.source)

        def steps(node):
            layer, c = node
            adj, forbid, free = rule[layer]
            for y, m in adj.get(c, ()):
                if not m & forbid:
                    yield (layer, y), m & ~free
            for y in down.get(node, ()):
                yield y, 0

        mask = fewest_conflicts(source, goal, steps, bound, budget)
        return None if mask is None else frozenset(q for q in self.poses if mask & self.bit[q])
