"""Adapter of the multirobot FTG planner (Lindzey et al. 2014) to the package interface.

Methods: ``ftg`` (default: P2 synthesis from the instance's robot starts, P1 existence
when it gives none), ``p1`` (existence for some placement, of ``robots.count`` robots or
any number), ``min-robots`` and ``shortest`` (P3), ``msr`` (P4).
"""
from __future__ import annotations

import dataclasses
from typing import Any

from rearrange.options import Guarantees, Method, Option, stats_keys
from rearrange.result import CheckReport, Result

KIND = "multirobot-boxes"

_ROBOTS = Option("robots", int, None, "ask for this many robots (default: the instance's "
                 "robots.count, or any number)", min=1, max=10_000, nullable=True,
                 flag="--team-size")
#: Which reasoning decides the question: the explicit propagation of robot assignments,
#: the CP-SAT walk model with symbolic counts, or ``auto``, the faster per question as
#: measured by ``benchmarks/multirobot.py --scale`` (docs/multirobot.md).  The disc
#: worlds (``systems.multirobot_discs``) declare the same option.
ENGINE = Option("engine", str, "auto", "propagation (explicit assignments), cpsat (walk "
                 "model with symbolic robot counts) or auto (the faster per question)",
                 choices=("auto", "propagation", "cpsat"))
#: (with engine="cpsat" the results also carry cp_models, cp_horizon and cp_variables)
_STATS = stats_keys("tiles", "strata", "ecs", "ftg_nodes", "ftg_edges")

# What each method guarantees holds within the model of Sec. 7 (robots free in their
# components, packing not limiting); ``shortest`` is optimal over walks of the FTG, whose
# nodes are the strata's representatives, not over all paths.  With engine="cpsat" the
# guarantees hold by the walk model's horizon bounds (docs/multirobot.md): infeasibility
# and P3 optimality are proved once the horizon reaches them, else the budget gives LIMIT.
METHODS = {
    "ftg": Method(
        "ftg", KIND, "rearrange.solver.multirobot.planner:synthesize",
        "P2 synthesis from the instance's robot starts (P1 existence when it gives none)",
        Guarantees(complete=True, optimal=False, proves_infeasibility=True),
        options=(_ROBOTS, ENGINE), stats=_STATS),
    "p1": Method(
        "p1", KIND, "rearrange.solver.multirobot.planner:exist",
        "P1 existence for some placement of robots.count robots (or of any number)",
        Guarantees(complete=True, optimal=False, proves_infeasibility=True),
        options=(_ROBOTS, ENGINE), stats=_STATS),
    "min-robots": Method(
        "min-robots", KIND, "rearrange.solver.multirobot.optimize:min_robots",
        "P3: the fewest robots that can push the object from start to goal",
        Guarantees(complete=True, optimal="robots", proves_infeasibility=True),
        options=(ENGINE,), stats=_STATS),
    "shortest": Method(
        "shortest", KIND, "rearrange.solver.multirobot.optimize:shortest_path",
        "P3: the shortest feasible object path over the FTG and the robots it needs",
        Guarantees(complete=True, optimal="path length over FTG walks",
                   proves_infeasibility=True),
        stats=_STATS),
    "msr": Method(
        "msr", KIND, "rearrange.solver.multirobot.msr:minimum_sufficient_robots",
        "P4: minimum sufficient robots over every feasible start/goal pair",
        Guarantees(complete=True, optimal="exact bound", proves_infeasibility=True),
        options=(Option("points", object, None, "object positions to restrict starts and "
                        "goals to (Python only)", cli=False), ENGINE),
        stats=stats_keys(*_STATS, "msr_team_sizes_tried")),
}
# P1 for some placement and P3 choose where the robots start (Sec. 5): the registry
# refuses them on an instance that fixes the starts, whose plans must start there.
METHODS = {name: dataclasses.replace(m, chooses_placement=True)
           if name in ("p1", "min-robots", "shortest") else m for name, m in METHODS.items()}
DEFAULT_METHOD = "ftg"


def load(data: dict, source: str | None = None):
    from rearrange.io.multirobot import parse

    return parse(data, source)


def check(instance, plan: dict, source=None, budget=None) -> CheckReport:
    """Replay a plan that :func:`rearrange.io.plans.check` has validated."""
    from rearrange.geometry.boxes_check import replay
    from rearrange.io.multirobot import parse_plan

    starts, steps = parse_plan(plan, source)
    return replay(instance, starts, steps, budget)


def plan_to_dict(instance, result: Result) -> dict:
    out: dict[str, Any] = {"status": result.status.value, "kind": KIND}
    if isinstance(result.plan, dict):
        out.update(result.plan)
    out.setdefault("stats", {})
    out["stats"] = {k: (round(v, 4) if isinstance(v, float) else v)
                    for k, v in dict(out["stats"], **result.stats).items()}
    return out


def report(instance, result: Result) -> str:
    def decomposition(st):
        if "tiles" not in st:
            return None
        return (f"decomposition: {st['tiles']} tiles, {st['strata']} strata, "
                f"{st['ecs']} equivalence classes; FTG {st['ftg_nodes']} nodes, "
                f"{st['ftg_edges']} edges")

    def motion(plan):
        pushes = sum(1 for s in plan["steps"] if s["type"] == "push")
        lines = [f"plan ({plan['question']}): {plan['robot_count']} robots, {pushes} "
                 f"pushes, {len(plan['steps']) - pushes} transit moves"]
        if "length" in plan:
            lines.append(f"object path length: {plan['length']:g}")
        return lines

    return team_report(result, decomposition, motion)


def team_report(result: Result, decomposition, motion) -> str:
    """The report of a team pushing one object, box world or disc world alike:
    ``decomposition(stats)`` gives the world's decomposition line (or None) and
    ``motion(plan)`` the lines that summarize a plan's steps."""
    plan = result.plan or {}
    st = result.stats
    lines = [f"status: {result.status.value}"]
    line = decomposition(st)
    if line:
        lines.append(line)
    if "msr" in plan:
        lines.append(f"minimum sufficient robots: {plan['msr']}"
                     + (f" (needed from {plan['pair'][0]} to {plan['pair'][1]})"
                        if plan.get("pair") else ""))
    if "min_robots" in plan:
        k = plan["min_robots"]
        lines.append(f"minimum robots: {k}" if k is not None else
                     "minimum robots: none (no number of robots can push it there)")
    if "steps" in plan:
        lines.extend(motion(plan))
        lines.append("ECs traversed: " + " -> ".join(a["ec"] for a in plan["assignments"]))
        for a in plan["assignments"]:
            counts = ", ".join(f"m_{k}={v}" for k, v in a["counts"].items())
            lines.append(f"  {a['ec']}: {counts}")
    if "execution_error" in st:
        lines.append(f"execution: {st['execution_error']}")
    lines.append(f"time: {st.get('time_total', st.get('time', 0)):.3f}s")
    return "\n".join(lines) + "\n"


def render(instance, plan, out, view=None, **options):
    from rearrange.render.multirobot import render as _render

    return _render(instance, plan, out, view=view, **options)
