"""The CLI end to end on grid-push files: solve, check, classify, and one-line errors."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

ROOT_INSTANCES = Path(__file__).resolve().parents[1] / "instances" / "push"

GOOD = {"kind": "grid-push",
        "map": ["##########", "#@ A  B  #", "#        #", "##########"],
        "goal": ["##########", "#    A  B#", "#       @#", "##########"],
        "contacts": {"A": "cof"}, "cof": {"A": [1.0, 3.0]}}


def run(*args, cwd=None):
    return subprocess.run([sys.executable, "-m", "rearrange", *map(str, args)],
                          capture_output=True, text=True, cwd=cwd, timeout=120)


def write(tmp_path, data, name="inst.json"):
    p = tmp_path / name
    p.write_text(data if isinstance(data, str) else json.dumps(data, indent=1))
    return p


def test_solve_check_classify(tmp_path):
    inst = write(tmp_path, GOOD)
    plan = tmp_path / "plan.json"
    r = run("solve", inst, "--out", plan)
    assert r.returncode == 0, r.stderr
    assert "status: solved" in r.stdout and "order: B -> A" in r.stdout
    r = run("check", inst, plan)
    assert r.returncode == 0 and r.stdout.strip() == "valid"
    r = run("classify", inst)
    assert r.returncode == 0 and "class: linear" in r.stdout


def test_check_reports_the_first_illegal_step(tmp_path):
    inst = write(tmp_path, GOOD)
    plan = write(tmp_path, {"status": "solved", "moves": "rrR"}, "bad.json")
    r = run("check", inst, plan)
    assert r.returncode == 1
    # step 2 pushes A from (1,3) into (1,4)? no: r,r walks to (1,3)=A, an illegal walk
    assert r.stdout.startswith("invalid: step 1:")
    plan = write(tmp_path, {"status": "solved", "moves": "x"}, "bad2.json")
    r = run("check", inst, plan)
    assert r.returncode == 2 and "unknown move letter" in r.stderr


def test_solve_json_is_a_plan_file(tmp_path):
    inst = write(tmp_path, GOOD)
    r = run("solve", inst, "--json", "--method", "lplan")
    plan = json.loads(r.stdout)
    assert plan["status"] == "solved" and plan["moves"]
    assert plan["stats"]["plan_calls"] >= 2
    out = tmp_path / "plan.json"
    out.write_text(r.stdout)
    checked = run("check", inst, out)
    assert checked.returncode == 0 and checked.stdout.strip() == "valid"


def bad(**changes):
    d = json.loads(json.dumps(GOOD))
    for k, v in changes.items():
        if v is None:
            d.pop(k, None)
        else:
            d[k] = v
    return d


CASES = [
    ('{"kind": "grid-push",\n  "map": [}', "line 2 column 11"),
    (bad(goal=["#########", "#    A  B#", "#       @#", "##########"]), "goal row 1"),
    (bad(goal=["##########", "#    A  B#", "##########"]), "map is 4x10"),
    (bad(goal=["##########", "#    A  B#", "#   #   @#", "##########"]), "goal row 2 col 4"),
    (bad(map=["##########", "#  A  B  #", "#        #", "##########"]), "no robot"),
    (bad(map=["##########", "#@ A  B @#", "#        #", "##########"]), "two robots"),
    (bad(goal=["##########", "#    A  B#", "#       B#", "##########"]), "not a translation"),
    (bad(contacts={"Q": "cof"}), "contacts.Q"),
    (bad(contacts={"A": "side"}), 'field \'contacts.A\': expected one of "any", "cof"'),
    (bad(bodies={"XY": [[1, 3]]}, goal_bodies={"XY": [[2, 2]]}), "overlap"),
    (bad(kind="grid-pull"), "unknown kind"),
    (bad(max_chain=0), "max_chain"),
    (bad(interchangeable=[["A", "Z"]]), "unknown body name"),
    (bad(goal=None), "field 'goal'"),
    (bad(map=["##########", "#@ A  B  #", "#       #", "##########"]), "map row 2"),
]


@pytest.mark.parametrize("data,needle", CASES)
def test_bad_instance_is_one_line_exit_2_and_writes_nothing(tmp_path, data, needle):
    inst = write(tmp_path, data)
    out = tmp_path / "plan.json"
    r = run("solve", inst, "--out", out)
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "Traceback" not in r.stderr
    assert str(inst) in lines[0] and needle in lines[0], lines[0]
    assert not out.exists()


def test_missing_file_and_unknown_method(tmp_path):
    r = run("solve", tmp_path / "nope.json")
    assert r.returncode == 2 and "no such file" in r.stderr
    inst = write(tmp_path, GOOD)
    r = run("solve", inst, "--method", "magic")
    assert r.returncode == 2 and "unknown method 'magic'" in r.stderr


def test_unsolved_exit_code_and_plan_file(tmp_path):
    trap = {"kind": "grid-push", "map": ["######", "#A  @#", "#    #", "######"],
            "goal": ["######", "#    #", "#  A #", "######"]}
    inst = write(tmp_path, trap)
    out = tmp_path / "plan.json"
    r = run("solve", inst, "--out", out)
    assert r.returncode == 1 and "status: infeasible" in r.stdout
    assert json.loads(out.read_text())["status"] == "infeasible"
    r = run("check", inst, out)
    assert r.returncode == 1 and "status 'infeasible': the file holds no solution" in r.stdout


def test_plan_file_json_error_names_line_and_column(tmp_path):
    inst = write(tmp_path, GOOD)
    plan = write(tmp_path, '{"status": "solved",\n "moves": }', "plan.json")
    r = run("check", inst, plan)
    assert r.returncode == 2
    assert f"{plan}: line 2 column 11: invalid JSON" in r.stderr


def test_time_limit_must_be_positive(tmp_path):
    inst = write(tmp_path, GOOD)
    r = run("solve", inst, "--time-limit", "-1")
    assert r.returncode == 2 and "option --time-limit: must be a positive" in r.stderr


def test_composite_search_options(tmp_path):
    inst = ROOT_INSTANCES / "beyond_eps_linear.json"
    plan = tmp_path / "plan.json"
    r = run("solve", inst, "--method", "astar", "--out", plan)
    assert r.returncode == 0 and "status: optimal" in r.stdout and "4 pushes" in r.stdout
    assert run("check", inst, plan).stdout.strip() == "valid"
    r = run("solve", inst, "--no-fallback")
    assert r.returncode == 1 and "status: unknown" in r.stdout
    r = run("solve", inst, "--weight", "novelty", "--macros", "--out", plan)
    assert r.returncode == 0 and "composite search" in r.stdout
    assert run("check", inst, plan).stdout.strip() == "valid"
    r = run("solve", inst, "--method", "astar", "--weight", "portfolio", "--out", plan)
    assert r.returncode == 0 and "novelty and greedy orders in turn" in r.stdout
    assert run("check", inst, plan).stdout.strip() == "valid"
    r = run("solve", inst, "--method", "astar", "--weight", "0.5")
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert "option '--weight': must be at least 1, got 0.5" in r.stderr


@pytest.mark.parametrize("option", [["--max-states", "0"], ["--jobs", "x"], ["--rounds", "-1"],
                                    ["--max-plan-calls", "0"]])
def test_count_options_must_be_positive_whole_numbers(tmp_path, option):
    r = run("solve", write(tmp_path, GOOD), *option)
    assert r.returncode == 2 and r.stderr.count("\n") == 1
    assert f"option '{option[0]}':" in r.stderr
