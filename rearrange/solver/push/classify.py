"""Classification of a pushing problem (Sec. V, Fig. 7): what the planners establish.

The classes nest: flat ⊂ linear ⊂ ε-linear ⊂ ε^k-linear ⊂ 1-sequential ⊂ m-sequential.
ELPLAN places a problem as low as it can (flat needs every order to work, checked
exhaustively up to ``flat_check`` bodies); when it cannot, the composite search (within
``max_states``) shows the problem sequential, or proves it infeasible.  Each answer comes
with its evidence: precedence cycles (Lemma 2), the perturbation used, the search that
was exhausted.
"""
from __future__ import annotations

from rearrange.geometry.grid import GridWorld
from rearrange.result import Status


def classify(world: GridWorld, *, time_limit=None, epsilon: int = 3, rounds: int = 2,
             jobs: int = 1, flat_check: int = 5, max_states: int = 300_000) -> dict:
    from rearrange.solver.push.planners import solve_basic, solve_elplan
    from rearrange.solver.push.precedence import initial_precedence_graph

    res = solve_elplan(world, time_limit=time_limit, epsilon=epsilon, rounds=rounds,
                       jobs=jobs, flat_check=flat_check)
    out = {"class": res.plan["class"], "status": res.status.value,
           "evidence": list(res.plan["evidence"]), "method": "elplan",
           "mpg_edges": res.stats.get("mpg_edges"), "perturbations": res.plan["perturbations"]}
    ipg = initial_precedence_graph(world, jobs=jobs)
    out["beta"] = {v: ipg.out_degree(v) for v in sorted(ipg.nodes)}
    from rearrange.solver.push.sat_linear import decide_linear

    out["linear"], why = decide_linear(world, time_limit=time_limit, jobs=jobs)
    out["evidence"].append(why)
    if out["linear"] and out["class"] not in ("flat", "linear"):
        out.update({"class": "linear", "status": "solved", "method": "sat-linear"})
        return out
    if res.status in (Status.SOLVED, Status.INFEASIBLE):
        return out
    basic = solve_basic(world, time_limit=time_limit, max_states=max_states)
    if basic.status == Status.OPTIMAL:
        out["class"] = basic.plan["class"]
        out["evidence"].append(f"composite search found a {basic.plan['n_pushes']}-push plan "
                               "that ELPLAN could not")
        out["method"] = "basic"
    elif basic.status == Status.INFEASIBLE:
        out["class"] = "infeasible"
        out["evidence"].append("composite search exhausted every reachable state: no plan")
        out["method"] = "basic"
    else:
        out["evidence"].append(f"composite search stopped at its budget ({max_states} states)")
    out["status"] = basic.status.value if basic.status != Status.LIMIT else res.status.value
    return out

