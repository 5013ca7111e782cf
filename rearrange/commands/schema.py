"""``rearrange schema KIND [--plan]``: print the JSON Schema of an instance kind (or of its
plan files), as shipped in ``rearrange/io/schemas/``; ``rearrange schema --list`` names
them."""
from __future__ import annotations

import sys


def register(sub, modules) -> None:
    p = sub.add_parser("schema", help="print the JSON Schema of an instance kind or its plans")
    p.add_argument("kind", nargs="?", help="an instance kind, or plan-KIND")
    p.add_argument("--plan", action="store_true", help="the schema of the kind's plan files")
    p.add_argument("--list", action="store_true", help="list the schemas")
    p.set_defaults(func=cmd_schema)


def cmd_schema(args) -> int:
    from rearrange.errors import InstanceError
    from rearrange.io.schema import SCHEMA_DIR, kinds, schema_text

    names = sorted(p.stem for p in SCHEMA_DIR.glob("*.json"))
    if args.list or not args.kind:
        if not args.list:
            raise InstanceError(None, "argument KIND", f"name a kind (known: "
                                                       f"{', '.join(kinds())})")
        sys.stdout.write("".join(f"{n}\n" for n in names))
        return 0
    name = args.kind
    if args.plan and not name.startswith("plan-"):
        name = f"plan-{name}"
    if name not in names:
        raise InstanceError(None, "argument KIND", f"no schema {name!r} (known: "
                                                   f"{', '.join(names)})")
    sys.stdout.write(schema_text(name))
    return 0
