"""The Equivalence Graph (Lindzey et al. 2014, Sec. 4.2 and 7.1).

An undirected graph with a node per equivalence class (EC), carrying its connected
components alpha_1, alpha_2, ..., and an edge per pair of ECs that share a boundary,
labelled with the conservation-of-robots constraints of crossing it.  Constraints come in
the paper's four forms, read from the groups of the component relation of the boundary:
identity ``m_a1 = m_b1``, merge ``m_a1 + m_a2 = m_b1``, split ``m_a1 = m_b1 + m_b2`` and a
component that has no counterpart, ``m_a = 0`` (it disappears, or appears empty).
"""
from __future__ import annotations

import networkx as nx


def ec_name(e: int) -> str:
    """Spreadsheet-style EC names: A, B, ..., Z, AA, ... (the paper uses Greek letters)."""
    s, e = "", e + 1
    while e:
        e, r = divmod(e - 1, 26)
        s = chr(65 + r) + s
    return s


def component_name(dec, sid: int, k: int) -> str:
    """Name of component ``k`` of stratum ``sid`` as a component of its EC, e.g. ``B2``."""
    s = dec.strata[sid]
    return f"{ec_name(s.ec)}{s.ec_comp[k] + 1}"


def conservation_constraints(dec, low: int, high: int, relation) -> list:
    """The conservation-of-robots constraints of crossing from stratum ``low`` to ``high``
    (each a dict ``{"form", "lhs", "rhs"}`` of component names; ``lhs`` sums equal ``rhs``
    sums)."""
    g = nx.Graph()
    for a in range(dec.strata[low].ncomp):
        g.add_node(("l", a))
    for b in range(dec.strata[high].ncomp):
        g.add_node(("h", b))
    g.add_edges_from((("l", a), ("h", b)) for a, b in relation)
    out = []
    for group in sorted(nx.connected_components(g), key=lambda c: sorted(c)):
        lhs = sorted(component_name(dec, low, a) for t, a in group if t == "l")
        rhs = sorted(component_name(dec, high, b) for t, b in group if t == "h")
        if not rhs or not lhs:
            form = "vanish"
        elif len(lhs) == 1 and len(rhs) == 1:
            form = "identity"
        elif len(rhs) == 1:
            form = "merge"
        elif len(lhs) == 1:
            form = "split"
        else:
            form = "transport"  # several-to-several: a flow, see search.transitions
        out.append({"form": form, "lhs": lhs, "rhs": rhs})
    return out


def format_constraint(c: dict) -> str:
    lhs = " + ".join(f"m_{n}" for n in c["lhs"]) or "0"
    rhs = " + ".join(f"m_{n}" for n in c["rhs"]) or "0"
    return f"{lhs} = {rhs}"


def equivalence_graph(dec) -> nx.Graph:
    """The EG: nodes are EC indices (attributes ``name``, ``components``, ``strata``,
    ``tiles``), edges carry ``constraints``: the distinct constraint sets of the boundaries
    between the two ECs (a list of lists; an EC pair may share several boundaries)."""
    g = nx.Graph()
    for e, sids in enumerate(dec.ecs):
        g.add_node(e, name=ec_name(e), components=[f"{ec_name(e)}{k + 1}" for k in
                                                   range(dec.ec_components[e])],
                   strata=list(sids), tiles=[s for s in sids if dec.strata[s].dim == 2])
    for inc in dec.incidences:
        lo, hi = dec.strata[inc.low], dec.strata[inc.high]
        cons = conservation_constraints(dec, inc.low, inc.high, inc.relation)
        if lo.ec == hi.ec and all(c["form"] == "identity" and c["lhs"] == c["rhs"]
                                  for c in cons):
            continue
        a, b = sorted((lo.ec, hi.ec))
        if (a, b) != (lo.ec, hi.ec):  # orient the labels from EC a to EC b
            cons = [{"form": _flip(c["form"]), "lhs": c["rhs"], "rhs": c["lhs"]} for c in cons]
        if not g.has_edge(a, b):
            g.add_edge(a, b, constraints=[])
        if cons not in g.edges[a, b]["constraints"]:
            g.edges[a, b]["constraints"].append(cons)
    return g


def _flip(form: str) -> str:
    return {"merge": "split", "split": "merge"}.get(form, form)
