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
when another label there has a subset of its conflicts (dominance), on the graph whose
conflict-free edges are contracted, bounded by a greedy path's conflict count.
"""
from __future__ import annotations

import itertools
import math
from collections import defaultdict
from dataclasses import dataclass

import numpy as np

from rearrange.solver.pebble.roadmap import MOVE, SWITCH, TRANSFER, TRANSIT

_EPS = 1e-9        # scipy's csgraph drops zero weights; switch edges get this instead
_MEMO = 32         # paths remembered per pair of poses (the most recent)
_SETS = 20000      # connectivity answers remembered (one per set of blocking poses)
_SMALL = 4         # bounds up to this: conflict sets tried one by one, on the reach table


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
        self.edge_id = {}
        for e in np.flatnonzero(move):
            u, v = (int(x) for x in rm.edges[e])
            self.adj[u].append((v, int(e)))
            self.adj[v].append((u, int(e)))
            self.edge_id[(u, v)] = self.edge_id[(v, u)] = int(e)
        self.switch = {}                       # transit grasp vertex -> transfer twin
        for e in np.flatnonzero(rm.kind == SWITCH):
            u, v = (int(x) for x in rm.edges[e])
            t, f = (u, v) if rm.mode[u] == TRANSIT else (v, u)
            self.switch[t] = f
        self._memo: dict = {}                  # free_path answers, see free_path
        self._reach_memo: dict = {}            # blocked poses -> transit vertices reached
        self._transfer_memo: dict = {}         # blocked poses -> transfer components
        self._rpg_memo: dict = {}              # RPG pose set -> RPGConflicts
        self._table_memo: dict = {}            # (RPG pose set, size) -> ReachTable
        self.grasps = {}
        for t in self.switch:
            self.grasps.setdefault(int(rm.pose[t]), []).append(t)
        # the conflict tables of each subset, once (float: a blocking count is one BLAS
        # matrix-vector product), and the layered graph's sparse structure, once: a query
        # only rewrites the edge weights (inf: no edge) instead of building a graph
        self.h_t, self.h_f = rm.hits[self.transit_e], rm.hits[self.transfer_e]
        self.c_t = self.h_t.astype(np.float32)
        self.c_f = self.h_f.astype(np.float32)
        self._csr_t = self._row_sorted(rm.edges[self.transit_e])
        self._csr_f = self._row_sorted(rm.edges[self.transfer_e])
        self._layered = self._layered_structure()

    # ------------------------------------------------------------------ conflict-free
    def free_path(self, p: int, p2: int, occupied) -> ConflictPath | None:
        """A three-segment path hitting no pose of ``occupied`` (nor the moved object), or
        None: the shortest one, unless a path found before for ``p -> p2`` already avoids
        ``occupied``.

        Each path found is remembered per pair ``(p, p2)`` with the set of poses its edges
        touch (it is free for any occupied set that misses them), and whether there is a path
        at all is first decided by :meth:`free_path_exists` from memoised connectivity: the
        complete search and the RPGs ask the same pair under many similar occupied sets, and
        one Dijkstra call on the layered graph per question was most of their time."""
        occ = mask_of(set(occupied) - {p, p2})
        memo = self._memo.setdefault((p, p2), ([],))
        for touched, path in memo[0]:
            if not touched & occ:
                return path
        if not self.free_path_exists(p, p2, occupied):
            return None
        path = self._dijkstra(p, p2, occupied, penalty=None)
        if path is not None:
            memo[0].append((self._touched(path), path))
            del memo[0][:-_MEMO]
        return path

    def maybe_free(self, table, p: int, p2: int) -> bool:
        """False when, with every pose of ``table``'s pose set but ``p`` and ``p2``
        occupied, no grasp of ``p`` or none of ``p2`` is reached from q_s: then
        :meth:`free_path` has no answer.  Read off the RPG's reach table, so that CREATE_RPG
        runs the memoised connectivity of :meth:`free_path_exists` only for the pairs that
        pass (most pairs of a crowded RPG fail here)."""
        there = table.bit((p2,))
        home = table.bit((p,))
        return (any(table.under(t) >> there & 1 for t in self.grasps.get(p, []))
                and any(table.under(t) >> home & 1 for t in self.grasps.get(p2, [])))

    def free_path_exists(self, p: int, p2: int, occupied) -> bool:
        """Whether :meth:`free_path` has an answer, from connectivity alone: the reach segment
        lives in the transit graph without the edges that hit ``occupied`` or ``p``, the
        transfer in the transfer graph without those hitting ``occupied``, the retract in the
        transit graph without those hitting ``occupied`` or ``p2``; a path exists exactly
        when some grasp of ``p`` reachable from q_s and some grasp of ``p2`` reachable from
        q_s have transfer twins in one transfer component.  Each connectivity answer depends
        only on a set of poses (for the complete search: the arrangement before the move, the
        one after, and the ``k - 1`` objects that stay), so it is memoised and shared by all
        the moves that ask it."""
        return self._exists(p, p2, mask_of(occupied) & ~((1 << p) | (1 << p2)))

    def _exists(self, p: int, p2: int, rest: int) -> bool:
        """:meth:`free_path_exists` with the other occupied poses as a bit mask ``rest``
        (without ``p`` and ``p2``): the memo keys, so that the many questions of one RPG
        cost a dictionary lookup each rather than three sets of poses built and hashed."""
        reach = self._transit_reach(rest | 1 << p)
        ends = [self.switch[t] for t in self.grasps.get(p, []) if reach[t]]
        if not ends:
            return False
        back = self._transit_reach(rest | 1 << p2)
        targets = [self.switch[t] for t in self.grasps.get(p2, []) if back[t]]
        if not targets:
            return False
        comp = self._transfer_components(rest)
        return bool(set(comp[ends].tolist()) & set(comp[targets].tolist()))

    def _blocked_count(self, costs, blocked) -> np.ndarray:
        """Per edge of a subset, how many poses of ``blocked`` it hits."""
        vec = np.zeros(self.rm.n_poses, dtype=np.float32)
        vec[sorted(blocked)] = 1.0
        return costs @ vec

    @staticmethod
    def _row_sorted(uv):
        """An edge list sorted by its first vertex (a CSR row order) and that order."""
        order = np.argsort(uv[:, 0], kind="stable")
        return uv[order], order

    def _components(self, structure, keep) -> np.ndarray:
        """Connected components of the roadmap's vertices over the edges ``keep`` of one
        subset (CSR built straight from the row-sorted edge list: no sorting per query)."""
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import connected_components

        uv, order = structure
        uv = uv[keep[order]]
        indptr = np.zeros(self.V + 1, dtype=np.int64)
        np.cumsum(np.bincount(uv[:, 0], minlength=self.V), out=indptr[1:])
        g = csr_matrix((np.ones(len(uv)), uv[:, 1], indptr), shape=(self.V, self.V))
        return connected_components(g, directed=False)[1]

    def _transit_reach(self, blocked: int) -> np.ndarray:
        """``(V,)`` bool: vertices joined to q_s by transit edges hitting no pose of
        ``blocked`` (a bit mask)."""
        hit = self._reach_memo.get(blocked)
        if hit is None:
            keep = self._blocked_count(self.c_t, poses_of(blocked)) == 0
            comp = self._components(self._csr_t, keep)
            hit = comp == comp[self.rm.safe]
            self._remember(self._reach_memo, blocked, hit)
        return hit

    def _transfer_components(self, blocked: int) -> np.ndarray:
        comp = self._transfer_memo.get(blocked)
        if comp is None:
            keep = self._blocked_count(self.c_f, poses_of(blocked)) == 0
            comp = self._components(self._csr_f, keep)
            self._remember(self._transfer_memo, blocked, comp)
        return comp

    @staticmethod
    def _remember(memo: dict, key, value) -> None:
        if len(memo) >= _SETS:
            del memo[next(iter(memo))]          # the oldest answer
        memo[key] = value

    def _touched(self, path) -> int:
        """The poses any moving edge of ``path`` hits (bit mask)."""
        mask = 0
        for seg in (path.reach, path.transfer, path.retract):
            for u, v in zip(seg[:-1], seg[1:]):
                mask |= self.hit_mask[self.edge_id[(u, v)]]
        return mask

    def greedy_path(self, p: int, p2: int, occupied) -> ConflictPath | None:
        """A path minimising the *sum* over edges of their conflicts with ``occupied`` (one
        Dijkstra call); its conflict set bounds the minimum from above."""
        return self._dijkstra(p, p2, occupied, penalty=1e3)

    def _layered_structure(self):
        """The three-layer graph of the path queries as a fixed CSR structure: reach
        (transit, layer 0), transfer (layer 1), retract (transit, layer 2), every move edge
        both ways, and every pose's mode switches from layer 0 to 1 and from 1 to 2 (one
        way).  Each entry is tagged with where its weight comes from; a query fills the
        weights and leaves the entries that are no edge for it at inf."""
        rm, V = self.rm, self.V
        et, ef = rm.edges[self.transit_e], rm.edges[self.transfer_e]
        nt, nf = len(et), len(ef)
        ts = np.array(sorted(self.switch), dtype=np.int64)
        fs = np.array([self.switch[t] for t in ts.tolist()], dtype=np.int64)
        rows = np.concatenate([et[:, 0], et[:, 1], V + ef[:, 0], V + ef[:, 1],
                               2 * V + et[:, 0], 2 * V + et[:, 1], ts, V + fs])
        cols = np.concatenate([et[:, 1], et[:, 0], V + ef[:, 1], V + ef[:, 0],
                               2 * V + et[:, 1], 2 * V + et[:, 0], V + fs, 2 * V + ts])
        order = np.lexsort((cols, rows))
        indptr = np.zeros(3 * V + 1, dtype=np.int64)
        np.cumsum(np.bincount(rows, minlength=3 * V), out=indptr[1:])
        spose = rm.pose[ts] if len(ts) else np.zeros(0, dtype=np.int64)
        return {"order": order, "indices": cols[order], "indptr": indptr, "nt": nt, "nf": nf,
                "switch_pose": np.asarray(spose)}

    def _dijkstra(self, p, p2, occupied, penalty):
        from scipy.sparse import csr_matrix
        from scipy.sparse.csgraph import dijkstra

        rm, V, L = self.rm, self.V, self._layered
        occ = np.zeros(rm.n_poses, dtype=bool)
        occ[list(set(occupied) - {p, p2})] = True
        cost_t = self._blocked_count(self.c_t, np.flatnonzero(occ))
        cost_f = self._blocked_count(self.c_f, np.flatnonzero(occ))
        w_t = rm.length[self.transit_e] + _EPS
        w_f = rm.length[self.transfer_e] + _EPS
        if penalty is None:           # conflict-free edges only
            w_t = np.where(cost_t == 0, w_t, np.inf)
            w_f = np.where(cost_f == 0, w_f, np.inf)
        else:                         # every edge, conflicts priced
            w_t = w_t + penalty * cost_t
            w_f = w_f + penalty * cost_f
        reach = np.where(self.h_t[:, p], np.inf, w_t)      # the object still on p
        back = np.where(self.h_t[:, p2], np.inf, w_t)      # the object now on p2
        sp = L["switch_pose"]
        weights = np.concatenate([reach, reach, w_f, w_f, back, back,
                                  np.where(sp == p, _EPS, np.inf),
                                  np.where(sp == p2, _EPS, np.inf)])
        g = csr_matrix((weights[L["order"]], L["indices"], L["indptr"]), shape=(3 * V, 3 * V))
        dist, pred = dijkstra(g, indices=rm.safe, return_predecessors=True)
        goal = 2 * V + rm.safe
        if not np.isfinite(dist[goal]):
            return None
        nodes = [goal]
        while nodes[-1] != rm.safe:
            nodes.append(int(pred[nodes[-1]]))
        nodes = nodes[::-1]
        conflicts = frozenset()
        length = float(dist[goal])
        if penalty is not None:
            conflicts, length = self._conflicts_along(nodes, occ)
        return self._path(p, p2, nodes, conflicts, length)

    def _conflicts_along(self, nodes, occ):
        V, rm = self.V, self.rm
        mask, length = 0, 0.0
        occ_mask = mask_of(np.flatnonzero(occ))
        for a, b in zip(nodes[:-1], nodes[1:]):
            la, u = divmod(int(a), V)
            lb, v = divmod(int(b), V)
            if la != lb:
                continue
            e = self.edge_id[(u, v)]
            mask |= self.hit_mask[e] & occ_mask
            length += float(rm.length[e])
        return poses_of(mask), length

    # ------------------------------------------------------------------ exact minimum
    def minimum_conflict_path(self, p: int, p2: int, occupied, bound: int | None = None,
                              budget=None) -> ConflictPath | None:
        """The path whose conflict set with ``occupied`` (less ``p``, ``p2``) is smallest,
        or None when the roadmap has no path at all -- or, given ``bound``, no path with
        fewer than ``bound`` conflicts.

        Exact: label-setting over conflict sets in order of size with subset dominance, run on
        the layered graph with every conflict-free edge contracted (so a label only changes
        where an edge hits an occupied pose), pruned by the greedy path's conflict count and
        by ``bound``.  The minimum set ``C`` found, the shortest path avoiding
        ``occupied - C`` realises it (``budget``, if given, is ticked by the bounded
        searches).  The search is exponential in the size of the sets it
        tries (a minimum-label path problem), so ``bound`` is what keeps it cheap: CREATE_RPG
        passes the RPG's blank count, as no larger set can ever be emptied (see
        :func:`~rearrange.solver.pebble.rpg.create_rpg`)."""
        if bound is not None and len(set(occupied) | {p, p2}) <= 52:
            # CREATE_RPG's question: its reach table (built for the pair's free test)
            # settles most pairs without a connectivity labelling
            table = self.rpg_reach(set(occupied) | {p, p2}, max(1, bound))
            fast = self.free_path(p, p2, occupied) if self.maybe_free(table, p, p2) else None
        else:
            fast = self.free_path(p, p2, occupied)
        if fast is not None:
            return fast
        if bound is not None and bound <= 1:
            return None                           # only a free path would do
        others = sorted(set(occupied) - {p, p2})
        if bound is not None:
            best = (self._small_conflict_set(p, p2, others, bound, budget) if bound <= _SMALL
                    else self.rpg_conflicts(set(others) | {p, p2}).smallest(p, p2, bound,
                                                                            budget))
            if best is None:
                return None
        else:
            upper = self.greedy_path(p, p2, occupied)
            if upper is None:
                return None
            if len(upper.conflicts) <= 1:
                return upper                      # no free path, so one conflict is least
            limit = len(upper.conflicts) if bound is None else min(bound, len(upper.conflicts))
            best = self._min_conflict_set(p, p2, others, limit)
            if best is None:
                return upper if limit == len(upper.conflicts) else None
        path = self.free_path(p, p2, set(occupied) - best)
        occ = np.zeros(self.rm.n_poses, dtype=bool)
        occ[sorted(set(occupied) - {p, p2})] = True
        nodes = self._nodes(path)
        conflicts, length = self._conflicts_along(nodes, occ)
        return self._path(p, p2, nodes, conflicts, length)

    def _nodes(self, path):
        V = self.V
        return [v for v in path.reach] + [V + v for v in path.transfer] + \
            [2 * V + v for v in path.retract]

    def rpg_conflicts(self, poses):
        """The contracted conflict graph of one RPG's pose set (the last few kept: CREATE_RPG
        asks about one RPG's pairs in a row)."""
        from rearrange.solver.pebble.rpg_conflicts import RPGConflicts

        key = frozenset(int(p) for p in poses)
        found = self._rpg_memo.get(key)
        if found is None:
            found = self._rpg_memo[key] = RPGConflicts(self, key)
            while len(self._rpg_memo) > 4:
                del self._rpg_memo[next(iter(self._rpg_memo))]
        return found

    def rpg_reach(self, poses, size: int):
        """The :class:`~rearrange.solver.pebble.rpg_reach.ReachTable` of a pose set (the last
        few kept: CREATE_RPG asks about one RPG's pairs in a row)."""
        from rearrange.solver.pebble.rpg_reach import ReachTable

        key = (frozenset(int(p) for p in poses), int(size))
        found = self._table_memo.get(key)
        if found is None:
            found = self._table_memo[key] = ReachTable(self, key[0], key[1])
            while len(self._table_memo) > 4:
                del self._table_memo[next(iter(self._table_memo))]
        return found

    def _small_conflict_set(self, p, p2, others, bound, budget=None):
        """The smallest conflict set below ``bound`` (small), or None: the sets of each size
        in turn (the first in ``itertools.combinations`` order), each decided as
        :meth:`free_path_exists` decides, its reach and retract segments read off the RPG's
        :class:`~rearrange.solver.pebble.rpg_reach.ReachTable` (one table answers every
        pair and every set tried, where a sparse labelling per blocking set was most of
        CREATE_RPG's time), its transfer from the memoised transfer components (asked only
        when both ends are reached).  For sets of one to three poses this is far cheaper
        than the label-setting search on the contracted graph."""
        rest = mask_of(others) & ~((1 << p) | (1 << p2))
        if not self._exists(p, p2, 0):
            return None                           # no path even on an empty shelf
        table = self.rpg_reach(set(others) | {p, p2}, bound)
        # per grasp: its transfer twin and the sets of empty poses under which it is reached
        reach = [(self.switch[t], table.under(t)) for t in self.grasps.get(p, [])]
        back = [(self.switch[t], table.under(t)) for t in self.grasps.get(p2, [])]
        if not any(r for _, r in reach) or not any(r for _, r in back):
            return None
        lp, lq = 1 << table.local[p], 1 << table.local[p2]
        local = [1 << table.local[o] for o in others]
        for size in range(1, bound):
            for subset in itertools.combinations(range(len(others)), size):
                if budget is not None:
                    budget.tick("minimum-conflict path")
                s = sum(local[i] for i in subset)
                there = table.number[s | lq]      # reach: p2 and the set empty, p occupied
                ends = [f for f, r in reach if r >> there & 1]
                if not ends:
                    continue
                home = table.number[s | lp]       # retract: p and the set empty
                targets = [f for f, r in back if r >> home & 1]
                if not targets:
                    continue
                chosen = [others[i] for i in subset]
                comp = self._transfer_components(rest & ~mask_of(chosen))
                if set(comp[ends].tolist()) & set(comp[targets].tolist()):
                    return frozenset(chosen)
        return None

    def _small_conflict_set_by_labelling(self, p, p2, others, bound, budget=None):
        """:meth:`_small_conflict_set` with one memoised sparse labelling per blocking set
        (the reference the tests compare the reach tables with)."""
        rest = mask_of(others) & ~((1 << p) | (1 << p2))
        if not self._exists(p, p2, 0):
            return None
        for size in range(1, bound):
            for subset in itertools.combinations(others, size):
                if budget is not None:
                    budget.tick("minimum-conflict path")
                if self._exists(p, p2, rest & ~mask_of(subset)):
                    return frozenset(subset)
        return None

    def _min_conflict_set(self, p, p2, others, bound):
        """The smallest conflict set (as poses) below ``bound``, or None."""
        from scipy.sparse import coo_matrix
        from scipy.sparse.csgraph import connected_components

        rm, V = self.rm, self.V
        # one bit per counted pose; Python integers beyond 62 poses
        dtype = np.int64 if len(others) <= 62 else object
        bits = np.zeros(rm.n_poses, dtype=dtype)
        for i, o in enumerate(others):
            bits[o] = 1 << i
        h_t, h_f = rm.hits[self.transit_e], rm.hits[self.transfer_e]
        m_t = (h_t * bits).sum(axis=1)
        m_f = (h_f * bits).sum(axis=1)
        us, vs, ms = [], [], []
        for es, keep, masks, layer in ((self.transit_e, ~h_t[:, p], m_t, 0),
                                       (self.transfer_e, np.ones(len(m_f), bool), m_f, 1),
                                       (self.transit_e, ~h_t[:, p2], m_t, 2)):
            uv = rm.edges[es[keep]] + layer * V
            us.append(uv[:, 0]), vs.append(uv[:, 1]), ms.append(masks[keep])
        sw0 = np.array([(t, V + self.switch[t]) for t in self.grasps.get(p, [])]).reshape(-1, 2)
        sw1 = np.array([(V + self.switch[t], 2 * V + t)
                        for t in self.grasps.get(p2, [])]).reshape(-1, 2)
        for sw in (sw0, sw1):
            us.append(sw[:, 0]), vs.append(sw[:, 1]), ms.append(np.zeros(len(sw), dtype))
        u, v, m = np.concatenate(us), np.concatenate(vs), np.concatenate(ms)
        zero = m == 0
        g = coo_matrix((np.ones(zero.sum()), (u[zero], v[zero])), shape=(3 * V, 3 * V))
        _, comp = connected_components(g, directed=False)
        cu, cv, cm = comp[u[~zero]], comp[v[~zero]], m[~zero]
        stacked = np.stack([np.minimum(cu, cv), np.maximum(cu, cv), cm], axis=1)
        n = len(others)
        if dtype is np.int64 and n <= 28:
            # one 1-D sort instead of a row-wise unique: pack (a, b, mask) in one integer
            span = np.int64(3 * V)
            key = np.unique(((stacked[:, 0] * span + stacked[:, 1]) << n) | stacked[:, 2])
            mask_part = key & ((np.int64(1) << n) - 1)
            ab = key >> n
            trip = np.stack([ab // span, ab % span, mask_part], axis=1)
        elif dtype is np.int64:
            trip = np.unique(stacked, axis=0)
        else:
            trip = np.array(sorted(set(map(tuple, stacked.tolist()))), dtype=object).reshape(-1, 3)
        trip = trip[trip[:, 0] != trip[:, 1]]
        source, goal = int(comp[rm.safe]), int(comp[2 * V + rm.safe])
        if source == goal:
            return frozenset()
        if sum(math.comb(n, s) for s in range(1, bound)) <= 256 and dtype is np.int64:
            return self._smallest_subset(trip, source, goal, others, bound)
        adj = defaultdict(list)
        for a, b, mask in trip.tolist():
            if a != b:
                adj[a].append((b, mask))
                adj[b].append((a, mask))
        from rearrange.solver.pebble.rpg_conflicts import fewest_conflicts

        mask = fewest_conflicts(source, goal, adj.__getitem__, bound)
        if mask is None:
            return None
        return frozenset(others[i] for i in range(len(others)) if mask >> i & 1)

    @staticmethod
    def _smallest_subset(trip, source, goal, others, bound):
        """Few candidate sets: try them by increasing size, each by a graph search on the
        contracted graph over the edges whose conflicts lie inside the set (edges with as many
        conflicts as the bound never help and are dropped first)."""
        trip = trip[np.bitwise_count(trip[:, 2]) < bound]
        adj = defaultdict(list)
        for a, b, mask in trip.tolist():
            adj[a].append((b, mask))
            adj[b].append((a, mask))
        for s in range(1, bound):
            for subset in itertools.combinations(range(len(others)), s):
                outside = ~sum(1 << i for i in subset)
                seen, stack = {source}, [source]
                while stack:
                    x = stack.pop()
                    for y, mask in adj[x]:
                        if y not in seen and not mask & outside:
                            if y == goal:
                                return frozenset(others[i] for i in subset)
                            seen.add(y)
                            stack.append(y)
        return None

    def _path(self, p, p2, nodes, conflicts, length) -> ConflictPath:
        V = self.V
        segs: tuple[list[int], list[int], list[int]] = ([], [], [])
        for n in nodes:
            layer, v = divmod(int(n), V)
            if not segs[layer] or segs[layer][-1] != v:
                segs[layer].append(v)
        return ConflictPath(p, p2, tuple(segs[0]), tuple(segs[1]), tuple(segs[2]),
                            frozenset(conflicts), length)
