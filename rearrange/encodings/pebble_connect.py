"""CONNECT_NODE's constraint model (Krontiris et al. 2014, Sec. IV-C, Fig. 3): can both
hyper-nodes place their ``k`` objects on ``k`` common poses?

Variables ``x[p]`` (object on common pose ``p``); exactly ``k`` of them; for each node and each
component ``c`` of its RPG, the objects on common poses of ``c`` equal the signature's count
(so every object of both nodes stands on a common pose).  Pure: build, then decode.
"""
from __future__ import annotations

from typing import Any, Iterable, Mapping, Sequence

from ortools.sat.python import cp_model


def build_connect_node(common: Iterable[Any], comp_a: Mapping[Any, int], sig_a: Sequence[int],
                       comp_b: Mapping[Any, int], sig_b: Sequence[int],
                       k: int) -> tuple[cp_model.CpModel, dict[str, Any]]:
    """``common``: poses both RPGs hold; ``comp_a[p]``/``comp_b[p]``: the component of ``p`` in
    each RPG; ``sig_a``/``sig_b``: the signatures.  Returns ``(model, varmap)``."""
    model = cp_model.CpModel()
    x = {p: model.new_bool_var(f"x[{p}]") for p in sorted(common)}
    model.add(sum(x.values()) == k)
    for name, comp, sig in (("a", comp_a, sig_a), ("b", comp_b, sig_b)):
        for c, count in enumerate(sig):
            members = [x[p] for p in x if comp[p] == c]
            if not members:
                if count:
                    model.add_bool_or([])          # an empty clause: infeasible
                continue
            model.add(sum(members) == count).with_name(f"sig_{name}[{c}]")
    return model, {"x": x}


def decode_connect_node(solver: cp_model.CpSolver, varmap: dict[str, Any]) -> tuple[Any, ...]:
    """The arrangement (sorted poses) of a feasible solution."""
    return tuple(sorted(p for p, v in varmap["x"].items() if solver.value(v)))
