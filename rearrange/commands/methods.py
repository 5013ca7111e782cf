"""``rearrange methods [KIND] [--json]``: every registered method, its guarantees, options
and stats keys, from the one declaration the solver and the CLI use."""
from __future__ import annotations

import json
import sys


def register(sub, modules) -> None:
    p = sub.add_parser("methods", help="list the methods of every system (or of one kind): "
                                       "guarantees, options, stats keys")
    p.add_argument("kind", nargs="?", default=None)
    p.add_argument("--json", action="store_true")
    p.set_defaults(func=cmd_methods)


def cmd_methods(args) -> int:
    from rearrange.systems import methods

    ms = methods(args.kind)
    if args.json:
        json.dump([m.as_dict() for m in ms], sys.stdout, indent=2)
        sys.stdout.write("\n")
        return 0
    kind = None
    for m in ms:
        if m.kind != kind:
            kind = m.kind
            sys.stdout.write(f"{kind}\n")
        g = m.guarantees
        sys.stdout.write(f"  {m.name}: {m.summary}\n"
                         f"    complete: {g.complete}; optimal: {g.optimal}; "
                         f"proves infeasibility: {g.proves_infeasibility}\n")
        for o in m.options:
            flag = o.cli_flag if o.cli else "(Python only)"
            sys.stdout.write(f"    {flag:22} {o.describe()}\n")
        sys.stdout.write(f"    stats: {', '.join(m.stats)}\n")
    return 0
