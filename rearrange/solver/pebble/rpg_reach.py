"""Where the empty arm can go from ``q_s`` within one RPG, for every way of emptying a few of
its poses at once (Krontiris et al. 2014, Alg. 1 line 4: CREATE_RPG's minimum-conflict paths).

CREATE_RPG asks, for each pair ``(p, p2)`` of an RPG's poses ``V_P`` joining two components,
for a smallest set ``S`` of other poses, below the RPG's blank count, whose emptying lets an
object move from ``p`` to ``p2``.  With small bounds the sets are tried in turn
(:meth:`ConflictSearch._small_conflict_set`), each by connectivity: the reach segment in the
transit graph with ``V_P`` less ``{p2} + S`` blocked, the retract segment with ``V_P`` less
``{p} + S`` blocked, the transfer in between.  Profiled at ``k = 12`` and ``16`` those transit
questions were 80-90 % of the planner's time: one sparse component labelling (~0.5 ms) for each
of hundreds of distinct blocking sets per RPG, shared by no other RPG.

Every such question is "which transit vertices reach ``q_s`` when only the poses ``U`` of
``V_P`` are empty", with ``|U| <= bound``, so :class:`ReachTable` answers all of them at once:
the transit edges hitting no pose of ``V_P`` are contracted (one labelling), the others keep
the set of ``V_P``'s poses they hit, and for every contracted component the set of ``U`` under
which it is reached is a bit set over the list of all small ``U``'s, found by one worklist
propagation from ``q_s`` (an edge whose hit set is ``m`` passes the ``U``'s containing ``m``:
one AND of two bit sets).  The answers are those of the sparse labellings, so CREATE_RPG gives
the same RPGs as before; tested against them on drawn pose sets.
"""
from __future__ import annotations

import itertools
from collections import defaultdict

import numpy as np


class ReachTable:
    """For the pose set ``poses`` (``V_P``) and ``size``: for every ``U`` of at most ``size``
    poses of ``V_P``, the transit vertices joined to ``q_s`` by transit edges hitting no pose
    of ``V_P`` outside ``U``."""

    def __init__(self, search, poses, size: int):
        rm = search.rm
        self.poses = tuple(sorted(int(p) for p in poses))
        n = len(self.poses)
        if n > 52:                      # hit sets go through float64 exactly up to 2**53
            raise ValueError("an RPG of more than 52 poses")
        self.local = {p: i for i, p in enumerate(self.poses)}
        weights = np.zeros(rm.n_poses)
        weights[list(self.poses)] = 2.0 ** np.arange(n)
        hit = np.rint(search.c_t @ weights).astype(np.int64)   # V_P's poses each edge hits
        self.comp = search._components(search._csr_t, hit == 0)
        # every U, as a local bit mask, numbered: U's bit in the sets below is its number
        subsets = [sum(1 << i for i in c) for s in range(size + 1)
                   for c in itertools.combinations(range(n), s)]
        self.number = {m: i for i, m in enumerate(subsets)}
        masks = np.array(subsets, dtype=np.int64)
        uv = rm.edges[search.transit_e]
        a, b = self.comp[uv[:, 0]], self.comp[uv[:, 1]]
        useful = (hit != 0) & (a != b) & (np.bitwise_count(hit) <= size)
        rows = np.unique(np.stack([np.minimum(a, b)[useful], np.maximum(a, b)[useful],
                                   hit[useful]], axis=1), axis=0)
        # hit set -> the U's containing it, for all distinct hit sets in one array operation
        distinct, which = np.unique(rows[:, 2], return_inverse=True)
        table = np.packbits((masks[None, :] & distinct[:, None]) == distinct[:, None],
                            axis=1, bitorder="little")
        passes = [int.from_bytes(row.tobytes(), "little") for row in table]
        adj: defaultdict = defaultdict(list)
        for (x, y), w in zip(rows[:, :2].tolist(), which.ravel().tolist()):
            adj[x].append((y, passes[w]))
            adj[y].append((x, passes[w]))
        reached: defaultdict = defaultdict(int)
        source = int(self.comp[rm.safe])
        reached[source] = (1 << len(subsets)) - 1
        stack = [source]
        while stack:                    # a monotone fixpoint: a component's set only grows
            x = stack.pop()
            rx = reached[x]
            for y, through in adj.get(x, ()):
                new = rx & through & ~reached[y]
                if new:
                    reached[y] |= new
                    stack.append(y)
        self.reached = reached

    def under(self, vertex: int) -> int:
        """The ``U``'s (a bit set over their numbers) under which ``vertex`` reaches q_s."""
        return self.reached.get(int(self.comp[vertex]), 0)

    def bit(self, empty) -> int:
        """The number of ``U = empty`` (poses of ``V_P``, at most ``size`` of them)."""
        return self.number[sum(1 << self.local[p] for p in empty)]
