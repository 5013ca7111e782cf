"""The hyper-graph of (RPG, signature) nodes and its growth and query (Krontiris et al. 2014,
Sec. IV-B to IV-E, Alg. 2).

Each hyper-node stands for every arrangement with one signature on one RPG.  CONNECT_NODE joins
nodes of different RPGs that can both hold the ``k`` objects on ``k`` common poses (a CP-SAT
model in :mod:`rearrange.encodings.pebble_connect`; the edge records that arrangement).
CONNECT_SIBLINGS joins nodes of one RPG through a constrained edge whose blocking poses and
target can be emptied and whose source can be filled under the signature (the edge records
the arrangement before and after the move).  The graph grows like a bidirectional EST from the
start and goal nodes, seeding each new RPG with an arrangement of an existing node, until the
two are connected; the query then solves one pebble-motion problem per RPG along the path.
"""
from __future__ import annotations

from collections import defaultdict
from dataclasses import dataclass

import networkx as nx
from networkx.utils import UnionFind

from rearrange.solver.pebble.pebble_motion import unlabelled_moves
from rearrange.solver.pebble.rpg import RPG, create_rpg, sample_pumped_arrangement
from rearrange.solver.pebble.signatures import arrangement_with, signature_of


@dataclass(frozen=True)
class HyperNode:
    rpg: int
    signature: tuple


class HyperGraph:
    def __init__(self, search, overlap, k: int):
        self.search, self.overlap, self.k = search, overlap, k
        self.rpgs: list[RPG] = []
        self.nodes: list[HyperNode] = []
        self.index: dict[tuple[int, tuple], int] = {}  # (rpg, signature) -> node id
        self.by_rpg: defaultdict[int, list[int]] = defaultdict(list)  # rpg -> its nodes
        self.graph = nx.DiGraph()                # hyper-edges, both ways: data oriented u -> v
        self.trees = UnionFind()                 # nodes connected by hyper-edges
        self.cache: dict = {}                    # minimum-conflict paths already searched
        self.connect_calls = 0
        self.budget = None                       # set by grow(): CONNECT_NODE's CP-SAT calls

    def connected(self, u, v) -> bool:
        return self.trees[u] == self.trees[v]

    def _edge(self, u, v, data, back):
        if u == v or self.graph.has_edge(u, v):
            return
        self.graph.add_edge(u, v, data=data)
        self.graph.add_edge(v, u, data=back)
        self.trees.union(u, v)

    # ------------------------------------------------------------------ Alg. 2
    def create_hypernodes(self, rpg: RPG) -> list:
        """CREATE_HYPERNODES: a node per signature, CONNECT_NODE each, CONNECT_SIBLINGS."""
        r = len(self.rpgs)
        self.rpgs.append(rpg)
        siblings: list[int] = []
        commons: dict = {}                       # other RPG -> its common-pose cells
        for sig in rpg.signatures(self.k):
            v = len(self.nodes)
            self.nodes.append(HyperNode(r, sig))
            self.index[(r, sig)] = v
            self.by_rpg[r].append(v)
            self.graph.add_node(v)
            self.trees[v]  # a node is a tree of its own until an edge joins it
            siblings.append(v)
            self.connect_node(v, commons)
        self.connect_siblings(r, siblings)
        return siblings

    def connect_node(self, v: int, commons=None) -> None:
        """CONNECT_NODE (Sec. IV-C, Fig. 3): join ``v`` to every node of another RPG that can
        hold the ``k`` objects on ``k`` common poses under both signatures (a transportation
        problem, :mod:`rearrange.solver.pebble.connect`).  ``commons`` caches the common-pose
        cells per other RPG for the siblings of ``v``."""
        from rearrange.solver.pebble.connect import CommonPoses

        nv = self.nodes[v]
        gv = self.rpgs[nv.rpg]
        commons = {} if commons is None else commons
        for r, gu in enumerate(self.rpgs):
            if r == nv.rpg:
                continue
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

    def connect_siblings(self, r: int, siblings) -> None:
        """CONNECT_SIBLINGS (Sec. IV-C, Fig. 4): a constrained edge ``p -> p2`` between two
        components changes the signature when its conflicts and ``p2`` can be emptied and ``p``
        filled."""
        rpg = self.rpgs[r]
        for v in siblings:
            if self.budget is not None:        # crowded RPGs: thousands of signatures
                self.budget.tick("hyper-graph: CONNECT_SIBLINGS", n=1 + len(rpg.constrained))
            sig = self.nodes[v].signature
            for cpath in rpg.constrained:
                for path in (cpath, cpath.reversed()):
                    a, b = rpg.component_of[path.pick], rpg.component_of[path.place]
                    if a == b:
                        continue
                    pre = arrangement_with(rpg.components, sig, must={path.pick},
                                           avoid=set(path.conflicts) | {path.place})
                    if pre is None:
                        continue
                    post = tuple(sorted(set(pre) - {path.pick} | {path.place}))
                    w = self.index[(r, signature_of(rpg.components, post))]
                    self._edge(v, w, ("sibling", pre, path, post),
                               ("sibling", post, path.reversed(), pre))

    # ------------------------------------------------------------------ Sec. IV-D
    def grow(self, rng, b: int, start_node: int, goal_node: int, candidates, budget,
             max_rpgs: int, progress=None, targets=((), ()), bias: float = 0.0) -> bool:
        """Bidirectional EST-like growth until start and goal nodes are connected.

        Each step picks a node of one tree (low out-degree first, as EST) and a seed
        arrangement of its signature (Sec. IV-D).  With probability ``bias`` the step is
        *directed* at the other tree's root arrangement (``targets``: the goal's poses for the
        start tree, the start's for the goal tree): the seed is the arrangement of the node's
        signature holding the most target poses, and the blank poses are target poses first.
        Undirected, two trees of random seeds have to meet by chance in the space of
        arrangements, which on a crowded shelf (``k >= 10``) takes hundreds of RPGs; directed,
        each RPG offers the moves that bring objects onto the other root's poses, and an RPG
        that contains them all can be joined to it by CONNECT_NODE.  The remaining undirected
        steps keep the growth probabilistically complete."""
        side, misses = 0, 0
        self.budget = budget
        while not self.connected(start_node, goal_node):
            if progress is not None:            # seconds used, or RPGs made without a limit
                progress.done = (int(budget.elapsed()) if budget.time_limit is not None
                                 else len(self.rpgs)) - 1
                progress.update(1)
            if budget.expired() or len(self.rpgs) >= max_rpgs or misses > 100 * max_rpgs:
                return False
            root = self.trees[(start_node, goal_node)[side]]
            target = set(targets[side]) if rng.random() < bias else set()
            side ^= 1
            tree = [u for u in range(len(self.nodes)) if self.trees[u] == root]
            weights = [1.0 / (1 + self.graph.out_degree(u)) for u in tree]
            total = sum(weights)
            u = tree[int(rng.choice(len(tree), p=[w / total for w in weights]))]
            nu = self.nodes[u]
            seed = arrangement_with(self.rpgs[nu.rpg].components, nu.signature, rng,
                                    prefer=target)
            assert seed is not None               # a node's signature is attainable
            poses = sample_pumped_arrangement(self.overlap, self.k + b, rng, seed=seed,
                                              candidates=candidates, prefer=target - set(seed),
                                              least=self.k + min(b, 1))
            if poses is None:                   # no room for a blank pose around this seed
                misses += 1
                continue
            self.create_hypernodes(create_rpg(self.search, poses, self.cache, budget, self.k))
        return True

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

