"""``rearrange export pddl``: write a grid-push world as a STRIPS domain and problem.

The encoding (grounded positions, one static fact per legal push) is described in
:mod:`rearrange.io.pddl` and docs/pddl.md; Fast Downward accepts the files as they are.
"""
from __future__ import annotations


def register(sub, modules) -> None:
    p = sub.add_parser("export", help="write an instance in another planner's input format")
    esub = p.add_subparsers(dest="format", metavar="FORMAT")
    esub.required = True
    q = esub.add_parser("pddl", help="STRIPS PDDL (domain.pddl + problem.pddl) of a "
                        "grid-push world, for classical planners such as Fast Downward")
    q.add_argument("instance")
    q.add_argument("outdir", metavar="OUTDIR")
    q.add_argument("--name", default=None, help="problem name (default: the instance's)")
    q.add_argument("--cost", choices=("moves", "pushes"), default="moves",
                   help="what an optimal plan minimizes: moves (plain STRIPS, unit costs; "
                   "default) or pushes (:action-costs, walks free)")
    q.set_defaults(func=cmd_export_pddl)


def cmd_export_pddl(args) -> int:
    from pathlib import Path

    import rearrange
    from rearrange.errors import InstanceError
    from rearrange.io.pddl import write_pddl

    world = rearrange.load(args.instance)
    if world.kind != "grid-push":
        raise InstanceError(args.instance, "field 'kind'",
                            f"PDDL export is defined for grid-push, not {world.kind}")
    name = args.name or world.name or Path(args.instance).stem
    model = write_pddl(world, args.outdir, name, args.cost)
    out = Path(args.outdir)
    print(f"written {out / 'domain.pddl'} ({len(model.schemas()) + 1} action schemas) and "
          f"{out / 'problem.pddl'} ({len(model.cells)} cells, {len(model.tokens)} tokens, "
          f"{len(model.pushes)} ground pushes)")
    for note in model.notes:
        print(f"note: {note}")
    return 0
