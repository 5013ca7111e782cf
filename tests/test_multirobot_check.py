"""``rearrange check`` on multirobot plan files: a plan that is not well formed is bad input
(PlanError naming the file, the JSON path and the problem; the CLI prints one line and exits
2); a well-formed plan that is illegal in the world is *invalid* (exit 1)."""
import copy
import json
import os

import pytest

import rearrange
from rearrange.cli import main
from rearrange.errors import PlanError
from rearrange.solver.multirobot.planner import synthesize

ROOT = os.path.join(os.path.dirname(__file__), "..")
DOORWAY = os.path.join(ROOT, "instances", "multirobot", "doorway.json")


@pytest.fixture(scope="module")
def solved():
    world = rearrange.load(DOORWAY)
    plan = rearrange.plan_to_dict(world, synthesize(world))
    assert rearrange.check(world, plan)  # the untouched plan replays
    kinds = [s["type"] for s in plan["steps"]]
    assert "push" in kinds
    return world, plan


def _transit_plan(plan):
    """The solved plan with a harmless transit first (the doorway plan has none): robot 1
    steps up and back, so the rest still replays."""
    out = copy.deepcopy(plan)
    (x, y) = out["robots_start"][1]
    out["steps"].insert(0, {"type": "transit", "robot": 1, "path": [[x, y], [x, y + 1],
                                                                    [x, y]]})
    return out


def _set(plan, path, value):
    """``plan`` with the item at ``path`` (keys/indices) replaced, or deleted if ``value``
    is ``DELETE``."""
    out = copy.deepcopy(plan)
    node = out
    for k in path[:-1]:
        node = node[k]
    if value is DELETE:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


DELETE = object()

MALFORMED = [  # (change to the solved plan, the JSON path named, words of the problem)
    (("status",), DELETE, "field 'status'", "missing"),
    (("status",), 3, "field 'status'", 'expected one of "solved", "optimal"'),
    (("steps",), DELETE, "field 'steps'", "missing: a solved plan must carry it"),
    (("steps",), {"0": 1}, "field 'steps'", "expected a list"),
    (("robots_start",), DELETE, "field 'robots_start'", "missing"),
    (("robots_start", 1), [1, "five"], "field 'robots_start[1][1]'", "expected a number"),
    (("robots_start", 0), [1, 2, 3], "field 'robots_start[0]'", "expected 2 items, got 3"),
    (("steps", 2), "push", "field 'steps[2]'", "expected an object"),
    (("steps", 2, "type"), "teleport", "field 'steps[2].type'", '"transit", "push"'),
    (("steps", 2, "robot"), 7, "field 'steps[2].robot'", "unknown robot 7"),
    (("steps", 2, "robot"), -1, "field 'steps[2].robot'", "must be at least 0"),
    (("steps", 2, "robot"), "0", "field 'steps[2].robot'", "expected an integer"),
    (("steps", 2, "robot"), True, "field 'steps[2].robot'", "expected an integer"),
    (("steps", 2, "robot"), DELETE, "field 'steps[2].robot'", "missing"),
    (("steps", 2, "object_to"), DELETE, "field 'steps[2].object_to'", "missing"),
    (("steps", 2, "object_to"), [3.0], "field 'steps[2].object_to'", "expected 2 items"),
    (("steps", 2, "path"), [[1, 1]], "field 'steps[2].path'", "unknown field"),
    (("placement",), 1, "field 'placement'", 'expected one of "given", "chosen"'),
]
MALFORMED_TRANSIT = [
    (("steps", 0, "path"), [1, 3], "field 'steps[0].path[0]'", "expected a list, got 1"),
    (("steps", 0, "path"), [], "field 'steps[0].path'", "expected at least 1 items"),
    (("steps", 0, "path"), "up", "field 'steps[0].path'", "expected a list"),
    (("steps", 0, "path", 1), [1, None], "field 'steps[0].path[1][1]'", "expected a number"),
]


def _cli_check(tmp_path, plan, capsys):
    path = tmp_path / "plan.json"
    path.write_text(json.dumps(plan))
    code = main(["check", DOORWAY, str(path)])
    out, err = capsys.readouterr()
    return code, out, err, str(path)


@pytest.mark.parametrize("change", MALFORMED + MALFORMED_TRANSIT,
                         ids=lambda c: f"{'.'.join(map(str, c[0]))}")
def test_malformed_plan_is_a_one_line_error_exit_2(solved, tmp_path, capsys, change):
    world, plan = solved
    keys, value, where, problem = change
    base = _transit_plan(plan) if change in MALFORMED_TRANSIT else plan
    bad = _set(base, keys, value)
    with pytest.raises(PlanError) as err:
        rearrange.check(world, bad)
    assert err.value.where == where and problem in err.value.problem
    code, out, stderr, path = _cli_check(tmp_path, bad, capsys)
    assert code == 2 and out == ""
    assert stderr.count("\n") == 1
    assert stderr.startswith(f"rearrange: error: {path}: {where}: ") and problem in stderr


def test_transit_plan_is_well_formed_and_valid(solved, tmp_path, capsys):
    world, plan = solved
    plan = _transit_plan(plan)
    assert rearrange.check(world, plan)
    assert _cli_check(tmp_path, plan, capsys)[:2] == (0, "valid\n")


WRONG = [  # a well-formed plan that is not legal in the world, and what the checker says
    (("steps", 0, "robot"), 1, "step 0: robot 1 cannot push"),
    (("steps", 0, "object_to"), [2.5, 3.5], "step 0: a push moves the object along exactly"),
    (("robots_start", 0), [1.0, 2.0], "robots_start differs from the instance's starts"),
    (("status",), "limit", "status 'limit': the file holds no solution to replay"),
]


@pytest.mark.parametrize("change", WRONG, ids=lambda c: c[2][:30])
def test_wrong_but_well_formed_plan_is_invalid_exit_1(solved, tmp_path, capsys, change):
    world, plan = solved
    keys, value, message = change
    bad = _set(plan, keys, value)
    report = rearrange.check(world, bad)
    assert not report and message in str(report)
    code, out, err, _ = _cli_check(tmp_path, bad, capsys)
    assert code == 1 and err == "" and out == f"{report}\n" and out.startswith("invalid: ")


def test_wrong_plans_built_by_hand_are_invalid(solved, tmp_path, capsys):
    world, plan = solved
    short = _set(plan, ("steps",), plan["steps"][:-1])
    assert "not at the goal" in str(rearrange.check(world, short))
    through_wall = _transit_plan(plan)
    (x, y) = plan["robots_start"][1]
    through_wall["steps"][0]["path"] = [[x, y], [x + 4, y]]
    report = rearrange.check(world, through_wall)
    assert not report and report.step == 0 and "collides" in report.message
    assert _cli_check(tmp_path, through_wall, capsys)[0] == 1
