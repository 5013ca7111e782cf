"""Propagating robot assignments through the FTG (Lindzey et al. 2014, Sec. 5).

An *assignment* at a node is the tuple of robot counts m_k per component of Q_R^free.  Along
an FTG edge it changes as the paper prescribes: the robots of one pusher team of the edge
push (manipulation constraint: a box world's team is one robot, m_b >= 1; a disc world's
tandem team is two, m_b >= 2 when both come from b) and each ends in the component its
contact position lies in; every other robot moves into a related component of the next node (conservation of
robots).  Where relations are more than 1-1 we enumerate the integer flows, which reduces to
the paper's forms: identity, merge, split, and m = 0 for a component with no counterpart.

The *occupancy abstraction* replaces counts by "empty / occupied by enough robots": a
0/1 vector.  A walk exists in it iff one exists for some number of robots (extra robots can
always shadow a robot that is already there, so more robots never hurt), which decides P1
and bounds P3 without fixing the team size.
"""
from __future__ import annotations

import heapq
import itertools
from collections import deque
from typing import Any


def compositions(n: int, parts: int):
    """All ways to write ``n`` as an ordered sum of ``parts`` non-negative integers."""
    if parts == 1:
        yield (n,)
        return
    for first in range(n, -1, -1):
        for rest in compositions(n - first, parts - 1):
            yield (first,) + rest


def _team_need(team) -> dict:
    """{start component: robots it must supply} for a pusher team."""
    need: dict = {}
    for b, _ in team:
        need[b] = need.get(b, 0) + 1
    return need


def successors(edge, nv: int, counts: tuple) -> dict:
    """Assignments reachable over ``edge`` from ``counts``: ``{new_counts: (team, flow)}``
    where ``team`` is the pusher team used (a tuple of (b, c): each pusher starts in b and
    ends in c) and ``flow`` a tuple of (k, c, how_many) for the others."""
    rights = edge.rights
    out: dict = {}
    for team in edge.pushers:
        need = _team_need(team)
        if any(counts[b] < k for b, k in need.items()):
            continue  # manipulation constraint: the team's components hold its robots
        rest = list(counts)
        for b, k in need.items():
            rest[b] -= k
        if any(rest[k] and k not in rights for k in range(len(rest))):
            continue  # a component with robots but no counterpart (m = 0 violated)
        movers = [k for k in range(len(rest)) if rest[k]]
        choices = [[(k, split) for split in compositions(rest[k], len(rights[k]))]
                   for k in movers]
        for combo in itertools.product(*choices):
            new = [0] * nv
            for _, c in team:
                new[c] += 1
            flow = []
            for k, split in combo:
                for target, n in zip(rights[k], split):
                    if n:
                        new[target] += n
                        flow.append((k, target, n))
            key = tuple(new)
            if key not in out:
                out[key] = (team, tuple(flow))
    return out


def abstract_successors(edge, nv: int, occ: tuple) -> dict:
    """Successors in the occupancy abstraction (0/1 per component; 1 is "as many robots
    as needed", so a team of two from one component needs only that it be occupied)."""
    rights = edge.rights
    out: dict = {}
    for team in edge.pushers:
        sources = {b for b, _ in team}
        if not all(occ[b] for b in sources):
            continue
        if any(occ[k] and k not in rights for k in range(len(occ)) if k not in sources):
            continue
        movers = [k for k in range(len(occ)) if occ[k]]
        choices = []
        for k in movers:
            opts = [s for r in range(0 if k in sources else 1, len(rights.get(k, [])) + 1)
                    for s in itertools.combinations(rights.get(k, []), r)]
            choices.append([(k, s) for s in opts])
        for combo in itertools.product(*choices):
            new = [0] * nv
            for _, c in team:
                new[c] = 1
            for _, s in combo:
                for t in s:
                    new[t] = 1
            out.setdefault(tuple(new), (team, ()))
    return out


def initial_assignments(ncomp: int, n: int | None):
    """Every assignment of ``n`` robots to ``ncomp`` components (``None``: every non-empty
    occupancy pattern of the abstraction)."""
    if n is None:
        return [p for p in itertools.product((0, 1), repeat=ncomp) if any(p)] or [()]
    if ncomp == 0:
        return [()] if n == 0 else []
    return list(compositions(n, ncomp))


def step(ftg, state, n):
    """(edge, new_state, team, flow) for every FTG edge out of ``state``."""
    node, counts = state
    for v in sorted(ftg.successors(node)):
        edge = ftg.edges[node, v]["edge"]
        nv = ftg.nodes[v]["ncomp"]
        succ = abstract_successors(edge, nv, counts) if n is None else \
            successors(edge, nv, counts)
        for new in sorted(succ, reverse=True):
            pusher, flow = succ[new]
            yield edge, (v, new), pusher, flow


def search(ftg, sources, goal: int, n, budget, shortest: bool = False):
    """Forward propagation of assignments (P2) from ``sources`` (states) to any state at
    node ``goal``.  Breadth first (fewest pushes), or by object path length when
    ``shortest``.  Returns ("found", walk) with walk = [(state, edge, pusher, flow), ...,
    (goal_state, None, None, None)], ("none", None) or ("limit", None)."""
    parent: dict[Any, tuple[Any, Any, Any, Any] | None] = {}
    order = itertools.count()
    # a heap when ``shortest``, else a FIFO queue (only one of the two is used)
    heap: list[tuple[float, int, Any]] = []
    for s in sources:
        if s not in parent:
            parent[s] = None
            heap.append((0, next(order), s))
    dist: dict[Any, float] = {s: 0 for _, _, s in heap}
    queue = deque(heap)
    expanded = 0
    while heap if shortest else queue:
        d, _, state = heapq.heappop(heap) if shortest else queue.popleft()
        if shortest and d > dist[state]:
            continue
        if state[0] == goal:
            return "found", _walk(parent, state)
        expanded += 1
        if expanded % 256 == 0 and budget.expired():
            return "limit", None
        for edge, new, pusher, flow in step(ftg, state, n):
            nd = d + edge.length
            if shortest:
                if new not in dist or nd < dist[new]:
                    dist[new] = nd
                    parent[new] = (state, edge, pusher, flow)
                    heapq.heappush(heap, (nd, next(order), new))
            elif new not in parent:
                parent[new] = (state, edge, pusher, flow)
                queue.append((nd, next(order), new))
    return "none", None


def _walk(parent, state):
    out = [(state, None, None, None)]
    while parent[state] is not None:
        prev, edge, pusher, flow = parent[state]
        out.append((prev, edge, pusher, flow))
        state = prev
    return out[::-1]


def walk_robot_count(ftg, nodes: list, budget, start_counts=None) -> int | None:
    """The fewest robots that can execute the fixed node sequence ``nodes`` (P3's robot
    count of a given object path): forward sets of assignments along the walk.  Robots
    that never push are useless, so at most one robot per pusher of a push is needed."""
    most = 1 + sum(max(len(t) for t in ftg.edges[u, v]["edge"].pushers)
                   for u, v in zip(nodes, nodes[1:]))
    for n in range(1 if len(nodes) > 1 else 0, most):
        layer = set(initial_assignments(ftg.nodes[nodes[0]]["ncomp"], n))
        for u, v in zip(nodes, nodes[1:]):
            edge = ftg.edges[u, v]["edge"]
            nxt: set[Any] = set()
            for counts in layer:
                nxt.update(successors(edge, ftg.nodes[v]["ncomp"], counts))
            layer = nxt
            if budget.expired():
                return None
        if layer:
            return n
    return None
