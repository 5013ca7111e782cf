"""Adapter of the pebble-graph planner (Krontiris et al. 2014): ``kind: "pebble-shelf"``."""
from __future__ import annotations

KIND = "pebble-shelf"
METHODS = {
    "rpg": "rearrange.solver.pebble.planner:solve_rpg",
    "search": "rearrange.solver.pebble.baseline:solve_baseline",
}
DEFAULT_METHOD = "rpg"


def load(data: dict, source: str | None = None):
    from rearrange.io.pebble import load_pebble

    return load_pebble(data, source)


def check(instance, plan: dict, source=None):
    from rearrange.geometry.shelf_check import check_plan

    return check_plan(instance, plan, source)


def plan_to_dict(instance, result) -> dict:
    out = {"status": result.status.value, "kind": KIND, "k": instance.k,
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
                "time"):
        if key in s:
            v = s[key]
            lines.append(f"{key.replace('_', ' ')}: {round(v, 3) if isinstance(v, float) else v}")
    return "\n".join(lines) + "\n"


def solve_options(args) -> dict:
    out = {}
    if getattr(args, "blanks", None) is not None:
        out["b"] = args.blanks
    if getattr(args, "no_smooth", False):
        out["smooth"] = False
    out["quiet"] = bool(getattr(args, "quiet", False)) or bool(getattr(args, "json", False))
    return out


def render(instance, plan, out, view=None, **options):
    from rearrange.render.pebble import render_pebble

    return render_pebble(instance, plan, out, view=view, **options)
