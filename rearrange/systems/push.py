"""Adapter of the push planner (``kind: "grid-push"``) for the registry and the CLI."""
from __future__ import annotations

from rearrange.options import Guarantees, Method, Option, stats_keys
from rearrange.solver.push.improve import IMPROVE_STATES

KIND = "grid-push"

# Options shared by several methods, declared once.
_PRECEDENCE = Option("precedence", bool, True, "run Plan() with the precedence graph; false: "
                     "a null graph (Table III's comparison)")
_JOBS = Option("jobs", int, 1, "processes for the precedence tests", min=1, max=256)
_MAX_PLAN_CALLS = Option("max_plan_calls", int, None, "Plan() call budget (default n^3, as "
                         "in Sec. IX)", min=1, nullable=True)
_FLAT_CHECK = Option("flat_check", int, 4, "up to this many bodies, an edgeless-MPG linear "
                     "problem is called flat only after all n! orders work (Def. 2)", min=0,
                     max=8, cli=False)
_PRUNE = Option("prune", bool, True, "Plan() with nogood memoization and forward checking "
                "(false: the paper's Plan())", cli=False)
_MAX_STATES = Option("max_states", int, 3_000_000, "states the composite search may generate "
                     "before it says limit (about 0.75 kB each at 20 bodies)", min=1)
_MACROS = Option("macros", bool, False, "composite search: after a push, also keep pushing "
                 "that body while its bound drops, as one step")
# the informed search is held by memory, not a count: its states are packed bytes
_MAX_STATES_OPT = Option("max_states", int, None, "a cap on the states the composite search "
                         "may generate (default none: --max-memory holds it)", min=1,
                         nullable=True)
_MAX_MEMORY = Option("max_memory", float, None, "megabytes the process may hold before the "
                     "composite search says limit (default 9/10 of --memory-limit; 2048 "
                     "without one)", min=64, nullable=True)
_DEADLOCKS = Option("deadlocks", bool, True, "composite search: cut freeze deadlocks "
                    "(one-cell bodies)")
_CORRALS = Option("corrals", bool, True, "composite search: PI-corral pruning and corral "
                  "deadlocks")
_PACKING = Option("packing", bool, True, "composite search, except A* at weight 1: also "
                  "push the body just moved to the next goal of a packing order found by "
                  "retrograde search, as one step (one-cell bodies)")
_TUNNELS = Option("tunnels", bool, True, "composite search, except A* at weight 1: push a "
                  "body on through a one-wide tunnel as one step (one-cell bodies)")
_LEARNED = Option("learned", bool, False, "composite search, with --deadlocks: cut the "
                  "deadlock patterns of 2-4 bodies a bounded sub-search proves dead "
                  "(one-cell bodies; off by default: a twentieth fewer nodes for a tenth more "
                  "CPU a node on Microban)")
_SEARCH = (_MAX_STATES_OPT, _MACROS, _MAX_MEMORY, _DEADLOCKS, _CORRALS, _PACKING, _TUNNELS,
           _LEARNED)


def _weight(default):
    return Option("weight", float, default, "order of the composite search: a weight >= 1 of "
                  "weighted A* (1: optimal in pushes), 'greedy' (best-first on the bound; "
                  "None in Python), 'novelty' (best-first width search), 'portfolio' (the "
                  "novelty and greedy orders taking turns over one closed set), 'fess' (those "
                  "two and a FESS-like feature-space order in turn) or 'auto' "
                  "(portfolio when every body is in an interchangeable group, else novelty)",
                  min=1, words=("greedy", "novelty", "portfolio", "fess", "auto"),
                  nullable=True)


_LINEAR = (_PRECEDENCE, _JOBS, _MAX_PLAN_CALLS, _FLAT_CHECK, _PRUNE)
_PUSH_STATS = ("plan_calls", "pushcpath_calls", "contacts_tried", "backtracks",
               "time_precedence", "time_perturb", "time_search")

METHODS = {
    "elplan": Method(
        "elplan", KIND, "rearrange.solver.push.planners:solve_elplan",
        "Perturb-Configuration + LPLAN (Sec. VII), falling back to the composite search "
        "when the problem is not shown epsilon^k-linear",
        Guarantees(complete="with its fallback (default), within the time and state budget",
                   optimal="pushes, when the improvement search ends (status optimal)",
                   proves_infeasibility="static test; the fallback's exhausted search"),
        options=_LINEAR + (
            Option("epsilon", int, 3, "radius of the perturbation neighbourhood in cells",
                   min=1, max=64),
            Option("rounds", int, 2, "k of epsilon^k-linear plans: perturbation rounds + 1",
                   min=1, max=16),
            Option("linear", str, "dfs", "ELPLAN's linear search: LPLAN's DFS or the SAT "
                   "order model", choices=("dfs", "sat"), flag="--linear-search"),
            Option("perturb_choice", str, "beta", "bodies to perturb: greedy max beta (Sec. "
                   "VII-A) or a minimum feedback vertex set of the precedence graphs",
                   choices=("beta", "fvs")),
            Option("persist", bool, False, "Perturb-Configuration goes on with the next "
                   "candidate when one has no admissible perturbation (the paper gives up)"),
            Option("fallback", bool, True, "when the problem is not shown epsilon^k-linear, "
                   "search the composite space, ELPLAN stopping after a count of PushCPath() calls "
                   "(false: the paper's ELPLAN, with its n^3 Plan() calls only)"),
            Option("serial", bool, True, "with the fallback, from 10 bodies on: before the "
                   "composite search, plan one body at a time with the others as obstacles, "
                   "moving blockers aside (labelled bodies, chains of 1)"),
            _weight("novelty"),
            Option("improve", int, "auto", "once a plan is found, A* looks for one with "
                   "fewer pushes, generating at most this many states (0: off; 'auto': "
                   f"{IMPROVE_STATES} when every body is in an interchangeable group, as in "
                   "Sokoban, else off); status optimal when it finds one or proves there is "
                   "none", min=0, words=("auto",))) + _SEARCH,
        stats=stats_keys(*_PUSH_STATS, "mpg_edges")),
    "lplan": Method(
        "lplan", KIND, "rearrange.solver.push.planners:solve_lplan",
        "precedence-guided DFS over the permutation net (Sec. VI), no perturbation",
        Guarantees(complete="for linear problems", optimal=False,
                   proves_infeasibility="static test only"),
        options=_LINEAR, stats=stats_keys(*_PUSH_STATS, "mpg_edges")),
    "sat-linear": Method(
        "sat-linear", KIND, "rearrange.solver.push.planners:solve_sat_linear",
        "a SAT model of the push order with lazy clauses, no perturbation",
        Guarantees(complete="for linear problems", optimal=False,
                   proves_infeasibility="static test only; proves non-linearity"),
        options=_LINEAR, stats=stats_keys(*_PUSH_STATS, "mpg_edges", "solver_calls",
                                          "clauses_learned")),
    "basic": Method(
        "basic", KIND, "rearrange.solver.push.planners:solve_basic",
        "breadth-first search of the composite configuration space (Sec. IV)",
        Guarantees(complete=True, optimal="pushes", proves_infeasibility=True),
        options=(_MAX_STATES,), stats=stats_keys("states", "expanded")),
    "astar": Method(
        "astar", KIND, "rearrange.solver.push.planners:solve_astar",
        "the composite space searched by (weighted) A* under a lower bound on the pushes "
        "left, dead ends cut (beyond the paper)",
        Guarantees(complete=True, optimal="pushes at weight 1; within the weight otherwise",
                   proves_infeasibility=True),
        options=(_weight(1.0),) + _SEARCH,
        stats=stats_keys("states", "expanded", "generated", "dead_ends", "deadlocks_freeze",
                         "deadlocks_corral", "corral_pruned", "goal_macros",
                         "tunnel_macros", "deadlocks_learned", "deadlocks_frozen_bound")),
}
DEFAULT_METHOD = "elplan"


def load(data, source=None):
    from rearrange.io.grid_push import load_grid_push

    return load_grid_push(data, source)


def plan_to_dict(instance, result) -> dict:
    plan = dict(result.plan or {})
    plan["status"] = result.status.value
    plan.setdefault("moves", None)
    plan["stats"] = {k: (round(v, 6) if isinstance(v, float) else v)
                     for k, v in result.stats.items()}
    return plan


def check(instance, plan: dict, source=None, budget=None):
    """Replay a plan that :func:`rearrange.io.plans.check` has validated."""
    from rearrange.geometry.grid import replay_letters
    from rearrange.io.grid_push import parse_moves

    return replay_letters(instance, parse_moves(plan["moves"], source), budget)


def report(instance, result) -> str:
    p = result.plan or {}
    st = result.stats
    lines = [f"status: {result.status.value}",
             f"class: {p.get('class', '?')}"]
    for e in p.get("evidence", []):
        lines.append(f"  evidence: {e}")
    if p.get("perturbations"):
        lines.append("perturbations: " + ", ".join(
            f"{q['body']} {tuple(q['from'])}->{tuple(q['to'])} ({q['pushes']} pushes, "
            f"beta {q['beta']})" for q in p["perturbations"]))
    if p.get("order"):
        lines.append("order: " + " -> ".join(p["order"]))
    if result:
        lines.append(f"moves: {p.get('moves')}")
        lines.append(f"length: {p.get('n_moves')} moves, {p.get('n_pushes')} pushes")
    counters = [f"{k}: {st[k]}" for k in ("plan_calls", "pushcpath_calls", "backtracks",
                                         "ispushable_calls", "ispushable_skipped", "mpg_edges",
                                         "states", "expanded", "dead_ends", "solver_calls",
                                         "clauses_learned", "astar_states", "astar_expanded")
                if k in st]
    if counters:
        lines.append("counters: " + "  ".join(counters))
    times = [f"{k[5:]} {st[k]:.3f}s" for k in ("time_precedence", "time_perturb",
                                                "time_search", "time_astar", "time_total")
             if k in st]
    lines.append("time: " + "  ".join(times))
    return "\n".join(lines) + "\n"


def render(instance, plan, out, view=None, **opts):
    from rearrange.render.grid import render_grid

    return render_grid(instance, plan, out, view=view, **opts)
