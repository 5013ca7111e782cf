"""Adapter of the pebble-graph planner (Krontiris et al. 2014): ``kind: "pebble-shelf"``."""
from __future__ import annotations

from rearrange.options import Guarantees, Method, Option, stats_keys

KIND = "pebble-shelf"
_ROADMAP = Option("roadmap", object, None, "a manipulation roadmap already built (Python "
                  "only; default: build it, or load it from the cache)", cli=False)
_CACHE_DIR = Option("cache_dir", str, None, "where roadmaps are cached (default "
                    "$REARRANGE_CACHE or ./.cache/pebble)", nullable=True)
_B = Option("b", int, 2, "blanks: an RPG has k + b poses (Sec. IV-D); fewer when the pose set "
            "cannot hold k + b objects", min=1, max=64, flag="--blanks")
_GOAL_BIAS = Option("goal_bias", float, 0.5, "share of growth steps whose seed and blanks are "
                    "directed: grown from a tree's node nearest the other tree towards that "
                    "tree's nearest arrangement (Sec. IV-D)", min=0.0, max=1.0)
_SIGNATURES = Option("signatures", str, "reachable", "which signatures of a new RPG become "
                     "hyper-nodes: those its seed's signature reaches by constrained edges, or "
                     "all of them (Alg. 2, line 2)", choices=("reachable", "all"))
METHODS = {
    "auto": Method(
        "auto", KIND, "rearrange.solver.pebble.choose:solve_auto",
        "the complete search while it stays small (or when no RPG can move an object off "
        "the start or goal), else the RPG planner (docs/pebble.md)",
        Guarantees(complete="within the roadmap when it runs the search, else "
                   "probabilistically", optimal="actions, when it runs the search",
                   proves_infeasibility="within the roadmap, when it runs the search"),
        options=(_B,
                 Option("smooth", bool, True, "smooth the plan (Sec. IV-F)"),
                 Option("max_rpgs", int, 5000, "RPGs the hyper-graph may grow to", min=1),
                 _GOAL_BIAS, _SIGNATURES,
                 Option("search_queries", int, 30000, "path queries the complete search may "
                        "make before the RPG planner takes over (unbounded when no pose is "
                        "free beside the start or goal)", min=0),
                 _ROADMAP, _CACHE_DIR),
        stats=stats_keys("chosen", "chosen_because", "roadmap_vertices", "roadmap_edges", "hyper_nodes",
                         "rpgs", "states", "actions", "length"),
        randomized=True),
    "rpg": Method(
        "rpg", KIND, "rearrange.solver.pebble.planner:solve_rpg",
        "rearrangement pebble graphs on a hyper-graph grown bidirectionally (Sec. IV), "
        "pebble motion inside each RPG, smoothing",
        Guarantees(complete="probabilistically, within the roadmap", optimal=False,
                   proves_infeasibility=False),
        options=(_B,
                 Option("smooth", bool, True, "smooth the plan (Sec. IV-F)"),
                 Option("max_rpgs", int, 5000, "RPGs the hyper-graph may grow to", min=1),
                 _GOAL_BIAS, _SIGNATURES,
                 _ROADMAP, _CACHE_DIR),
        stats=stats_keys("roadmap_vertices", "roadmap_edges", "hyper_nodes", "hyper_edges",
                         "rpgs", "connect_node_tests", "b_used", "actions", "length"),
        randomized=True),
    "search": Method(
        "search", KIND, "rearrange.solver.pebble.baseline:solve_baseline",
        "breadth-first search over arrangements with minimum-conflict paths (the complete "
        "baseline)",
        Guarantees(complete="within the roadmap", optimal="actions",
                   proves_infeasibility="within the roadmap"),
        options=(_ROADMAP, _CACHE_DIR),
        stats=stats_keys("states", "path_queries", "actions", "length")),
}
DEFAULT_METHOD = "auto"


def load(data: dict, source: str | None = None):
    from rearrange.io.pebble import load_pebble

    return load_pebble(data, source)


def check(instance, plan: dict, source=None, budget=None):
    """Replay a plan that :func:`rearrange.io.plans.check` has validated."""
    from rearrange.geometry.shelf_check import replay
    from rearrange.io.pebble import parse_actions

    return replay(instance, parse_actions(instance, plan, source), budget)


def plan_to_dict(instance, result) -> dict:
    """The plan file of a pebble world (the planar shelf's, and the 3-D arm's)."""
    out = {"status": result.status.value, "kind": instance.kind, "k": instance.k,
           "safe": list(instance.safe)}
    if result.plan:
        out.update(result.plan)
    out["stats"] = {k: v for k, v in result.stats.items()
                    if isinstance(v, (int, float, str, bool, list)) or v is None}
    return out


def report(instance, result) -> str:
    s = result.stats
    lines = [f"status: {result.status.value}", f"objects k: {instance.k}, stable poses: "
             f"{len(instance.poses)}"]
    for key in ("roadmap_vertices", "roadmap_edges", "hyper_nodes", "hyper_edges", "rpgs",
                "states", "path_queries", "actions", "length", "length_before_smoothing",
                "time_total"):
        if key in s:
            v = s[key]
            lines.append(f"{key.replace('_', ' ')}: {round(v, 3) if isinstance(v, float) else v}")
    return "\n".join(lines) + "\n"


def render(instance, plan, out, view=None, **options):
    from rearrange.render.pebble import render_pebble

    return render_pebble(instance, plan, out, view=view, **options)
