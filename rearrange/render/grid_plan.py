"""A grid-push plan as a timeline of configurations and major steps, for drawing.

The figures never trust a plan: :func:`replay_plan` replays every move through the
reference semantics (:func:`rearrange.geometry.grid.apply_move`) and raises
:class:`~rearrange.errors.PlanError` naming the first illegal step.  The steps are the
plan's segments (Sec. VIII: "all figures show major planning steps of each solution");
a ``composite`` segment of the basic planner, or a plan without segments, is split into
one step per pushed body, so that its figure reads like the paper's Figs. 13-15 too.
"""
from __future__ import annotations

from dataclasses import dataclass
from typing import Any

from rearrange.errors import PlanError
from rearrange.geometry.grid import Cell, Config, GridWorld, IllegalMove, apply_move, \
    is_goal, parse_moves

#: body colours (RGB), a qualitative palette that stays readable on the light floor
PALETTE = [(31, 119, 180), (255, 127, 14), (44, 160, 44), (214, 39, 40), (148, 103, 189),
           (140, 86, 75), (227, 119, 194), (23, 190, 207), (188, 189, 34), (127, 127, 127),
           (57, 59, 121), (173, 73, 74), (99, 121, 57), (206, 109, 189), (0, 128, 128)]
WALL = (60, 60, 64)
FLOOR = (242, 240, 232)
ROBOT = (20, 20, 20)
TRAIL = (200, 30, 30)
PERTURB = (255, 200, 0)


def body_colours(world: GridWorld) -> list[tuple[int, int, int]]:
    """One colour per body; interchangeable bodies share their group's colour, since any
    of them may take any of the group's goals."""
    out: list[tuple[int, int, int]] = []
    k = 0
    group_colour: dict[int, tuple[int, int, int]] = {}
    for i in range(world.n):
        g = world.group_of[i]
        if g is not None and g in group_colour:
            out.append(group_colour[g])
            continue
        colour = PALETTE[k % len(PALETTE)]
        k += 1
        if g is not None:
            group_colour[g] = colour
        out.append(colour)
    return out


def outline_edges(cells) -> list[tuple[tuple[int, int], tuple[int, int]]]:
    """Unit edges on the boundary of a polyomino, as ((x0, y0), (x1, y1)) in (col, row)
    corner coordinates: the edges of its cells that no other of its cells shares."""
    cells = set(cells)
    edges = []
    for r, c in cells:
        if (r - 1, c) not in cells:
            edges.append(((c, r), (c + 1, r)))
        if (r + 1, c) not in cells:
            edges.append(((c, r + 1), (c + 1, r + 1)))
        if (r, c - 1) not in cells:
            edges.append(((c, r), (c, r + 1)))
        if (r, c + 1) not in cells:
            edges.append(((c + 1, r), (c + 1, r + 1)))
    return edges


def label_cell(cells) -> tuple[int, int]:
    """The cell a body's label (and its drawn path) goes through: its cell nearest the
    centroid, so that it lies on the body even when the polyomino is not convex."""
    mr = sum(r for r, _ in cells) / len(cells)
    mc = sum(c for _, c in cells) / len(cells)
    return min(cells, key=lambda rc: ((rc[0] - mr) ** 2 + (rc[1] - mc) ** 2, rc))


@dataclass(frozen=True)
class Step:
    """One major step: moves ``start`` .. ``end - 1`` of the plan (configs[start] is the
    configuration before it, configs[end] the one after)."""

    number: int
    kind: str  # push | perturb | walk | composite
    body: str | None
    start: int
    end: int

    @property
    def title(self) -> str:
        if self.kind == "walk" or self.body is None:
            return f"{self.number}. walk"
        return f"{self.number}. {'perturb' if self.kind == 'perturb' else 'push'} {self.body}"


@dataclass
class Timeline:
    """Every configuration of a replayed plan and its major steps."""

    world: GridWorld
    letters: str
    configs: list[Config]
    steps: list[Step]

    @property
    def final(self) -> Config:
        return self.configs[-1]

    @property
    def reached_goal(self) -> bool:
        return is_goal(self.world, self.final)

    def robot_at(self, k: int) -> Cell:
        """The robot's cell after ``k`` moves (a replayed configuration always has one)."""
        robot = self.configs[k].robot
        assert robot is not None
        return robot

    def robot_path(self, step: Step, upto: int | None = None) -> list[tuple[int, int]]:
        end = step.end if upto is None else min(upto, step.end)
        return [self.robot_at(k) for k in range(step.start, end + 1)]

    def transit_paths(self, step: Step) -> list[list[tuple[int, int]]]:
        """The robot's transit paths in a step: its maximal runs of walking moves (the
        pushes show as the bodies' paths)."""
        runs: list[list[Cell]] = []
        run: list[Cell] | None = None
        for k in range(step.start, step.end):
            if self.letters[k].islower():
                if run is None:
                    run = [self.robot_at(k)]
                run.append(self.robot_at(k + 1))
            elif run is not None:
                runs.append(run)
                run = None
        if run is not None:
            runs.append(run)
        return runs

    def moved_bodies(self, step: Step) -> list[int]:
        """Bodies some move of the step displaces (a chain push moves several)."""
        return [i for i in range(self.world.n)
                if len({self.configs[k].anchors[i] for k in range(step.start, step.end + 1)}) > 1]

    def body_path(self, step: Step, i: int) -> list[tuple[int, int]]:
        """Anchors body ``i`` passes through during the step (repeats removed)."""
        path: list[Cell] = []
        for k in range(step.start, step.end + 1):
            a = self.configs[k].anchors[i]
            if not path or path[-1] != a:
                path.append(a)
        return path

    def step_at(self, k: int) -> Step | None:
        """The step that move ``k`` (1-based: the move leading to configs[k]) belongs to."""
        for s in self.steps:
            if s.start < k <= s.end:
                return s
        return None


def _letters(moves, where) -> str:
    if not isinstance(moves, str):
        raise PlanError(None, where, "expected a string of l u r d / L U R D")
    try:
        return parse_moves(moves)
    except ValueError as exc:
        raise PlanError(None, where, str(exc)) from None


def _split_by_body(world, configs, start, end, kind, out):
    """Cut moves start..end-1 into one step per pushed body (a step ends with the last push
    of its body; a trailing walk is a step of its own)."""
    run_start, run_body, last_push = start, None, None
    for k in range(start, end):
        before, after = configs[k], configs[k + 1]
        if before.anchors == after.anchors:
            continue
        pushed = next(i for i, b in enumerate(world.bodies)
                      if after.robot in b.cells(before.anchors[i]))
        if run_body is not None and pushed != run_body:
            out.append((kind, world.bodies[run_body].name, run_start, last_push + 1))
            run_start = last_push + 1
        run_body, last_push = pushed, k
    if run_body is not None:
        out.append((kind, world.bodies[run_body].name, run_start, last_push + 1))
        run_start = last_push + 1
    if run_start < end:
        out.append(("walk", None, run_start, end))


def replay_plan(world: GridWorld, plan: dict) -> Timeline:
    """Replay ``plan["moves"]`` from the start, with the plan's segments as steps.

    Raises :class:`PlanError` when a move is illegal (naming the step) or when the
    segments' moves do not add up to the plan's moves.
    """
    if not isinstance(plan, dict):
        raise PlanError(None, "top level", "expected a plan object")
    if plan.get("moves") is None:
        raise PlanError(None, "field 'moves'",
                        f"the plan holds no moves (status {plan.get('status')})")
    letters = _letters(plan["moves"], "field 'moves'")
    configs = [world.start]
    for k, letter in enumerate(letters):
        try:
            configs.append(apply_move(world, configs[-1], letter))
        except IllegalMove as exc:
            raise PlanError(None, f"plan step {k} ({letter!r})", f"illegal move: {exc}") from None
    segments = plan.get("segments") or [{"kind": "composite", "body": None,
                                         "moves": letters}]
    if not isinstance(segments, list):
        raise PlanError(None, "field 'segments'", "expected a list of segments")
    raw: list[tuple[str, Any, int, int]] = []
    pos = 0
    for s, seg in enumerate(segments):
        if not isinstance(seg, dict):
            raise PlanError(None, f"segments[{s}]", "expected an object")
        seg_letters = _letters(seg.get("moves", ""), f"segments[{s}].moves")
        end = pos + len(seg_letters)
        if letters[pos:end] != seg_letters:
            raise PlanError(None, f"segments[{s}]", "its moves are not the plan's moves at "
                            f"steps {pos}..{end - 1}")
        kind = seg.get("kind", "push")
        if kind == "composite" or (kind in ("push", "perturb") and seg.get("body") is None):
            _split_by_body(world, configs, pos, end, "push", raw)
        elif end > pos:
            raw.append((kind, seg.get("body"), pos, end))
        pos = end
    if pos != len(letters):
        raise PlanError(None, "field 'segments'",
                        f"segments hold {pos} moves, the plan {len(letters)}")
    steps = [Step(n + 1, kind, body, a, b) for n, (kind, body, a, b) in enumerate(raw)]
    return Timeline(world, letters, configs, steps)


def start_timeline(world: GridWorld) -> Timeline:
    """The timeline of no plan: the start configuration alone."""
    return Timeline(world, "", [world.start], [])
