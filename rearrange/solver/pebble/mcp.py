"""Minimum-conflict paths on the manipulation roadmap (Krontiris et al. 2014, Sec. IV-A,
Fig. 2, Sec. VI).

To move an object from pose ``p`` to ``p2`` the arm follows three segments: reach
``q_s -> x_p^t`` (transit, the object still on ``p``), transfer ``x_p^t -> x_p2^t`` (carrying
it) and retract ``x_p2^t -> q_s`` (transit, the object now on ``p2``).  Given the set ``O`` of
other poses that may be occupied, the *minimum-conflict path* is the three-segment path whose
roadmap edges together hit the fewest poses of ``O``; its conflict set is that union.  A path
that would hit the object being moved (on ``p`` while reaching, on ``p2`` while retracting) is
not a path at all.

The search runs on a three-layer graph (reach layer, transfer layer, retract layer, joined by
the mode-switch edges of ``p`` and ``p2``).  :meth:`ConflictSearch.free_path` answers the
common question "is there a path with no conflict?" with one Dijkstra call (scipy) on the
edges that hit nothing in ``O``; :meth:`ConflictSearch.minimum_conflict_path` is exact:
label-setting over conflict sets in order of their size, where a label at a vertex is dropped
when another label there has a subset of its conflicts (dominance).
"""
from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from rearrange.solver.pebble.roadmap import MOVE, SWITCH, TRANSFER, TRANSIT

_EPS = 1e-9        # scipy's csgraph drops zero weights; switch edges get this instead


@dataclass(frozen=True)
class ConflictPath:
    """A three-segment path: roadmap vertex ids of each segment and the conflict set."""

    pick: int
    place: int
    reach: tuple
    transfer: tuple
    retract: tuple
    conflicts: frozenset
    length: float

    def reversed(self) -> "ConflictPath":
        """The same motion backwards moves an object from ``place`` to ``pick``: the retract
        reversed is a reach of ``place`` (the object there, ``pick`` empty), and so on, so
        the conflict set is the same."""
        return ConflictPath(self.place, self.pick, self.retract[::-1], self.transfer[::-1],
                            self.reach[::-1], self.conflicts, self.length)


def mask_of(poses) -> int:
    m = 0
    for p in poses:
        m |= 1 << int(p)
    return m


def poses_of(mask: int) -> frozenset:
    out, i = [], 0
    while mask:
        if mask & 1:
            out.append(i)
        mask >>= 1
        i += 1
    return frozenset(out)


class ConflictSearch:
    """Minimum-conflict path queries on one roadmap (no collision checking: only the
    roadmap's conflict tables)."""

    def __init__(self, roadmap):
        self.rm = rm = roadmap
        V = len(rm.q)
        self.V = V
        move = rm.kind == MOVE
        umode = rm.mode[rm.edges[:, 0]]
        self.transit_e = np.flatnonzero(move & (umode == TRANSIT))
        self.transfer_e = np.flatnonzero(move & (umode == TRANSFER))
        self.hit_mask = [mask_of(np.flatnonzero(row)) for row in rm.hits]
        self.adj = [[] for _ in range(V)]
        for e in np.flatnonzero(move):
            u, v = (int(x) for x in rm.edges[e])
            self.adj[u].append((v, int(e)))
            self.adj[v].append((u, int(e)))
        self.switch = {}                       # transit grasp vertex -> transfer twin
        for e in np.flatnonzero(rm.kind == SWITCH):
            u, v = (int(x) for x in rm.edges[e])
            t, f = (u, v) if rm.mode[u] == TRANSIT else (v, u)
            self.switch[t] = f
        self.grasps = {}
        for t in self.switch:
            self.grasps.setdefault(int(rm.pose[t]), []).append(t)

    # ------------------------------------------------------------------ conflict-free
    def free_path(self, p: int, p2: int, occupied) -> ConflictPath | None:
        """The shortest three-segment path hitting no pose of ``occupied`` (nor the moved
        object), or None."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import dijkstra

        rm, V = self.rm, self.V
        occ = np.zeros(rm.n_poses, dtype=bool)
        occ[list(set(occupied) - {p, p2})] = True
        h_t, h_f = rm.hits[self.transit_e], rm.hits[self.transfer_e]
        busy_t = h_t[:, occ].any(axis=1)
        layers = [(self.transit_e[~busy_t & ~h_t[:, p]], 0),
                  (self.transfer_e[~h_f[:, occ].any(axis=1)], 1),
                  (self.transit_e[~busy_t & ~h_t[:, p2]], 2)]
        rows, cols, w = [], [], []
        for es, layer in layers:
            uv = rm.edges[es] + layer * V
            rows += [uv[:, 0], uv[:, 1]]
            cols += [uv[:, 1], uv[:, 0]]
            w += [rm.length[es] + _EPS] * 2
        for t in self.grasps.get(p, []):
            rows.append([t]), cols.append([V + self.switch[t]]), w.append([_EPS])
        for t in self.grasps.get(p2, []):
            rows.append([V + self.switch[t]]), cols.append([2 * V + t]), w.append([_EPS])
        g = coo_matrix((np.concatenate(w), (np.concatenate(rows), np.concatenate(cols))),
                       shape=(3 * V, 3 * V)).tocsr()
        dist, pred = dijkstra(g, indices=rm.safe, return_predecessors=True)
        goal = 2 * V + rm.safe
        if not np.isfinite(dist[goal]):
            return None
        nodes = [goal]
        while nodes[-1] != rm.safe:
            nodes.append(int(pred[nodes[-1]]))
        return self._path(p, p2, nodes[::-1], frozenset(), float(dist[goal]))

    # ------------------------------------------------------------------ exact minimum
    def minimum_conflict_path(self, p: int, p2: int, occupied) -> ConflictPath | None:
        """The path whose conflict set with ``occupied`` (less ``p``, ``p2``) is smallest
        (exact label-setting with subset dominance; ties broken by length), or None when the
        roadmap has no path at all."""
        fast = self.free_path(p, p2, occupied)
        if fast is not None:
            return fast
        rm, V = self.rm, self.V
        occ = mask_of(set(occupied) - {p, p2})
        forbid = (1 << p, 0, 1 << p2)
        grasps = (set(self.grasps.get(p, [])), set(self.grasps.get(p2, [])))
        twin = self.switch
        untwin = {f: t for t, f in twin.items()}
        settled = {}
        labels = []                               # (node, mask, parent)
        heap = [(0, 0.0, 0, rm.safe, 0, -1)]      # (|L|, length, tie, node, mask, parent)
        tie = 0
        goal = 2 * V + rm.safe
        while heap:
            size, length, _, node, mask, parent = heapq.heappop(heap)
            done = settled.setdefault(node, [])
            if any(m & ~mask == 0 for m in done):
                continue
            done.append(mask)
            labels.append((node, mask, parent))
            me = len(labels) - 1
            if node == goal:
                nodes = []
                i = me
                while i >= 0:
                    nodes.append(labels[i][0])
                    i = labels[i][2]
                return self._path(p, p2, nodes[::-1], poses_of(mask), length)
            layer, v = divmod(node, V)
            succ = [(layer * V + w, e) for w, e in self.adj[v]]
            if layer == 0 and v in grasps[0]:
                succ.append((V + twin[v], -1))
            if layer == 1 and v in untwin and untwin[v] in grasps[1]:
                succ.append((2 * V + untwin[v], -1))
            for nxt, e in succ:
                if e >= 0:
                    h = self.hit_mask[e]
                    if h & forbid[layer]:
                        continue
                    nm, nl = mask | (h & occ), length + float(rm.length[e])
                else:
                    nm, nl = mask, length
                if any(m & ~nm == 0 for m in settled.get(nxt, ())):
                    continue
                tie += 1
                heapq.heappush(heap, (bin(nm).count("1"), nl, tie, nxt, nm, me))
        return None

    def _path(self, p, p2, nodes, conflicts, length) -> ConflictPath:
        V = self.V
        segs = ([], [], [])
        for n in nodes:
            layer, v = divmod(int(n), V)
            if not segs[layer] or segs[layer][-1] != v:
                segs[layer].append(v)
        return ConflictPath(p, p2, tuple(segs[0]), tuple(segs[1]), tuple(segs[2]),
                            frozenset(conflicts), length)
