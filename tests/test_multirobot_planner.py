"""P1-P4 end to end, the CLI, bad input and budgets for multirobot box worlds."""
import copy
import dataclasses
import json
import os
import subprocess
import sys

import pytest

import rearrange
from rearrange.errors import InstanceError, PlanError
from rearrange.io.multirobot import from_ascii, parse
from rearrange.result import Status
from rearrange.solver.multirobot.ftg import edge_label
from rearrange.solver.multirobot.planner import exist, prepare, synthesize

ROOT = os.path.join(os.path.dirname(__file__), "..")
DOORWAY = os.path.join(ROOT, "instances", "multirobot", "doorway.json")
FIG5 = os.path.join(ROOT, "instances", "multirobot", "fig5_4_6_9.json")


def cli(*args):
    env = dict(os.environ, PYTHONPATH=os.path.abspath(ROOT))
    return subprocess.run([sys.executable, "-m", "rearrange", *args], capture_output=True,
                          text=True, env=env, cwd=ROOT)


def doorway(**changes):
    with open(DOORWAY) as fh:
        d = json.load(fh)
    for k, v in changes.items():
        d[k] = v
    return d


def test_p2_plan_replays_and_follows_the_assignments():
    world = rearrange.load(DOORWAY)
    result = synthesize(world)
    assert result.status is Status.SOLVED
    plan = rearrange.plan_to_dict(world, result)
    json.dumps(plan)
    assert rearrange.check(world, plan)
    assert [a["ec"] for a in plan["assignments"]] == ["A", "B", "C"]
    assert all(sum(a["counts"].values()) == 2 for a in plan["assignments"])
    assert plan["object_path"][0] == [2.0, 3.0] and plan["object_path"][-1] == [8.0, 3.0]


def test_checker_rejects_tampered_plans():
    world = rearrange.load(DOORWAY)
    plan = rearrange.plan_to_dict(world, synthesize(world))
    pushes = [i for i, s in enumerate(plan["steps"]) if s["type"] == "push"]
    bad = copy.deepcopy(plan)
    bad["steps"][pushes[0]]["robot"] = 1  # the robot at (1, 5) does not touch the object
    assert not rearrange.check(world, bad)
    bad = copy.deepcopy(plan)
    bad["steps"].insert(0, {"type": "transit", "robot": 1, "path": [[1, 5], [4.5, 5]]})
    assert "collides" in str(rearrange.check(world, bad))
    bad = copy.deepcopy(plan)
    bad["steps"] = bad["steps"][:-1]
    assert "not at the goal" in str(rearrange.check(world, bad))
    bad = copy.deepcopy(plan)
    del bad["steps"][pushes[0]]["object_to"]  # not well formed: an error, not 'invalid'
    with pytest.raises(PlanError, match="'steps\\[0\\].object_to': missing"):
        rearrange.check(world, bad)
    bad = copy.deepcopy(plan)
    bad["steps"][pushes[0]]["object_to"] = [3.0, 4.0]  # diagonal
    assert "one axis" in str(rearrange.check(world, bad))


def test_p1_for_a_team_and_for_any_number():
    world = parse(doorway(robots={"size": [1, 1], "count": 3}))
    r = exist(world)
    assert r and r.plan["robot_count"] == 3 and rearrange.check(world, r)
    world = parse(doorway(robots={"size": [1, 1]}))
    r = synthesize(world)  # no starts: P1, realised with the fewest robots
    assert r and r.plan["robot_count"] == 1 and rearrange.check(world, r)


def test_infeasible_and_trivial_questions():
    boxed = parse(from_ascii(["#####", "#S.G#", "#####"]))  # nobody fits behind S
    assert exist(boxed).status is Status.INFEASIBLE
    res = rearrange.solve(dataclasses.replace(boxed, robot_starts=None), "min-robots")
    assert res.status is Status.INFEASIBLE and res.plan["min_robots"] is None
    same = parse(doorway(object={"size": [1, 1], "start": [2, 3], "goal": [2, 3]}))
    r = synthesize(same)
    assert r and r.plan["steps"] == [] and rearrange.check(same, r)
    assert rearrange.solve(dataclasses.replace(same, robot_starts=None),
                           "min-robots").plan["min_robots"] == 0


@pytest.mark.parametrize("method", ["ftg", "p1", "min-robots", "shortest", "msr"])
def test_budget_gives_limit_not_a_crash(method):
    import dataclasses

    # a world no other test has decomposed: the decomposition cache must not help
    world = dataclasses.replace(rearrange.load(FIG5), name=f"budget-{method}")
    assert rearrange.solve(world, method, time_limit=0).status is Status.LIMIT


def test_same_instance_same_plan():
    world = rearrange.load(DOORWAY)
    a = rearrange.plan_to_dict(world, synthesize(world, seed=3))
    b = rearrange.plan_to_dict(world, synthesize(world, seed=3))
    a.pop("stats"), b.pop("stats")
    assert a == b


def test_ftg_edges_carry_manipulation_and_conservation_constraints():
    prep = prepare(rearrange.load(DOORWAY))
    labels = [edge_label(prep.dec, d["edge"]) for _, _, d in prep.ftg.edges(data=True)]
    assert all(lab["manipulation"] for lab in labels)
    crossing = [lab for lab in labels if "conservation" in lab]
    assert crossing and any(c["form"] == "split" for lab in crossing
                            for c in lab["conservation"])


@pytest.mark.parametrize("change,where", [
    ({"workspace": [0, 0, -1, 8]}, "workspace"),
    ({"obstacles": [[1, 1, 1, 2]]}, "obstacles[0]"),
    ({"object": {"size": [1, 1], "start": [4, 1], "goal": [8, 3]}}, "object.start"),
    ({"robots": {"size": [1, 1], "start": [[4.5, 1]]}}, "robots.start[0]"),
    ({"robots": {"size": [1, 1], "count": 3, "start": [[1, 1]]}}, "robots.count"),
    ({"colour": "red"}, "colour"),
])
def test_bad_files_name_the_field(tmp_path, change, where):
    path = tmp_path / "bad.json"
    path.write_text(json.dumps(doorway(**change)))
    with pytest.raises(InstanceError) as err:
        rearrange.load(str(path))
    assert where in str(err.value) and "bad.json" in str(err.value)
    out = cli("solve", str(path))
    assert out.returncode == 2 and out.stderr.count("\n") == 1 and where in out.stderr


def test_cli_solve_check_robots(tmp_path):
    plan = tmp_path / "plan.json"
    out = cli("solve", DOORWAY, "--out", str(plan))
    assert out.returncode == 0 and "ECs traversed: A -> B -> C" in out.stdout
    assert cli("check", DOORWAY, str(plan)).stdout.strip() == "valid"
    assert json.loads(cli("robots", DOORWAY, "--min", "--json").stdout) == {"min_robots": 1}
    msr = json.loads(cli("robots", FIG5, "--msr", "--json").stdout)
    assert msr["msr"] == 9 and len(msr["pair"]) == 2
    # P1 chooses the placement; the doorway fixes its robots' starts: one line, exit 2
    out = cli("solve", DOORWAY, "--method", "p1", "--team-size", "2", "--json")
    assert out.returncode == 2 and out.stderr.count("\n") == 1
    assert "chooses where the robots start" in out.stderr


def test_without_a_goal_only_p4_is_asked(tmp_path):
    d = doorway()
    del d["object"]["goal"]
    path = tmp_path / "nogoal.json"
    path.write_text(json.dumps(d))
    world = rearrange.load(str(path))
    with pytest.raises(InstanceError, match="nogoal.json: field 'object.goal'"):
        synthesize(world)
    assert rearrange.solve(world, "msr").plan["msr"] >= 1
