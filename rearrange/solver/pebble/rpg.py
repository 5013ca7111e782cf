"""Rearrangement pebble graphs (Krontiris et al. 2014, Sec. IV-A, Alg. 1, Fig. 7).

An RPG's nodes are a *pumped arrangement*: ``k + b`` stable poses no two of which overlap.  An
edge ``(p, p2)`` is added when the minimum-conflict path between them hits no other pose of
the RPG, i.e. the arm can move an object along it whatever the other poses hold; otherwise the
pair is a *constrained edge* kept in ``E_c`` with its conflict set (the poses that must be
empty to use it).
"""
from __future__ import annotations

from dataclasses import dataclass, field

import networkx as nx

from rearrange.solver.pebble.signatures import generate_signatures


@dataclass
class RPG:
    poses: tuple                                    # the pumped arrangement (sorted)
    edges: dict = field(default_factory=dict)       # (p, p2) with p < p2 -> ConflictPath
    constrained: list = field(default_factory=list)  # ConflictPaths with non-empty conflicts

    def __post_init__(self):
        self.graph = nx.Graph()
        self.graph.add_nodes_from(self.poses)
        self.graph.add_edges_from(self.edges)
        comps = sorted((frozenset(c) for c in nx.connected_components(self.graph)), key=min)
        self.components = comps
        self.component_of = {p: i for i, c in enumerate(comps) for p in c}

    def signatures(self, k: int) -> list:
        return generate_signatures([len(c) for c in self.components], k)

    def path(self, u, v):
        """The stored three-segment path that moves an object from ``u`` to ``v``."""
        if u < v:
            return self.edges[(u, v)]
        return self.edges[(v, u)].reversed()


def sample_pumped_arrangement(overlap, n: int, rng, seed=(), candidates=None, tries: int = 50,
                              prefer=(), least: int | None = None):
    """``n`` poses, pairwise non-overlapping, containing ``seed`` (Alg. 1, line 1), or None.

    Poses of ``prefer`` are tried first (in random order), the rest of the pool after them.
    When no ``n`` such poses contain the seed (a crowded shelf: the seed's poses block every
    other pose but a few), the largest set found with at least ``least`` poses is returned
    instead of failing: an RPG with ``k + 1`` poses is all the completeness argument of Sec. V
    needs, and retrying a seed that cannot be extended only wastes time."""
    P = overlap.shape[0]
    pool = list(range(P)) if candidates is None else list(candidates)
    preferred = [p for p in pool if p in set(prefer)]
    others = [p for p in pool if p not in set(prefer)]
    best: list = []
    for _ in range(tries):
        chosen = list(seed)
        order = list(rng.permutation(preferred)) + list(rng.permutation(others)) if preferred \
            else list(rng.permutation(pool))
        for p in order:
            p = int(p)
            if len(chosen) == n:
                break
            if p not in chosen and not any(overlap[p, q] for q in chosen):
                chosen.append(p)
        if len(chosen) == n:
            return tuple(sorted(chosen))
        if len(chosen) > len(best):
            best = chosen
        if len(chosen) == len(seed):
            break                    # nothing fits beside the seed: no retry will differ
    if least is not None and len(best) >= least:
        return tuple(sorted(best))
    return None


def create_rpg(search, poses, cache=None, budget=None, k: int | None = None) -> RPG:
    """CREATE_RPG (Alg. 1) on a given pumped arrangement: every pair's minimum-conflict path
    with every other pose of the RPG occupied.  ``cache`` maps ``(p, p2, others)`` to paths so
    that RPGs sharing poses do not search twice.

    First every pair gets the cheap conflict-free test (the RPG's edges); the exact minimum
    conflict set is then computed only for the pairs joining two different components, the
    only constrained edges CONNECT_SIBLINGS can use (one inside a component does not change the
    signature), which saves most of the exact searches on crowded shelves.  ``budget`` is
    checked before every path query."""
    poses = tuple(sorted(poses))
    cache = {} if cache is None else cache

    # a constrained edge p -> p2 is used (CONNECT_SIBLINGS) only with its conflicts and p2
    # empty, and an RPG of n poses holding k objects has n - k empty poses: a conflict set
    # of n - k poses or more can never be emptied, so the exact search looks no further
    bound = None if k is None else len(poses) - k

    def cached(kind, search_fn, p, p2, others, *extra):
        if budget is not None:                # an RPG of many poses can take a while
            budget.check("CREATE_RPG")
        key = (kind, p, p2, others, *extra)
        if key not in cache:
            cache[key] = search_fn(p, p2, others, *extra, **({"budget": budget} if extra else {}))
        return cache[key]

    # which grasps the empty arm reaches with all but a few of the RPG's poses occupied,
    # for every such few at once: it settles most pairs' free test and every set the
    # bounded minimum-conflict search tries (rpg_reach.py)
    table = search.rpg_reach(poses, max(1, bound or 1)) if len(poses) <= 52 else None
    edges, pending = {}, []
    for i, p in enumerate(poses):
        for p2 in poses[i + 1:]:
            others = frozenset(poses) - {p, p2}
            if table is not None and not search.maybe_free(table, p, p2):
                pending.append((p, p2, others))
                continue
            path = cached("free", search.free_path, p, p2, others)
            if path is not None:
                edges[(p, p2)] = path
            else:
                pending.append((p, p2, others))
    rpg = RPG(poses, edges, [])
    for p, p2, others in pending:
        if rpg.component_of[p] == rpg.component_of[p2]:
            continue
        path = cached("min", search.minimum_conflict_path, p, p2, others, bound)
        if path is not None:
            rpg.constrained.append(path)
    return rpg
