"""Figures for disc worlds, in the manner of Lindzey et al. 2014, Fig. 6.

``view``: ``tiling`` (default: the candidate EC boundaries dotted, as Fig. 6a/6c, over the
tiles shaded by EC with N(q_M) marked at each tile as in Fig. 6b: triangle 3+, star 2,
circle 1), ``ftg`` (the PRM FTG over the ECs), ``world``.  With a plan, a still image draws
the object path; a ``.gif`` animates every step.
"""
from __future__ import annotations

from rearrange.io.files import atomic_output

_MARK = {1: "o", 2: "*"}


def _poly(ax, poly, **kw):
    from matplotlib.patches import PathPatch
    from matplotlib.path import Path

    verts, codes = [], []
    for ring in [poly.exterior, *poly.interiors]:
        c = list(ring.coords)
        verts += c
        codes += [Path.MOVETO] + [Path.LINETO] * (len(c) - 2) + [Path.CLOSEPOLY]
    ax.add_patch(PathPatch(Path(verts, codes), **kw))


def _world(ax, world):
    from rearrange.geometry.discs import geometry

    ws, obs = geometry(world)
    _poly(ax, ws, facecolor="none", edgecolor="black", lw=1.5)
    for o in obs:
        _poly(ax, o, facecolor="0.15", edgecolor="black")
    x0, y0, x1, y1 = ws.bounds
    ax.set_xlim(x0 - 0.2, x1 + 0.2)
    ax.set_ylim(y0 - 0.2, y1 + 0.2)
    ax.set_aspect("equal")


def _discs(ax, world, q, robots):
    from matplotlib.patches import Circle

    ax.add_patch(Circle(q, world.object_radius, color="tab:red", alpha=0.8))
    for p in robots:
        ax.add_patch(Circle(p, world.robot_radius, color="tab:blue", alpha=0.8))


def _tiling(ax, dec, marks=True):
    for t in dec.tiles:
        shade = 0.45 + 0.5 * ((t.ec * 0.618) % 1.0)
        _poly(ax, t.polygon, facecolor=str(shade), edgecolor="none")
    for kind, style in (("connectivity", ":"), ("existence", "-")):
        for c in dec.curves[kind]:
            xs, ys = c.xy
            ax.plot(xs, ys, style, color="black", lw=0.6)
    if marks:
        for t in dec.tiles:
            ax.plot(*t.rep, _MARK.get(t.ncomp, "^"), color="white", ms=4,
                    markeredgecolor="black", markeredgewidth=0.4)


def render(world, plan, out, view=None):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    out = str(out)
    if out.endswith(".gif"):
        return _animate(world, plan, out)
    fig, ax = plt.subplots(figsize=(8, 6))
    _world(ax, world)
    view = view or "tiling"
    if view in ("tiling", "ftg"):
        from rearrange.solver.multirobot.discs_prepare import DiscPrepared
        from rearrange.solver.multirobot.prepare import prepare

        prep = prepare(world, with_goal=world.object_goal is not None)
        _tiling(ax, prep.dec, marks=view == "tiling")
        if view == "ftg":
            g = prep.ftg
            for u, v in g.edges:
                (x0, y0), (x1, y1) = g.nodes[u]["pos"], g.nodes[v]["pos"]
                ax.plot([x0, x1], [y0, y1], "-", color="tab:green", lw=0.3)
            xs, ys = zip(*(g.nodes[v]["pos"] for v in g.nodes))
            ax.plot(xs, ys, ".", color="tab:green", ms=3)
        del DiscPrepared
    elif view != "world":
        from rearrange.errors import RearrangeError

        raise RearrangeError(f"unknown view {view!r} (tiling, ftg, world)")
    if plan and plan.get("object_path"):
        xs, ys = zip(*plan["object_path"])
        ax.plot(xs, ys, "-", color="tab:red", lw=2, label="object path")
        ax.legend(loc="upper right")
    _discs(ax, world, world.object_start, (plan or {}).get("robots_start")
           or world.robot_starts or ())
    ax.set_title(f"{world.name or 'disc world'}: {view}")
    with atomic_output(out) as tmp:
        fig.savefig(tmp, format=out.rsplit(".", 1)[-1], bbox_inches="tight", dpi=110)
    plt.close(fig)
    return out


def _animate(world, plan, out, fps=6):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter

    if not plan or "steps" not in plan:
        from rearrange.errors import PlanError

        raise PlanError(None, None, "an animation needs a plan with steps")
    from rearrange.render.frames import thin

    frames = thin([(world.object_start, plan["robots_start"])] +
                  [(s["object"], s["robots"]) for s in plan["steps"]])
    fig, ax = plt.subplots(figsize=(6, 4.5))

    def draw(k):
        ax.clear()
        _world(ax, world)
        _discs(ax, world, *frames[k])
        ax.set_title(f"frame {k + 1} / {len(frames)}")

    anim = FuncAnimation(fig, draw, frames=len(frames))
    with atomic_output(out) as tmp:
        anim.save(tmp, writer=PillowWriter(fps=fps))
    plt.close(fig)
    return out
