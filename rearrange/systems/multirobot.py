"""Adapter of the multirobot FTG planner (Lindzey et al. 2014) to the package interface.

Methods: ``ftg`` (default: P2 synthesis from the instance's robot starts, P1 existence
when it gives none), ``p1`` (existence for some placement, of ``robots.count`` robots or
any number), ``min-robots`` and ``shortest`` (P3), ``msr`` (P4).
"""
from __future__ import annotations

from rearrange.errors import PlanError
from rearrange.result import CheckReport, Result

KIND = "multirobot-boxes"
METHODS = {
    "ftg": "rearrange.solver.multirobot.planner:synthesize",
    "p1": "rearrange.solver.multirobot.planner:exist",
    "min-robots": "rearrange.solver.multirobot.optimize:min_robots",
    "shortest": "rearrange.solver.multirobot.optimize:shortest_path",
    "msr": "rearrange.solver.multirobot.msr:minimum_sufficient_robots",
}
DEFAULT_METHOD = "ftg"

#: What each method guarantees (cf. OMPL's PlannerSpecs), within the model of Sec. 7
#: (robots free in their components, packing not limiting).  ``shortest`` is optimal over
#: walks of the FTG, whose nodes are the strata's representatives, not over all paths.
GUARANTEES = {
    "ftg": {"complete": True, "proves_infeasibility": True, "optimal": False},
    "p1": {"complete": True, "proves_infeasibility": True, "optimal": False},
    "min-robots": {"complete": True, "proves_infeasibility": True, "optimal": "robots"},
    "shortest": {"complete": True, "proves_infeasibility": True,
                 "optimal": "path length over FTG walks"},
    "msr": {"complete": True, "proves_infeasibility": True, "optimal": "exact bound"},
}


def load(data: dict, source: str | None = None):
    from rearrange.io.multirobot import parse

    return parse(data, source)


def check(instance, plan: dict, source=None) -> CheckReport:
    from rearrange.geometry.boxes_check import check_plan

    status = plan.get("status")
    if not isinstance(status, str):
        raise PlanError(source, "field 'status'", f"expected a status string, got {status!r}")
    if status not in ("solved", "optimal"):  # a search that failed has nothing to replay
        return CheckReport(False, None, f"plan has no trajectories (status {status!r})")
    return check_plan(instance, plan, source)


def plan_to_dict(instance, result: Result) -> dict:
    out = {"status": result.status.value, "kind": KIND}
    if isinstance(result.plan, dict):
        out.update(result.plan)
    out.setdefault("stats", {})
    out["stats"] = {k: (round(v, 4) if isinstance(v, float) else v)
                    for k, v in dict(out["stats"], **result.stats).items()}
    return out


def report(instance, result: Result) -> str:
    plan = result.plan or {}
    st = result.stats
    lines = [f"status: {result.status.value}"]
    if "tiles" in st:
        lines.append(f"decomposition: {st['tiles']} tiles, {st['strata']} strata, "
                     f"{st['ecs']} equivalence classes; FTG {st['ftg_nodes']} nodes, "
                     f"{st['ftg_edges']} edges")
    if "msr" in plan:
        lines.append(f"minimum sufficient robots: {plan['msr']}"
                     + (f" (needed from {plan['pair'][0]} to {plan['pair'][1]})"
                        if plan.get("pair") else ""))
    if "min_robots" in plan:
        k = plan["min_robots"]
        lines.append(f"minimum robots: {k}" if k is not None else
                     "minimum robots: none (no number of robots can push it there)")
    if "steps" in plan:
        pushes = sum(1 for s in plan["steps"] if s["type"] == "push")
        lines.append(f"plan ({plan['question']}): {plan['robot_count']} robots, {pushes} "
                     f"pushes, {len(plan['steps']) - pushes} transit moves")
        if "length" in plan:
            lines.append(f"object path length: {plan['length']:g}")
        ecs = " -> ".join(a["ec"] for a in plan["assignments"])
        lines.append(f"ECs traversed: {ecs}")
        for a in plan["assignments"]:
            counts = ", ".join(f"m_{k}={v}" for k, v in a["counts"].items())
            lines.append(f"  {a['ec']}: {counts}")
    lines.append(f"time: {st.get('time', 0):.3f}s")
    return "\n".join(lines) + "\n"


def render(instance, plan, out, view=None, **options):
    from rearrange.render.multirobot import render as _render

    return _render(instance, plan, out, view=view, **options)


def solve_options(args) -> dict:
    n = getattr(args, "team_size", None)
    out = {"quiet": bool(getattr(args, "quiet", False))}
    if n is not None:
        out["robots"] = n
    return out
