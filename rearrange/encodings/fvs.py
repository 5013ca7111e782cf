"""A minimum-weight feedback vertex set as weighted MaxSAT with implicit hitting sets.

Variables (an ``IDPool`` keyed ``("remove", v)``): node v is removed.  Soft clauses "keep v"
(weight: the cost of removing v), hard units for nodes that may not be removed, and for
every cycle left after removing the chosen set a hard clause "remove one of its nodes"
(:func:`cycle_clause`), added lazily by the caller until no cycle is left: the last
optimum then hits every cycle of the graph, so it is a minimum FVS.  Nothing here knows
about pushing.

>>> wcnf, vm = build_fvs_model(["A", "B"], {"A": 1, "B": 2})
>>> wcnf.append(cycle_clause(vm, ["A", "B"]))
>>> from rearrange.encodings.run import solve_maxsat
>>> decode_fvs(solve_maxsat(wcnf), vm)
['A']
"""
from __future__ import annotations

from typing import Any, Iterable


def build_fvs_model(nodes: Iterable, weights: dict | None = None, forbidden=()):
    """``(wcnf, varmap)``: one variable per node, soft "keep it" clauses."""
    from pysat.formula import WCNF, IDPool

    pool = IDPool()
    nodes = sorted(nodes)
    wcnf = WCNF()
    for v in nodes:
        x = pool.id(("remove", v))
        if v in forbidden:
            wcnf.append([-x])
        else:
            wcnf.append([-x], weight=int((weights or {}).get(v, 1)))
    return wcnf, {"pool": pool, "nodes": nodes}


def cycle_clause(varmap: dict, cycle: Iterable) -> list[int]:
    """The hard clause "remove one node of this cycle"."""
    return sorted({varmap["pool"].id(("remove", v)) for v in cycle})


def decode_fvs(model: list[int] | None, varmap: dict) -> list[Any] | None:
    """The removed nodes of a MaxSAT model (sorted), or None for no model."""
    if model is None:
        return None
    true = {lit for lit in model if lit > 0}
    return [v for v in varmap["nodes"] if varmap["pool"].id(("remove", v)) in true]
