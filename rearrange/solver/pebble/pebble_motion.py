"""Pebble motion on graphs (Krontiris et al. 2014, Sec. IV-E, after Auletta et al. 1999,
Kornhauser et al. 1984, Calinescu et al. 2008).

*Unlabelled* pebbles (identical objects): a move slides one pebble along a path of empty
vertices.  An arrangement ``S`` can be turned into ``T`` exactly when every connected component
holds as many pebbles in both.  On a tree the moves come from the unique net flow of pebbles
across each edge: repeatedly take an occupied vertex with outgoing flow and follow flow edges
through empty vertices until an empty vertex with no further outflow (a target that still
needs a pebble); if the walk meets an occupied vertex first, start again from there.  Every
pebble moves at most once and exactly those pebbles move that must (those on ``S \\ T`` and
those on ``S & T`` that flow passes through), so the number of moves is optimal on trees.  On a
general graph we use a BFS spanning tree of each component (valid, not always optimal).

*Labelled* feasibility (distinct pebbles): :func:`labelled_feasible` decides whether one
assignment can reach another, by Kornhauser, Miller and Spirakis's characterisation where it
applies in closed form (no empty vertex; cycles; 2-connected graphs with at least two empty
vertices, or one with Wilson's parity rule), on trees by Auletta et al.'s classes of
exchangeable pebbles (computed as orbits over unlabelled configurations), and by exhaustive
search otherwise (graphs with cut vertices that are not trees; small instances only).
"""
from __future__ import annotations

from collections import deque

import networkx as nx
from networkx.utils import UnionFind


class PebbleError(ValueError):
    """The two arrangements cannot be connected (counts differ in some component)."""


def components_agree(graph: nx.Graph, start, goal) -> bool:
    """Unlabelled feasibility: equal pebble counts in every connected component."""
    start, goal = set(start), set(goal)
    return all(len(start & c) == len(goal & c) for c in nx.connected_components(graph))


def unlabelled_moves(graph: nx.Graph, start, goal) -> list:
    """Moves (each a vertex path, pebble at its first vertex, every later vertex empty) that
    take arrangement ``start`` to ``goal``.  Raises :class:`PebbleError` if infeasible.

    >>> g = nx.path_graph(3)
    >>> unlabelled_moves(g, {0, 1}, {1, 2})
    [[1, 2], [0, 1]]
    """
    start, goal = set(start), set(goal)
    if len(start) != len(goal) or not start <= set(graph) or not goal <= set(graph):
        raise PebbleError("arrangements differ in size or leave the graph")
    if not components_agree(graph, start, goal):
        raise PebbleError("pebble counts differ in some connected component")
    moves = []
    for comp in sorted(nx.connected_components(graph), key=min):
        s, t = start & comp, goal & comp
        if s == t:
            continue
        root = min(comp)
        tree = nx.bfs_tree(graph.subgraph(comp), root)
        moves += tree_moves(tree, root, s, t)
    return moves


def tree_moves(tree: nx.DiGraph, root, start: set, goal: set) -> list:
    """Optimal unlabelled moves on a tree (``tree`` directed away from ``root``)."""
    flow = {}                                   # (u, v) -> pebbles that must cross u -> v

    def subtree_excess(v):
        # iterative post-order: excess = pebbles - targets in the subtree below v
        order, stack = [], [v]
        while stack:
            x = stack.pop()
            order.append(x)
            stack.extend(tree.successors(x))
        excess = {}
        for x in reversed(order):
            e = (x in start) - (x in goal) + sum(excess[c] for c in tree.successors(x))
            excess[x] = e
            for c in tree.successors(x):
                if excess[c] > 0:
                    flow[(c, x)] = excess[c]
                elif excess[c] < 0:
                    flow[(x, c)] = -excess[c]
        return excess

    subtree_excess(root)
    out_edges = {}
    for (u, v), f in flow.items():
        out_edges.setdefault(u, []).append(v)

    def outflow(u):
        return [v for v in out_edges.get(u, []) if flow.get((u, v), 0) > 0]

    occupied = set(start)
    moves = []
    while True:
        src = next((u for u in sorted(occupied, key=str) if outflow(u)), None)
        if src is None:
            break
        path = [src]
        while True:
            nxt = outflow(path[-1])[0]
            if nxt in occupied:
                path = [nxt]                    # blocked: that pebble moves first
                continue
            path.append(nxt)
            if not outflow(nxt):
                break
        for u, v in zip(path[:-1], path[1:]):
            flow[(u, v)] -= 1
        occupied.discard(path[0])
        occupied.add(path[-1])
        moves.append(path)
    assert occupied == set(goal), "tree flow left pebbles off target"
    return moves


def apply_moves(graph: nx.Graph, start, moves) -> set:
    """Replay moves, checking each slides along edges through empty vertices."""
    occ = set(start)
    for path in moves:
        if path[0] not in occ:
            raise PebbleError(f"no pebble at {path[0]}")
        for u, v in zip(path[:-1], path[1:]):
            if not graph.has_edge(u, v):
                raise PebbleError(f"{u}-{v} is not an edge")
            if v in occ:
                raise PebbleError(f"{v} is occupied")
        occ.discard(path[0])
        occ.add(path[-1])
    return occ


def min_moves_bfs(graph: nx.Graph, start, goal):
    """Fewest unlabelled sliding moves by breadth-first search over arrangements (for tests on
    small graphs); ``None`` when unreachable."""
    start, goal = frozenset(start), frozenset(goal)
    dist = {start: 0}
    queue = deque([start])
    while queue:
        s = queue.popleft()
        if s == goal:
            return dist[s]
        for u in s:
            seen, stack = {u}, [u]
            while stack:                         # empty vertices reachable from u
                x = stack.pop()
                for y in graph[x]:
                    if y not in seen and y not in s:
                        seen.add(y)
                        stack.append(y)
                        nxt = (s - {u}) | {y}
                        if nxt not in dist:
                            dist[nxt] = dist[s] + 1
                            queue.append(nxt)
    return None


# ---------------------------------------------------------------------- labelled feasibility
def labelled_feasible(graph: nx.Graph, start: dict, goal: dict, max_states: int = 200_000):
    """Can distinct pebbles (``start``/``goal``: pebble -> vertex) reach ``goal``, moving one
    pebble at a time to an adjacent empty vertex?  Decided per connected component:

    * no empty vertex: only if nothing has to move;
    * a path: the pebbles' order along it is invariant;
    * a cycle: their cyclic order is invariant (Kornhauser, Miller & Spirakis 1984);
    * 2-connected and not a cycle: with two or more empty vertices always (Kornhauser et al.);
      with one, Wilson's theorem: a bipartite graph allows exactly the permutations whose sign
      matches the parity of the empty vertex's displacement, any other graph all of them
      (Wilson's exceptional graph theta_0 is searched);
    * trees (Auletta et al. 1999): the achievable permutations are all permutations within the
      classes of mutually exchangeable pebbles; the classes are found as orbits from a search
      over *unlabelled* configurations (see :func:`_tree_orbits_feasible`);
    * otherwise (graphs with cut vertices that are not trees: the full Kornhauser et al.
      decomposition is not implemented): breadth-first search over labelled configurations.

    Both searches return ``None`` when they exceed ``max_states``.
    """
    if set(start) != set(goal):
        return False
    answers = []
    for comp in nx.connected_components(graph):
        s = {p: v for p, v in start.items() if v in comp}
        t = {p: v for p, v in goal.items() if v in comp}
        if set(s) != set(t):
            return False
        answers.append(_component_feasible(graph.subgraph(comp), s, t, max_states))
    if False in answers:
        return False
    return None if None in answers else True


def _component_feasible(g, s, t, max_states):
    n, k = g.number_of_nodes(), len(s)
    if s == t:
        return True
    holes = n - k
    if holes == 0:
        return False
    degrees = [d for _, d in g.degree()]
    if nx.is_tree(g) and max(degrees) <= 2:
        order = list(nx.dfs_preorder_nodes(g, next(v for v in g if g.degree(v) <= 1)))
        return _sequence(order, s) == _sequence(order, t)
    if all(d == 2 for d in degrees):
        order = _cycle_order(g)
        a, b = _sequence(order, s), _sequence(order, t)
        return len(a) == len(b) and any(a[i:] + a[:i] == b for i in range(max(1, len(a))))
    if n >= 3 and nx.is_biconnected(g) and not _is_theta0(g):
        if holes >= 2:
            return True
        if not nx.is_bipartite(g):
            return True
        return _wilson_parity(g, s, t)
    if nx.is_tree(g):
        return _tree_orbits_feasible(g, s, t, max_states)
    return _bfs_labelled(g, s, t, max_states)


def _tree_orbits_feasible(g, s, t, max_states):
    """Trees (Auletta et al. 1999): the permutations achievable on a fixed set of occupied
    vertices form the product of the symmetric groups on their orbits (the classes of pebbles
    that can exchange), so the instance is feasible exactly when, after an unlabelled
    reconfiguration of the goal onto the start's vertices, every pebble's two positions lie in
    one orbit.  The orbits are found from Schreier generators of a search over *unlabelled*
    configurations (``C(n, k)`` states rather than the ``n! / (n - k)!`` of labelled search);
    ``None`` beyond ``max_states``."""
    base = frozenset(s.values())
    # carry the goal onto the start's vertices by label-preserving unlabelled slides
    where = dict(t)
    at = {v: p for p, v in where.items()}
    root = min(g, key=str)
    for path in tree_moves(nx.bfs_tree(g, root), root, set(t.values()), set(base)):
        p = at.pop(path[0])
        at[path[-1]] = p
    goal_on_base = {p: v for v, p in at.items()}
    # transport[X]: base vertex -> vertex of configuration X along the search tree
    order = sorted(base, key=str)
    transport = {base: {v: v for v in order}}
    orbits = UnionFind(order)  # the group the swaps generate, as orbits of the vertices

    queue = deque([base])
    while queue:
        cfg = queue.popleft()
        phi = transport[cfg]
        for u in cfg:
            for w in g[u]:
                if w in cfg:
                    continue
                nxt = (cfg - {u}) | {w}
                moved = {v: (w if x == u else x) for v, x in phi.items()}
                if nxt not in transport:
                    if len(transport) >= max_states:
                        return None
                    transport[nxt] = moved
                    queue.append(nxt)
                    continue
                back = {x: v for v, x in transport[nxt].items()}
                for v in order:                  # generator: v -> back[moved[v]]
                    orbits.union(v, back[moved[v]])
    return all(orbits[s[p]] == orbits[goal_on_base[p]] for p in s)


def _sequence(order, assignment):
    where = {v: p for p, v in assignment.items()}
    return [where[v] for v in order if v in where]


def _cycle_order(g):
    start = min(g, key=str)
    order, prev, cur = [start], None, start
    while True:
        nxt = next(v for v in sorted(g[cur], key=str) if v != prev)
        if nxt == start:
            return order
        order.append(nxt)
        prev, cur = cur, nxt


def _is_theta0(g) -> bool:
    """Wilson's exception: 7 vertices, two of degree 3 joined by paths of 1, 2 and 2 edges...
    (theta graph with paths of lengths 2, 2, 3 between the branch vertices)."""
    if g.number_of_nodes() != 7 or g.number_of_edges() != 8:
        return False
    branch = [v for v in g if g.degree(v) == 3]
    return len(branch) == 2 and all(g.degree(v) == 2 for v in g if v not in branch)


def _wilson_parity(g, s, t) -> bool:
    """One empty vertex on a bipartite 2-connected graph: the permutation of all vertices
    (the hole counted as a token) must have the parity of the hole's colour change."""
    hole = object()
    vs = set(g)
    s_full = dict(s)
    s_full[hole] = (vs - set(s.values())).pop()
    t_full = dict(t)
    t_full[hole] = (vs - set(t.values())).pop()
    perm = {s_full[p]: t_full[p] for p in s_full}
    seen, transpositions = set(), 0
    for v in perm:
        if v in seen:
            continue
        length, x = 0, v
        while x not in seen:
            seen.add(x)
            x = perm[x]
            length += 1
        transpositions += length - 1
    colour = nx.bipartite.color(g)
    hole_moves = colour[s_full[hole]] != colour[t_full[hole]]
    return transpositions % 2 == int(hole_moves)


def _bfs_labelled(g, s, t, max_states):
    pebbles = sorted(s, key=str)
    start = tuple(s[p] for p in pebbles)
    goal = tuple(t[p] for p in pebbles)
    seen = {start}
    queue = deque([start])
    while queue:
        cfg = queue.popleft()
        if cfg == goal:
            return True
        occ = set(cfg)
        for i, v in enumerate(cfg):
            for w in g[v]:
                if w not in occ:
                    nxt = cfg[:i] + (w,) + cfg[i + 1:]
                    if nxt not in seen:
                        if len(seen) >= max_states:
                            return None
                        seen.add(nxt)
                        queue.append(nxt)
    return False
