"""Instance errors, the independent checker, and the CLI for pebble-shelf worlds."""
from __future__ import annotations

import copy
import json
import subprocess
import sys

import pytest

from test_pebble_fixtures import ROOT, TINY, pebble_cache, tiny_roadmap, tiny_world  # noqa: F401
from rearrange.errors import InstanceError


def _data():
    return json.loads(TINY.read_text())


def _load(data):
    from rearrange.io.pebble import load_pebble

    return load_pebble(data, "t.json")


@pytest.mark.parametrize("edit, message", [
    (lambda d: d["start"].__setitem__(1, [-0.14, 0.51]), "overlaps start[0]"),
    (lambda d: d["goal"].__setitem__(0, [0.5, 0.5]), "not inside the shelf"),
    (lambda d: d["start"].append([0.0, 0.47]), "k must agree"),
    (lambda d: d.__setitem__("safe", [0, 0, 0]), "safe"),
    (lambda d: d["arm"].__setitem__("links", [0.2, 0.1, 0.05]), "unreachable"),
    (lambda d: d.__setitem__("obstacles", [[-0.2, 0.45, -0.1, 0.55]]), "obstacle"),
    (lambda d: d["shelf"].__setitem__("interior", [0, 0, -1, 1]), "min < max"),
    (lambda d: d.__setitem__("obstacles", ["POLYGON((0 0, 1"]), "bad WKT"),
])
def test_instance_errors_name_field_and_problem(edit, message):
    d = _data()
    edit(d)
    with pytest.raises(InstanceError) as err:
        _load(d)
    assert message in str(err.value) and str(err.value).startswith("t.json: field")


def test_obstacle_forms():
    d = _data()
    d["obstacles"] = [[0.24, 0.66, 0.29, 0.71], [[-0.29, 0.66], [-0.24, 0.66], [-0.29, 0.71]],
                      "POLYGON((0.25 0.41, 0.29 0.41, 0.29 0.45, 0.25 0.41))"]
    d["poses"] = []
    w = _load(d)
    assert len(w.obstacles) == 3 and len(w.poses) == 4


@pytest.fixture(scope="module")
def tiny_plan(tiny_world, tiny_roadmap):
    import rearrange

    result = rearrange.solve(tiny_world, "search", roadmap=tiny_roadmap)
    assert result
    return rearrange.plan_to_dict(tiny_world, result)


def test_search_plan_replays(tiny_world, tiny_plan):
    import rearrange

    assert rearrange.check(tiny_world, tiny_plan)
    assert json.loads(json.dumps(tiny_plan)) == tiny_plan


@pytest.mark.parametrize("tamper, message", [
    (lambda p: p["actions"][0]["transfer"].__setitem__(0, [0.0, 0.0, 0.0]), "does not start"),
    (lambda p: p["actions"].pop(), "goal"),
    (lambda p: p["actions"][-1]["retract"].pop(), "safe configuration"),
    (lambda p: p["actions"][0]["reach"].insert(1, [0.0, 0.0, 0.0]), "hits"),
])
def test_checker_rejects(tiny_world, tiny_plan, tamper, message):
    import rearrange

    bad = copy.deepcopy(tiny_plan)
    tamper(bad)
    report = rearrange.check(tiny_world, bad)
    assert not report and message in report.message


def test_checker_rejects_wrong_grasp(tiny_world, tiny_plan):
    """Reaching a configuration whose grasp point holds no disc."""
    import numpy as np

    import rearrange

    bad = copy.deepcopy(tiny_plan)
    a = bad["actions"][0]
    q = np.asarray(a["reach"][-1]) + [0.0, 0.0, 0.05]
    a["reach"].append(q.tolist())
    a["transfer"].insert(0, q.tolist())
    report = rearrange.check(tiny_world, bad)
    assert not report and ("grasp" in report.message or "hits" in report.message)


def test_cli_check_render_roadmap(tiny_plan, tmp_path, pebble_cache):
    plan = tmp_path / "plan.json"
    plan.write_text(json.dumps(tiny_plan))
    env = {"PYTHONPATH": str(ROOT), "REARRANGE_CACHE": str(pebble_cache), "PATH": ""}
    run = lambda *a: subprocess.run([sys.executable, "-m", "rearrange", *a], cwd=ROOT, env=env,
                                    capture_output=True, text=True)
    out = run("check", str(TINY), str(plan))
    assert out.returncode == 0 and out.stdout.strip() == "valid"
    out = run("roadmap", str(TINY), "--json")
    assert out.returncode == 0 and json.loads(out.stdout)["cached"] is True
    out = run("render", str(TINY), str(plan), "--out", str(tmp_path / "p.png"))
    assert out.returncode == 0 and (tmp_path / "p.png").stat().st_size > 1000
    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**_data(), "start": [[9, 9], [0.1, 0.62]]}))
    out = run("check", str(bad), str(plan))
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and "start[0]" in out.stderr


def test_render_animation(tiny_world, tiny_plan, tmp_path):
    import rearrange

    out = tmp_path / "plan.gif"
    rearrange.render(tiny_world, tiny_plan, str(out), max_frames=12)
    assert out.stat().st_size > 1000


@pytest.mark.parametrize("plan", [{"status": "solved"}, {"actions": [1]},
                                  {"actions": [{"reach": [[0, 0]], "transfer": [[0, 0, 0]],
                                                "retract": [[0, 0, 0]]}]}])
def test_malformed_plans_raise_plan_error(tiny_world, plan):
    import rearrange
    from rearrange.errors import PlanError

    with pytest.raises(PlanError):
        rearrange.check(tiny_world, plan)
