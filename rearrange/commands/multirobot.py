"""``rearrange robots INSTANCE [--min | --msr] [--json]``: P3/P4 of the multirobot FTG
planner; also adds ``--team-size N`` to ``rearrange solve`` (P1 with N robots)."""
from __future__ import annotations

import json
import sys


def register(sub, modules) -> None:
    p = sub.add_parser("robots", help="multirobot worlds: minimum robots (P3) or minimum "
                                      "sufficient robots (P4)")
    p.add_argument("instance")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--min", action="store_true",
                   help="fewest robots for the instance's start and goal (default)")
    g.add_argument("--msr", action="store_true",
                   help="minimum sufficient robots for every feasible start/goal pair")
    p.add_argument("--json", action="store_true")
    p.add_argument("--time-limit", type=float, default=None, metavar="S")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.set_defaults(func=cmd_robots)


def solve_arguments(parser) -> None:
    parser.add_argument("--team-size", type=int, default=None, metavar="N",
                        help="multirobot worlds: ask P1 for N robots (method p1)")


def cmd_robots(args) -> int:
    import rearrange
    from rearrange.errors import InstanceError
    from rearrange.systems import adapter

    inst = rearrange.load(args.instance)
    if inst.kind not in ("multirobot-boxes", "multirobot-discs"):
        raise InstanceError(args.instance, "field 'kind'",
                            "`rearrange robots` needs a multirobot-boxes or "
                            "multirobot-discs instance")
    method = "msr" if args.msr else "min-robots"
    result = rearrange.solve(inst, method, time_limit=args.time_limit, seed=args.seed,
                             quiet=args.quiet)
    plan = result.plan or {}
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
