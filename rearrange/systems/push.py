"""Adapter of the push planner (``kind: "grid-push"``) for the registry and the CLI."""
from __future__ import annotations

from rearrange.errors import PlanError

KIND = "grid-push"
METHODS = {
    "elplan": "rearrange.solver.push.planners:solve_elplan",
    "lplan": "rearrange.solver.push.planners:solve_lplan",
    "sat-linear": "rearrange.solver.push.planners:solve_sat_linear",
    "basic": "rearrange.solver.push.planners:solve_basic",
    "astar": "rearrange.solver.push.planners:solve_astar",
}
DEFAULT_METHOD = "elplan"


def load(data, source=None):
    from rearrange.io.grid_push import load_grid_push

    return load_grid_push(data, source)


def solve_options(args) -> dict:
    opts = {}
    if getattr(args, "no_precedence", False):
        opts["precedence"] = False
    if getattr(args, "persist", False):
        opts["persist"] = True
    if not getattr(args, "quiet", True) and args.method in (None, "elplan", "lplan",
                                                             "sat-linear", "astar"):
        opts["progress"] = True  # shown only on a terminal
    for name in ("jobs", "epsilon", "rounds", "max_plan_calls", "perturb_choice",
                 "max_states", "max_memory"):
        v = getattr(args, name, None)
        if v is not None:
            opts[name] = v
    if getattr(args, "no_fallback", False):
        opts["fallback"] = False
    if getattr(args, "no_deadlocks", False):
        opts["deadlocks"] = False
    if getattr(args, "no_corrals", False):
        opts["corrals"] = False
    if getattr(args, "macros", False):
        opts["macros"] = True
    weight = getattr(args, "weight", None)
    if weight is not None:
        opts["weight"] = None if weight == "greedy" else weight
    if getattr(args, "linear_search", None):
        opts["linear"] = args.linear_search
    return opts


def plan_to_dict(instance, result) -> dict:
    plan = dict(result.plan or {})
    plan["status"] = result.status.value
    plan.setdefault("moves", None)
    plan["stats"] = {k: (round(v, 6) if isinstance(v, float) else v)
                     for k, v in result.stats.items()}
    return plan


def check(instance, plan: dict, source=None):
    from rearrange.geometry.grid import replay
    from rearrange.result import CheckReport

    moves = plan.get("moves")
    if moves is None:
        if plan.get("status") in ("solved", "optimal"):
            raise PlanError(source, "field 'moves'", "a solved plan must have a moves string")
        return CheckReport(False, None, f"the plan holds no moves (status {plan.get('status')})")
    if not isinstance(moves, str):
        raise PlanError(source, "field 'moves'", "expected a string of l u r d / L U R D")
    bad = [ch for ch in moves if not (ch.isspace() or ch.isdigit() or ch.lower() in "lurd")]
    if bad:
        raise PlanError(source, "field 'moves'", f"unknown move letter {bad[0]!r}")
    return replay(instance, moves)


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
