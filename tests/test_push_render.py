"""Figures, animations and precedence drawings of grid-push worlds and plans."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import networkx as nx
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st
from PIL import Image

import rearrange
from rearrange.errors import InstanceError, PlanError
from rearrange.io.grid_push import load_grid_push, to_dict
from rearrange.render.grid import choose_steps, render_grid
from rearrange.render.frames import frame_indices
from rearrange.render.grid_plan import Step, replay_plan
from rearrange.render.precedence import edge_kind, precedence_figure, to_dot
from rearrange.solver.push.precedence import maximal_precedence_graph

ROOT = Path(__file__).resolve().parents[1]

#: an ε-linear problem (B and A are in the way; ELPLAN perturbs them first)
TWO_ROOMS = {
    "kind": "grid-push", "name": "two rooms",
    "map": ["##############",
            "#@     #     #",
            "#  AA  #  CC #",
            "#   A     C  #",
            "#      B     #",
            "#     BB  DD #",
            "#            #",
            "##############"],
    "goal": ["##############",
             "#      #     #",
             "# CC   #  AA #",
             "# C        A #",
             "#   B        #",
             "#  BB  DD  @ #",
             "#            #",
             "##############"]}

SMALL = {"kind": "grid-push",
         "map": ["#######", "#@ A  #", "#  B  #", "#######"],
         "goal": ["#######", "#    A#", "#   B #", "#######"]}


@pytest.fixture(scope="module")
def two_rooms():
    world = load_grid_push(TWO_ROOMS, "two_rooms")
    result = rearrange.solve(world, time_limit=60)
    assert result, result.plan.get("evidence")
    plan = rearrange.plan_to_dict(world, result)
    assert rearrange.check(world, plan)
    return world, plan


@pytest.fixture(scope="module")
def small_basic():
    world = load_grid_push(SMALL, "small")
    result = rearrange.solve(world, "basic", time_limit=20)
    assert result
    plan = rearrange.plan_to_dict(world, result)
    assert rearrange.check(world, plan)
    return world, plan


def _is_image(path, fmt):
    with Image.open(path) as im:
        im.load()
        return im.format == fmt and im.size[0] > 50 and im.size[1] > 50


@pytest.mark.parametrize("view", [None, "steps", "final", "world"])
def test_png_views_are_images(two_rooms, tmp_path, view):
    world, plan = two_rooms
    out = render_grid(world, plan, tmp_path / "x.png", view=view)
    assert _is_image(out, "PNG")
    assert [p.name for p in tmp_path.iterdir()] == ["x.png"]  # no temporary left behind


def test_world_without_plan(tmp_path):
    world = load_grid_push(SMALL, "small")
    assert _is_image(render_grid(world, None, tmp_path / "w.png"), "PNG")
    text = render_grid(world, None, tmp_path / "w.svg").read_text()
    assert text.lstrip().startswith("<?xml") and "<svg" in text


def test_steps_figure_is_wider_than_the_final_view(two_rooms, tmp_path):
    world, plan = two_rooms
    with Image.open(render_grid(world, plan, tmp_path / "s.png")) as steps, \
            Image.open(render_grid(world, plan, tmp_path / "f.png", view="final")) as final:
        assert steps.size[0] * steps.size[1] > 3 * final.size[0] * final.size[1]


def test_svg_steps(two_rooms, tmp_path):
    world, plan = two_rooms
    text = render_grid(world, plan, tmp_path / "s.svg").read_text()
    assert "<svg" in text


def test_gif_has_a_frame_per_move(two_rooms, tmp_path):
    world, plan = two_rooms
    out = render_grid(world, plan, tmp_path / "a.gif")
    with Image.open(out) as im:
        assert im.format == "GIF"
        assert im.n_frames == len(plan["moves"]) + 1 <= 300
        first = im.convert("RGB").tobytes()
        im.seek(im.n_frames - 1)
        assert im.convert("RGB").tobytes() != first


def test_long_plan_gif_is_thinned(tmp_path):
    world = load_grid_push(SMALL, "small")
    moves = "d" + "rl" * 200  # 401 moves, walking only
    out = render_grid(world, {"status": "unknown", "moves": moves}, tmp_path / "long.gif",
                      max_frames=120)
    with Image.open(out) as im:
        assert 2 <= im.n_frames <= 120


@settings(max_examples=60, deadline=None)
@given(st.integers(0, 2000), st.integers(2, 400))
def test_frame_indices_keep_first_and_last(n, max_frames):
    ks = frame_indices(n + 1, max_frames)  # the configurations of an n-move plan
    assert ks[0] == 0 and ks[-1] == n
    assert ks == sorted(set(ks))
    assert len(ks) <= max_frames
    if n + 1 <= max_frames:
        assert ks == list(range(n + 1))


def test_composite_plan_splits_into_one_step_per_pushed_body(small_basic, tmp_path):
    world, plan = small_basic
    assert [s["kind"] for s in plan["segments"]] == ["composite"]
    tl = replay_plan(world, plan)
    assert tl.steps[0].start == 0 and tl.steps[-1].end == len(tl.letters)
    assert all(a.end == b.start for a, b in zip(tl.steps, tl.steps[1:]))
    for s in tl.steps:
        moved = [world.bodies[i].name for i in tl.moved_bodies(s)]
        assert moved == ([] if s.kind == "walk" else [s.body])
    assert {s.body for s in tl.steps if s.kind == "push"} == {"A", "B"}
    assert _is_image(render_grid(world, plan, tmp_path / "c.png"), "PNG")


def test_perturbation_steps_are_kept_in_order(two_rooms):
    world, plan = two_rooms
    tl = replay_plan(world, plan)
    assert [s.kind for s in tl.steps] == [s["kind"] for s in plan["segments"]]
    assert [s.title.split(". ")[1] for s in tl.steps] == \
        [f"{s['kind']} {s['body']}" for s in plan["segments"]]
    assert tl.reached_goal


def test_choose_steps_keeps_perturbations_first_and_last():
    steps = [Step(k + 1, "perturb" if k in (3, 17) else "push", "A", k, k + 1)
             for k in range(30)]
    chosen = choose_steps(steps, 8)
    numbers = [s.number for s, _ in chosen]
    assert len(chosen) <= 8 and numbers == sorted(numbers)
    assert {1, 4, 18, 30} <= set(numbers)
    assert all(omitted == (prev + 1 != s.number)
               for (s, omitted), prev in zip(chosen[1:], numbers))
    assert choose_steps(steps[:5], 8) == [(s, False) for s in steps[:5]]


def test_illegal_move_raises_plan_error_naming_the_step(tmp_path):
    world = load_grid_push(SMALL, "small")
    for out in ("bad.png", "bad.gif"):
        with pytest.raises(PlanError, match=r"step 2 \('u'\).*wall"):  # r, push A, wall
            render_grid(world, {"status": "solved", "moves": "rRu"}, tmp_path / out)
        # the second 'r' walks into A: a step into a body must be written as a push
        with pytest.raises(PlanError, match=r"step 1 \('r'\)"):
            render_grid(world, {"status": "solved", "moves": "rrR"}, tmp_path / out)
    assert list(tmp_path.iterdir()) == []


def test_segments_must_add_up_to_the_moves(small_basic, tmp_path):
    world, plan = small_basic
    bad = dict(plan, segments=[{"kind": "push", "body": "A", "moves": plan["moves"][:-1]}])
    with pytest.raises(PlanError, match="segments"):
        render_grid(world, bad, tmp_path / "x.png")
    with pytest.raises(PlanError, match="no moves"):
        render_grid(world, {"status": "unknown", "moves": None}, tmp_path / "x.png")


def test_unknown_suffix_and_view(tmp_path):
    world = load_grid_push(SMALL, "small")
    with pytest.raises(InstanceError, match="unknown output type"):
        render_grid(world, None, tmp_path / "x.bmp")
    with pytest.raises(InstanceError, match="unknown view"):
        render_grid(world, None, tmp_path / "x.png", view="sideways")
    assert list(tmp_path.iterdir()) == []


def test_adapter_and_cli_render(two_rooms, tmp_path):
    from rearrange.io import write_json_atomic
    from rearrange.systems import push

    world, plan = two_rooms
    assert _is_image(push.render(world, plan, tmp_path / "a.png"), "PNG")
    write_json_atomic(tmp_path / "inst.json", to_dict(world))
    write_json_atomic(tmp_path / "plan.json", plan)
    run = subprocess.run([sys.executable, "-m", "rearrange", "render", str(tmp_path / "inst.json"),
                          str(tmp_path / "plan.json"), "--out", str(tmp_path / "cli.gif")],
                         cwd=ROOT, capture_output=True, text=True)
    assert run.returncode == 0, run.stderr
    with Image.open(tmp_path / "cli.gif") as im:
        assert im.n_frames > 10


# ------------------------------------------------------------------ precedence drawings

def _graph():
    g = nx.DiGraph()
    g.add_nodes_from(["A", "B", "C", 'D"q'])
    g.add_edge("A", "B", reasons=[{"test": "initial", "frozen": "A", "at": "start",
                                   "pushed": "B"}])
    g.add_edge("B", "A", reasons=[{"test": "goal", "frozen": "A", "at": "goal", "pushed": "B"}])
    g.add_edge("C", 'D"q', reasons=[{"test": "initial", "frozen": "C", "at": "start",
                                     "pushed": 'D"q'},
                                    {"test": "goal", "frozen": 'D"q', "at": "goal",
                                     "pushed": "C"}])
    return g


def test_dot_text_names_every_edge_and_reason():
    g = _graph()
    dot = to_dot(g)
    assert dot.startswith("digraph precedence {") and dot.rstrip().endswith("}")
    for u, v in g.edges:
        line = next(ln for ln in dot.splitlines() if ln.strip().startswith(
            '"%s" -> "%s"' % (u.replace('"', '\\"'), v.replace('"', '\\"'))))
        for r in g[u][v]["reasons"]:
            assert f"{r['test']}: " in line
    assert [edge_kind(g, u, v) for u, v in g.edges] == ["initial", "goal", "both"]


def test_dot_of_a_solver_graph(two_rooms):
    world, _ = two_rooms
    g = maximal_precedence_graph(world)
    assert g.number_of_edges() > 0
    dot = to_dot(g)
    assert sum("->" in ln for ln in dot.splitlines()) == g.number_of_edges()


@pytest.mark.parametrize("suffix,fmt", [(".png", "PNG"), (".svg", None)])
def test_precedence_figure(tmp_path, suffix, fmt):
    out = precedence_figure(_graph(), tmp_path / f"g{suffix}")
    if fmt:
        assert _is_image(out, fmt)
    else:
        assert "<svg" in out.read_text()
    with pytest.raises(InstanceError):
        precedence_figure(_graph(), tmp_path / "g.gif")
    empty = precedence_figure(nx.DiGraph(), tmp_path / "e.png")
    assert _is_image(empty, "PNG")


@st.composite
def random_walks(draw):
    """A random legal move sequence in SMALL's world (walks and pushes)."""
    from rearrange.geometry.grid import IllegalMove, apply_move

    world = load_grid_push(SMALL, "small")
    config, moves = world.start, []
    for letter in draw(st.lists(st.sampled_from("lurdLURD"), max_size=40)):
        try:
            config = apply_move(world, config, letter)
        except IllegalMove:
            continue
        moves.append(letter)
    return world, "".join(moves)


@settings(max_examples=40, deadline=None)
@given(random_walks())
def test_split_steps_tile_the_plan_and_push_one_body_each(walk):
    world, moves = walk
    tl = replay_plan(world, {"status": "unknown", "moves": moves})
    assert len(tl.configs) == len(moves) + 1
    assert [s.number for s in tl.steps] == list(range(1, len(tl.steps) + 1))
    bounds = [(s.start, s.end) for s in tl.steps]
    assert all(a < b for a, b in bounds)
    if bounds:
        assert [a for a, _ in bounds] == [0] + [b for _, b in bounds[:-1]]
        assert bounds[-1][1] == len(moves)
    else:
        assert moves == ""
    for s in tl.steps:
        moved = [world.bodies[i].name for i in tl.moved_bodies(s)]
        assert moved == ([] if s.kind == "walk" else [s.body])
        walks = sum(ch.islower() for ch in tl.letters[s.start:s.end])
        assert sum(len(run) - 1 for run in tl.transit_paths(s)) == walks
    assert sum(s.kind == "walk" for s in tl.steps) <= 1  # only a trailing walk stands alone
