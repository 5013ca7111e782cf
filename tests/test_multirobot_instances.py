"""The designed instances (instances/multirobot/) have the properties their notes claim,
and every plan obtained on them replays in the independent checker."""
import dataclasses
import glob
import json
import os

import pytest

import rearrange
from rearrange.io.multirobot import parse
from rearrange.solver.multirobot.bruteforce import Oracle
from rearrange.solver.multirobot.eg import equivalence_graph
from rearrange.solver.multirobot.msr import minimum_sufficient_robots
from rearrange.solver.multirobot.optimize import min_robots, shortest_path
from rearrange.solver.multirobot.planner import prepare

HERE = os.path.join(os.path.dirname(__file__), "..", "instances", "multirobot")
FILES = sorted(f for f in glob.glob(os.path.join(HERE, "*.json"))
               if json.load(open(f)).get("kind") == "multirobot-boxes")  # discs: own tests


def load(name):
    return rearrange.load(os.path.join(HERE, name + ".json"))


@pytest.mark.parametrize("path", FILES, ids=os.path.basename)
def test_every_instance_solves_and_replays(path):
    world = rearrange.load(path)
    assert world.note, "every designed instance says what it shows"
    result = rearrange.solve(world)
    assert result, result.status
    report = rearrange.check(world, result)
    assert report, report


def test_fig2_eg_has_every_constraint_form():
    eg = equivalence_graph(prepare(load("fig2_eg")).dec)
    forms = {c["form"] for _, _, d in eg.edges(data=True) for cs in d["constraints"]
             for c in cs}
    assert {"identity", "merge", "split", "vanish"} <= forms


def test_fig3_two_routes_need_different_robot_counts():
    world = load("fig3_two_routes")
    fewest = min_robots(world)
    shortest = shortest_path(world)
    assert fewest.plan["min_robots"] == 1
    assert shortest.plan["robot_count"] == 2
    assert shortest.plan["length"] < _length(fewest.plan)
    for r in (fewest, shortest):
        assert rearrange.check(world, r)
    assert Oracle(world).min_robots(2) == 1


def _length(plan):
    p = plan["object_path"]
    return sum(abs(a[0] - b[0]) + abs(a[1] - b[1]) for a, b in zip(p, p[1:]))


def test_fig4_msr_is_the_worse_half_not_the_union():
    world = load("fig4_halves")
    whole = minimum_sufficient_robots(world).plan["msr"]
    mid = 8  # the solid wall between the halves spans x in [5, 8]
    halves = []
    for keep_left in (True, False):
        cut = (mid, 0, world.workspace[2], world.workspace[3]) if keep_left else \
            (0, 0, mid - 3, world.workspace[3])
        halves.append(minimum_sufficient_robots(
            dataclasses.replace(world, obstacles=world.obstacles + (cut,))).plan["msr"])
    assert halves == [2, 3]
    assert whole == max(halves) < sum(halves)


def test_fig5_paths_need_4_6_and_9_robots():
    world = load("fig5_4_6_9")
    ends = [(9, 14), (18, 17), (10, 7)]
    got = [min_robots(dataclasses.replace(world, object_goal=e)) for e in ends]
    assert [r.plan["min_robots"] for r in got] == [4, 6, 9]
    for r, e in zip(got, ends):
        assert rearrange.check(dataclasses.replace(world, object_goal=e), r)
    msr = minimum_sufficient_robots(world)
    assert msr.plan["msr"] == 9


def test_instance_files_round_trip():
    from rearrange.io.multirobot import to_dict

    for path in FILES:
        with open(path) as fh:
            data = json.load(fh)
        assert parse(to_dict(parse(data))) == parse(data)
