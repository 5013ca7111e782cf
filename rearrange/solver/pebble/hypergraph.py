"""The hyper-graph of (RPG, signature) nodes and its growth and query (Krontiris et al. 2014,
Sec. IV-B to IV-E, Alg. 2).

Each hyper-node stands for every arrangement with one signature on one RPG.  CONNECT_NODE joins
nodes of different RPGs that can both hold the ``k`` objects on ``k`` common poses (a
transportation problem, :mod:`rearrange.solver.pebble.connect`; the edge records that
arrangement).
CONNECT_SIBLINGS joins nodes of one RPG through a constrained edge whose blocking poses and
target can be emptied and whose source can be filled under the signature (the edge records
the arrangement before and after the move).  The graph grows like a bidirectional tree
planner from the start and goal nodes, seeding each new RPG with an arrangement of an existing
node, until the two are connected (:mod:`rearrange.solver.pebble.growth`); the query then
solves one pebble-motion problem per RPG along the path.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import networkx as nx

from rearrange.solver.pebble.growth import Trees
from rearrange.solver.pebble.pebble_motion import unlabelled_moves
from rearrange.solver.pebble.rpg import RPG
from rearrange.solver.pebble.signatures import arrangement_with, signature_of


@dataclass(frozen=True)
class HyperNode:
    rpg: int
    signature: tuple


class HyperGraph:
    """``signatures``: ``"all"`` makes a node of every signature of a new RPG (Alg. 2, line 2);
    ``"reachable"`` only of those its seed's signature reaches by CONNECT_SIBLINGS' moves."""

    def __init__(self, search, overlap, k: int, signatures: str = "reachable"):
        if signatures not in ("reachable", "all"):
            raise ValueError(f"signatures: {signatures!r} is not 'reachable' or 'all'")
        self.search, self.overlap, self.k = search, overlap, k
        self.signatures = signatures
        self.rpgs: list[RPG] = []
        self.nodes: list[HyperNode] = []
        self.index: dict[tuple[int, tuple], int] = {}  # (rpg, signature) -> node id
        self.by_rpg: defaultdict[int, list[int]] = defaultdict(list)  # rpg -> its nodes
        self.rpgs_at: defaultdict[int, list[int]] = defaultdict(list)  # pose -> RPGs holding it
        self.graph = nx.DiGraph()                # hyper-edges, both ways: data oriented u -> v
        self.trees = Trees()                     # nodes connected by hyper-edges
        self.cache: dict = {}                    # minimum-conflict paths already searched
        self.connect_calls = 0
        self.made: set = set()                   # (RPG poses, seed signature) grown so far
        self.budget = None                       # set by grow(): ticked by the long loops

    def connected(self, u, v) -> bool:
        return self.trees.find(u) == self.trees.find(v)

    def _edge(self, u, v, data, back):
        if u == v or self.graph.has_edge(u, v):
            return
        self.graph.add_edge(u, v, data=data)
        self.graph.add_edge(v, u, data=back)
        self.trees.union(u, v)

    # ------------------------------------------------------------------ Alg. 2
    def create_hypernodes(self, rpg: RPG, seed=None) -> list:
        """CREATE_HYPERNODES: a node per signature, CONNECT_NODE each, CONNECT_SIBLINGS.

        With ``signatures="reachable"`` and a ``seed`` (the arrangement the RPG was grown
        around, Sec. IV-D), only the signatures reachable from the seed's by constrained
        edges become nodes: the others join neither tree through this RPG, and at ``k = 16``
        an RPG has 72 signatures at ``b = 2`` (about 300 at ``b = 3``), each of them tested
        by CONNECT_NODE against every overlapping RPG."""
        r = len(self.rpgs)
        self.rpgs.append(rpg)
        moves = None
        if seed is not None and self.signatures == "reachable":
            sigs, moves = self._reachable_signatures(rpg, signature_of(rpg.components, seed))
        else:
            sigs = rpg.signatures(self.k)
        siblings: list[int] = []
        for sig in sigs:
            v = len(self.nodes)
            self.nodes.append(HyperNode(r, sig))
            self.index[(r, sig)] = v
            self.by_rpg[r].append(v)
            self.graph.add_node(v)
            self.trees.add(v)  # a node is a tree of its own until an edge joins it
            siblings.append(v)
        overlapping = self._overlapping(rpg)
        for p in rpg.poses:
            self.rpgs_at[p].append(r)
        commons: dict = {}                       # other RPG -> its common-pose cells
        for v in siblings:
            self.connect_node(v, commons, overlapping)
        self.connect_siblings(r, siblings, moves)
        return siblings

    def _overlapping(self, rpg) -> list:
        """The RPGs sharing at least ``k`` poses with ``rpg`` (the only ones CONNECT_NODE can
        join it to), from the index of RPGs by pose."""
        count: defaultdict = defaultdict(int)
        for p in rpg.poses:
            for r in self.rpgs_at[p]:
                count[r] += 1
        return sorted(r for r, c in count.items() if c >= self.k)

    def connect_node(self, v: int, commons=None, overlapping=None) -> None:
        """CONNECT_NODE (Sec. IV-C, Fig. 3): join ``v`` to every node of another RPG that can
        hold the ``k`` objects on ``k`` common poses under both signatures (a transportation
        problem, :mod:`rearrange.solver.pebble.connect`).  ``commons`` caches the common-pose
        cells per other RPG for the siblings of ``v``; ``overlapping`` lists the RPGs that
        share ``k`` poses with ``v``'s (default: every other RPG is tried)."""
        from rearrange.solver.pebble.connect import CommonPoses

        nv = self.nodes[v]
        gv = self.rpgs[nv.rpg]
        commons = {} if commons is None else commons
        others = range(len(self.rpgs)) if overlapping is None else overlapping
        for r in others:
            if r == nv.rpg:
                continue
            gu = self.rpgs[r]
            if r not in commons:
                common = set(gu.poses) & set(gv.poses)
                # the k objects of both nodes must stand on common poses
                commons[r] = (CommonPoses(common, gu.components, gv.components)
                              if len(common) >= self.k else None)
            cells = commons[r]
            if cells is None or not cells.fits_b(nv.signature):
                continue
            for u in self.by_rpg[r]:
                nu = self.nodes[u]
                if self.connected(u, v) or not cells.fits_a(nu.signature):
                    continue
                self.connect_calls += 1
                arr = cells.arrangement(nu.signature, nv.signature, self.k)
                if arr is not None:
                    self._edge(u, v, ("node", arr), ("node", arr))
            if self.budget is not None:
                self.budget.tick("hyper-graph: CONNECT_NODE")

    def sibling_moves(self, rpg: RPG, sig) -> list:
        """CONNECT_SIBLINGS' moves from signature ``sig`` (Sec. IV-C, Fig. 4): ``(pre, path,
        post)`` for each constrained edge ``p -> p2`` between two components whose conflicts
        and ``p2`` can be emptied and ``p`` filled under ``sig``."""
        out = []
        for cpath in rpg.constrained:
            for path in (cpath, cpath.reversed()):
                if rpg.component_of[path.pick] == rpg.component_of[path.place]:
                    continue
                pre = arrangement_with(rpg.components, sig, must={path.pick},
                                       avoid=set(path.conflicts) | {path.place})
                if pre is None:
                    continue
                out.append((pre, path, tuple(sorted(set(pre) - {path.pick} | {path.place}))))
        return out

    def _reachable_signatures(self, rpg: RPG, first):
        """The signatures CONNECT_SIBLINGS' moves reach from ``first`` (breadth first) and the
        moves of each."""
        order, moves = [first], {}
        for sig in order:
            if self.budget is not None:
                self.budget.tick("hyper-graph: CONNECT_SIBLINGS", n=1 + len(rpg.constrained))
            moves[sig] = self.sibling_moves(rpg, sig)
            for _, _, post in moves[sig]:
                nxt = signature_of(rpg.components, post)
                if nxt not in moves and nxt not in order:
                    order.append(nxt)
        return order, moves

    def connect_siblings(self, r: int, siblings, moves=None) -> None:
        """CONNECT_SIBLINGS (Sec. IV-C, Fig. 4): a constrained edge ``p -> p2`` between two
        components changes the signature when its conflicts and ``p2`` can be emptied and ``p``
        filled (``moves``: the moves per signature, when already found)."""
        rpg = self.rpgs[r]
        for v in siblings:
            sig = self.nodes[v].signature
            if moves is None:
                if self.budget is not None:    # crowded RPGs: thousands of signatures
                    self.budget.tick("hyper-graph: CONNECT_SIBLINGS", n=1 + len(rpg.constrained))
                found = self.sibling_moves(rpg, sig)
            else:
                found = moves[sig]
            for pre, path, post in found:
                w = self.index[(r, signature_of(rpg.components, post))]
                self._edge(v, w, ("sibling", pre, path, post),
                           ("sibling", post, path.reversed(), pre))

    # ------------------------------------------------------------------ Sec. IV-D
    def grow(self, rng, b: int, start_node: int, goal_node: int, candidates, budget,
             max_rpgs: int, progress=None, targets=((), ()), bias: float = 0.0) -> bool:
        """Bidirectional growth until start and goal nodes are connected
        (:func:`rearrange.solver.pebble.growth.grow`)."""
        from rearrange.solver.pebble.growth import grow

        return grow(self, rng, b, start_node, goal_node, candidates, budget, max_rpgs,
                    progress=progress, targets=targets, bias=bias)

    # ------------------------------------------------------------------ Sec. IV-E
    def query(self, start_node: int, goal_node: int) -> list:
        """Hyper-node path with the fewest hyper-edges."""
        return nx.shortest_path(self.graph, start_node, goal_node)

    def extract(self, node_path, start) -> list:
        """The object moves (ConflictPaths) along a hyper-node path: pebble motion inside each
        RPG to the arrangement the next hyper-edge needs, then the edge's own move."""
        alpha = tuple(sorted(start))
        moves = []
        for u, v in zip(node_path[:-1], node_path[1:]):
            data = self.graph.edges[u, v]["data"]
            rpg = self.rpgs[self.nodes[u].rpg]
            target = data[1]
            for slide in unlabelled_moves(rpg.graph, alpha, target):
                moves += [rpg.path(x, y) for x, y in zip(slide[:-1], slide[1:])]
            alpha = target
            if data[0] == "sibling":
                moves.append(data[2])
                alpha = data[3]
        return moves

