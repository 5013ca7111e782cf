"""A small directed graph for the precedence graphs (MPG, IPG, GPG; Secs. VI-B, VII-A).

Why not ``networkx.DiGraph``: importing networkx costs about 0.1 s of a process whose
whole solve of a small maze takes less (``benchmarks/startup.py``), and the planners need
only a handful of operations on graphs of at most a few hundred bodies.  :class:`Digraph`
keeps networkx's interface for exactly those operations (``add_edge(u, v, **attr)``,
``g[u][v]``, ``edges(data=True)``, ``in_degree``, ``copy``, ``subgraph``, ...), with the
same node and successor orders (insertion order), so that the planners' choices are the
ones they made on networkx's graphs; :func:`find_cycle` returns the cycle networkx's
``find_cycle`` returns on the same graph.  ``tests/test_push_digraph.py`` checks both
against networkx on graphs hypothesis draws.  Anything more (drawing, enumerating simple
cycles) converts with :func:`as_networkx` and uses networkx.

The functions take a :class:`Digraph` or a ``networkx.DiGraph`` alike (they use only
iteration over the nodes and ``g[u]``, the successors).

>>> g = Digraph()
>>> add_path(g, ["A", "B", "C"])
>>> g.add_edge("C", "A", reasons=[])
>>> find_cycle(g)
[('A', 'B'), ('B', 'C'), ('C', 'A')]
>>> g.remove_edge("C", "A")
>>> is_directed_acyclic_graph(g), list(topological_sort(g))
(True, ['A', 'B', 'C'])
"""
from __future__ import annotations

from collections.abc import Hashable, Iterable, Iterator
from typing import Any


class NoCycle(Exception):
    """:func:`find_cycle` found no cycle (networkx: ``NetworkXNoCycle``)."""


class _EdgeView:
    """``g.edges``: iterable of ``(u, v)``; ``g.edges(data=True)`` gives ``(u, v, attrs)``."""

    __slots__ = ("_succ",)

    def __init__(self, succ: dict) -> None:
        self._succ = succ

    def __iter__(self) -> Iterator[tuple]:
        return ((u, v) for u, nbrs in self._succ.items() for v in nbrs)

    def __len__(self) -> int:
        return sum(len(nbrs) for nbrs in self._succ.values())

    def __contains__(self, e: Any) -> bool:
        u, v = e
        return u in self._succ and v in self._succ[u]

    def __call__(self, data: bool | str = False, default: Any = None) -> Iterator[tuple]:
        """``data=True``: ``(u, v, attrs)``; ``data="key"``: ``(u, v, attrs.get("key"))``
        (``default`` when absent), as networkx's."""
        if data is True:
            return ((u, v, d) for u, nbrs in self._succ.items() for v, d in nbrs.items())
        if data is False:
            return iter(self)
        return ((u, v, d.get(data, default)) for u, nbrs in self._succ.items()
                for v, d in nbrs.items())


class Digraph:
    """A directed graph without parallel edges: nodes in insertion order, each edge with a
    dict of attributes.  ``g[u]`` is u's successor map (``{v: attrs}``); treat it as
    read-only, as networkx's."""

    __slots__ = ("_succ", "_pred")

    def __init__(self, edges: Iterable[tuple] = ()) -> None:
        self._succ: dict[Hashable, dict[Hashable, dict]] = {}
        self._pred: dict[Hashable, dict[Hashable, dict]] = {}
        for u, v in edges:
            self.add_edge(u, v)

    # nodes
    def add_node(self, n: Hashable) -> None:
        if n not in self._succ:
            self._succ[n] = {}
            self._pred[n] = {}

    def add_nodes_from(self, nodes: Iterable[Hashable]) -> None:
        for n in nodes:
            self.add_node(n)

    def remove_node(self, n: Hashable) -> None:
        for v in self._succ.pop(n):
            del self._pred[v][n]
        for u in self._pred.pop(n):
            del self._succ[u][n]

    @property
    def nodes(self):
        """The nodes, in insertion order (iterable, sized, ``in``)."""
        return self._succ.keys()

    def has_node(self, n: Hashable) -> bool:
        return n in self._succ

    def __contains__(self, n: Hashable) -> bool:
        return n in self._succ

    def __iter__(self) -> Iterator[Hashable]:
        return iter(self._succ)

    def __len__(self) -> int:
        return len(self._succ)

    def number_of_nodes(self) -> int:
        return len(self._succ)

    # edges
    def add_edge(self, u: Hashable, v: Hashable, **attr: Any) -> None:
        self.add_node(u)
        self.add_node(v)
        d = self._succ[u].get(v)
        if d is None:
            d = self._succ[u][v] = self._pred[v][u] = {}
        d.update(attr)

    def add_edges_from(self, edges: Iterable[tuple]) -> None:
        for e in edges:
            self.add_edge(e[0], e[1], **(e[2] if len(e) > 2 else {}))

    def remove_edge(self, u: Hashable, v: Hashable) -> None:
        del self._succ[u][v]
        del self._pred[v][u]

    def has_edge(self, u: Hashable, v: Hashable) -> bool:
        return u in self._succ and v in self._succ[u]

    @property
    def edges(self) -> _EdgeView:
        return _EdgeView(self._succ)

    def number_of_edges(self) -> int:
        return sum(len(nbrs) for nbrs in self._succ.values())

    def out_edges(self, n: Hashable) -> list[tuple]:
        return [(n, v) for v in self._succ[n]]

    def in_edges(self, n: Hashable) -> list[tuple]:
        return [(u, n) for u in self._pred[n]]

    def successors(self, n: Hashable) -> Iterator[Hashable]:
        return iter(self._succ[n])

    def predecessors(self, n: Hashable) -> Iterator[Hashable]:
        return iter(self._pred[n])

    def out_degree(self, n: Hashable) -> int:
        return len(self._succ[n])

    def in_degree(self, n: Hashable) -> int:
        return len(self._pred[n])

    def __getitem__(self, u: Hashable) -> dict[Hashable, dict]:
        return self._succ[u]

    def is_directed(self) -> bool:
        return True

    # whole graphs
    def copy(self) -> Digraph:
        """An independent graph; each edge's attribute dict is copied, not its values
        (networkx's ``copy()``: the ``reasons`` lists are shared)."""
        g = Digraph()
        g.add_nodes_from(self._succ)
        for u, nbrs in self._succ.items():
            for v, d in nbrs.items():
                g.add_edge(u, v, **d)
        return g

    def subgraph(self, nodes: Iterable[Hashable]) -> Digraph:
        """The subgraph induced by ``nodes`` (a copy, not networkx's view), in this graph's
        node order whatever the order of ``nodes`` (networkx's view may follow the order
        of a set there, which string hashing changes from one process to the next)."""
        keep = set(nodes)
        g = Digraph()
        g.add_nodes_from(n for n in self._succ if n in keep)
        for u in g._succ:
            for v, d in self._succ[u].items():
                if v in keep:
                    g.add_edge(u, v, **d)
        return g

    def __repr__(self) -> str:
        return f"Digraph({self.number_of_nodes()} nodes, {self.number_of_edges()} edges)"


def add_path(g, nodes: Iterable[Hashable]) -> None:
    """Edges n0 -> n1 -> ... (networkx's ``add_path``)."""
    nodes = list(nodes)
    g.add_nodes_from(nodes)
    for u, v in zip(nodes, nodes[1:]):
        g.add_edge(u, v)


def find_cycle(g) -> list[tuple]:
    """The edges of a directed cycle, found as networkx's ``find_cycle(g)`` finds it: a
    depth-first search from each unexplored node in node order, successors in order, up
    to the first edge back into the current path; the cycle starts at that edge's head.
    Raises :class:`NoCycle` when the graph is acyclic."""
    explored: set = set()      # nodes whose every path was searched: no cycle through them
    for start in g:
        if start in explored:
            continue
        path = [start]           # the current path of the search
        on_path = {start}
        its = [iter(g[start])]   # the successors left to try, of each node on the path
        while its:
            v = next(its[-1], _DONE)
            if v is _DONE:
                u = path.pop()
                on_path.remove(u)
                explored.add(u)
                its.pop()
            elif v in on_path:
                cyc = path[path.index(v):]
                return list(zip(cyc, cyc[1:] + [v]))
            elif v not in explored:
                path.append(v)
                on_path.add(v)
                its.append(iter(g[v]))
    raise NoCycle("no cycle found")


_DONE = object()


def is_directed_acyclic_graph(g) -> bool:
    """True when ``g`` has no directed cycle (a self-loop is a cycle)."""
    try:
        find_cycle(g)
    except NoCycle:
        return True
    return False


def topological_sort(g) -> Iterator[Hashable]:
    """The nodes so that every edge goes forward: Kahn's rule, ready nodes taken first
    come first served (sources in node order).  Raises ``ValueError`` on a cycle."""
    indeg = {n: 0 for n in g}
    for u in g:
        for v in g[u]:
            indeg[v] += 1
    ready = [n for n in g if indeg[n] == 0]
    out = []
    while ready:
        u = ready.pop(0)
        out.append(u)
        for v in g[u]:
            indeg[v] -= 1
            if indeg[v] == 0:
                ready.append(v)
    if len(out) != len(indeg):
        raise ValueError("the graph has a cycle")
    return iter(out)


def as_networkx(g):
    """``g`` as a ``networkx.DiGraph`` (the same graph when it is one already), for what
    this module does not do: layouts, drawing, enumerating simple cycles."""
    import networkx as nx

    if isinstance(g, nx.DiGraph):
        return g
    h = nx.DiGraph()
    h.add_nodes_from(g.nodes)
    h.add_edges_from(g.edges(data=True))
    return h
