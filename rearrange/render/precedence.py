"""Drawings of precedence graphs (MPG, IPG, GPG; Ben-Shahar & Rivlin 1998, Secs. VI-B, VII-A).

An edge u -> v says that u must be pushed before v; its ``reasons`` attribute lists the
freeze tests that put it there: ``{"test": "initial"|"goal", "frozen": ..., "at": ...,
"pushed": ...}``.  :func:`precedence_figure` draws the graph with matplotlib, edges
coloured by the kind of test; :func:`to_dot` writes Graphviz DOT text (no Graphviz
needed to produce it).

>>> import networkx as nx
>>> g = nx.DiGraph()
>>> g.add_edge("A", "B", reasons=[{"test": "initial", "frozen": "A", "at": "start",
...                                "pushed": "B"}])
>>> print(to_dot(g))  # doctest: +NORMALIZE_WHITESPACE
digraph precedence {
  node [shape=circle, fontname="Helvetica"];
  "A";
  "B";
  "A" -> "B" [label="initial: B blocked by A at start", color="#1f77b4"];
}
"""
from __future__ import annotations

from pathlib import Path
from typing import Any

import networkx as nx

from rearrange.errors import InstanceError
from rearrange.io.files import atomic_output

#: edge colour by the tests behind it
KIND_COLOURS = {"initial": "#1f77b4", "goal": "#d62728", "both": "#9467bd"}
KIND_LABELS = {"initial": "initial test (frozen at its start)",
               "goal": "goal test (frozen at its goal)",
               "both": "both tests"}


def edge_kind(graph: nx.DiGraph, u, v) -> str:
    """``"initial"``, ``"goal"`` or ``"both"``: which freeze tests made edge u -> v."""
    tests = {r.get("test") for r in graph[u][v].get("reasons", [])}
    if tests >= {"initial", "goal"}:
        return "both"
    return "goal" if tests == {"goal"} else "initial"


def reason_text(reason: dict) -> str:
    """One reason, short: ``initial: B blocked by A at start``."""
    return (f"{reason.get('test', '?')}: {reason.get('pushed', '?')} blocked by "
            f"{reason.get('frozen', '?')} at {reason.get('at', '?')}")


def _quote(s) -> str:
    return '"' + str(s).replace("\\", "\\\\").replace('"', '\\"') + '"'


def to_dot(graph: nx.DiGraph, name: str = "precedence") -> str:
    """The graph as DOT text: one node per body, one edge per precedence, labelled with
    its reasons and coloured by their kind."""
    lines = [f"digraph {name} {{", '  node [shape=circle, fontname="Helvetica"];']
    lines += [f"  {_quote(n)};" for n in graph.nodes]
    for u, v in graph.edges:
        label = "\\n".join(_quote(reason_text(r))[1:-1]
                           for r in graph[u][v].get("reasons", []))
        lines.append(f'  {_quote(u)} -> {_quote(v)} [label="{label}", '
                     f'color="{KIND_COLOURS[edge_kind(graph, u, v)]}"];')
    lines.append("}")
    return "\n".join(lines) + "\n"


def precedence_figure(graph: nx.DiGraph, out, title: str | None = None, dpi: int = 100):
    """Draw the graph to ``out`` (``.png`` or ``.svg``): a circular layout (so that cycles,
    the sign of a nonlinear problem by Lemma 2, show as loops), edges coloured by the
    kind of test, a legend.  Returns the output path."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in (".png", ".svg"):
        raise InstanceError(str(out), None, f"unknown output type {suffix or '(none)'!r} "
                            "for a precedence figure (known: .png, .svg)")
    from matplotlib.figure import Figure
    from matplotlib.lines import Line2D

    from rearrange.solver.push.digraph import as_networkx

    graph = as_networkx(graph)  # the planners' own digraph, or networkx's: drawn by networkx
    n = graph.number_of_nodes()
    size = max(3.5, min(9.0, 2.5 + 0.35 * n))
    fig = Figure(figsize=(size, size + 0.5))
    ax = fig.add_subplot()
    pos = nx.circular_layout(sorted(graph.nodes, key=str)) if n > 1 else \
        {v: (0.0, 0.0) for v in graph.nodes}
    node_size = max(250, min(900, 9000 // max(1, n)))
    nx.draw_networkx_nodes(graph, pos, ax=ax, node_color="#f2f0e8", edgecolors="#333333",
                           node_size=node_size)
    nx.draw_networkx_labels(graph, pos, ax=ax, font_size=9 if n < 20 else 7)
    kinds: dict[str, list[tuple[Any, Any]]] = {}
    for u, v in graph.edges:
        kinds.setdefault(edge_kind(graph, u, v), []).append((u, v))
    for kind, edges in kinds.items():
        # curved, so that the two edges of a 2-cycle do not lie on each other
        nx.draw_networkx_edges(graph, pos, edgelist=edges, ax=ax, edge_color=KIND_COLOURS[kind],
                               arrows=True, arrowstyle="-|>", arrowsize=14, width=1.6,
                               node_size=node_size, connectionstyle="arc3,rad=0.12")
    handles = [Line2D([0], [0], color=KIND_COLOURS[k], lw=2, label=KIND_LABELS[k])
               for k in ("initial", "goal", "both") if k in kinds]
    if handles:
        ax.legend(handles=handles, loc="upper center", bbox_to_anchor=(0.5, -0.01), ncol=1,
                  fontsize=8, frameon=False)
    cycles = not nx.is_directed_acyclic_graph(graph)
    head = title or "precedence graph"
    ax.set_title(f"{head}: {n} bodies, {graph.number_of_edges()} edges, "
                 f"{'cycles' if cycles else 'no cycles'}", fontsize=10)
    ax.set_axis_off()
    ax.margins(0.12)
    fig.tight_layout()
    with atomic_output(out) as tmp:
        fig.savefig(tmp, dpi=dpi, format=suffix[1:])
    return out
