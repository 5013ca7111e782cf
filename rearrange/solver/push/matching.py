"""Can every body get a distinct goal it can reach?  A bipartite matching (Hall's
condition), by networkx's Hopcroft-Karp.

Used by the static infeasibility test and LPLAN's forward checking for groups of
interchangeable bodies, and by the delete relaxation.

>>> matchable({0: {10, 11}, 1: {10}}, {10, 11})
True
>>> matchable({0: {10}, 1: {10}}, {10, 11})
False
"""
from __future__ import annotations


def matchable(adj: dict[int, set], goals: set) -> bool:
    """True when the bodies of ``adj`` (body -> reachable goals) can be given distinct
    goals among ``goals``."""
    import networkx as nx
    from networkx.algorithms.bipartite import hopcroft_karp_matching

    g = nx.Graph()
    bodies = [("body", b) for b in sorted(adj)]
    g.add_nodes_from(bodies)
    g.add_edges_from((("body", b), ("goal", x)) for b in sorted(adj)
                     for x in sorted(adj[b] & goals))
    matching = hopcroft_karp_matching(g, top_nodes=bodies)
    return all(b in matching for b in bodies)
