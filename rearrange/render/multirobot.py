"""Figures for multirobot box worlds: the tiling and ECs (like Fig. 6), the EG (like
Fig. 2), the FTG (like Fig. 7a), and plan animations.

``view``: ``tiling`` (default), ``eg``, ``ftg``; a plan draws the object path over the
world (``.png``/``.svg``) or animates it step by step (``.gif``).
"""
from __future__ import annotations

from rearrange.io.files import atomic_output


def render(world, plan, out, view=None, fps: int = 8):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rearrange.solver.multirobot.planner import prepare

    out = str(out)
    if out.endswith(".gif"):
        if not plan or "steps" not in plan:
            from rearrange.errors import PlanError

            raise PlanError(None, None, "an animation needs a plan with steps")
        return _animate(world, plan, out, fps)
    prep = prepare(world, with_goal=world.object_goal is not None)
    fig, ax = plt.subplots(figsize=(8, 6))
    view = view or "tiling"
    if view == "tiling":
        _tiling(ax, prep)
    elif view == "eg":
        _eg(ax, prep)
    elif view == "ftg":
        _tiling(ax, prep, light=True)
        _ftg(ax, prep)
    else:
        from rearrange.errors import RearrangeError

        raise RearrangeError(f"unknown view {view!r} (tiling, eg, ftg)")
    if plan and plan.get("object_path") and view != "eg":
        xs, ys = zip(*plan["object_path"])
        ax.plot(xs, ys, "-", color="tab:red", lw=2, label="object path")
        ax.legend(loc="upper right")
    ax.set_title(f"{world.name or 'multirobot world'}: {view}")
    if view != "eg":
        ax.set_xlabel("object x (lower-left corner)")
        ax.set_ylabel("object y")
    with atomic_output(out) as tmp:
        fig.savefig(tmp, format=out.rsplit(".", 1)[-1], bbox_inches="tight")
    plt.close(fig)
    return out


def _shade(e, n):
    return str(0.35 + 0.55 * ((e * 0.618) % 1.0)) if n else "0.8"


def _tiling(ax, prep, light=False):
    """Q_M^free in the object's configuration space (lower-left corners): strata shaded by
    EC, C-obstacles black, each tile labelled with N(q_M)."""
    from matplotlib.patches import Rectangle

    dec, uw, w = prep.dec, prep.uw, prep.world
    x0, y0, x1, y1 = uw.object_range()
    wx0, wy0 = uw.world((x0, y0))
    wx1, wy1 = uw.world((x1, y1))
    ax.add_patch(Rectangle((wx0, wy0), wx1 - wx0, wy1 - wy0, color="black"))
    necs = len(dec.ecs)
    for s in dec.strata:
        i, j = s.index
        lo = uw.world((_c(dec.qx, i, 0), _c(dec.qy, j, 0)))
        hi = uw.world((_c(dec.qx, i, 1), _c(dec.qy, j, 1)))
        colour = _shade(s.ec, necs)
        if s.dim == 2:
            ax.add_patch(Rectangle(lo, hi[0] - lo[0], hi[1] - lo[1], color=colour,
                                   alpha=0.5 if light else 1.0, lw=0))
            if not light:
                ax.text((lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, str(s.ncomp), ha="center",
                        va="center", fontsize=7)
        elif s.dim == 1:
            ax.plot([lo[0], hi[0]], [lo[1], hi[1]], color=colour, lw=2.5)
        else:
            ax.plot([lo[0]], [lo[1]], "s", color=colour, ms=3)
    if not light:
        for line in dec.candidate_boundaries():
            xs, ys = line.xy
            ax.plot(xs, ys, ":", color="tab:orange", lw=0.6)
    for sid, label in zip(prep.nodes, ("start", "goal")):
        p = uw.world(dec.strata[sid].rep)
        ax.plot(*p, "o" if label == "start" else "*", color="tab:blue", ms=10, label=label)
    ax.set_xlim(w.workspace[0] - 0.5, w.workspace[2] + 0.5)
    ax.set_ylim(w.workspace[1] - 0.5, w.workspace[3] + 0.5)
    ax.set_aspect("equal")


def _c(coords, i, side):
    return coords[i // 2] if i % 2 == 0 else coords[i // 2 + side]


def _eg(ax, prep):
    import networkx as nx

    from rearrange.solver.multirobot.eg import equivalence_graph, format_constraint

    dec, uw = prep.dec, prep.uw
    eg = equivalence_graph(dec)
    pos = {}
    for e in eg.nodes:
        pts = [uw.world(dec.strata[s].rep) for s in eg.nodes[e]["strata"]]
        pos[e] = (sum(p[0] for p in pts) / len(pts), sum(p[1] for p in pts) / len(pts))
    labels = {e: f"{eg.nodes[e]['name']}\n{','.join(eg.nodes[e]['components'])}"
              for e in eg.nodes}
    nx.draw_networkx(eg, pos, ax=ax, labels=labels, node_color="0.85", node_size=900,
                     font_size=7)
    if eg.number_of_edges() <= 40:
        edge_text = {(a, b): "\n".join(format_constraint(c) for c in d["constraints"][0])
                     for a, b, d in eg.edges(data=True)}
        nx.draw_networkx_edge_labels(eg, pos, edge_labels=edge_text, ax=ax, font_size=6)
    ax.set_aspect("equal")


def _ftg(ax, prep):
    dec, uw = prep.dec, prep.uw
    for u, v in prep.ftg.edges:
        a, b = uw.world(dec.strata[u].rep), uw.world(dec.strata[v].rep)
        ax.annotate("", xy=b, xytext=a, arrowprops=dict(arrowstyle="->", lw=0.6,
                                                        color="tab:green"))
    xs = [uw.world(s.rep)[0] for s in dec.strata]
    ys = [uw.world(s.rep)[1] for s in dec.strata]
    ax.plot(xs, ys, ".", color="tab:green", ms=3)


def _frames(world, plan):
    """(object, robots) after every step, with transit paths split into their vertices."""
    q = tuple(world.object_start)
    robots = [tuple(p) for p in plan["robots_start"]]
    out = [(q, list(robots))]
    for st in plan["steps"]:
        r = st["robot"]
        if st["type"] == "transit":
            for p in st["path"][1:]:
                robots[r] = tuple(p)
                out.append((q, list(robots)))
        else:
            to = tuple(st["object_to"])
            d = (to[0] - q[0], to[1] - q[1])
            robots[r] = (robots[r][0] + d[0], robots[r][1] + d[1])
            q = to
            out.append((q, list(robots)))
    return out


def _animate(world, plan, out, fps):
    import matplotlib.pyplot as plt
    from matplotlib.animation import FuncAnimation, PillowWriter
    from matplotlib.patches import Rectangle

    from rearrange.render.frames import thin

    frames = thin(_frames(world, plan))
    fig, ax = plt.subplots(figsize=(6, 4.5))

    def draw(k):
        ax.clear()
        x0, y0, x1, y1 = world.workspace
        ax.add_patch(Rectangle((x0, y0), x1 - x0, y1 - y0, fill=False, lw=2))
        for o in world.obstacles:
            ax.add_patch(Rectangle(o[:2], o[2] - o[0], o[3] - o[1], color="black"))
        if world.object_goal is not None:
            ax.add_patch(Rectangle(world.object_goal, *world.object_size, fill=False,
                                   ls="--", color="tab:red"))
        q, robots = frames[k]
        ax.add_patch(Rectangle(q, *world.object_size, color="tab:red"))
        for n, p in enumerate(robots):
            ax.add_patch(Rectangle(p, *world.robot_size, color="tab:blue", alpha=0.7))
            ax.text(p[0] + world.robot_size[0] / 2, p[1] + world.robot_size[1] / 2, str(n),
                    ha="center", va="center", color="white", fontsize=7)
        ax.set_xlim(x0 - 0.5, x1 + 0.5)
        ax.set_ylim(y0 - 0.5, y1 + 0.5)
        ax.set_aspect("equal")
        ax.set_title(f"frame {k + 1}/{len(frames)}")

    anim = FuncAnimation(fig, draw, frames=len(frames))
    with atomic_output(out) as tmp:
        anim.save(str(tmp), writer=PillowWriter(fps=fps))
    plt.close(fig)
    return out
