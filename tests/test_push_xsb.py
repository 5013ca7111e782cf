"""Sokoban XSB import: the reader, the conversion, the commands, and small levels solved."""
from __future__ import annotations

import argparse
import json
import re
from collections import deque
from pathlib import Path

import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

import rearrange
from rearrange import cli
from rearrange.commands import push_tools
from rearrange.errors import InstanceError
from rearrange.io.grid_push import load_grid_push
from rearrange.io.xsb import level_to_instance, parse_level_ranges, read_collection, \
    read_levels

DATA = Path(__file__).resolve().parents[1].parent / "shared" / "data" / "sokoban"
BOXOBAN = ["boxoban/unfiltered_train_000.txt", "boxoban/medium_train_000.txt"]


def _data(name):
    path = DATA / name
    if not path.exists():
        pytest.skip(f"shared Sokoban data not found at {path}")
    return path


def _count(rows, chars):
    return sum(ch in chars for row in rows for ch in row)


def _inside(world):
    """Every non-wall cell lies in the robot's region or in a sealed pocket holding a box or
    a goal (Microban 155 walls boxes in on their goals): the outside became wall."""
    H, W = world.shape
    seeds = [world.robot] + [b.start for b in world.bodies] + [b.goal for b in world.bodies]
    seen, queue = set(seeds), deque(seeds)
    while queue:
        r, c = queue.popleft()
        for cell in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1)):
            if world.is_free_static(cell) and cell not in seen:
                seen.add(cell)
                queue.append(cell)
    return seen == {(r, c) for r in range(H) for c in range(W) if not world.walls[r, c]}


def _check_level(title, rows, source, credit):
    data = level_to_instance(rows, title, note=credit, source=source)
    world = load_grid_push(json.loads(json.dumps(data)), source)  # survives a JSON round trip
    n = _count(rows, "$*")
    assert world.n == n == _count(rows, ".+*")
    if n:
        assert world.groups == (tuple(range(n)),)
    assert world.robot_goal is None and world.name == title
    assert credit in world.note
    assert _inside(world)
    return world


def test_microban_all_levels():
    path = _data("Microban.xsb")
    credit, levels = read_collection(path)
    assert len(levels) == 155
    assert [t for t, _ in levels] == [str(k) for k in range(1, 156)]
    assert credit.startswith("Microban (155 puzzles") and "David W. Skinner" in credit
    for title, rows in levels:
        _check_level(title, rows, str(path), credit)


@pytest.mark.parametrize("name", BOXOBAN)
def test_boxoban_first_levels(name):
    path = _data(name)
    credit, levels = read_collection(path)
    assert len(levels) == 1000 and "DeepMind" in credit
    assert [t for t, _ in levels[:3]] == ["0", "1", "2"]
    for title, rows in levels[:50]:
        world = _check_level(title, rows, str(path), credit)
        assert world.n == 4 and world.shape == (10, 10)


def test_crlf_file_and_header_author():
    path = _data("Microban_III.txt")
    credit, levels = read_collection(path)
    assert len(levels) == 101 and credit == "Microban III, by David W. Skinner"
    assert not any("\r" in row for _, rows in levels for row in rows)


def test_reader_on_titles_ragged_rows_and_outside(tmp_path):
    f = tmp_path / "x.xsb"
    f.write_text("; My set\n; Author: Someone\n\nTitle: first\n  ####\n###  #\n#@$ .#\n"
                 "######\n\nTitle: second\n#####\n#+$*#\n#####\n\n; third\n\n#####\n"
                 "#@* #\n#####\n")
    credit, levels = read_collection(f)
    assert credit == "My set, by Someone"
    assert [t for t, _ in levels] == ["first", "second", "third"]
    assert levels[0][1] == ["  ####", "###  #", "#@$ .#", "######"]
    d = level_to_instance(levels[0][1], "first")
    assert d["map"][0] == "######"  # the two cells outside the walls are walls now
    assert d["bodies"] == {"B1": [[2, 2]]} and d["goal_bodies"] == {"B1": [[2, 4]]}
    d = level_to_instance(levels[1][1], "second")  # player on a goal, box on a goal
    assert d["bodies"] == {"B1": [[1, 2]], "B2": [[1, 3]]}
    assert d["goal_bodies"] == {"B1": [[1, 1]], "B2": [[1, 3]]}
    world = load_grid_push(level_to_instance(levels[2][1], "third"), "t")
    assert rearrange.check(world, {"status": "solved", "moves": ""})  # already solved
    assert read_levels(f) == levels


def test_labelled_variant_keeps_the_row_major_assignment():
    rows = ["#######", "#@$ . #", "# $ . #", "#######"]
    d = level_to_instance(rows, "two", labelled=True)
    assert "interchangeable" not in d
    world = load_grid_push(d, "two")
    assert world.groups == ()
    assert [(b.name, b.start, b.goal) for b in world.bodies] == \
        [("B1", (1, 2), (1, 4)), ("B2", (2, 2), (2, 4))]


@pytest.mark.parametrize("rows,problem", [
    (["#####", "# $.#", "#####"], "no player"),
    (["######", "#@$.@#", "######"], "two players"),
    (["######", "#@$$.#", "######"], "2 box(es) but 1 goal"),
    (["#####", "#@$x#", "#####"], "unknown board character"),
])
def test_bad_levels(rows, problem):
    with pytest.raises(InstanceError, match=re.escape(problem)) as err:
        level_to_instance(rows, "7", source="set.xsb")
    assert err.value.source == "set.xsb" and err.value.where.startswith("level 7")


def test_level_ranges():
    assert parse_level_ranges("1-3,2,9", 10) == [0, 1, 2, 8]
    for bad in ("0-2", "5-11", "3-1", "x"):
        with pytest.raises(InstanceError, match="--levels"):
            parse_level_ranges(bad, 10)


def test_small_microban_levels_solve_and_replay():
    path = _data("Microban.xsb")
    credit, levels = read_collection(path)
    worlds = [load_grid_push(level_to_instance(r, t, note=credit), str(path)) for t, r in levels]
    smallest = sorted(worlds, key=lambda w: (w.n, w.walls.size, w.name))[:6]
    solved = 0
    for w in smallest:
        for method in ("basic", None):
            result = rearrange.solve(w, method, time_limit=20)
            if result:
                report = rearrange.check(w, result)
                assert report, (w.name, method, report)
                solved += method == "basic"
    assert solved >= 2


# ------------------------------------------------------------------------ commands

def _main(argv, monkeypatch):
    if "rearrange.commands.push_tools" not in cli.COMMAND_MODULES:
        monkeypatch.setattr(cli, "COMMAND_MODULES",
                            cli.COMMAND_MODULES + ["rearrange.commands.push_tools"])
    return cli.main(argv)


def test_import_xsb_command(tmp_path, monkeypatch, capsys):
    path = _data("Microban.xsb")
    out = tmp_path / "out"
    assert _main(["import-xsb", str(path), str(out), "--levels", "1-3,10"], monkeypatch) == 0
    assert sorted(p.name for p in out.iterdir()) == \
        ["microban_001.json", "microban_002.json", "microban_003.json", "microban_010.json"]
    assert "imported 4 level(s)" in capsys.readouterr().out
    world = rearrange.load(out / "microban_010.json")
    assert world.name == "10" and len(world.groups) == 1
    assert _main(["import-xsb", str(path), str(tmp_path / "lab"), "--labelled", "--levels",
                  "2"], monkeypatch) == 0
    assert rearrange.load(tmp_path / "lab" / "microban_002.json").groups == ()


def test_import_xsb_bad_level_writes_nothing(tmp_path, monkeypatch, capsys):
    f = tmp_path / "bad.xsb"
    f.write_text("; 1\n\n#####\n#@$.#\n#####\n\n; 2\n\n#####\n#@$ #\n#####\n")
    assert _main(["import-xsb", str(f), str(tmp_path / "out")], monkeypatch) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "level 2" in err and "goal" in err
    assert not (tmp_path / "out").exists()
    assert _main(["import-xsb", str(f), str(tmp_path / "out"), "--levels", "3"],
                 monkeypatch) == 2


def test_precedence_command(tmp_path, monkeypatch, capsys):
    from rearrange.io import write_json_atomic

    inst = tmp_path / "corridor.json"
    write_json_atomic(inst, {"kind": "grid-push",
                             "map": ["#######", "#@AB  #", "#######"],
                             "goal": ["#######", "#   AB#", "#######"]})
    dot, png = tmp_path / "g.dot", tmp_path / "g.png"
    assert _main(["precedence", str(inst), "--dot", str(dot), "--png", str(png)],
                 monkeypatch) == 0
    out = capsys.readouterr().out.splitlines()
    # A stands where the robot must be to push B (A -> B, initial test); A at its goal
    # stands on B's path (B -> A, goal test): a 2-cycle, so the corridor is not linear
    assert out[0] == "A -> B: B cannot reach its goal while A stands at its start"
    assert out[1].startswith("B -> A: B cannot reach its goal while A stands at its goal")
    assert out[2] == "nodes: 2  edges: 2  cycles: yes (A->B->A)"
    text = dot.read_text()
    assert '"A" -> "B"' in text and '"B" -> "A"' in text and png.stat().st_size > 1000
    assert _main(["precedence", str(inst), "--png", str(tmp_path / "g.bmp")], monkeypatch) == 2


def test_shortest_cycles_are_canonical():
    import networkx as nx

    g = nx.DiGraph([("C", "A"), ("A", "B"), ("B", "C"), ("D", "E"), ("E", "D"), ("B", "A")])
    assert push_tools.shortest_cycles(g) == [["A", "B"], ["D", "E"]]
    assert push_tools.shortest_cycles(nx.DiGraph([("A", "B"), ("B", "C"), ("C", "A")])) == \
        [["A", "B", "C"]]
    assert push_tools.shortest_cycles(nx.DiGraph([("A", "B")])) == []


def test_register_builds_its_own_parser():
    parser = argparse.ArgumentParser()
    push_tools.register(parser.add_subparsers(dest="command"), [])
    args = parser.parse_args(["precedence", "x.json", "--jobs", "2"])
    assert args.jobs == 2 and args.func is push_tools.cmd_precedence


@st.composite
def random_levels(draw):
    """A walled random level: one player, as many boxes as goals, ragged right edges."""
    h, w = draw(st.integers(1, 5)), draw(st.integers(2, 7))
    inner = [[draw(st.sampled_from("  #")) for _ in range(w)] for _ in range(h)]
    cells = [(r, c) for r in range(h) for c in range(w)]
    picks = draw(st.permutations(cells))
    k = draw(st.integers(0, max(0, (len(cells) - 1) // 2)))
    player, boxes, goals = picks[0], picks[1:1 + k], picks[1 + k:1 + 2 * k]
    for r, c in boxes:
        inner[r][c] = "$"
    for r, c in goals:
        inner[r][c] = "."
    inner[player[0]][player[1]] = "@"
    if draw(st.booleans()) and boxes:  # a box already on a goal
        r, c = boxes[0]
        inner[r][c] = "*"
        inner[goals[0][0]][goals[0][1]] = " "
    rows = ["#" * (w + 2)] + ["#" + "".join(row) + "#" for row in inner] + ["#" * (w + 2)]
    cut = draw(st.integers(0, 1))  # a ragged last row, padded by the reader
    return rows[:-1] + [rows[-1][:len(rows[-1]) - cut]]


@settings(max_examples=80, deadline=None)
@given(random_levels(), st.booleans())
def test_random_levels_convert_and_load(rows, labelled):
    data = level_to_instance(rows, "r", labelled=labelled)
    world = load_grid_push(data, "random")
    padded = [r.ljust(max(map(len, rows))) for r in rows]
    boxes = [(r, c) for r, row in enumerate(padded) for c, ch in enumerate(row) if ch in "$*"]
    goals = [(r, c) for r, row in enumerate(padded) for c, ch in enumerate(row) if ch in ".+*"]
    # B1..Bn in row-major order (the loader lists bodies by name: B1, B10, B2, ...)
    assert {b.name: b.start for b in world.bodies} == {f"B{k + 1}": x for k, x in enumerate(boxes)}
    assert {b.name: b.goal for b in world.bodies} == {f"B{k + 1}": x for k, x in enumerate(goals)}
    assert world.robot == next((r, c) for r, row in enumerate(padded)
                               for c, ch in enumerate(row) if ch in "@+")
    assert all(world.walls[r, c] for r, row in enumerate(padded) for c, ch in enumerate(row)
               if ch == "#")
    assert world.groups == (() if labelled or not boxes else (tuple(range(len(boxes))),))
    assert len(world.bodies) == len(boxes)
    assert _inside(world)
