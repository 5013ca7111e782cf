"""Pictures and animations of grid-push worlds and plans.

``.png``/``.svg``: a still figure (matplotlib, Agg).  Without a plan it shows the world:
walls dark, floor light, each body a coloured polyomino labelled with its name, its goal
placement a dashed outline of the same colour, the robot a disc, its goal a ring.  With a
plan, ``view`` ``"steps"`` (the default) draws the major planning steps the way Figs.
13-15 of Ben-Shahar & Rivlin (1998, Sec. VIII-B) do: one panel per step, ordered left to
right and top to bottom, each showing the configuration before the step, the robot's
transit path as an arrow and the pushed body's path; the perturbation steps of ELPLAN
(Sec. VII) get the paper's "brighter frame"; a last panel shows the goal reached.
``view="final"`` draws only the final configuration, ``view="world"`` only the world.

``.gif``: an animation, one frame per move (see :mod:`rearrange.render.grid_gif`).

Every plan is replayed through the reference semantics first
(:func:`~rearrange.render.grid_plan.replay_plan`); an illegal move is a
:class:`~rearrange.errors.PlanError` naming the step.
"""
from __future__ import annotations

import math
from pathlib import Path

from rearrange.errors import InstanceError
from rearrange.geometry.grid import Config, GridWorld
from rearrange.io.files import atomic_output
from rearrange.render.grid_plan import FLOOR, PERTURB, ROBOT, TRAIL, WALL, Timeline, \
    body_colours, label_cell, outline_edges, replay_plan, start_timeline

SUFFIXES = (".png", ".svg", ".gif")
VIEWS = (None, "steps", "final", "world")
#: Largest grid drawn (cells): a figure's memory grows with the cells it draws.
MAX_RENDER_CELLS = 40_000


def render_grid(world: GridWorld, plan: dict | None, out, view: str | None = None, *,
                dpi: int = 100, max_panels: int = 24, max_frames: int = 300,
                frame_ms: int = 100, cell_px: int | None = None):
    """Draw ``world`` (and ``plan``, a plan-file dict) to ``out``; the suffix picks the
    output (``.png``, ``.svg``, ``.gif``).  Options: ``dpi`` (100), ``max_panels`` (24:
    more steps are thinned, the omission marked with two dots as in the paper),
    ``max_frames`` (300), ``frame_ms`` (100), ``cell_px`` (GIF cell size).
    Returns the output path."""
    out = Path(out)
    suffix = out.suffix.lower()
    if suffix not in SUFFIXES:
        raise InstanceError(str(out), None, f"unknown output type {suffix or '(none)'!r} "
                            f"(known: {', '.join(SUFFIXES)})")
    if view not in VIEWS:
        raise InstanceError(str(out), "option --view", f"unknown view {view!r} for grid-push "
                            "(known: steps, final, world)")
    h, w = world.shape
    if h * w > MAX_RENDER_CELLS:
        raise InstanceError(world.source, "field 'map'", f"{h}x{w} = {h * w} cells: more than "
                            f"render draws ({MAX_RENDER_CELLS}; see docs/input_limits.md)")
    timeline = replay_plan(world, plan) if plan is not None else start_timeline(world)
    if view == "world":
        timeline = start_timeline(world)
    if suffix == ".gif":
        from rearrange.render.grid_gif import write_gif

        with atomic_output(out) as tmp:
            write_gif(timeline, tmp, max_frames=max_frames, frame_ms=frame_ms,
                      cell_px=cell_px)
        return out
    with atomic_output(out) as tmp:
        _still(timeline, plan if view != "world" else None, view, tmp, dpi=dpi,
               max_panels=max_panels)
    return out


# ----------------------------------------------------------------------------- drawing

def _rgb(colour, alpha=None):
    c = tuple(v / 255 for v in colour)
    return c if alpha is None else c + (alpha,)


def _centre(body, anchor):
    """The point (x, y) a body's label and path go through."""
    r, c = label_cell(body.cells(anchor))
    return c + 0.5, r + 0.5


def _corners(points):
    """Drop the collinear middle points of a polyline of cell centres."""
    out = []
    for p in points:
        if out and out[-1] == p:
            continue
        if len(out) >= 2:
            (x0, y0), (x1, y1) = out[-2], out[-1]
            if (x1 - x0) * (p[1] - y1) == (y1 - y0) * (p[0] - x1):
                out[-1] = p
                continue
        out.append(p)
    return out


def _arrow(ax, points, colour, lw, z):
    """A polyline with an arrow head at its end."""
    pts = _corners(points)
    if len(pts) < 2:
        return
    xs, ys = zip(*pts)
    ax.plot(xs, ys, color=colour, lw=lw, solid_capstyle="round", solid_joinstyle="round",
            zorder=z)
    ax.annotate("", xy=pts[-1], xytext=pts[-2], zorder=z,
                arrowprops=dict(arrowstyle="-|>", color=colour, lw=lw,
                                mutation_scale=6 + 4 * lw, shrinkA=0, shrinkB=0))


def draw_config(ax, world: GridWorld, config: Config, colours, cell_in: float,
                ghosts=()):
    """One configuration on ``ax``: walls, goal outlines, bodies, robot and its goal;
    ``ghosts`` (body index, anchor) are drawn faintly (where a pushed body is going)."""
    import numpy as np
    from matplotlib.collections import LineCollection, PatchCollection
    from matplotlib.patches import Circle, Rectangle
    from matplotlib.patheffects import withStroke

    H, W = world.shape
    img = np.where(np.asarray(world.walls)[..., None], np.array(WALL) / 255, np.array(FLOOR) / 255)
    ax.imshow(img, extent=(0, W, H, 0), interpolation="nearest", zorder=0)
    lw = max(0.6, min(2.0, cell_in * 6))
    for i, b in enumerate(world.bodies):
        ax.add_collection(LineCollection(outline_edges(b.cells(b.goal)), colors=[_rgb(colours[i])],
                                         linewidths=lw, linestyles=(0, (2, 1.5)), zorder=2))
    for i, anchor in ghosts:
        ax.add_collection(PatchCollection(
            [Rectangle((c, r), 1, 1) for r, c in world.bodies[i].cells(anchor)],
            facecolor=_rgb(colours[i], 0.28), edgecolor="none", zorder=3))
    font = max(4.5, min(11.0, 72 * cell_in * 0.42))
    for i, (b, anchor) in enumerate(zip(world.bodies, config.anchors)):
        ax.add_collection(PatchCollection(
            [Rectangle((c, r), 1, 1) for r, c in b.cells(anchor)],
            facecolor=_rgb(colours[i], 0.9), edgecolor="none", zorder=4))
        ax.add_collection(LineCollection(outline_edges(b.cells(anchor)), colors="black",
                                         linewidths=lw * 0.8, zorder=5))
        x, y = _centre(b, anchor)
        ax.text(x, y, b.name, ha="center", va="center", fontsize=font * (1 if len(b.name) < 3
                                                                         else 0.75),
                color="white", fontweight="bold", zorder=12,  # above the path arrows
                path_effects=[withStroke(linewidth=1.5, foreground="black")])
    if world.robot_goal is not None:
        r, c = world.robot_goal
        ax.add_patch(Circle((c + 0.5, r + 0.5), 0.33, facecolor="none", edgecolor=_rgb(ROBOT),
                            lw=lw, zorder=7))
    assert config.robot is not None, "a drawn configuration has the robot on the grid"
    r, c = config.robot
    ax.add_patch(Circle((c + 0.5, r + 0.5), 0.36, facecolor=_rgb(ROBOT), edgecolor="white",
                        lw=lw * 0.5, zorder=8))
    ax.set_xlim(0, W)
    ax.set_ylim(H, 0)
    ax.set_aspect("equal")
    ax.set_xticks([])
    ax.set_yticks([])
    for sp in ax.spines.values():
        sp.set_color("#999999")
        sp.set_linewidth(0.6)


def draw_step(ax, timeline: Timeline, step, colours, cell_in: float,
              perturbed: bool = False):
    """A step panel: the configuration before it, the pushed bodies' paths (their end
    placement faint) and the robot's transit paths, each ending in an arrow head.  Perturbation
    steps, and the perturbed configuration LPLAN starts from (``perturbed``), get the
    paper's brighter frame (Figs. 14-15)."""
    world = timeline.world
    moved = timeline.moved_bodies(step)
    end = timeline.configs[step.end]
    draw_config(ax, world, timeline.configs[step.start], colours, cell_in,
                ghosts=[(i, end.anchors[i]) for i in moved])
    lw = max(0.8, min(2.5, cell_in * 8))
    for i in moved:
        b = world.bodies[i]
        _arrow(ax, [_centre(b, a) for a in timeline.body_path(step, i)], _rgb(colours[i]),
               lw * 1.3, 9)
    for run in timeline.transit_paths(step):
        _arrow(ax, [(c + 0.5, r + 0.5) for r, c in run], _rgb(TRAIL), lw * 0.8, 10)
    if step.kind == "perturb" or perturbed:
        for sp in ax.spines.values():
            sp.set_color(_rgb(PERTURB))
            sp.set_linewidth(4 if perturbed else 2.5)


def choose_steps(steps, limit: int):
    """At most ``limit`` steps to draw: every perturbation, the first and the last, the
    rest spread evenly.  Returns (step, omitted_before) pairs."""
    if len(steps) <= limit:
        return [(s, False) for s in steps]
    keep = {0, len(steps) - 1} | {k for k, s in enumerate(steps) if s.kind == "perturb"}
    rest = [k for k in range(len(steps)) if k not in keep]
    room = max(0, limit - len(keep))
    if room and rest:
        keep |= {rest[round(j * (len(rest) - 1) / max(1, room - 1))] for j in range(room)}
    kept = sorted(keep)
    return [(steps[k], n > 0 and kept[n - 1] != k - 1) for n, k in enumerate(kept)]


def _still(timeline: Timeline, plan, view, path: Path, dpi: int = 100, max_panels: int = 24):
    from matplotlib.figure import Figure  # no pyplot: no global state, no GUI backend

    world = timeline.world
    H, W = world.shape
    colours = body_colours(world)
    cell_in = max(0.09, min(0.3, 3.4 / max(W, H)))
    panels = []  # (title, draw(ax))
    name = world.name or (Path(world.source).stem if world.source else "grid-push world")
    if name.isdigit():  # an imported Sokoban level is titled by its number
        name = f"level {name}"
    if plan is None or view == "final" or not timeline.steps:
        if plan is None:
            title = name
        else:
            title = "final configuration" + (" (goal reached)" if timeline.reached_goal else
                                              " (not the goal)")
        panels.append((title, lambda ax: draw_config(ax, world, timeline.final, colours,
                                                     cell_in)))
    else:
        chosen = choose_steps(timeline.steps, max(2, max_panels - 1))
        after_perturb = {b.number for a, b in zip(timeline.steps, timeline.steps[1:])
                         if a.kind == "perturb" and b.kind != "perturb"}
        for step, omitted in chosen:
            perturbed = step.number in after_perturb
            def panel(ax, s=step, f=perturbed) -> None:
                draw_step(ax, timeline, s, colours, cell_in, f)

            panels.append((("·· " if omitted else "") + step.title +
                           (" (perturbed Q)" if perturbed else ""), panel))
        last = len(timeline.steps) + 1
        panels.append((f"{last}. " + ("goal reached" if timeline.reached_goal else
                                      "final (not the goal)"),
                       lambda ax: draw_config(ax, world, timeline.final, colours, cell_in)))
    pw, ph = W * cell_in + 0.25, H * cell_in + 0.45
    widest = max(1, min(len(panels), int(15.5 // pw)))  # panels a ~16 inch row holds
    nrows = math.ceil(len(panels) / widest)
    ncols = math.ceil(len(panels) / nrows)  # balanced rows: 7 panels as 4 + 3, not 6 + 1
    fig = Figure(figsize=(ncols * pw, nrows * ph + 0.4))
    axes = fig.subplots(nrows, ncols, squeeze=False)
    for k, ax in enumerate(axes.ravel()):
        if k >= len(panels):
            ax.axis("off")
            continue
        title, draw = panels[k]
        draw(ax)
        ax.set_title(title, fontsize=9, loc="left")
    if plan is not None and view != "final":
        cls = plan.get("class")
        head = f"{name}: " + (f"{cls}, " if cls else "") + \
            f"{len(timeline.letters)} moves, {sum(ch.isupper() for ch in timeline.letters)} " \
            "pushes"
        fig.suptitle(head, fontsize=10, x=0.01, ha="left")
    fig.tight_layout()
    fig.savefig(path, dpi=dpi, format=path.suffix[1:])
