"""``rearrange import-xsb`` and ``rearrange precedence``: tools of the push planner.

``import-xsb`` turns a Sokoban level file into one grid-push instance file per level;
``precedence`` prints an instance's maximal precedence graph (Ben-Shahar & Rivlin 1998,
Sec. VI-B) edge by edge, with why each edge is there, and can draw it.
"""
from __future__ import annotations

import re
from pathlib import Path


def register(sub, modules) -> None:
    p = sub.add_parser("import-xsb", help="convert Sokoban .xsb levels to grid-push "
                       "instance files (one JSON per level)")
    p.add_argument("levels", metavar="LEVELS.xsb")
    p.add_argument("outdir", metavar="OUTDIR")
    p.add_argument("--labelled", action="store_true",
                   help="box k must reach goal k (row-major order) instead of any goal")
    p.add_argument("--levels", dest="select", metavar="RANGES", default=None,
                   help="1-based levels to import, e.g. 1-10,15 (default: all)")
    p.set_defaults(func=cmd_import_xsb)

    p = sub.add_parser("precedence", help="print (and draw) the maximal precedence graph of "
                       "a grid-push instance")
    p.add_argument("instance")
    p.add_argument("--dot", metavar="OUT.dot", help="write the graph as Graphviz DOT text")
    p.add_argument("--png", metavar="OUT.png", help="draw the graph (.png or .svg)")
    p.add_argument("--jobs", type=int, default=1, help="processes for the freeze tests")
    p.set_defaults(func=cmd_precedence)


def level_file_stem(path) -> str:
    """``Microban.xsb`` -> ``microban``: the file stem, lower case, safe in file names."""
    return re.sub(r"[^a-z0-9]+", "_", Path(path).stem.lower()).strip("_") or "level"


def convert_levels(path, labelled: bool = False, select: str | None = None) -> list[tuple]:
    """``[(file name, instance dict), ...]`` for the chosen levels, every one validated by
    :func:`~rearrange.io.grid_push.load_grid_push`; the first bad level raises
    :class:`~rearrange.errors.InstanceError`."""
    from rearrange.errors import InstanceError
    from rearrange.io.grid_push import load_grid_push
    from rearrange.io.xsb import level_to_instance, parse_level_ranges, read_collection

    credit, levels = read_collection(path)
    if not levels:
        raise InstanceError(str(path), None, "no Sokoban level in the file")
    chosen = parse_level_ranges(select, len(levels), str(path)) if select else range(len(levels))
    stem = level_file_stem(path)
    digits = max(3, len(str(len(levels))))
    out = []
    for k in chosen:
        title, rows = levels[k]
        data = level_to_instance(rows, title, labelled=labelled, note=credit, source=str(path))
        load_grid_push(data, f"{path}: level {title}")
        out.append((f"{stem}_{k + 1:0{digits}d}.json", data))
    return out


def shortest_cycles(graph, cap: int = 10_000) -> list[list]:
    """The graph's shortest cycles, each rotated to start at its least node, sorted: the
    same text on every run (networkx's enumeration order follows set iteration order,
    which string hashing randomizes between processes)."""
    import itertools

    import networkx as nx

    from rearrange.solver.push.digraph import as_networkx

    graph = as_networkx(graph)
    if nx.is_directed_acyclic_graph(graph):
        return []
    for bound in range(2, graph.number_of_nodes() + 1):
        found = list(itertools.islice(nx.simple_cycles(graph, length_bound=bound), cap))
        if found:
            rotated = {tuple(c[c.index(min(c, key=str)):] + c[:c.index(min(c, key=str))])
                       for c in found}
            return [list(c) for c in sorted(rotated, key=lambda c: (len(c), [str(v) for v in c]))]
    return []


def cmd_import_xsb(args) -> int:
    from rearrange.io.files import write_json_atomic

    converted = convert_levels(args.levels, args.labelled, args.select)  # all, before writing
    outdir = Path(args.outdir)
    outdir.mkdir(parents=True, exist_ok=True)
    for name, data in converted:
        write_json_atomic(outdir / name, data)
    kind = "labelled" if args.labelled else "unlabelled"
    print(f"imported {len(converted)} level(s) from {args.levels} into {outdir} ({kind} goals)")
    return 0


def cmd_precedence(args) -> int:
    import rearrange
    from rearrange.errors import InstanceError
    from rearrange.solver.push.precedence import describe_edge, maximal_precedence_graph

    inst = rearrange.load(args.instance)
    if inst.kind != "grid-push":
        raise InstanceError(args.instance, "field 'kind'",
                            f"precedence graphs are defined for grid-push, not {inst.kind}")
    if args.jobs < 1:
        raise InstanceError(args.instance, "option --jobs", "expected an integer >= 1")
    if args.png and Path(args.png).suffix.lower() not in (".png", ".svg"):  # before the work
        raise InstanceError(args.png, "option --png", "expected a .png or .svg file name")
    graph = maximal_precedence_graph(inst, jobs=args.jobs)
    for u, v in sorted(graph.edges):
        print(describe_edge(graph, u, v))
    cycles = shortest_cycles(graph)
    shown = "; ".join("->".join(c + [c[0]]) for c in cycles[:3])
    print(f"nodes: {graph.number_of_nodes()}  edges: {graph.number_of_edges()}  cycles: "
          + (f"yes ({shown}{'; ...' if len(cycles) > 3 else ''})" if cycles else "no"))
    if args.dot:
        from rearrange.io.files import write_text_atomic
        from rearrange.render.precedence import to_dot

        write_text_atomic(args.dot, to_dot(graph))
        print(f"written {args.dot}")
    if args.png:
        from rearrange.render.precedence import precedence_figure

        precedence_figure(graph, args.png, title=inst.name or Path(args.instance).stem)
        print(f"written {args.png}")
    return 0
