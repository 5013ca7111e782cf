"""Commands of the push planner: solve options, classify, precedence, import-xsb."""
from __future__ import annotations


def solve_arguments(p) -> None:
    g = p.add_argument_group("push planner (grid-push)")
    g.add_argument("--no-precedence", action="store_true",
                   help="run Plan() with a null precedence graph (Table III's comparison)")
    g.add_argument("--jobs", type=int, default=None, help="processes for precedence tests")
    g.add_argument("--epsilon", type=int, default=None,
                   help="radius of the perturbation neighbourhood in cells (default 3)")
    g.add_argument("--rounds", type=int, default=None,
                   help="k of epsilon^k-linear plans: perturbation rounds + 1 (default 2)")
    g.add_argument("--max-plan-calls", type=int, default=None,
                   help="Plan() call budget (default n^3, as in Sec. IX)")


def register(sub, modules) -> None:
    p = sub.add_parser("classify", help="place a grid-push problem in the classes of Sec. V")
    p.add_argument("instance")
    p.add_argument("--time-limit", type=float, default=None, metavar="S")
    p.add_argument("--epsilon", type=int, default=3)
    p.add_argument("--rounds", type=int, default=2, help="k of epsilon^k-linear (default 2)")
    p.add_argument("--jobs", type=int, default=1)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_classify)


def _grid_world(path):
    import rearrange
    from rearrange.errors import InstanceError

    world = rearrange.load(path)
    if world.kind != "grid-push":
        raise InstanceError(path, "field 'kind'", f"this command needs a grid-push instance, "
                            f"not {world.kind!r}")
    return world


def cmd_classify(args) -> int:
    import json

    from rearrange.solver.push.classify import classify

    world = _grid_world(args.instance)
    out = classify(world, time_limit=args.time_limit, epsilon=args.epsilon,
                   rounds=args.rounds, jobs=args.jobs)
    if args.json:
        print(json.dumps(out, indent=2))
        return 0
    print(f"class: {out['class']}")
    for e in out["evidence"]:
        print(f"  evidence: {e}")
    print(f"MPG edges: {out['mpg_edges']}")
    print("beta (IPG out-degree): " + ", ".join(f"{k}={v}" for k, v in out["beta"].items()))
    for q in out["perturbations"]:
        print(f"perturbation: {q['body']} {tuple(q['from'])} -> {tuple(q['to'])}")
    return 0
