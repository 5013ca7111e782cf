"""``rearrange solve | check | render``: shared by every system, dispatched by ``kind``."""
from __future__ import annotations

import json
import sys


def register(sub, modules) -> None:
    p = sub.add_parser("solve", help="solve an instance file and print a report")
    p.add_argument("instance")
    p.add_argument("--method", default=None,
                   help="planner to use (default: the system's; see README)")
    p.add_argument("--out", metavar="PLAN.json", help="write the plan file here")
    p.add_argument("--animate", metavar="OUT.gif", help="write an animation of the plan")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="wall-clock budget in seconds (default: none)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true", help="print the plan file's JSON instead")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-timings", action="store_true",
                   help="leave wall-clock times out of the plan file, so that runs with the "
                        "same instance, seed and options give identical bytes")
    for mod in modules:
        if hasattr(mod, "solve_arguments"):
            mod.solve_arguments(p)
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("check", help="replay a plan; print 'valid' or the first illegal step")
    p.add_argument("instance")
    p.add_argument("plan")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="wall-clock budget in seconds from the command's start (default: "
                        "none); when it runs out the answer is 'undecided', exit 1")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("render", help="draw an instance (and a plan) as .png, .svg or .gif")
    p.add_argument("instance")
    p.add_argument("plan", nargs="?")
    p.add_argument("--out", required=True, metavar="FILE")
    p.add_argument("--view", default=None,
                   help="what to draw, where a system offers several views")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="wall-clock budget in seconds for checking the plan first")
    p.set_defaults(func=cmd_render)


def check_time_limit(seconds) -> None:
    """A budget option must be a positive number of seconds (or absent)."""
    from rearrange.errors import InstanceError

    if seconds is not None and not seconds > 0:
        raise InstanceError(None, "option --time-limit",
                            f"must be a positive number of seconds, not {seconds:g}")


def check_outputs(args) -> None:
    """``solve``'s output paths are checked before the search, not after it."""
    from rearrange.io.files import check_output_path

    if getattr(args, "out", None):
        check_output_path(args.out, None, "plan file")
    if getattr(args, "animate", None):
        check_output_path(args.animate, RENDER_SUFFIXES, "animation")


def cmd_solve(args) -> int:
    import rearrange
    from rearrange.io import write_json_atomic
    from rearrange.systems import adapter

    from rearrange.errors import InstanceError

    check_time_limit(args.time_limit)
    check_outputs(args)
    inst = rearrange.load(args.instance)
    ad = adapter(inst.kind)
    if args.method and args.method not in ad.METHODS:
        raise InstanceError(args.instance, "option --method",
                            f"unknown method {args.method!r} for {inst.kind} "
                            f"(known: {', '.join(ad.METHODS)})")
    options = ad.solve_options(args) if hasattr(ad, "solve_options") else {}
    result = rearrange.solve(inst, args.method, time_limit=args.time_limit, seed=args.seed,
                             **options)
    plan = rearrange.plan_to_dict(inst, result)
    if getattr(args, "no_timings", False):
        from rearrange.io.plans import without_timings

        plan = without_timings(plan)
    if args.out:
        write_json_atomic(args.out, plan)
    if args.animate and result:
        rearrange.render(inst, plan, args.animate)
    if args.json:
        json.dump(plan, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(ad.report(inst, result))
        if args.out:
            sys.stdout.write(f"plan written to {args.out}\n")
        if args.animate and result:
            sys.stdout.write(f"animation written to {args.animate}\n")
    return 0 if result else 1


#: Picture and animation files ``render`` writes, by suffix.
RENDER_SUFFIXES = (".png", ".svg", ".gif")
#: The views each kind offers (``--view``); a kind not listed takes any.
VIEWS = {"grid-push": ("steps", "final", "world"), "multirobot-boxes": ("tiling", "eg", "ftg"),
         "pebble-shelf": ("roadmap",)}


def cmd_check(args) -> int:
    import rearrange
    from rearrange.budget import Budget
    from rearrange.io.plans import check, load_plan

    check_time_limit(args.time_limit)
    budget = Budget(args.time_limit)
    inst = rearrange.load(args.instance)
    plan = load_plan(args.plan, inst.kind)
    report = check(inst, plan, args.plan, budget)
    print(report)
    return 0 if report else 1


def cmd_render(args) -> int:
    """Check everything that can be wrong before drawing: the output's name, the
    instance, the plan (and that ``check`` accepts it), the view; then draw."""
    import rearrange
    from rearrange.budget import Budget
    from rearrange.errors import InstanceError, PlanError
    from rearrange.io.files import check_output_path
    from rearrange.io.plans import check, load_plan

    check_time_limit(args.time_limit)
    budget = Budget(args.time_limit)
    check_output_path(args.out, RENDER_SUFFIXES, "picture")
    inst = rearrange.load(args.instance)
    views = VIEWS.get(inst.kind)
    if args.view is not None and views is not None and args.view not in views:
        raise InstanceError(None, "option --view", f"unknown view {args.view!r} for "
                            f"{inst.kind} (known: {', '.join(views)})")
    plan = None
    if args.plan:
        plan = load_plan(args.plan, inst.kind)
        report = check(inst, plan, args.plan, budget)
        if not report:
            raise PlanError(args.plan, None if report.step is None else f"step {report.step}",
                            f"not a valid plan ({report.message.removeprefix('undecided: ')});"
                            " render draws only plans that check accepts")
    if args.out.lower().endswith(".gif") and plan is None and inst.kind in (
            "multirobot-boxes", "pebble-shelf"):
        raise InstanceError(args.out, None, "an animation needs a plan (render INSTANCE PLAN "
                                            "--out FILE.gif)")
    if inst.kind == "multirobot-boxes" and not args.out.lower().endswith(".gif"):
        # the views draw the decomposition: build it under the budget (it is remembered)
        from rearrange.budget import LimitReached
        from rearrange.geometry.boxes_decomposition import DecompositionLimit
        from rearrange.solver.multirobot.planner import prepare

        try:
            prepare(inst, with_goal=inst.object_goal is not None, budget=budget)
        except (DecompositionLimit, LimitReached):
            print(f"limit: the decomposition did not finish in {args.time_limit:g} s; "
                  "nothing written")
            return 1
    try:
        rearrange.render(inst, plan, args.out, view=args.view)
    except (ValueError, TypeError, KeyError, IndexError) as exc:
        # a plan check accepted that a drawing code still trips on is the plan's
        # problem as far as the user can tell: name the file, not a traceback
        raise PlanError(args.plan or args.instance, None,
                        f"cannot draw it: {type(exc).__name__}: {exc}") from None
    print(f"written {args.out}")
    return 0
