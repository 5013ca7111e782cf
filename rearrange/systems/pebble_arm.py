"""Adapter of the pebble-graph planner on a 3-D URDF arm (Krontiris et al. 2014, Sec. VI-VII):
``kind: "pebble-arm"``.  The world is :class:`rearrange.geometry.shelf3d.ArmWorld` (PyBullet,
the optional extra ``arm``); the planner above the manipulation model is the planar world's,
unchanged."""
from __future__ import annotations

from rearrange.options import Guarantees, Method, Option, stats_keys

KIND = "pebble-arm"

_GUARANTEES = Guarantees(
    complete="probabilistically, within the roadmap, for problems whose grasped poses are "
             "reachable from q_s (Sec. V)",
    optimal=False, proves_infeasibility=False)
_STATS = stats_keys("roadmap_vertices", "roadmap_edges", "roadmap_cached", "hyper_nodes",
                    "hyper_edges", "rpgs", "actions", "length", "length_before_smoothing")

METHODS = {
    "rpg": Method(
        "rpg", KIND, "rearrange.systems.pebble_arm:solve_rpg_arm",
        "rearrangement pebble graphs on the cached 3-D manipulation roadmap (Sec. IV-VI)",
        _GUARANTEES,
        options=(Option("b", int, 2, "blank poses in each RPG", min=1, max=16,
                        flag="--blanks"),
                 Option("smooth", bool, True, "shortcut the trajectory (Sec. IV-F)"),
                 Option("max_rpgs", int, 5000, "RPGs sampled at most", min=1),
                 Option("cache_dir", str, None, "roadmap cache directory", nullable=True)),
        stats=_STATS, randomized=True),
}
DEFAULT_METHOD = "rpg"


def solve_rpg_arm(instance, *, budget, seed: int = 0, progress: bool = False, b: int = 2,
                  smooth: bool = True, max_rpgs: int = 5000, cache_dir: str | None = None):
    """The roadmap (built within ``budget`` or loaded from the cache), then the RPG planner."""
    from rearrange.progress import Progress
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.planner import solve_rpg

    with Progress(1, "roadmap edges", quiet=not progress) as bar:
        rm, cached = roadmap_for(instance, cache_dir, progress=bar, budget=budget)
    budget.check("after the roadmap")
    result = solve_rpg(instance, budget=budget, seed=seed, progress=progress, b=b,
                       smooth=smooth, max_rpgs=max_rpgs, roadmap=rm)
    result.stats["roadmap_cached"] = cached
    return result


def load(data: dict, source: str | None = None):
    from rearrange.io.pebble_arm import load_pebble_arm

    return load_pebble_arm(data, source)


def check(instance, plan: dict, source=None, budget=None):
    """Replay a plan that :func:`rearrange.io.plans.check` has validated (densely, in the
    physics library, under ``budget``)."""
    from rearrange.geometry.shelf3d_check import check_plan

    return check_plan(instance, plan, source, budget=budget)


def plan_to_dict(instance, result) -> dict:
    from rearrange.systems.pebble import plan_to_dict as pebble_plan

    return pebble_plan(instance, result)  # one plan-file form for both pebble worlds


def report(instance, result) -> str:
    s = result.stats
    lines = [f"status: {result.status.value}",
             f"objects k: {instance.k}, stable poses: {len(instance.poses)}, "
             f"arm joints: {instance.dof}"]
    for key in ("roadmap_vertices", "roadmap_edges", "roadmap_cached", "hyper_nodes",
                "hyper_edges", "rpgs", "actions", "length", "length_before_smoothing", "time"):
        if key in s:
            v = s[key]
            lines.append(f"{key.replace('_', ' ')}: {round(v, 3) if isinstance(v, float) else v}")
    return "\n".join(lines) + "\n"


def solve_options(args) -> dict:
    out = {"progress": not (getattr(args, "quiet", False) or getattr(args, "json", False))}
    if getattr(args, "blanks", None) is not None:
        out["b"] = args.blanks
    if getattr(args, "no_smooth", False):
        out["smooth"] = False
    return out


def render(instance, plan, out, view=None, **options):
    from rearrange.render.pebble_arm import render_pebble_arm

    return render_pebble_arm(instance, plan, out, view=view, **options)
