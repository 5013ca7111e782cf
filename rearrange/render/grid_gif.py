"""GIF animations of grid-push plans, drawn with PIL directly in palette mode.

PPP's output was "a full animated rearrangement solution" (Ben-Shahar & Rivlin 1998,
Sec. VIII-A); this is ours.  One frame per move (thinned evenly to ``max_frames`` for long
plans, the last frame always kept), the robot and the bodies moving, the robot's trail in
the current step drawn, and a caption with the step number and the step.  Frames are
painted straight into a fixed palette, so no per-frame colour quantisation is needed:
that is what keeps a few hundred frames within a second or two.
"""
from __future__ import annotations

from rearrange.render.grid_plan import FLOOR, PERTURB, ROBOT, TRAIL, WALL, Timeline, \
    body_colours, label_cell, outline_edges

CAPTION_BG = (255, 255, 255)
TEXT = (20, 20, 20)


class _Palette:
    """Colour -> palette index, built once for every frame."""

    def __init__(self):
        self.colours: list[tuple[int, int, int]] = []
        self.index: dict[tuple[int, int, int], int] = {}

    def __call__(self, rgb) -> int:
        rgb = tuple(rgb)
        if rgb not in self.index:
            self.index[rgb] = len(self.colours)
            self.colours.append(rgb)
        return self.index[rgb]

    def flat(self) -> list[int]:
        flat = [v for rgb in self.colours for v in rgb]
        return flat + [0] * (768 - len(flat))


def _font(size: int):
    from PIL import ImageFont

    try:
        return ImageFont.load_default(size)
    except TypeError:  # Pillow < 10.1: one fixed bitmap font
        return ImageFont.load_default()


def _text(draw, xy, text, fill, font, anchor):
    """Text anchored ``"mm"`` (centred) or ``"lm"`` (left, middle); the bitmap font of old
    Pillow versions takes no anchor, so place it by its box instead."""
    from PIL import ImageFont

    if isinstance(font, ImageFont.FreeTypeFont):
        draw.text(xy, text, fill=fill, font=font, anchor=anchor)
        return
    x0, y0, x1, y1 = draw.textbbox((0, 0), text, font=font)
    x = xy[0] - (x1 - x0) / 2 if anchor[0] == "m" else xy[0]
    draw.text((x, xy[1] - (y1 - y0) / 2), text, fill=fill, font=font)


def _dashed(draw, edges, cs, fill, width):
    """Dashed polyomino outline: each unit edge drawn as two dashes."""
    for (x0, y0), (x1, y1) in edges:
        for a, b in ((0.0, 0.35), (0.6, 0.95)):
            draw.line([(x0 + (x1 - x0) * a) * cs, (y0 + (y1 - y0) * a) * cs,
                       (x0 + (x1 - x0) * b) * cs, (y0 + (y1 - y0) * b) * cs],
                      fill=fill, width=width)


def _frame_indices(n_moves: int, max_frames: int) -> list[int]:
    """Configurations to show: all of them, or ``max_frames`` spread evenly, keeping the
    first and the last."""
    total = n_moves + 1
    if total <= max_frames:
        return list(range(total))
    k = max(2, max_frames)
    return sorted({round(j * n_moves / (k - 1)) for j in range(k)})


def _caption(timeline: Timeline, k: int) -> str:
    n = len(timeline.letters)
    if k == 0:
        return f"start  ({n} moves)" if n else "start"
    if k == n:
        return f"step {k}/{n}  " + ("goal reached" if timeline.reached_goal else
                                    "end (not the goal)")
    step = timeline.step_at(k)
    return f"step {k}/{n}  {step.title if step else ''}"


#: Pixels (one byte each) of all of an animation's frames together.
GIF_PIXELS = 128 * 2**20


def write_gif(timeline: Timeline, path, max_frames: int = 300, frame_ms: int = 100,
              cell_px: int | None = None):
    """Write the animation of ``timeline`` to ``path`` (a ``.gif`` name)."""
    from PIL import Image, ImageDraw

    world = timeline.world
    H, W = world.shape
    cs = cell_px or max(3, min(32, 560 // max(W, H)))
    cap = max(16, cs)
    pal = _Palette()
    i_floor, i_wall, i_robot, i_trail = pal(FLOOR), pal(WALL), pal(ROBOT), pal(TRAIL)
    i_bg, i_text, i_perturb, i_white = pal(CAPTION_BG), pal(TEXT), pal(PERTURB), pal((255,) * 3)
    colours = [pal(c) for c in body_colours(world)]
    i_edge = pal((0, 0, 0))
    width = max(1, cs // 10)

    label_font = _font(max(8, int(cs * 0.5)))
    caption_font = _font(max(10, int(cap * 0.65)))
    shown = _frame_indices(len(timeline.letters), max_frames)
    captions = [_caption(timeline, k) for k in shown]
    # a narrow board gets a wider canvas, so that its captions fit
    wide = max(W * cs, max(int(caption_font.getlength(t)) + 8 for t in captions))
    # every frame is held until the file is written: fewer frames of a big board
    fit = max(2, GIF_PIXELS // (wide * (H * cs + cap)))
    if len(shown) > fit:
        shown = _frame_indices(len(timeline.letters), fit)
        captions = [_caption(timeline, k) for k in shown]

    bg = Image.new("P", (wide, H * cs + cap), i_bg)
    bg.putpalette(pal.flat())  # every colour is registered above; copies share it
    d = ImageDraw.Draw(bg)
    d.rectangle([0, 0, W * cs - 1, H * cs - 1], fill=i_floor)
    for r in range(H):
        for c in range(W):
            if world.walls[r, c]:
                d.rectangle([c * cs, r * cs, (c + 1) * cs - 1, (r + 1) * cs - 1], fill=i_wall)
    for i, b in enumerate(world.bodies):
        _dashed(d, outline_edges(b.cells(b.goal)), cs, colours[i], max(1, cs // 8))
    if world.robot_goal is not None:
        r, c = world.robot_goal
        m = cs * 0.18
        d.ellipse([c * cs + m, r * cs + m, (c + 1) * cs - m, (r + 1) * cs - m], outline=i_robot,
                  width=max(1, cs // 9))

    frames, durations = [], []
    for k, text in zip(shown, captions):
        config = timeline.configs[k]
        img = bg.copy()
        d = ImageDraw.Draw(img)
        step = timeline.step_at(k)
        if step is not None and k > step.start:  # the robot's trail in this step so far
            pts = [((c + 0.5) * cs, (r + 0.5) * cs) for r, c in timeline.robot_path(step, k)]
            d.line(pts, fill=i_trail, width=max(2, cs // 6), joint="curve")
        for i, (b, anchor) in enumerate(zip(world.bodies, config.anchors)):
            cells = b.cells(anchor)
            for r, c in cells:
                d.rectangle([c * cs, r * cs, (c + 1) * cs - 1, (r + 1) * cs - 1], fill=colours[i])
            for (x0, y0), (x1, y1) in outline_edges(cells):  # the last pixel row/col is
                d.line([min(x0 * cs, W * cs - 1), min(y0 * cs, H * cs - 1),  # on the image
                        min(x1 * cs, W * cs - 1), min(y1 * cs, H * cs - 1)],
                       fill=i_edge, width=width)
            if cs >= 12:
                r, c = label_cell(cells)
                _text(d, ((c + 0.5) * cs, (r + 0.5) * cs), b.name, i_white, label_font, "mm")
        r, c = timeline.robot_at(k)
        m = cs * 0.12
        d.ellipse([c * cs + m, r * cs + m, (c + 1) * cs - m, (r + 1) * cs - m], fill=i_robot,
                  outline=i_white)
        if step is not None and step.kind == "perturb":
            d.rectangle([0, 0, W * cs - 1, H * cs - 1], outline=i_perturb, width=max(3, cs // 5))
        _text(d, (4, H * cs + cap // 2), text, i_text, caption_font, "lm")
        frames.append(img)
        durations.append(frame_ms)
    durations[0] = max(frame_ms, 600)
    durations[-1] = 2000
    frames[0].save(path, format="GIF", save_all=True, append_images=frames[1:],
                   duration=durations, loop=0, optimize=False, disposal=1)
