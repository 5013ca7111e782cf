"""Classification of a pushing problem (Sec. V, Fig. 7): what the planners establish.

The classes nest: flat ⊂ linear ⊂ ε-linear ⊂ ε^k-linear ⊂ 1-sequential ⊂ m-sequential.
ELPLAN (the paper's, without its fallback) places a problem as low as it can (flat needs
every order to work, checked exhaustively up to ``flat_check`` bodies); when it cannot, the
composite search -- A* under the lower bound of :mod:`ccs_heuristic`, which is complete --
(within ``max_states``) shows the problem sequential, or proves it infeasible.  Each answer comes
with its evidence: precedence cycles (Lemma 2), the perturbation used, the search that
was exhausted.
"""
from __future__ import annotations

from typing import TYPE_CHECKING

from rearrange.budget import Budget, LimitReached
from rearrange.result import Status

if TYPE_CHECKING:  # the CLI reads DEFAULT_TIME_LIMIT at start-up: keep this import light
    from rearrange.geometry.grid import GridWorld

#: Seconds ``classify`` spends in all, unless told otherwise: its stages (ELPLAN, the IPG,
#: the SAT order model, the composite search) are each exponential in the worst case, and
#: a classification that runs out says "not shown" / "undecided" instead of hanging.
DEFAULT_TIME_LIMIT = 60.0


def classify(world: GridWorld, *, time_limit: float | None = DEFAULT_TIME_LIMIT,
             budget: Budget | None = None, epsilon: int = 3, rounds: int = 2, jobs: int = 1,
             flat_check: int = 5, max_states: int = 1_000_000) -> dict:
    """The class of ``world`` with its evidence, within ``time_limit`` seconds in all
    (``None``: unlimited), or within a ``budget`` already running.  One budget is shared
    by the stages, each getting what the ones before it left, so a limit that runs out
    gives a status (``limit``, class ``not shown``, ``linear`` None), never an exception."""
    import rearrange
    from rearrange.solver.push.precedence import initial_precedence_graph

    budget = Budget(time_limit) if budget is None else budget
    res = rearrange.solve(world, "elplan", budget=budget, epsilon=epsilon, rounds=rounds,
                          jobs=jobs, flat_check=flat_check, fallback=False)
    if res.plan is None:  # the budget ran out before ELPLAN could say anything
        res.plan = {"class": "not shown", "evidence": ["time limit"], "perturbations": []}
    out = {"class": res.plan["class"], "status": res.status.value,
           "evidence": list(res.plan["evidence"]), "method": "elplan",
           "mpg_edges": res.stats.get("mpg_edges"), "perturbations": res.plan["perturbations"]}
    try:
        ipg = initial_precedence_graph(world, jobs=jobs, budget=budget)
        out["beta"] = {v: ipg.out_degree(v) for v in sorted(ipg.nodes)}
    except LimitReached:
        out["beta"] = None  # not needed for the class; only reported
    out["linear"], why = decide_linear(world, budget=budget, jobs=jobs)
    out["evidence"].append(why)
    if out["linear"] and out["class"] not in ("flat", "linear"):
        out.update({"class": "linear", "status": "solved", "method": "sat-linear"})
        return out
    if res.status in (Status.SOLVED, Status.INFEASIBLE):
        return out
    search = rearrange.solve(world, "astar", budget=budget, max_states=max_states)
    if search.status == Status.OPTIMAL:
        out["class"] = search.plan["class"]
        out["evidence"].append(f"composite search found a {search.plan['n_pushes']}-push plan "
                               "that ELPLAN could not")
        out["method"] = "astar"
    elif search.status == Status.INFEASIBLE:
        out["class"] = "infeasible"
        out["evidence"].append("composite search exhausted every reachable live state: no "
                               "plan")
        out["method"] = "astar"
    elif search.stats.get("limit") == "states":
        out["evidence"].append(f"composite search stopped at its budget ({max_states} states)")
    else:
        out["evidence"].append(f"composite search stopped at the time limit "
                               f"({search.stats.get('states', 0)} states)")
    # the composite search is complete: if it did not conclude, a budget ran out
    out["status"] = search.status.value
    return out


def decide_linear(world, *, budget: Budget | None = None, jobs: int = 1):
    """Exactly: is the problem linear (Def. 3)?  (True | False | None on budget, evidence).

    Not only "the MPG has a cycle": an acyclic MPG whose every order fails is shown
    non-linear too, by the unsatisfiable order model (:mod:`sat_linear`)."""
    import rearrange

    res = rearrange.solve(world, "sat-linear", budget=Budget.of(budget), jobs=jobs,
                          flat_check=0)
    st = res.stats
    tally = (f"{st.get('solver_calls', 0)} solver call(s), "
             f"{st.get('clauses_learned', 0)} clause(s) learned")
    if res:
        return True, f"linear: the order model found {' -> '.join(res.plan['order'])} ({tally})"
    if res.status == Status.LIMIT:
        return None, f"linearity undecided: budget ran out ({tally})"
    if res.status == Status.INFEASIBLE:
        return False, "not linear: infeasible"
    why = [e.removeprefix("not linear: ") for e in res.plan["evidence"]
           if e.startswith("not linear")]
    return False, "not linear (proved): " + "; ".join(why) + f" ({tally})"
