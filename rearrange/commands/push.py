"""Commands of the push planner: solve options, classify, precedence, import-xsb."""
from __future__ import annotations


def positive_int(text: str) -> int:
    """A count option (processes, cells, rounds, calls, states): a whole number >= 1."""
    import argparse

    try:
        n = int(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a whole number, got {text!r}")
    if n < 1:
        raise argparse.ArgumentTypeError(f"must be at least 1, got {text!r}")
    return n


def _weight(text: str):
    """``--weight``: a number >= 1, ``greedy``, ``novelty``, ``portfolio`` or ``auto``."""
    import argparse

    if text in ("greedy", "novelty", "portfolio", "auto"):
        return text
    try:
        w = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number >= 1, 'greedy', 'novelty', 'portfolio' or 'auto', "
                                         f"got {text!r}")
    if not w >= 1:
        raise argparse.ArgumentTypeError(f"a weight below 1 is not allowed, got {text!r}")
    return w


def register(sub, modules) -> None:
    from rearrange.commands.core import add_budget_arguments
    from rearrange.solver.push.classify import DEFAULT_TIME_LIMIT

    p = sub.add_parser("classify", help="place a grid-push problem in the classes of Sec. V")
    p.add_argument("instance")
    add_budget_arguments(p, DEFAULT_TIME_LIMIT)
    p.add_argument("--epsilon", type=positive_int, default=3)
    p.add_argument("--rounds", type=positive_int, default=2, help="k of epsilon^k-linear (default 2)")
    p.add_argument("--jobs", type=positive_int, default=1)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_classify)
    register_generate(sub)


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

    from rearrange.commands.core import command_budget

    budget = command_budget(args)
    world = _grid_world(args.instance)
    out = classify(world, budget=budget, epsilon=args.epsilon,
                   rounds=args.rounds, jobs=args.jobs)
    code = 1 if out["status"] == "limit" else 0  # a search that did not finish: exit 1
    if args.json:
        print(json.dumps(out, indent=2))
        return code
    print(f"class: {out['class']}")
    if out["status"] == "limit":
        print(f"status: limit (the {args.time_limit:g} s budget ran out; see --time-limit)")
    for e in out["evidence"]:
        print(f"  evidence: {e}")
    print("linear: " + {True: "yes", False: "no (proved)", None: "undecided"}[out["linear"]])
    print(f"MPG edges: {out['mpg_edges']}")
    print("beta (IPG out-degree): " + (", ".join(f"{k}={v}" for k, v in out["beta"].items())
                                       if out["beta"] is not None else "not computed (time "
                                       "limit)"))
    for q in out["perturbations"]:
        print(f"perturbation: {q['body']} {tuple(q['from'])} -> {tuple(q['to'])}")
    return code


def register_generate(sub) -> None:
    p = sub.add_parser("generate", help="generate random problems (Sec. IX)")
    gsub = p.add_subparsers(dest="generator", metavar="GENERATOR")
    gsub.required = True
    m = gsub.add_parser("maze", help="maze-like worlds of rooms and corridors")
    m.add_argument("--movables", type=int, default=5)
    m.add_argument("--count", type=int, default=10)
    m.add_argument("--seed", type=int, default=0)
    m.add_argument("--out", required=True, metavar="DIR")
    m.add_argument("--rows", type=int, default=16)
    m.add_argument("--cols", type=int, default=24)
    m.add_argument("--narrow-weight", type=float, default=6.0,
                   help="how much likelier narrow-passage cells are to be occupied")
    m.add_argument("--no-cof", action="store_true", help="contacts 'any' instead of 'cof'")
    m.add_argument("--keep-trivial", action="store_true",
                   help="keep problems the flat-problem planner solves")
    m.add_argument("--quiet", action="store_true")
    m.set_defaults(func=cmd_generate_maze)


def cmd_generate_maze(args) -> int:
    from pathlib import Path

    from rearrange.errors import InstanceError
    from rearrange.geometry.maze import MazeSpec
    from rearrange.io.files import write_json_atomic
    from rearrange.io.grid_push import to_dict
    from rearrange.progress import Progress
    from rearrange.solver.push.generate import generate_maze

    if args.movables < 1 or args.count < 1 or args.rows < 5 or args.cols < 5:
        raise InstanceError(None, "options", "need --movables >= 1, --count >= 1, "
                            "--rows/--cols >= 5")
    spec = MazeSpec(rows=args.rows, cols=args.cols, movables=args.movables,
                    narrow_weight=args.narrow_weight, cof=not args.no_cof)
    out = Path(args.out)
    made = []
    with Progress(args.count, "generate", args.quiet) as bar:
        for k, world in enumerate(generate_maze(spec, args.count, args.seed,
                                                keep_trivial=args.keep_trivial)):
            d = to_dict(world)
            d["name"] = f"maze n={args.movables} seed={args.seed} #{k}"
            made.append((out / f"maze_n{args.movables:02d}_s{args.seed}_{k:03d}.json", d))
            bar.update()
    for path, d in made:  # write only once every problem is made
        write_json_atomic(path, d)
    print(f"generated {len(made)} problem(s) with {args.movables} movables in {out}"
          + ("" if len(made) == args.count else f" (asked for {args.count}: the rest were "
             "trivial or infeasible within the tries)"))
    return 0 if made else 1
