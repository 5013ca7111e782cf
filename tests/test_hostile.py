"""Hostile but honest input: one regression test per way a malformed instance or plan used
to fool ``check``, exhaust memory, or end in a traceback.  Every command runs in process
(``rearrange.cli.main``); bad input must be exit 2 with exactly one stderr line naming the
file, and nothing written."""
import copy
import json
import os
from pathlib import Path

import pytest
from hypothesis import given
from hypothesis import strategies as st

import rearrange
from rearrange.cli import main

ROOT = Path(__file__).resolve().parent.parent
INST = ROOT / "instances"
DOORWAY = INST / "multirobot" / "doorway.json"
P2 = INST / "push" / "p2_linear.json"
TINY = INST / "pebble" / "tiny.json"


def run(capsys, *argv):
    code = main([str(a) for a in argv])
    out, err = capsys.readouterr()
    return code, out, err


def bad_input(capsys, *argv, names, field=None):
    """The command is exit 2, one stderr line naming ``names`` (and ``field``)."""
    code, out, err = run(capsys, *argv)
    lines = err.strip().splitlines()
    assert code == 2, (code, out, err)
    assert len(lines) == 1, err
    assert str(names) in lines[0], lines[0]
    if field is not None:
        assert field in lines[0], lines[0]
    assert "Traceback" not in err
    return lines[0]


def write(tmp_path, name, data):
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else json.dumps(data), encoding="utf-8")
    return p


def data_of(path):
    return json.loads(Path(path).read_text())


def solved_plan(instance, folder):
    """The plan ``solve`` writes for ``instance``, replayed valid by ``check`` first."""
    out = folder / "plan.json"
    assert main(["solve", str(instance), "--out", str(out), "--quiet"]) == 0
    assert main(["check", str(instance), str(out)]) == 0
    return data_of(out)


@pytest.fixture(scope="module")
def doorway_plan(tmp_path_factory):
    return solved_plan(DOORWAY, tmp_path_factory.mktemp("door"))


@pytest.fixture(scope="module")
def push_plan(tmp_path_factory):
    return solved_plan(P2, tmp_path_factory.mktemp("push"))


# ------------------------------------------------------------ check is the ground truth

def test_nan_waypoint_cannot_teleport_through_a_wall(tmp_path, capsys, doorway_plan):
    plan = copy.deepcopy(doorway_plan)
    x, y = plan["robots_start"][1]
    plan["steps"].insert(0, {"type": "transit", "robot": 1,
                             "path": [[x, y], [float("nan"), float("nan")], [x, y]]})
    p = write(tmp_path, "plan.json", json.dumps(plan))  # json writes NaN
    bad_input(capsys, "check", DOORWAY, p, names=p, field="field 'steps[0].path[1][0]'")


def test_nan_robot_start_is_refused(tmp_path, capsys, doorway_plan):
    plan = copy.deepcopy(doorway_plan)
    plan["robots_start"][0] = [float("nan"), float("nan")]
    p = write(tmp_path, "plan.json", json.dumps(plan))
    bad_input(capsys, "check", DOORWAY, p, names=p, field="robots_start[0][0]")
    inst = data_of(DOORWAY)
    inst["robots"]["start"][0] = [float("inf"), 3]
    i = write(tmp_path, "inst.json", json.dumps(inst))
    bad_input(capsys, "solve", i, names=i, field="robots.start[0][0]")


SEALED = {"kind": "multirobot-boxes", "workspace": [0, 0, 10, 6],
          "obstacles": [[3, 0, 4, 6]],  # a full-height wall: the right side is sealed off
          "object": {"size": [1, 1], "start": [5, 2], "goal": [7, 2]},
          "robots": {"size": [1, 1], "count": 1, "start": [[1, 2]]}}


def test_a_plan_cannot_choose_the_starts_the_instance_fixes(tmp_path, capsys):
    inst = write(tmp_path, "sealed.json", SEALED)
    code, out, _ = run(capsys, "solve", inst, "--quiet")
    assert code == 1 and "infeasible" in out
    plan = {"status": "solved", "kind": "multirobot-boxes", "placement": "chosen",
            "robots_start": [[4, 2]],
            "steps": [{"type": "push", "robot": 0, "object_to": [6, 2]},
                      {"type": "push", "robot": 0, "object_to": [7, 2]}]}
    p = write(tmp_path, "plan.json", plan)
    code, out, _ = run(capsys, "check", inst, p)
    assert code == 1 and "differs from the instance's starts" in out
    # with the starts left open the same pushes are a plan (the checker is not just "no")
    free = copy.deepcopy(SEALED)
    del free["robots"]["start"]
    f = write(tmp_path, "free.json", free)
    assert run(capsys, "check", f, p)[0] == 0
    # a plan may not bring more robots than the instance has
    plan2 = dict(plan, robots_start=[[4, 2], [8, 4]])
    assert run(capsys, "check", f, write(tmp_path, "p2.json", plan2))[0] == 1


def _slit(tol):
    return {"kind": "multirobot-boxes", "workspace": [0, 0, 10, 5], "tolerance": tol,
            "obstacles": [[4, 0, 5, 2], [4, 2.2, 5, 5]],      # a slit 0.2 wide
            "object": {"size": [1, 1], "start": [7, 3], "goal": [7, 3]},
            "robots": {"size": [1, 1], "start": [[1, 2]]}}


@pytest.mark.parametrize("tol", [1e-6, 0.05, 0.1])
def test_tolerance_does_not_shrink_a_robot_through_a_slit(tmp_path, capsys, tol):
    inst = write(tmp_path, "slit.json", _slit(tol))
    plan = {"status": "solved", "robots_start": [[1, 2]],
            "steps": [{"type": "transit", "robot": 0, "path": [[1, 2], [6, 2]]}]}
    code, out, _ = run(capsys, "check", inst, write(tmp_path, "p.json", plan))
    assert code == 1 and "collides" in out


@pytest.mark.parametrize("tol", [1e-6, 0.05, 0.1])
def test_solve_and_check_share_the_tolerance(tmp_path, capsys, tol):
    inst = data_of(DOORWAY)
    inst["tolerance"] = tol
    i = write(tmp_path, "door.json", inst)
    out = tmp_path / "plan.json"
    assert run(capsys, "solve", i, "--out", out, "--quiet")[0] == 0
    code, text, _ = run(capsys, "check", i, out)
    assert code == 0 and text.strip() == "valid"


@pytest.mark.parametrize("tol,field", [(1e-300, "tolerance"), (0.5, "tolerance"),
                                        (0, "tolerance")])
def test_tolerance_out_of_range_is_refused(tmp_path, capsys, tol, field):
    inst = data_of(DOORWAY)
    inst["tolerance"] = tol
    i = write(tmp_path, "door.json", inst)
    bad_input(capsys, "solve", i, names=i, field=f"field '{field}'")


def test_sizes_below_the_tolerance_grid_are_refused(tmp_path, capsys):
    inst = data_of(DOORWAY)
    inst["tolerance"] = 0.1
    inst["obstacles"].append([10, 6, 10.5, 7])          # a side of 0.5 < 10 tolerances
    i = write(tmp_path, "door.json", inst)
    bad_input(capsys, "solve", i, names=i, field="field 'obstacles[2]'")


@pytest.mark.parametrize("kind", ["push", "multirobot"])
def test_status_rule_is_one_for_every_system(tmp_path, capsys, kind, push_plan,
                                             doorway_plan):
    inst, plan = (P2, push_plan) if kind == "push" else (DOORWAY, doorway_plan)
    assert run(capsys, "check", inst, write(tmp_path, "ok.json", plan))[0] == 0
    for status in ("limit", "infeasible", "unknown"):
        p = write(tmp_path, "p.json", dict(plan, status=status))
        code, out, _ = run(capsys, "check", inst, p)
        assert code == 1 and f"status '{status}'" in out
    replayable = "moves" if kind == "push" else "steps"
    missing = {k: v for k, v in plan.items() if k != replayable}
    p = write(tmp_path, "m.json", missing)
    bad_input(capsys, "check", inst, p, names=p, field=f"field '{replayable}'")
    p = write(tmp_path, "s.json", dict(plan, status="won"))
    bad_input(capsys, "check", inst, p, names=p, field="field 'status'")


def test_pebble_status_rule(tmp_path, capsys):
    plan = {"status": "limit", "actions": []}
    code, out, _ = run(capsys, "check", TINY, write(tmp_path, "p.json", plan))
    assert code == 1 and "status 'limit'" in out
    p = write(tmp_path, "q.json", {"status": "solved"})
    bad_input(capsys, "check", TINY, p, names=p, field="field 'actions'")


# ------------------------------------------------------------ memory bounded by the input

@pytest.mark.parametrize("moves", ["2000000000r", "999999999999r", "1" * 5000 + "r",
                                   "600000r600000l"])
def test_run_length_counts_are_bounded(tmp_path, capsys, moves):
    p = write(tmp_path, "p.json", {"status": "solved", "moves": moves})
    line = bad_input(capsys, "check", P2, p, names=p, field="field 'moves'")
    assert "more than the limit of 1000000 steps" in line  # counted, never expanded


def _pebble(**changes):
    d = data_of(TINY)
    for path, value in changes.items():
        node = d
        keys = path.split(".")
        for k in keys[:-1]:
            node = node[k]
        node[keys[-1]] = value
    return d


@pytest.mark.parametrize("path,value,field", [
    ("margin", 1e-6, "field 'margin'"),
    ("poses", {"count": 1000000, "seed": 0}, "field 'poses.count'"),
    ("approach_angles", list(range(1000)), "field 'approach_angles'"),
    ("roadmap.transit_samples", 1e7, "field 'roadmap.transit_samples'"),
    ("poses", {"count": 4, "seed": -1}, "field 'poses.seed'"),
    ("roadmap.seed", None, "field 'roadmap.seed'"),
    ("obstacles", 5, "field 'obstacles'"),
    ("arm.links", [0, 0, 0], "field 'arm.links[0]'"),
    ("disc_radius", float("nan"), "field 'disc_radius'"),
    ("safe", [60, "x", 60], "field 'safe[1]'"),
    ("shelf.interior", [0, 0, 1e308 * 10, 1], "field 'shelf.interior[2]'"),
    ("colour", "red", "field 'colour'"),  # misspelled or unknown fields are refused
])
def test_pebble_fields_are_bounded_and_typed(tmp_path, capsys, path, value, field):
    i = write(tmp_path, "inst.json", json.dumps(_pebble(**{path: value})))
    bad_input(capsys, "roadmap", i, "--cache", tmp_path / "cache", names=i, field=field)
    assert not (tmp_path / "cache").exists()  # refused before any roadmap work


def test_multirobot_count_is_bounded(tmp_path, capsys):
    inst = data_of(DOORWAY)
    del inst["robots"]["start"]
    inst["robots"]["count"] = 1000000000
    i = write(tmp_path, "inst.json", inst)
    bad_input(capsys, "solve", i, names=i, field="field 'robots.count'")


@pytest.mark.parametrize("cmd", ["solve", "robots", "render"])
def test_a_decomposition_too_large_is_refused_before_it_starts(tmp_path, capsys, cmd):
    """40 boxes at arbitrary coordinates: 228,435 strata of 27,889-cell robot grids."""
    import random

    rng = random.Random(3)
    obstacles = []
    for _ in range(40):
        x, y = rng.uniform(1, 28), rng.uniform(1, 18)
        obstacles.append([round(x, 6), round(y, 6), round(x + rng.uniform(0.3, 1.7), 6),
                          round(y + rng.uniform(0.3, 1.7), 6)])
    i = write(tmp_path, "float40.json", {
        "kind": "multirobot-boxes", "workspace": [0, 0, 30, 20], "obstacles": obstacles,
        "object": {"size": [1, 1], "start": [0, 0], "goal": [29, 19]},
        "robots": {"size": [0.7, 0.7], "count": 3}})
    out = tmp_path / ("t.png" if cmd == "render" else "s.json")
    argv = {"solve": ["solve", i, "--out", out], "robots": ["robots", i, "--min"],
            "render": ["render", i, "--view", "tiling", "--out", out]}[cmd]
    bad_input(capsys, *argv, names=i, field="field 'obstacles'")
    assert not out.exists()


def test_a_decomposition_with_a_tiny_grid_cache_is_the_same(monkeypatch):
    """The robot grids a decomposition keeps are bounded; one that recomputes them after
    evicting every one is the same decomposition."""
    import rearrange.geometry.boxes_decomposition as bd

    world = rearrange.load(INST / "multirobot" / "fig5_4_6_9.json")
    pts = [world.units.point(world.object_start), world.units.point(world.object_goal)]
    full = bd.Decomposition(world.units, pts)
    monkeypatch.setattr(bd, "GRID_CACHE_BYTES", 1)
    tiny = bd.Decomposition(world.units, pts)
    assert len(tiny._grids) == 1 and len(full._grids) > 1
    assert [(s.index, s.ncomp, s.ec, s.ec_comp) for s in tiny.strata] == \
        [(s.index, s.ncomp, s.ec, s.ec_comp) for s in full.strata]
    assert [(i.low, i.high, i.relation, i.pushers) for i in tiny.incidences] == \
        [(i.low, i.high, i.relation, i.pushers) for i in full.incidences]


def test_an_animation_of_a_long_valid_plan_has_a_bounded_number_of_frames(
        tmp_path, capsys, doorway_plan):
    """A robot that steps back and forth 3,000 times: a valid plan, drawn in at most
    240 frames (every frame is held until the file is written)."""
    from PIL import Image

    plan = copy.deepcopy(doorway_plan)
    x, y = plan["robots_start"][1]
    plan["steps"].insert(0, {"type": "transit", "robot": 1,
                             "path": [[x, y], [x, y + 0.5]] * 1500 + [[x, y]]})
    p = write(tmp_path, "long.json", plan)
    assert run(capsys, "check", DOORWAY, p)[0] == 0
    out = tmp_path / "long.gif"
    assert run(capsys, "render", DOORWAY, p, "--out", out)[0] == 0
    with Image.open(out) as im:
        assert im.n_frames <= 240


def test_pebble_waypoint_jump_is_bounded(tmp_path, capsys):
    q = [1.0471975511965976, -2.6179938779914944, 1.0471975511965976]
    plan = {"status": "solved", "actions": [
        {"reach": [q, [1e4, 0, 0]], "transfer": [[1e4, 0, 0]], "retract": [[1e4, 0, 0], q]}]}
    p = write(tmp_path, "p.json", plan)
    bad_input(capsys, "check", TINY, p, names=p, field="field 'actions[0].reach[1][0]'")
    far = [6.9, -6.9, 6.9]
    plan["actions"] = [{"reach": [q, far] * 2000, "transfer": [far], "retract": [far, q]}]
    p = write(tmp_path, "p.json", plan)
    bad_input(capsys, "check", TINY, p, names=p, field="collision checks")


def test_render_grid_size_is_bounded(tmp_path, capsys):
    n = 250
    rows = ["#" * n] + ["#" + " " * (n - 2) + "#" for _ in range(n - 2)] + ["#" * n]
    m = list(rows)
    m[1] = "#@A" + m[1][3:]
    g = list(rows)
    g[1] = "# A" + g[1][3:]
    i = write(tmp_path, "big.json", {"kind": "grid-push", "map": m, "goal": g})
    out = tmp_path / "big.png"
    bad_input(capsys, "render", i, "--out", out, names=i, field="field 'map'")
    assert not out.exists()


# ------------------------------------------------------------ outputs checked first

@pytest.mark.parametrize("name", ["x.bmp", "noext", "x.json"])
def test_render_refuses_unknown_suffixes(tmp_path, capsys, name):
    out = tmp_path / name
    bad_input(capsys, "render", P2, "--out", out, names=out)
    assert not out.exists()


def test_solve_out_is_checked_before_the_search(tmp_path, capsys):
    d = tmp_path / "dir"
    d.mkdir()
    f = tmp_path / "file"
    f.write_text("x")
    for out in (d, f / "plan.json"):
        code, stdout, err = run(capsys, "solve", P2, "--out", out)
        assert code == 2 and str(out) in err and err.count("\n") == 1
        assert "status" not in stdout          # no search ran
    bad_input(capsys, "solve", P2, "--animate", tmp_path / "a.bmp", names="a.bmp")


def test_render_with_a_plan_check_rejects_names_the_plan(tmp_path, capsys, push_plan):
    p = write(tmp_path, "p.json", dict(push_plan, moves="lllll"))
    out = tmp_path / "x.png"
    bad_input(capsys, "render", P2, p, "--out", out, names=p, field="not a valid plan")
    assert not out.exists()
    q = write(tmp_path, "q.json", dict(push_plan, moves=7))
    bad_input(capsys, "render", P2, q, "--out", out, names=q, field="field 'moves'")
    # valid moves, but segments (which only the drawing reads) that do not add up to them
    segments = copy.deepcopy(push_plan["segments"])
    segments[-1] = {}
    r = write(tmp_path, "r.json", dict(push_plan, segments=segments))
    assert run(capsys, "check", P2, r)[0] == 0
    bad_input(capsys, "render", P2, r, "--out", out, names=r, field="field 'segments'")
    assert not out.exists()


def test_no_numpy_warnings_before_the_error_line(tmp_path, capsys):
    d = _pebble(disc_radius=1e-320, **{"arm.base": [1e-320, float("-inf")]})
    i = write(tmp_path, "i.json", json.dumps(d))
    bad_input(capsys, "solve", i, names=i)


# ------------------------------------------------------------ no traceback, one line

LONE = '"\\ud800"'


@pytest.mark.parametrize("cmd", ["solve", "classify", "render", "check"])
def test_lone_surrogate_in_a_body_name(tmp_path, capsys, cmd):
    text = ('{"kind": "grid-push", "map": ["#####", "#@ #", "#####"], '
            '"goal": ["#####", "#  #", "#####"], "bodies": {' + LONE + ': [[1, 2]]},'
            '"goal_bodies": {' + LONE + ': [[1, 2]]}}')
    i = write(tmp_path, "i.json", text)
    argv = {"solve": [cmd, i], "classify": [cmd, i], "check": [cmd, i, i],
            "render": [cmd, i, "--out", tmp_path / "x.png"]}[cmd]
    bad_input(capsys, *argv, names=i)


def test_lone_surrogate_in_a_note(tmp_path, capsys):
    d = data_of(P2)
    i = write(tmp_path, "i.json", json.dumps(d)[:-1] + ', "note": ' + LONE + "}")
    bad_input(capsys, "solve", i, names=i, field="field 'note'")


def test_deep_nesting(tmp_path, capsys):
    i = write(tmp_path, "i.json", "[" * 100000 + "]" * 100000)
    bad_input(capsys, "solve", i, names=i, field="nesting deeper")
    p = write(tmp_path, "p.json", '{"status": "solved", "moves": ' + "[" * 50 + "]" * 50 + "}")
    bad_input(capsys, "check", P2, p, names=p, field="nesting deeper")


def test_five_thousand_digit_integer(tmp_path, capsys):
    d = json.dumps(data_of(P2))
    i = write(tmp_path, "i.json", d[:-1] + ', "max_chain": ' + "9" * 5000 + "}")
    bad_input(capsys, "solve", i, names=i, field="line 1 column")
    i = write(tmp_path, "j.json", d[:-1] + ', "max_chain": ' + "9" * 400 + "}")
    bad_input(capsys, "solve", i, names=i, field="field 'max_chain'")


@pytest.mark.parametrize("data,field", [
    ({"kind": []}, "field 'kind'"),
    ({"kind": {"a": 1}}, "field 'kind'"),
    ([1, 2], "top level"),
    (json.dumps("just text"), "top level"),
    ({"kind": "grid-push", "map": ["#@A #"], "goal": ["#  A#"],
      "interchangeable": [[["A"]]]}, "field 'interchangeable[0][0]'"),
    ({"kind": "grid-push", "map": ["#@A #"], "goal": ["#  A#"], "max_chain": "2"},
     "field 'max_chain'"),
    ({"kind": "grid-push", "map": ["#@A #"], "goal": ["#  A#"], "cof": {"A": [1, None]}},
     "field 'cof.A[1]'"),
    ({"kind": "multirobot-boxes", "workspace": [0, 0, 1e308, 8],
      "object": {"size": [1, 1], "start": [0, 0]}, "robots": {"size": [1, 1]}},
     "field 'workspace[2]'"),
    ({"kind": "multirobot-boxes", "workspace": [0, 0, 9, 8],
      "object": {"size": [1, 1], "start": [0, 0], "mass": 3}, "robots": {"size": [1, 1]}},
     "field 'object.mass'"),
])
def test_wrong_types(tmp_path, capsys, data, field):
    i = write(tmp_path, "i.json", data)
    bad_input(capsys, "solve", i, names=i, field=field)


@pytest.mark.parametrize("cmd", ["robots", "check", "render", "roadmap"])
def test_time_limits_are_checked_by_every_command(capsys, tmp_path, cmd):
    argv = {"robots": ["robots", DOORWAY], "check": ["check", P2, P2],
            "render": ["render", P2, "--out", tmp_path / "x.png"],
            "roadmap": ["roadmap", TINY, "--cache", tmp_path]}[cmd]
    for bad in ("-1", "nan", "0"):
        code, _, err = run(capsys, *argv, "--time-limit", bad)
        assert code == 2 and err.count("\n") == 1 and "--time-limit" in err


# ------------------------------------------------------------ files

def test_render_writes_through_a_unique_temporary(tmp_path, capsys):
    out = tmp_path / "w.png"
    victim = tmp_path / "victim"
    victim.write_text("secret")
    os.chmod(victim, 0o600)
    (tmp_path / ".w.tmp.png").symlink_to(victim)  # the fixed name the old writer used
    assert run(capsys, "render", P2, "--out", out, "--view", "world")[0] == 0
    assert victim.read_text() == "secret" and out.stat().st_size > 0
    from rearrange.io.files import atomic_output

    a, b = atomic_output(out), atomic_output(out)
    assert a.tmp != b.tmp and a.tmp.suffix == ".png"
    a.discard()
    b.discard()
    assert sorted(p.name for p in tmp_path.iterdir()) == [".w.tmp.png", "victim", "w.png"]


def test_damaged_pebble_cache_is_rebuilt(tmp_path):
    from rearrange.solver.pebble.cache import DamagedCache, cache_path, load_roadmap, \
        roadmap_for

    world = rearrange.load(TINY)
    rm, cached = roadmap_for(world, tmp_path)
    assert not cached and roadmap_for(world, tmp_path)[1]
    path = cache_path(world, tmp_path)
    raw = path.read_bytes()
    for damaged in (raw[: len(raw) // 2], raw[:-1] + bytes([raw[-1] ^ 1]),
                    raw[:200] + bytes([raw[200] ^ 0x40]) + raw[201:], b""):
        path.write_bytes(damaged)
        try:  # a flipped bit in zip metadata may leave every array intact: then it loads
            read = load_roadmap(path)
        except DamagedCache:
            again, cached = roadmap_for(world, tmp_path)
            assert not cached                               # discarded and rebuilt
        else:
            again = read
        assert (again.q == rm.q).all() and (again.edges == rm.edges).all()
        assert roadmap_for(world, tmp_path)[1]          # whole again, from the cache
    path.write_bytes(raw[: len(raw) // 2])
    with pytest.raises(DamagedCache):
        load_roadmap(path)


@pytest.mark.parametrize("inst", [P2, DOORWAY, INST / "push" / "beyond_eps_linear.json"])
def test_plan_files_are_identical_bytes_without_timings(tmp_path, capsys, inst):
    files = []
    for k in range(2):
        out = tmp_path / f"plan{k}.json"
        assert run(capsys, "solve", inst, "--out", out, "--no-timings", "--quiet")[0] == 0
        files.append(out.read_bytes())
    assert files[0] == files[1]
    assert b"time" not in files[0]
    assert run(capsys, "check", inst, tmp_path / "plan0.json")[0] == 0


@given(st.text(alphabet="lurdLURD0123 \n\tx٣", max_size=12))
def test_the_move_parser_agrees_with_a_token_by_token_expansion(moves):
    from oracles.push import expand_moves

    from rearrange.geometry.grid import parse_moves

    want = expand_moves(moves, 40)
    try:
        got = parse_moves(moves, 40)
    except ValueError as exc:
        got = "limit" if "limit" in str(exc) else None
    # text with two problems may name either; which one it is, is all that may differ
    assert got == want or (got in (None, "limit") and want in (None, "limit")), (got, want)

