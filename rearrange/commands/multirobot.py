"""``rearrange robots INSTANCE [--min | --msr] [--json]``: P3/P4 of the multirobot FTG
planner."""
from __future__ import annotations

import json
import sys
from typing import Any


def register(sub, modules) -> None:
    from rearrange.commands.core import add_budget_arguments

    p = sub.add_parser("robots", help="multirobot worlds: minimum robots (P3) or minimum "
                                      "sufficient robots (P4)")
    p.add_argument("instance")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--min", action="store_true",
                   help="fewest robots for the instance's start and goal (default)")
    g.add_argument("--msr", action="store_true",
                   help="minimum sufficient robots for every feasible start/goal pair")
    p.add_argument("--json", action="store_true")
    add_budget_arguments(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--engine", choices=("auto", "propagation", "cpsat"), default=None,
                   help="explicit propagation, the CP-SAT walk model, or the faster per "
                        "question (default: auto)")
    p.set_defaults(func=cmd_robots)


def cmd_robots(args) -> int:
    import rearrange
    from rearrange.commands.core import command_budget
    from rearrange.errors import InstanceError
    from rearrange.systems import adapter

    budget = command_budget(args)
    inst = rearrange.load(args.instance)
    if inst.kind not in ("multirobot-boxes", "multirobot-discs"):
        raise InstanceError(args.instance, "field 'kind'",
                            "`rearrange robots` needs a multirobot-boxes or "
                            "multirobot-discs instance")
    method = "msr" if args.msr else "min-robots"
    # the numbers are properties of the world and its start/goal: where the instance puts
    # its robots does not enter them
    import dataclasses

    inst = dataclasses.replace(inst, robot_starts=None)
    options = {} if args.engine is None else {"engine": args.engine}
    result = rearrange.solve(inst, method, budget=budget, seed=args.seed,
                             progress=not (args.quiet or args.json), **options)
    plan = result.plan or {}
    out: dict[str, Any]
    if result.status.value == "limit":
        out = {"status": "limit"}
    elif args.msr:
        out = {"msr": plan.get("msr"), "pair": plan.get("pair")}
    else:
        out = {"min_robots": plan.get("min_robots")}
    if args.json:
        json.dump(out, sys.stdout)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(adapter(inst.kind).report(inst, result))
    return 1 if result.status.value == "limit" else 0
