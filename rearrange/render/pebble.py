"""Pictures of the shelf world: the shelf, obstacles, stable poses, start and goal discs, the
arm at q_s, optionally the roadmap (``view="roadmap"``: grasp points of the roadmap's vertices
and edges), and animations of plans (``.gif``)."""
from __future__ import annotations

import numpy as np


def _draw_world(ax, world, discs, q, held=False, poses=True):
    from matplotlib.patches import Circle, Polygon

    for poly in world.shelf.walls():
        ax.add_patch(Polygon(poly, closed=True, color="#8d6e63"))
    for poly in world.obstacles:
        ax.add_patch(Polygon(np.asarray(poly), closed=True, color="#555555"))
    if poses:
        for i, (x, y) in enumerate(world.poses):
            ax.add_patch(Circle((x, y), world.radius, fill=False, ls=":", lw=0.6, color="#999"))
            ax.text(x, y, str(i), fontsize=5, ha="center", va="center", color="#999")
    for i in world.goal:
        x, y = world.poses[i]
        ax.add_patch(Circle((x, y), world.radius, fill=False, lw=1.2, ls="--", color="#2e7d32"))
    for (x, y) in discs:
        ax.add_patch(Circle((x, y), world.radius, color="#1565c0", alpha=0.8))
    _draw_arm(ax, world, q, held)


def _draw_arm(ax, world, q, held):
    """The arm's collision capsules, drawn to scale."""
    import shapely.geometry as sg
    from matplotlib.patches import Circle, Polygon

    a, b, rad = world.arm.capsules(np.asarray(q, float))
    for s, e, r in zip(a, b, rad):
        shape = sg.LineString([s, e]).buffer(float(r), quad_segs=6)
        ax.add_patch(Polygon(np.asarray(shape.exterior.coords), closed=True, color="#e65100",
                             alpha=0.85, lw=0))
    if held:
        g = world.arm.grasp_point(np.asarray(q, float))
        ax.add_patch(Circle(g, world.radius, color="#1565c0", alpha=0.8))


def _frame(ax, world):
    x0, y0, x1, y1 = world.shelf.interior
    bx, by = world.arm.base
    reach = sum(world.arm.lengths)
    ax.set_xlim(min(x0, bx - reach) - 0.05, max(x1, bx + reach) + 0.05)
    ax.set_ylim(min(by, y0) - 0.25, y1 + 0.08)
    ax.set_aspect("equal")
    ax.axis("off")


def render_pebble(world, plan, out, view=None, fps: int = 20, max_frames: int = 240):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rearrange.io.files import atomic_output

    out = str(out)
    start = [tuple(world.poses[i]) for i in world.start]
    if out.endswith(".gif"):
        if not plan or not plan.get("actions"):
            raise ValueError("an animation needs a plan with actions")
        from rearrange.render.frames import thin

        frames = thin(_frames(world, plan, start), max_frames)
        from matplotlib.animation import FuncAnimation, PillowWriter

        fig, ax = plt.subplots(figsize=(5, 4), dpi=80)

        def draw(i):
            ax.clear()
            discs, q, held, label = frames[i]
            _draw_world(ax, world, discs, q, held, poses=False)
            _frame(ax, world)
            ax.set_title(label, fontsize=8)

        anim = FuncAnimation(fig, draw, frames=len(frames))
        with atomic_output(out) as tmp:
            anim.save(str(tmp), writer=PillowWriter(fps=fps))
        plt.close(fig)
        return out
    fig, ax = plt.subplots(figsize=(7, 5), dpi=120)
    _draw_world(ax, world, start, world.safe)
    if view == "roadmap":
        from rearrange.solver.pebble.cache import roadmap_for

        rm, _ = roadmap_for(world)
        g = world.arm.grasp_point(rm.q)
        for (u, v), t in zip(rm.edges, rm.mode[rm.edges[:, 0]]):
            ax.plot(*zip(g[u], g[v]), lw=0.2, alpha=0.3, color="#6a1b9a" if t else "#00838f")
        ax.scatter(g[:, 0], g[:, 1], s=1.5, color="k")
        ax.set_title(f"roadmap: {len(rm.q)} vertices, {len(rm.edges)} edges (grasp points)",
                     fontsize=8)
    elif plan and plan.get("actions"):
        for a in plan["actions"]:
            for name, col in (("reach", "#00838f"), ("transfer", "#6a1b9a"), ("retract", "#9e9d24")):
                g = world.arm.grasp_point(np.asarray(a[name], float))
                ax.plot(g[:, 0], g[:, 1], lw=0.7, color=col)
    _frame(ax, world)
    with atomic_output(out) as tmp:
        fig.savefig(str(tmp), format=out.rsplit(".", 1)[-1])
    plt.close(fig)
    return out


def _frames(world, plan, start):
    discs = list(start)
    frames = []
    for i, a in enumerate(plan["actions"]):
        for name in ("reach", "transfer", "retract"):
            seg = np.asarray(a[name], float)
            held = name == "transfer"
            if held:
                g = world.arm.grasp_point(seg[0])
                j = int(np.argmin([np.hypot(*(np.asarray(c) - g)) for c in discs]))
                discs.pop(j)
            for s, e in zip(seg[:-1], seg[1:]):
                n = max(1, world.steps(s, e, held, step=0.03))
                for t in np.linspace(0, 1, n, endpoint=False):
                    frames.append((list(discs), s + t * (e - s), held, f"action {i + 1}: {name}"))
            if held:
                discs.append(tuple(world.arm.grasp_point(seg[-1])))
    frames.append((list(discs), np.asarray(world.safe), False, "done"))
    return frames
