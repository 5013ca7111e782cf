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
    for mod in modules:
        if hasattr(mod, "solve_arguments"):
            mod.solve_arguments(p)
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("check", help="replay a plan; print 'valid' or the first illegal step")
    p.add_argument("instance")
    p.add_argument("plan")
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("render", help="draw an instance (and a plan) as .png, .svg or .gif")
    p.add_argument("instance")
    p.add_argument("plan", nargs="?")
    p.add_argument("--out", required=True, metavar="FILE")
    p.add_argument("--view", default=None,
                   help="what to draw, where a system offers several views")
    p.set_defaults(func=cmd_render)


def check_time_limit(seconds) -> None:
    """A budget option must be a positive number of seconds (or absent)."""
    from rearrange.errors import InstanceError

    if seconds is not None and not seconds > 0:
        raise InstanceError(None, "option --time-limit",
                            f"must be a positive number of seconds, not {seconds:g}")


def cmd_solve(args) -> int:
    import rearrange
    from rearrange.io import write_json_atomic
    from rearrange.systems import adapter

    from rearrange.errors import InstanceError

    check_time_limit(args.time_limit)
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


def cmd_check(args) -> int:
    import rearrange
    from rearrange.io import load_plan

    inst = rearrange.load(args.instance)
    plan = load_plan(args.plan)
    from rearrange.systems import adapter

    report = adapter(inst.kind).check(inst, plan, source=args.plan)
    print(report)
    return 0 if report else 1


def cmd_render(args) -> int:
    import rearrange
    from rearrange.io import load_plan

    inst = rearrange.load(args.instance)
    plan = load_plan(args.plan) if args.plan else None
    rearrange.render(inst, plan, args.out, view=args.view)
    print(f"written {args.out}")
    return 0
