"""Adapter of the multirobot FTG planner to polygonal disc worlds (Lindzey et al. 2014,
Sec. 7 "Polygonal Obstacles"): ``kind: "multirobot-discs"``.

The questions are the box worlds' (P1-P4 in ``solver.multirobot``), asked of the disc
world's exact EC decomposition and PRM FTG (``solver.multirobot.discs_prepare``).  Their
guarantees are those of a PRM: probabilistically complete (a larger ``samples`` never
loses a solution), and infeasibility is proved only for the roadmap.
"""
from __future__ import annotations

import dataclasses

from rearrange.options import Guarantees, Method, Option, stats_keys
from rearrange.result import CheckReport, Result, Status
from rearrange.systems.multirobot import ENGINE

KIND = "multirobot-discs"

_PRM = (
    Option("samples", int, None, "PRM samples of Q_M^free (default: about a dozen "
           "neighbours each)", min=2, max=5000, nullable=True),
    Option("radius", float, None, "PRM connection radius (default: 2 (R_M + R_R))",
           min=1e-6, nullable=True),
)
_STATS = stats_keys("tiles", "ecs", "wedges", "prm_samples", "ftg_nodes", "ftg_edges")
_PROB = Guarantees(complete="probabilistically (PRM)", optimal=False,
                   proves_infeasibility="on the roadmap only")


def _method(name, fn, summary, optimal=False, extra=()):
    g = Guarantees(_PROB.complete, optimal, _PROB.proves_infeasibility)
    return Method(name, KIND, f"rearrange.systems.multirobot_discs:{fn}", summary, g,
                  options=_PRM + tuple(extra), stats=_STATS, randomized=True)


METHODS = {
    "ftg": _method("ftg", "solve_ftg", "P2 synthesis from the robots' starts (P1 without)",
                   extra=(ENGINE,)),
    "p1": _method("p1", "solve_p1", "P1: does some placement of robots push it to the goal",
                  extra=(Option("team_size", int, None, "number of robots (default: the "
                                "instance's, else any)", min=0, max=64, nullable=True),
                         ENGINE)),
    "min-robots": _method("min-robots", "solve_min_robots", "P3: fewest robots, with a plan",
                          optimal="robots, over the roadmap", extra=(ENGINE,)),
    "shortest": _method("shortest", "solve_shortest", "P3: shortest object path over the "
                        "roadmap", optimal="path length over FTG walks"),
    "msr": _method("msr", "solve_msr", "P4: minimum sufficient robots over the roadmap",
                   optimal="exact bound over the roadmap", extra=(ENGINE,)),
}
# P1 for some placement and P3 choose where the robots start (Sec. 5): the registry
# refuses them on an instance that fixes the starts, whose plans must start there.
METHODS = {name: dataclasses.replace(m, chooses_placement=True)
           if name in ("p1", "min-robots", "shortest") else m for name, m in METHODS.items()}
DEFAULT_METHOD = "ftg"


def _run(query, instance, budget, seed, samples, radius, **kw) -> Result:
    from rearrange.budget import LimitReached
    from rearrange.solver.multirobot.discs_execute import ExecutionError
    from rearrange.solver.multirobot.discs_prepare import with_prm

    import inspect

    pw = with_prm(instance, samples, radius, seed)
    params = inspect.signature(query).parameters
    if "quiet" in kw and "quiet" not in params:  # the declared form says ``progress``
        kw["progress"] = not kw.pop("quiet")
    # the P1-P4 functions take the one Budget in the declared form, seconds before it
    timing = {"budget": budget} if "budget" in params else {"time_limit": budget.remaining()}
    try:
        return query(pw, seed=seed, **timing, **kw)
    except LimitReached as exc:
        return Result(Status.LIMIT, None, {"time": budget.elapsed(), "limit": exc.what})
    except ExecutionError as exc:  # a walk the executor could not realise: say so
        return Result(Status.UNKNOWN, None, {"time": budget.elapsed(),
                                             "execution_error": str(exc)})


def solve_ftg(instance, *, budget, seed: int = 0, progress: bool = False, samples=None,
              radius=None, engine: str = "auto") -> Result:
    from rearrange.solver.multirobot.planner import synthesize

    return _run(synthesize, instance, budget, seed, samples, radius, engine=engine)


def solve_p1(instance, *, budget, seed: int = 0, progress: bool = False, samples=None,
             radius=None, team_size=None, engine: str = "auto") -> Result:
    from rearrange.solver.multirobot.planner import exist

    return _run(exist, instance, budget, seed, samples, radius, robots=team_size,
                engine=engine)


def solve_min_robots(instance, *, budget, seed: int = 0, progress: bool = False,
                     samples=None, radius=None, engine: str = "auto") -> Result:
    from rearrange.solver.multirobot.optimize import min_robots

    return _run(min_robots, instance, budget, seed, samples, radius, engine=engine)


def solve_shortest(instance, *, budget, seed: int = 0, progress: bool = False,
                   samples=None, radius=None) -> Result:
    from rearrange.solver.multirobot.optimize import shortest_path

    return _run(shortest_path, instance, budget, seed, samples, radius)


def solve_msr(instance, *, budget, seed: int = 0, progress: bool = False, samples=None,
              radius=None, engine: str = "auto") -> Result:
    from rearrange.solver.multirobot.msr import minimum_sufficient_robots

    return _run(minimum_sufficient_robots, instance, budget, seed, samples, radius,
                quiet=not progress, engine=engine)


def load(data: dict, source: str | None = None):
    from rearrange.io.multirobot_discs import parse

    return parse(data, source)


def check(instance, plan: dict, source=None, budget=None) -> CheckReport:
    """Replay a plan that :func:`rearrange.io.plans.check` has validated."""
    from rearrange.geometry.discs_check import check_plan
    from rearrange.io.multirobot_discs import parse_plan

    starts, steps = parse_plan(instance, plan, source)
    return check_plan(instance, starts, steps, budget)


def plan_to_dict(instance, result: Result) -> dict:
    from rearrange.systems.multirobot import plan_to_dict as boxes

    out = boxes(instance, result)
    out["kind"] = KIND
    return out


def report(instance, result: Result) -> str:
    from rearrange.systems.multirobot import team_report

    def decomposition(st):
        if "ecs" not in st:
            return None
        return (f"decomposition: {st['tiles']} tiles, {st['ecs']} equivalence classes, "
                f"{st['wedges']} wedges; PRM FTG {st['ftg_nodes']} nodes, "
                f"{st['ftg_edges']} edges")

    def motion(plan):
        steps = plan["steps"]
        objs = [instance.object_start] + [s["object"] for s in steps]
        pushes = sum(1 for a, b in zip(objs, objs[1:]) if list(a) != list(b))
        return [f"plan ({plan['question']}): {plan['robot_count']} robots, {pushes} "
                f"tandem pushes, {len(steps) - pushes} transit steps"]

    return team_report(result, decomposition, motion)


def render(instance, plan, out, view=None, **options):
    from rearrange.render.multirobot_discs import render as _render

    return _render(instance, plan, out, view=view, **options)


def solve_options(args) -> dict:
    out = {"quiet": bool(getattr(args, "quiet", False))}
    for name in ("samples", "radius"):
        if getattr(args, name, None) is not None:
            out[name] = getattr(args, name)
    if getattr(args, "team_size", None) is not None:
        if getattr(args, "method", None) != "p1":
            from rearrange.errors import InstanceError

            raise InstanceError(None, "option --team-size", "needs --method p1")
        out["team_size"] = args.team_size
    return out
