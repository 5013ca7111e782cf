"""One contract for every method: declared options, one budget, one status for running out.

Every registry entry resolves to a function whose keyword-only parameters are exactly its
declared options (plus ``budget``, ``seed``, ``progress``); an unknown or ill-typed option
is refused by name; every method, on an instance it cannot finish, returns
``Status.LIMIT`` within its time limit and a second.
"""
from __future__ import annotations

import importlib.util
import inspect
import json
import random
import time
from pathlib import Path

import pytest

import rearrange
from rearrange.options import OptionError
from rearrange.systems import SYSTEMS, methods

ROOT = Path(__file__).resolve().parent.parent
ALL = [(m.kind, m.name) for m in methods()]


@pytest.mark.parametrize("kind,name", ALL)
def test_every_registry_entry_resolves_to_its_declaration(kind, name):
    m = next(x for x in methods(kind) if x.name == name)
    fn = m.resolve()
    params = inspect.signature(fn).parameters
    assert not any(p.kind is p.VAR_KEYWORD for p in params.values()), "no **kwargs"
    keyword = {n for n, p in params.items() if p.kind is p.KEYWORD_ONLY}
    declared = {o.name for o in m.options}
    assert {"budget", "seed", "progress"} <= keyword
    assert declared <= keyword, f"declared but not taken: {declared - keyword}"
    # internal switches a caller inside the package may pass are not options of the API
    for o in m.options:
        assert params[o.name].default == o.default or o.type is object, o.name
        assert o.validate(o.default, "test") == o.default
    assert "time_total" in m.stats
    assert m.kind in SYSTEMS


def test_methods_lists_every_kind_default_first():
    kinds = {m.kind for m in rearrange.methods()}
    assert kinds == set(SYSTEMS)
    for kind in kinds:
        from rearrange.systems import adapter

        assert rearrange.methods(kind)[0].name == adapter(kind).DEFAULT_METHOD


def test_misspelled_options_are_refused_by_name():
    inst = rearrange.load(ROOT / "instances" / "push" / "p2_linear.json")
    with pytest.raises(OptionError, match="'epsilom': unknown option .*epsilon"):
        rearrange.solve(inst, "elplan", epsilom=5)
    with pytest.raises(OptionError, match="'tiem_limit': unknown option"):
        rearrange.solve(inst, "elplan", tiem_limit=1)
    with pytest.raises(OptionError, match="'epsilon': expected a whole number"):
        rearrange.solve(inst, "elplan", epsilon="5")
    with pytest.raises(OptionError, match="'epsilon': expected a whole number"):
        rearrange.solve(inst, "elplan", epsilon=True)
    with pytest.raises(OptionError, match="'time_limit'"):
        rearrange.solve(inst, "elplan", time_limit=float("nan"))
    with pytest.raises(OptionError, match="unknown method 'nope'"):
        rearrange.solve(inst, "nope")


def test_cli_refuses_a_flag_the_method_does_not_take(capsys):
    from rearrange.cli import main

    path = str(ROOT / "instances" / "push" / "p2_linear.json")
    assert main(["solve", path, "--method", "basic", "--epsilon", "3"]) == 2
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "'--epsilon': does not apply to method 'basic'" in err


def test_methods_command_prints_every_declaration(capsys):
    from rearrange.cli import main

    assert main(["methods", "--json"]) == 0
    listed = json.loads(capsys.readouterr().out)
    assert [(m["kind"], m["name"]) for m in listed] == ALL
    assert main(["methods", "grid-push"]) == 0
    out = capsys.readouterr().out
    assert "--linear-search" in out and "proves infeasibility" in out


def test_stats_keys_are_the_declared_ones():
    """On a small solved instance of each system, every declared stats key is reported."""
    cases = [("instances/push/beyond_eps_linear.json", m.name) for m in methods("grid-push")]
    cases += [("instances/multirobot/doorway.json", "ftg"),
              ("instances/multirobot/doorway.json", "min-robots")]
    for path, name in cases:
        inst = rearrange.load(ROOT / path)
        m = next(x for x in methods(inst.kind) if x.name == name)
        if m.chooses_placement:  # asked of the world without the instance's starts
            import dataclasses

            inst = dataclasses.replace(inst, robot_starts=None)
        res = rearrange.solve(inst, name, time_limit=60)
        m = next(x for x in methods(inst.kind) if x.name == name)
        missing = [k for k in m.stats if k not in res.stats]
        assert not missing, (path, name, missing)
        if res:  # every case here plans: its plan is replayed
            assert rearrange.check(inst, res), (path, name)


# -- one budget: an instance no method can finish in a second ----------------------------

def _big_push_world():
    rng = random.Random(0)
    # 26 bodies in a 60 x 80 room: LPLAN solves it, but in about 9 s (a 30 x 40 room took
    # it 2 s once the grid labeller was fast, too close to the 1 s budget)
    H, W, n = 60, 80, 26
    cells = [(r, c) for r in range(2, H - 2) for c in range(2, W - 2)]
    rng.shuffle(cells)
    names = [chr(ord("A") + k) for k in range(n)]
    grid = [["#" if r in (0, H - 1) or c in (0, W - 1) else " " for c in range(W)]
            for r in range(H)]
    goal = [row[:] for row in grid]
    for k, name in enumerate(names):
        r, c = cells[k]
        grid[r][c] = name
        gr, gc = cells[n + k]
        goal[gr][gc] = name
    grid[1][1] = "@"
    return rearrange.io.grid_push.load_grid_push(
        {"kind": "grid-push", "map": ["".join(r) for r in grid],
         "goal": ["".join(r) for r in goal]})


def _big_box_world():
    from rearrange.io.multirobot import parse

    rng = random.Random(1)
    obstacles = []
    while len(obstacles) < 70:
        x, y = rng.randrange(2, 58), rng.randrange(2, 38)
        box = [x, y, x + 1, y + 1]
        if box not in obstacles and (x, y) not in ((1, 1), (57, 37)):
            obstacles.append(box)
    return parse({"kind": "multirobot-boxes", "workspace": [0, 0, 60, 40],
                  "obstacles": obstacles,
                  "object": {"size": [1, 1], "start": [0, 0], "goal": [59, 39]},
                  "robots": {"size": [1, 1], "count": 3}})


def _big_disc_world():
    """36 triangles in a 6 x 6 lattice: its decomposition alone takes many seconds."""
    from rearrange.geometry.discs import DiscWorld

    obstacles = [[[4 * i + 2, 3 * j + 1.5], [4 * i + 3.4, 3 * j + 1.7], [4 * i + 2.5, 3 * j + 2.6]]
                 for i in range(6) for j in range(6)]
    return DiscWorld.make([[0, 0], [25, 0], [25, 19], [0, 19]], obstacles, 0.5, (1, 1),
                          (24, 18), 0.3)


LIMIT = 1.0


@pytest.fixture(scope="module")
def slow_worlds(tmp_path_factory):
    import rearrange.io.grid_push  # noqa: F401

    shelf = rearrange.load(ROOT / "instances" / "pebble" / "shelf20.json")
    worlds = {"grid-push": _big_push_world(), "multirobot-boxes": _big_box_world(),
              "multirobot-discs": _big_disc_world(), "pebble-shelf": shelf,
              "cache": str(tmp_path_factory.mktemp("empty-cache"))}
    if importlib.util.find_spec("pybullet") is not None:  # the optional [arm] extra
        worlds["pebble-arm"] = rearrange.load(ROOT / "instances" / "pebble" / "arm_grid.json")
    return worlds


@pytest.mark.parametrize("kind,name", ALL)
def test_every_method_returns_limit_within_its_time_limit(slow_worlds, kind, name):
    if kind not in slow_worlds:
        pytest.skip(f"{kind} needs an optional extra")
    inst = slow_worlds[kind]
    opts = {"cache_dir": slow_worlds["cache"]} if kind.startswith("pebble") else {}
    t0 = time.perf_counter()
    res = rearrange.solve(inst, name, time_limit=LIMIT, **opts)
    elapsed = time.perf_counter() - t0
    assert res.status is rearrange.Status.LIMIT, (name, res.status)
    assert res.stats["limit"] == "time"
    assert elapsed < LIMIT + 1.0, f"{name}: {elapsed:.2f} s for a {LIMIT} s budget"


def test_a_memory_limit_is_a_status_not_a_dead_machine(tmp_path):
    import subprocess
    import sys

    from rearrange.io.grid_push import to_dict

    path = tmp_path / "big.json"
    path.write_text(json.dumps(to_dict(_big_push_world())))
    r = subprocess.run([sys.executable, "-m", "rearrange", "solve", str(path), "--method",
                        "basic", "--max-states", "100000000", "--memory-limit", "400",
                        "--time-limit", "120", "--json"], capture_output=True, text=True)
    assert r.returncode == 1, r.stderr
    plan = json.loads(r.stdout)
    assert plan["status"] == "limit" and plan["stats"]["limit"] == "memory"


def test_budget_options_are_checked_like_solve(capsys):
    from rearrange.cli import main

    path = str(ROOT / "instances" / "multirobot" / "doorway.json")
    for argv in (["robots", path, "--time-limit", "-1"], ["robots", path, "--time-limit", "nan"],
                 ["solve", path, "--memory-limit", "0"]):
        assert main(argv) == 2
        assert capsys.readouterr().err.count("\n") == 1


@pytest.mark.parametrize("path", ["instances/push/p2_linear.json",
                                  "instances/multirobot/doorway.json",
                                  "instances/multirobot/discs_two_pushers.json"])
def test_a_misspelled_render_option_is_refused(tmp_path, path):
    inst = rearrange.load(ROOT / path)
    with pytest.raises(TypeError, match="unexpected keyword"):
        rearrange.render(inst, None, tmp_path / "x.png", dpj=300)
    assert not list(tmp_path.iterdir())  # nothing written


def test_a_check_that_runs_out_is_undecided_not_invalid(tmp_path, capsys):
    from rearrange.cli import main

    path = ROOT / "instances" / "multirobot" / "doorway.json"
    inst = rearrange.load(path)
    res = rearrange.solve(inst, time_limit=60)
    assert rearrange.check(inst, res)            # the plan is valid ...
    report = rearrange.check(inst, res, time_limit=1e-9)
    assert not report and not report.decided     # ... but not shown so in no time
    assert str(report) == "undecided: the check's time limit ran out"
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(rearrange.plan_to_dict(inst, res)))
    assert main(["check", str(path), str(plan), "--time-limit", "1e-9"]) == 1
    assert capsys.readouterr().out.strip() == "undecided: the check's time limit ran out"


@pytest.mark.parametrize("command", ["solve", "batch"])
def test_a_percent_sign_in_an_option_help_is_printed_not_a_crash(monkeypatch, capsys, command):
    """argparse formats help texts with ``%``: a declared help saying "50 %" must print."""
    import dataclasses

    from rearrange.cli import main
    from rearrange.systems import adapter

    ad = adapter("grid-push")
    m = ad.METHODS[ad.DEFAULT_METHOD]
    first = next(o for o in m.options if o.cli)
    marked = dataclasses.replace(first, help=first.help + " (50 % of it)")
    options = tuple(marked if o is first else o for o in m.options)
    monkeypatch.setitem(ad.METHODS, ad.DEFAULT_METHOD, dataclasses.replace(m, options=options))
    with pytest.raises(SystemExit) as exit_:
        main([command, "--help"])
    assert exit_.value.code == 0
    assert "50 % of it" in capsys.readouterr().out
