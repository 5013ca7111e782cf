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
        self.index = {}                          # (rpg, signature) -> node id
        self.by_rpg = defaultdict(list)          # rpg -> its nodes (siblings)
        self.graph = nx.DiGraph()                # hyper-edges, both ways: data oriented u -> v
        self.trees = UnionFind()                 # nodes connected by hyper-edges
        self.cache = {}                          # minimum-conflict paths already searched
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
        siblings = []
        for sig in rpg.signatures(self.k):
            v = len(self.nodes)
            self.nodes.append(HyperNode(r, sig))
            self.index[(r, sig)] = v
            self.by_rpg[r].append(v)
            self.graph.add_node(v)
            self.trees[v]  # a node is a tree of its own until an edge joins it
            siblings.append(v)
            self.connect_node(v)
        self.connect_siblings(r, siblings)
        return siblings

    def connect_node(self, v: int) -> None:
        """CONNECT_NODE (Sec. IV-C, Fig. 3)."""
        from rearrange.encodings.run import solve_cp_sat
        from rearrange.encodings.pebble_connect import build_connect_node, decode_connect_node

        nv = self.nodes[v]
        gv = self.rpgs[nv.rpg]
        if not _counts_fit(gv, nv.signature, set(gv.poses)):
            return
        for r, gu in enumerate(self.rpgs):
            if r == nv.rpg:
                continue
            common = set(gu.poses) & set(gv.poses)
            # the k objects of both nodes must stand on common poses
            if len(common) < self.k or not _counts_fit(gv, nv.signature, common):
                continue
            for u in self.by_rpg[r]:
                nu = self.nodes[u]
                if self.graph.has_edge(v, u) or not _counts_fit(gu, nu.signature, common):
                    continue
                self.connect_calls += 1
                model, varmap = build_connect_node(common, gu.component_of, nu.signature,
                                                   gv.component_of, nv.signature, self.k)
                out = solve_cp_sat(model, self.budget, seed=0)
                if out.feasible:
                    arr = decode_connect_node(out.solver, varmap)
                    self._edge(u, v, ("node", arr), ("node", arr))

    def connect_siblings(self, r: int, siblings) -> None:
        """CONNECT_SIBLINGS (Sec. IV-C, Fig. 4): a constrained edge ``p -> p2`` between two
        components changes the signature when its conflicts and ``p2`` can be emptied and ``p``
        filled."""
        rpg = self.rpgs[r]
        for v in siblings:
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
             max_rpgs: int, progress=None) -> bool:
        """Bidirectional EST-like growth until start and goal nodes are connected."""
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
            side ^= 1
            tree = [u for u in range(len(self.nodes)) if self.trees[u] == root]
            weights = [1.0 / (1 + self.graph.out_degree(u)) for u in tree]
            total = sum(weights)
            u = tree[int(rng.choice(len(tree), p=[w / total for w in weights]))]
            nu = self.nodes[u]
            seed = arrangement_with(self.rpgs[nu.rpg].components, nu.signature, rng)
            poses = sample_pumped_arrangement(self.overlap, self.k + b, rng, seed=seed,
                                              candidates=candidates)
            if poses is None:                   # no room for k + b poses around this seed
                misses += 1
                continue
            self.create_hypernodes(create_rpg(self.search, poses, self.cache))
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


def _counts_fit(rpg: RPG, signature, common) -> bool:
    """Necessary for CONNECT_NODE: each component holds its objects on common poses."""
    return all(count <= len(comp & common) for comp, count in zip(rpg.components, signature))
