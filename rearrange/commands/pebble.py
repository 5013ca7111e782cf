"""Commands of the pebble-graph planner: ``rearrange roadmap INSTANCE`` builds (or loads from
the cache) the manipulation roadmap and reports its size; solve options ``--blanks`` and
``--no-smooth``."""
from __future__ import annotations

import json
import sys


def register(sub, modules) -> None:
    p = sub.add_parser("roadmap", help="pebble: build or load the cached manipulation roadmap "
                                       "and report vertices, edges and conflict-table size")
    p.add_argument("instance")
    p.add_argument("--rebuild", action="store_true", help="ignore the cache")
    p.add_argument("--cache", default=None, metavar="DIR",
                   help="cache directory (default $REARRANGE_CACHE or .cache)")
    p.add_argument("--json", action="store_true")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    from rearrange.commands.core import add_budget_arguments

    add_budget_arguments(p)
    p.set_defaults(func=cmd_roadmap)


def cmd_roadmap(args) -> int:
    import rearrange
    from rearrange.budget import LimitReached
    from rearrange.commands.core import command_budget
    from rearrange.errors import InstanceError
    from rearrange.progress import Progress
    from rearrange.solver.pebble.cache import cache_path, roadmap_for
    from rearrange.solver.pebble.mcp import ConflictSearch
    from rearrange.solver.pebble.reach import reachable_poses

    budget = command_budget(args)
    inst = rearrange.load(args.instance, budget=budget)
    if inst.kind not in ("pebble-shelf", "pebble-arm"):
        raise InstanceError(args.instance, "field 'kind'",
                            "roadmap needs a pebble-shelf or pebble-arm instance")
    try:
        with Progress(1, "roadmap edges", quiet=args.quiet) as bar:
            rm, cached = roadmap_for(inst, args.cache, use_cache=not args.rebuild, progress=bar,
                                     budget=budget)
    except (LimitReached, MemoryError) as exc:
        what = getattr(exc, "what", "memory")
        print(f"status: limit ({what}): the roadmap was not finished; nothing cached")
        return 1
    out = rm.summary()
    out["cached"] = cached
    out["cache_file"] = str(cache_path(inst, args.cache))
    out["reachable_poses"] = len(reachable_poses(ConflictSearch(rm)))
    if args.json:
        json.dump(out, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        for k, v in out.items():
            print(f"{k.replace('_', ' ')}: {v}")
    return 0
