"""Export a grid-push world as a STRIPS planning task (PDDL), and read plans back.

The peers of Ben-Shahar & Rivlin's planners today are domain-independent classical
planners.  To run one (Fast Downward) on our worlds, the world is written as a typed
STRIPS domain + problem whose ground actions are exactly the legal moves of
:func:`rearrange.geometry.grid.apply_move` (the reference semantics):

* ``(robot-at ?c)``: the robot's cell; ``(clear ?c)``: no *body* covers free cell ``c``
  (the robot's own cell is clear, since "the robot's own cell counts as free" for pushes);
  ``(at ?t ?a)``: token ``t`` has a body anchored at ``a``.
* ``walk ?from ?to``: a step into an adjacent clear cell (static ``adj`` facts).
* ``push<m>-<k> ?rf ?rt  ?t1 ?f1 ?n1 [...]  ?e1..?ek ?l1..?lk``: the robot steps from
  ``rf`` to ``rt`` pushing a line of ``m`` bodies (token ``ti`` from anchor ``fi`` to
  ``ni``) one cell; the union of their cells enters ``k`` cells ``e`` (which must be
  clear) and leaves ``k`` cells ``l``.  Positions are grounded here, so every legal
  combination -- placement inside the walls, the contact rule (``cof``: the pushing line
  through the centre of friction), the robot behind a body cell, which cells enter and
  leave -- is one static fact of the same name; the planner's grounding only joins on it.
  One schema per (m, k) class keeps the arity fixed.
* Interchangeable groups (similar parts): when all members have the same contact rule and
  centre offset they are one token ``g`` that is ``at`` several anchors at once; the goal
  ``(at g a)`` for each of the group's goal anchors is then exactly "the group occupies its
  goal placements in some assignment" (m distinct anchors of a token need m bodies).  A
  group whose members push differently keeps one token per body and adds
  ``(gat ?g ?a)`` facts that its pushes maintain (schemas ``push<m>-<k>-<p|t>...``).
* ``max_chain``: lines of up to :data:`MAX_EXPORTED_CHAIN` (2) bodies are exported.
  A world with ``max_chain`` > 2 is exported with chains of at most 2: every plan of the
  task is still legal, but plans that need longer chains are missed (documented in
  docs/pddl.md and in the problem file's header).

Every action has unit cost, so an optimal configuration minimizes moves (walks + pushes);
``cost="pushes"`` writes ``:action-costs`` instead (walks free, pushes 1), so that it
minimizes pushes, the measure of the paper's basic planner.
"""
from __future__ import annotations

import importlib.util
import re
from dataclasses import dataclass, field
from pathlib import Path
from typing import TYPE_CHECKING, Iterable, Sequence

from rearrange.errors import PlanError
from rearrange.geometry.grid import DIRECTIONS, LETTER, Cell, GridWorld

if TYPE_CHECKING:
    from rearrange.io.files import StrPath

MAX_EXPORTED_CHAIN = 2
COSTS = ("moves", "pushes")
_DIRS = tuple(DIRECTIONS.values())

#: One body line member of a ground push: (token, from anchor, to anchor, gat token | None).
Moved = tuple[str, Cell, Cell, "str | None"]
#: A fact: (predicate, argument, ...).
Fact = tuple[str, ...]


def cell_name(cell: Cell) -> str:
    return f"c{cell[0]}_{cell[1]}"


@dataclass(frozen=True)
class Token:
    """A PDDL object whose ``at`` facts stand for one body, or for a whole group of
    interchangeable bodies that push alike.  ``group`` names the ``gat`` token of a
    tracked group member (None otherwise)."""

    name: str
    body: int            # a representative body (shape and contact rule)
    members: tuple[int, ...]  # indices of the bodies behind the token
    group: str | None = None


@dataclass(frozen=True)
class GroundPush:
    """One ground push: robot rf -> rt; moved = ((token, from, to, gat token|None), ...)."""

    rf: Cell
    rt: Cell
    moved: tuple[Moved, ...]
    entering: tuple[Cell, ...]
    leaving: tuple[Cell, ...]

    @property
    def schema(self) -> str:
        name = f"push{len(self.moved)}-{len(self.entering)}"
        flags = "".join("t" if g else "p" for *_, g in self.moved)
        return name + ("-" + flags if "t" in flags else "")

    def args(self) -> list[str]:
        out = [cell_name(self.rf), cell_name(self.rt)]
        for tok, a, b, g in self.moved:
            out += [tok, cell_name(a), cell_name(b)] + ([g] if g else [])
        return out + [cell_name(c) for c in self.entering + self.leaving]


@dataclass
class StripsModel:
    """The grounded-position STRIPS task of a world (what the PDDL files say)."""

    tokens: list[Token]
    cells: list[Cell]                # every cell object (free cells and anchors)
    init: list[Fact]                 # fluent and static facts, as (pred, arg, ...)
    goal: list[Fact]
    pushes: list[GroundPush] = field(default_factory=list)
    chain: int = 1
    notes: list[str] = field(default_factory=list)
    cost: str = "moves"              # "moves": unit costs; "pushes": walks free, pushes 1

    def schemas(self) -> list[str]:
        return sorted({p.schema for p in self.pushes})


def _tokens(world: GridWorld) -> tuple[list[Token], dict[int, Token]]:
    """Labelled bodies ``b<i>``; an alike group ``g<j>``; a mixed group ``b<i>`` + ``gat``."""
    tokens: list[Token] = []
    of: dict[int, Token] = {}
    for j, members in enumerate(world.groups):
        bodies = [world.bodies[i] for i in members]
        alike = len({(b.contact, b.cof if b.contact == "cof" else None) for b in bodies}) == 1
        if alike:
            t = Token(f"g{j}", members[0], tuple(members))
            tokens.append(t)
            of.update({i: t for i in members})
        else:
            for i in members:
                t = Token(f"b{i}", i, (i,), group=f"g{j}")
                tokens.append(t)
                of[i] = t
    for i in range(world.n):
        if i not in of:
            of[i] = Token(f"b{i}", i, (i,))
            tokens.append(of[i])
    tokens.sort(key=lambda t: t.name)
    return tokens, of


def placements(world: GridWorld, shape: Sequence[Cell]) -> set[Cell]:
    """Every anchor at which a body of this shape lies inside the walls."""
    H, W = world.shape
    return {(r, c) for r in range(H) for c in range(W)
            if all(world.is_free_static((r + dr, c + dc)) for dr, dc in shape)}


def _shift(cells: Iterable[Cell], d: tuple[int, int]) -> set[Cell]:
    return {(r + d[0], c + d[1]) for r, c in cells}


def ground_pushes(world: GridWorld, tokens: Sequence[Token], chain: int) -> list[GroundPush]:
    """Every legal push of a line of at most ``chain`` bodies (<= 2), by the rules of
    :func:`~rearrange.geometry.grid.apply_move`, positions grounded."""
    out: list[GroundPush] = []
    places = {t.name: placements(world, world.bodies[t.body].shape) for t in tokens}
    for t in tokens:
        body = world.bodies[t.body]
        for a in sorted(places[t.name]):
            old = set(body.cells(a))
            for d in _DIRS:
                a2 = (a[0] + d[0], a[1] + d[1])
                if a2 not in places[t.name]:
                    continue
                enter1 = _shift(old, d) - old
                robots = sorted({(r - d[0], c - d[1]) for r, c in old} - old)
                for rf in robots:
                    if not world.is_free_static(rf) or not body.allows(rf, a, d):
                        continue
                    rt = (rf[0] + d[0], rf[1] + d[1])
                    first: Moved = (t.name, a, a2, t.group)
                    out.append(GroundPush(rf, rt, (first,), tuple(sorted(enter1)),
                                          tuple(sorted(old - _shift(old, d)))))
                    if chain >= 2:
                        out += _second_bodies(world, tokens, places, t, first, old, enter1,
                                              rf, rt, d)
    return out


def _second_bodies(world: GridWorld, tokens: Sequence[Token], places: dict[str, set[Cell]],
                   t: Token, first: Moved, old: set[Cell], enter1: set[Cell], rf: Cell,
                   rt: Cell, d: tuple[int, int]) -> list[GroundPush]:
    """Pushes where the first body runs into a second one that moves along (chain 2)."""
    out: list[GroundPush] = []
    for t2 in tokens:
        if t2.name == t.name and len(t.members) < 2:
            continue
        shape2 = world.bodies[t2.body].shape
        cands = {(r - dr, c - dc) for r, c in enter1 for dr, dc in shape2}
        for a in sorted(cands & places[t2.name]):
            cells2 = set(world.bodies[t2.body].cells(a))
            a2 = (a[0] + d[0], a[1] + d[1])
            if cells2 & old or rf in cells2 or a2 not in places[t2.name]:
                continue
            union = old | cells2
            moved = _shift(union, d)
            out.append(GroundPush(rf, rt, (first, (t2.name, a, a2, t2.group)),
                                  tuple(sorted(moved - union)),
                                  tuple(sorted(union - moved))))
    return out


def build_model(world: GridWorld, cost: str = "moves") -> StripsModel:
    """The STRIPS task of ``world`` (see the module docstring for the encoding).

    ``cost="moves"`` (default) writes plain STRIPS, every action of cost 1; ``"pushes"``
    adds ``:action-costs`` with free walks and pushes of cost 1, the basic planner's
    measure (Sec. IV), so that an optimal planner minimizes pushes."""
    if cost not in COSTS:
        raise ValueError(f"unknown cost {cost!r} (known: {', '.join(COSTS)})")
    tokens, of = _tokens(world)
    chain = min(world.max_chain, MAX_EXPORTED_CHAIN)
    notes: list[str] = []
    if world.max_chain > MAX_EXPORTED_CHAIN:
        notes.append(f"max_chain {world.max_chain} exported as {MAX_EXPORTED_CHAIN}: plans "
                     "needing longer chains of bodies are not in this task")
    pushes = ground_pushes(world, tokens, chain)
    H, W = world.shape
    free = [(r, c) for r in range(H) for c in range(W) if not world.walls[r, c]]
    covered = {cell for b in world.bodies for cell in b.cells(b.start)}
    init: list[Fact] = [("robot-at", cell_name(world.robot))]
    init += [("at", of[i].name, cell_name(b.start)) for i, b in enumerate(world.bodies)]
    init += [("gat", g, cell_name(b.start)) for i, b in enumerate(world.bodies)
             if (g := of[i].group)]
    init += [("clear", cell_name(c)) for c in free if c not in covered]
    init += [("adj", cell_name(c), cell_name((c[0] + d[0], c[1] + d[1])))
             for c in free for d in _DIRS if world.is_free_static((c[0] + d[0], c[1] + d[1]))]
    init += [("ok-" + p.schema,) + tuple(p.args()) for p in pushes]
    goals: set[Fact] = set()
    for i, b in enumerate(world.bodies):
        t = of[i]
        goals.add(("gat", t.group, cell_name(b.goal)) if t.group else
                  ("at", t.name, cell_name(b.goal)))
    goal = sorted(goals)
    if world.robot_goal is not None:
        goal.append(("robot-at", cell_name(world.robot_goal)))
    cells = set(free) | {b.start for b in world.bodies} | {b.goal for b in world.bodies}
    cells |= {c for p in pushes for m in p.moved for c in (m[1], m[2])}
    return StripsModel(tokens, sorted(cells), init, goal, pushes, chain, notes, cost)


def _schema_text(key: str, cost: str = "moves") -> str:
    """The action schema of one class ``push<m>-<k>[-flags]``."""
    m, k = (int(x) for x in key[4:].split("-")[:2])
    flags = key.split("-")[2] if key.count("-") == 2 else "p" * m
    params, pre, eff = ["?rf - cell", "?rt - cell"], ["(robot-at ?rf)"], \
        ["(not (robot-at ?rf))", "(robot-at ?rt)"]
    args = ["?rf", "?rt"]
    for i in range(1, m + 1):
        t, f, n = f"?t{i}", f"?f{i}", f"?n{i}"
        params += [f"{t} - token", f"{f} - cell", f"{n} - cell"]
        args += [t, f, n]
        pre.append(f"(at {t} {f})")
        eff += [f"(not (at {t} {f}))", f"(at {t} {n})"]
        if flags[i - 1] == "t":
            params.append(f"?g{i} - token")
            args.append(f"?g{i}")
            eff += [f"(not (gat ?g{i} {f}))", f"(gat ?g{i} {n})"]
    for j in range(1, k + 1):
        params += [f"?e{j} - cell"]
        pre.append(f"(clear ?e{j})")
        eff.append(f"(not (clear ?e{j}))")
    for j in range(1, k + 1):
        params += [f"?l{j} - cell"]
        eff.append(f"(clear ?l{j})")
    args += [f"?e{j}" for j in range(1, k + 1)] + [f"?l{j}" for j in range(1, k + 1)]
    pre.insert(0, f"(ok-{key} {' '.join(args)})")
    if cost == "pushes":
        eff.append("(increase (total-cost) 1)")
    return (f"  (:action {key}\n    :parameters ({' '.join(params)})\n"
            f"    :precondition (and {' '.join(pre)})\n    :effect (and {' '.join(eff)}))\n")


def _signature(key: str) -> str:
    """The static predicate's typed parameter list (the schema's own parameters)."""
    found = re.search(r":parameters \((.*)\)\n", _schema_text(key))
    assert found is not None  # every schema text has a parameter list
    return found.group(1)


def domain_text(model: StripsModel, name: str = "grid-push") -> str:
    keys = model.schemas()
    preds = ["(robot-at ?c - cell)", "(at ?t - token ?a - cell)", "(clear ?c - cell)",
             "(adj ?x - cell ?y - cell)"]
    if any(t.group for t in model.tokens):
        preds.append("(gat ?g - token ?a - cell)")
    preds += [f"(ok-{k} {_signature(k)})" for k in keys]
    costs = model.cost == "pushes"
    out = [f"(define (domain {name})",
           f"  (:requirements :strips :typing{' :action-costs' if costs else ''})",
           "  (:types cell token)", "  (:predicates", *(f"    {p}" for p in preds), "  )"]
    out += ["  (:functions (total-cost) - number)"] if costs else []
    out += ["  (:action walk\n    :parameters (?from - cell ?to - cell)\n"
            "    :precondition (and (adj ?from ?to) (robot-at ?from) (clear ?to))\n"
            "    :effect (and (not (robot-at ?from)) (robot-at ?to)))"]
    out += [_schema_text(k, model.cost).rstrip("\n") for k in keys]
    return "\n".join(out) + "\n)\n"


def problem_text(model: StripsModel, world: GridWorld, name: str = "world",
                 domain: str = "grid-push") -> str:
    head = [f"; grid-push world {world.name or world.source or ''}".rstrip(),
            f"; a push moves a line of up to {model.chain} "
            f"bod{'y' if model.chain == 1 else 'ies'}"] + [f"; {n}" for n in model.notes]
    for t in model.tokens:
        names = ", ".join(world.bodies[i].name for i in t.members)
        head.append(f"; token {t.name} = bod{'ies' if len(t.members) > 1 else 'y'} {names}"
                    + (f" (group {t.group})" if t.group else ""))
    tokens = [t.name for t in model.tokens] + sorted({t.group for t in model.tokens
                                                       if t.group})
    fact = lambda f: f"({' '.join(f)})"  # noqa: E731
    lines = head + [f"(define (problem {name})", f"  (:domain {domain})",
                    f"  (:objects {' '.join(cell_name(c) for c in model.cells)} - cell"
                    + (f"\n            {' '.join(tokens)} - token)" if tokens else ")"),
                    "  (:init"]
    lines += [f"    {fact(f)}" for f in model.init]
    lines += ["    (= (total-cost) 0)"] if model.cost == "pushes" else []
    lines += ["  )", "  (:goal (and " + " ".join(fact(g) for g in model.goal) + "))"]
    lines += ["  (:metric minimize (total-cost))"] if model.cost == "pushes" else []
    lines.append(")")
    return "\n".join(lines) + "\n"


def write_pddl(world: GridWorld, outdir: StrPath, name: str | None = None,
               cost: str = "moves") -> StripsModel:
    """Write ``outdir/domain.pddl`` and ``outdir/problem.pddl``; return the model."""
    from rearrange.io.files import write_text_atomic

    model = build_model(world, cost)
    pname = re.sub(r"[^a-z0-9-]+", "-", (name or world.name or "world").lower()).strip("-")
    outdir = Path(outdir)
    write_text_atomic(outdir / "domain.pddl", domain_text(model))
    write_text_atomic(outdir / "problem.pddl", problem_text(model, world, pname or "world"))
    return model


_CELL = re.compile(r"c(\d+)_(\d+)$")


def plan_to_moves(world: GridWorld, sas_plan_text: str, source: str = "sas_plan") -> str:
    """A Fast Downward plan (``(walk c1_2 c1_3)`` lines, ``;`` comments) -> LURD moves.

    Every action's first two arguments are the robot's cells before and after, so the
    letter is their difference; upper case for a push.  The move string is meant to be
    replayed by :func:`rearrange.check`, which is the judge of legality."""
    robot = world.robot
    moves: list[str] = []
    for ln, line in enumerate(sas_plan_text.splitlines(), 1):
        line = line.strip()
        if not line or line.startswith(";"):
            continue
        parts = line.strip("()").split()
        if len(parts) < 3 or not (parts[0] == "walk" or parts[0].startswith("push")):
            raise PlanError(source, f"line {ln}", f"not an action of the grid-push domain: {line}")
        cells = [m for m in (_CELL.match(p) for p in parts[1:3]) if m is not None]
        if len(cells) < 2:
            raise PlanError(source, f"line {ln}", f"expected two cell names: {line}")
        rf, rt = [(int(m.group(1)), int(m.group(2))) for m in cells]
        if rf != robot:
            raise PlanError(source, f"line {ln}", f"the robot is at {robot}, the action "
                            f"starts from {rf}")
        d = (rt[0] - rf[0], rt[1] - rf[1])
        if d not in LETTER:
            raise PlanError(source, f"line {ln}", f"{rf} -> {rt} is not a step")
        moves.append(LETTER[d].upper() if parts[0].startswith("push") else LETTER[d])
        robot = rt
    return "".join(moves)


def fast_downward_driver() -> str | None:
    """Path of the ``fast-downward.py`` driver bundled with the PyPI package
    ``up-fast-downward`` (found without importing it: its ``__init__`` needs the
    unified-planning library, the driver does not), or None when it is not installed."""
    spec = importlib.util.find_spec("up_fast_downward")
    if spec is None or not spec.submodule_search_locations:
        return None
    for loc in spec.submodule_search_locations:
        p = Path(loc) / "downward" / "fast-downward.py"
        if p.exists():
            return str(p)
    return None
