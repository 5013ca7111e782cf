"""The Feasible Transition Graph (Lindzey et al. 2014, Sec. 4.3 and 7.2).

Nodes are the strata of the decomposition at their representatives: tile centroids,
mid-points of boundary segments and vertices (start and goal are vertices, because the
decomposition is cut by lines through their coordinates, Sec. 7.3).  A directed edge joins
a stratum to an incident one when a push along the axis between them is feasible: some
robot component touches the object's trailing face with non-zero length.  Each edge is
labelled with its manipulation constraint (a disjunction ``m_a >= 1 or m_b >= 1`` over
the components that can push) and with the component relation of the boundary it crosses,
whose groups are the conservation-of-robots constraints when the edge leaves its EC.
"""
from __future__ import annotations

from dataclasses import dataclass

import networkx as nx


@dataclass(frozen=True)
class FTGEdge:
    """A push from stratum ``u`` to stratum ``v`` in direction ``d`` (unit axis vector).

    ``pushers``: the *pusher teams* that can make the push, a tuple of options, each a
    tuple of (start component of u, end component of v) pairs, one per pushing robot.  A
    box world's push needs one robot (teams of length 1); a disc world's tandem push needs
    two (length 2, possibly from one component, which then needs two robots).  A bare
    (b, c) pair is accepted for a one-robot team.
    ``relation``: (component of u, component of v) pairs robots may move between.
    """

    u: int
    v: int
    d: tuple
    pushers: tuple
    relation: tuple
    length: float  # object path length: Manhattan (int) on a grid, Euclidean on discs

    def __post_init__(self):
        teams = tuple(tuple(sorted((int(p[0]), int(p[1])) for p in t))
                      if t and isinstance(t[0], (tuple, list))
                      else ((int(t[0]), int(t[1])),) for t in self.pushers)
        object.__setattr__(self, "pushers", tuple(sorted(set(teams))))

    @property
    def rights(self) -> dict:
        out: dict = {}
        for a, b in self.relation:
            out.setdefault(a, []).append(b)
        return out


def feasible_transition_graph(dec) -> nx.DiGraph:
    """The FTG of a decomposition: a DiGraph on stratum ids with edge attribute ``edge``
    (an :class:`FTGEdge`); parallel pushes do not occur (one direction per incidence)."""
    g = nx.DiGraph()
    for s in dec.strata:
        g.add_node(s.sid, rep=s.rep, ec=s.ec, dim=s.dim, ncomp=s.ncomp)
    for inc in dec.incidences:
        lo, hi = dec.strata[inc.low], dec.strata[inc.high]
        length = abs(lo.rep[0] - hi.rep[0]) + abs(lo.rep[1] - hi.rep[1])
        e = inc.e
        back = (-e[0], -e[1])
        if e in inc.pushers:
            g.add_edge(lo.sid, hi.sid, edge=FTGEdge(lo.sid, hi.sid, e, tuple(sorted(
                inc.pushers[e])), tuple(sorted(inc.relation)), length))
        if back in inc.pushers:
            g.add_edge(hi.sid, lo.sid, edge=FTGEdge(hi.sid, lo.sid, back, tuple(sorted(
                inc.pushers[back])), tuple(sorted((b, a) for a, b in inc.relation)), length))
    return g


def manipulation_constraint(dec, edge: FTGEdge) -> list:
    """The disjunction over pusher teams: the components of ``edge.u`` of which one must be
    occupied (a team of two is written ``B1&B2``, ``B1&B1`` when both come from B1)."""
    from rearrange.solver.multirobot.eg import component_name

    return sorted({"&".join(component_name(dec, edge.u, b) for b, _ in team)
                   for team in edge.pushers})


def edge_label(dec, edge: FTGEdge) -> dict:
    """Constraints on an FTG edge: manipulation, and conservation when it crosses ECs."""
    from rearrange.solver.multirobot.eg import conservation_constraints

    u, v = dec.strata[edge.u], dec.strata[edge.v]
    label = {"manipulation": manipulation_constraint(dec, edge)}
    if u.ec != v.ec:
        label["conservation"] = conservation_constraints(dec, edge.u, edge.v, edge.relation)
    return label
