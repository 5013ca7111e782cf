"""Adapter of the multirobot FTG planner (Lindzey et al. 2014) to the package interface.

Methods: ``ftg`` (default: P2 synthesis from the instance's robot starts, P1 existence
when it gives none), ``p1`` (existence for some placement, of ``robots.count`` robots or
any number), ``min-robots`` and ``shortest`` (P3), ``msr`` (P4).
"""
from __future__ import annotations

from rearrange.errors import PlanError
from rearrange.result import CheckReport, Result

from rearrange.options import Guarantees, Method, Option, stats_keys

KIND = "multirobot-boxes"

#: Which reasoning decides the question: the explicit propagation of robot assignments,
#: the CP-SAT walk model with symbolic counts, or ``auto`` (the faster one per question,
#: measured by ``benchmarks/multirobot.py --scale``; see docs/multirobot.md).
ENGINE = Option("engine", str, "auto", "propagation (explicit assignments), cpsat (walk "
                "model with symbolic robot counts) or auto (the faster per question)",
                choices=("auto", "propagation", "cpsat"))
ROBOTS = Option("robots", int, None, "team size for P1 (default: the instance's count, "
                "else any number)", min=0, max=1000, nullable=True, flag="--team-size")
_STATS = stats_keys("tiles", "strata", "ecs", "ftg_nodes", "ftg_edges", "cp_models",
                    "cp_horizon", "cp_variables")
_MR = "rearrange.solver.multirobot."

#: The methods in the declared form (name, function, guarantees, options, stats).  The
#: CP-SAT engine is complete by its horizon bounds (docs/multirobot.md) but proves
#: infeasibility only once the horizon reaches them; before that a budget gives LIMIT.
SPECS = {
    "ftg": Method("ftg", KIND, _MR + "planner:synthesize",
                  "P2 synthesis from the instance's robot starts (P1 when it gives none)",
                  Guarantees(True, False, True), (ENGINE,), _STATS),
    "p1": Method("p1", KIND, _MR + "planner:exist",
                 "P1 existence for some placement of a team (or of any number)",
                 Guarantees(True, False, True), (ROBOTS, ENGINE), _STATS),
    "min-robots": Method("min-robots", KIND, _MR + "optimize:min_robots",
                         "P3 the fewest robots that push the object to the goal",
                         Guarantees(True, "robots", True), (ENGINE,), _STATS),
    "shortest": Method("shortest", KIND, _MR + "optimize:shortest_path",
                       "P3 the shortest object path over FTG walks, and its robots",
                       Guarantees(True, "path length over FTG walks", True), (), _STATS),
    "msr": Method("msr", KIND, _MR + "msr:minimum_sufficient_robots",
                  "P4 the minimum sufficient robots for every feasible motion",
                  Guarantees(True, "exact bound", True), (ENGINE,),
                  stats_keys(*_STATS, "msr_team_sizes_tried", "msr_pairs_solved")),
}
METHODS = {name: m.function for name, m in SPECS.items()}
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
    if getattr(args, "engine", None) is not None:
        out["engine"] = args.engine
    return out
