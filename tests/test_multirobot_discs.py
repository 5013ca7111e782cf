"""Disc worlds (Lindzey et al. 2014, Sec. 7 "Polygonal Obstacles"): parsing, the exact
decomposition against sampling, the PRM FTG's monotonicity, plans replayed by the checker."""
import json
import math
import os

import pytest
from hypothesis import given, settings, strategies as st
from shapely.geometry import Point

import rearrange
from rearrange.budget import Budget
from rearrange.errors import InstanceError, PlanError
from rearrange.geometry.discs import DiscWorld, is_bijection, relation, robot_components
from rearrange.geometry.discs_decomposition import decompose
from rearrange.io.multirobot_discs import parse
from rearrange.solver.multirobot.discs_prepare import DiscPrepared, with_prm
from rearrange.systems import multirobot_discs as MD

HERE = os.path.join(os.path.dirname(__file__), "..", "instances", "multirobot")

BASE = {"kind": "multirobot-discs", "workspace": [[0, 0], [6, 0], [6, 3], [0, 3]],
        "obstacles": [[[3, 0], [3.5, 0], [3.5, 1.2], [3, 1.2]]],
        "object": {"radius": 0.5, "start": [1, 1.5], "goal": [5, 1.5]},
        "robots": {"radius": 0.25, "start": [[0.3, 0.3], [0.3, 2.7]]}}


def world(**changes):
    d = json.loads(json.dumps(BASE))
    for k, v in changes.items():
        d[k] = v
    return parse(d, "t.json")


@pytest.mark.parametrize("change, message", [
    ({"workspace": [[0, 0], [2, 2], [2, 0], [0, 2]]}, "invalid polygon"),
    ({"obstacles": ["POLYGON ((0 0, 1 0"]}, "bad WKT"),
    ({"object": {"radius": 0, "start": [1, 1.5]}}, "radius must be positive"),
    ({"object": {"radius": 0.5, "start": [3.2, 1.0]}}, "overlaps an obstacle"),
    ({"object": {"radius": 0.5, "start": [0.2, 1.5]}}, "overlaps an obstacle"),
    ({"robots": {"radius": 0.25, "start": [[0.3, 0.3], [0.5, 0.3]]}}, "overlaps robot 0"),
    ({"robots": {"radius": 0.25, "start": [[1.2, 1.5]]}}, "overlaps the object"),
    ({"tolerance": 0.5}, "tolerance"),
    ({"object": {"radius": 0.5, "start": [1e300, 1.5]}}, "limit"),
    ({"obstacles": [[[0, 0]] * 3]}, "invalid polygon"),
    ({"obstacles": [[[0, 0], [1, 0]]]}, "at least 3"),
])
def test_bad_instances_are_one_line_errors(change, message):
    with pytest.raises(InstanceError) as exc:
        world(**change)
    assert message in str(exc.value) and "\n" not in str(exc.value)
    assert str(exc.value).startswith("t.json: field")


def test_nan_and_too_many_vertices():
    d = json.loads(json.dumps(BASE))
    d["object"]["start"] = [float("nan"), 1.0]
    with pytest.raises(InstanceError, match="finite"):
        parse(d, "t.json")
    d = json.loads(json.dumps(BASE))
    ring = [[3 + 0.2 * math.cos(k * 2 * math.pi / 21000), 2 + 0.2 * math.sin(
        k * 2 * math.pi / 21000)] for k in range(21000)]
    d["obstacles"] = [ring]
    with pytest.raises(InstanceError, match="vertices, above the limit"):
        parse(d, "t.json")


def test_wkt_with_hole_is_accepted():
    w = world(obstacles=["POLYGON ((2.5 0.9, 4 0.9, 4 2.1, 2.5 2.1, 2.5 0.9), "
                         "(2.9 1.3, 3.6 1.3, 3.6 1.7, 2.9 1.7, 2.9 1.3))"])
    assert len(w.obstacles) == 1


SMALL = DiscWorld.make([[0, 0], [6, 0], [6, 3.5], [0, 3.5]],
                       [[[2.8, 0], [3.4, 0], [3.4, 1.3], [2.8, 1.3]]], 0.5, (1, 1.75),
                       (5, 1.75), 0.3)


@pytest.fixture(scope="module")
def dec():
    return decompose(SMALL, Budget(60))


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_points_of_a_tile_share_its_components(dec, data):
    """N(q) and the component structure are the tile's for points inside it."""
    tile = data.draw(st.sampled_from(dec.tiles))
    inner = tile.polygon.buffer(-0.02)
    if inner.is_empty:
        return
    x0, y0, x1, y1 = inner.bounds
    fx = data.draw(st.floats(0, 1))
    fy = data.draw(st.floats(0, 1))
    q = (x0 + fx * (x1 - x0), y0 + fy * (y1 - y0))
    if not inner.contains(Point(q)):
        return
    comps = robot_components(SMALL, q)
    assert len(comps) == tile.ncomp
    rel = relation(SMALL, q, tile.rep, comps, tile.comps)
    from shapely.geometry import LineString
    if tile.polygon.contains(LineString([q, tile.rep])):
        assert is_bijection(rel, len(comps), tile.ncomp)


def test_neighbouring_ecs_could_not_be_merged(dec):
    """Across every boundary between two ECs the components do not correspond one to
    one; tiles joined into one EC do."""
    assert dec.adjacency
    for (t, u), rel in dec.adjacency.items():
        a, b = dec.tiles[t], dec.tiles[u]
        if a.ec != b.ec:
            assert not is_bijection(rel, a.ncomp, b.ncomp)
    assert len(dec.ecs) > 1 and dec.wedges


def test_more_samples_never_lose_a_solution():
    """The FTG of n samples is a subgraph of the FTG of more (same seed)."""
    pts = [SMALL.object_start, SMALL.object_goal]
    small = DiscPrepared(with_prm(SMALL, samples=25, seed=3), pts).ftg
    big = DiscPrepared(with_prm(SMALL, samples=50, seed=3), pts).ftg
    where = {big.nodes[v]["pos"]: v for v in big.nodes}
    assert all(small.nodes[v]["pos"] in where for v in small.nodes)
    assert small.number_of_edges() < big.number_of_edges()
    for u, v, d in small.edges(data=True):
        bu, bv = where[small.nodes[u]["pos"]], where[small.nodes[v]["pos"]]
        e = big.edges[bu, bv]["edge"]
        assert (e.pushers, e.relation, e.length) == (d["edge"].pushers, d["edge"].relation,
                                                     d["edge"].length)


def _solve_and_check(name, method=None, **opts):
    """Solve and replay; a question that chooses the robots (P1, P3) is asked of the world
    without the instance's robot starts (a plan may not change what the instance fixes)."""
    import dataclasses

    w = rearrange.load(os.path.join(HERE, name + ".json"))
    assert w.note
    if method in ("p1", "min-robots", "shortest"):  # they choose the placement: no starts
        w = dataclasses.replace(w, robot_starts=None, robot_count=None)
    r = rearrange.solve(w, method, time_limit=240, **opts)
    if r:
        report = rearrange.check(w, r)
        assert report, report
    return w, r


def test_wedge_corner_is_solved_and_replays():
    w, r = _solve_and_check("discs_wedge_corner")
    assert r.status.value == "solved"
    assert r.stats["wedges"] >= 4


def test_plan_is_deterministic_and_checker_rejects_tampering():
    w = rearrange.load(os.path.join(HERE, "discs_wedge_corner.json"))
    a = rearrange.plan_to_dict(w, rearrange.solve(w, time_limit=240))
    b = rearrange.plan_to_dict(w, rearrange.solve(w, time_limit=240))
    assert a["steps"] == b["steps"]
    bad = json.loads(json.dumps(a))
    k = next(i for i, s in enumerate(bad["steps"]) if i and s["object"] !=
             bad["steps"][i - 1]["object"])
    bad["steps"][k]["object"][0] += 0.3  # the object leaves its pushers
    assert not rearrange.check(w, bad)
    bad = json.loads(json.dumps(a))
    bad["robots_start"][0] = [1.0, 1.0]
    with pytest.raises(PlanError, match="instance fixes"):
        rearrange.check(w, bad)
    bad = json.loads(json.dumps(a))
    bad["steps"][0]["robots"][0] = [float("inf"), 0]
    with pytest.raises(PlanError, match="finite"):
        rearrange.check(w, bad)
    bad = json.loads(json.dumps(a))
    bad["steps"][-1]["robots"][0] = list(bad["steps"][-1]["object"])
    assert not rearrange.check(w, bad)


@pytest.mark.parametrize("name, robots", [("discs_two_pushers", 2),
                                          ("discs_corridor_pinch", 2),
                                          ("discs_wedge_corner", 2)])
def test_designed_instances(name, robots):
    w, r = _solve_and_check(name)
    assert r.status.value == "solved"
    _, m = _solve_and_check(name, "min-robots")
    assert m.plan["min_robots"] == robots


def test_no_solution_instance():
    w, r = _solve_and_check("discs_no_solution")
    assert r.status.value == "infeasible"
    _, m = _solve_and_check("discs_no_solution", "min-robots")
    assert m.plan["min_robots"] is None


def test_corridor_pinch_separates_robots():
    """Inside the corridor no robot passes the object: N = 2 there."""
    w = rearrange.load(os.path.join(HERE, "discs_corridor_pinch.json"))
    assert len(robot_components(w, (6.0, 2.5))) == 2
    assert len(robot_components(w, (2.0, 2.5))) == 1


def test_schemas_accept_the_instances_and_a_plan(tmp_path):
    jsonschema = pytest.importorskip("jsonschema")
    base = os.path.join(os.path.dirname(rearrange.__file__), "io", "schemas")
    inst = json.load(open(os.path.join(base, "multirobot-discs.json")))
    plan = json.load(open(os.path.join(base, "plan-multirobot-discs.json")))
    import glob
    for f in glob.glob(os.path.join(HERE, "discs_*.json")):
        jsonschema.validate(json.load(open(f)), inst)
    w = rearrange.load(os.path.join(HERE, "discs_wedge_corner.json"))
    d = rearrange.plan_to_dict(w, rearrange.solve(w, time_limit=240))
    jsonschema.validate(json.loads(json.dumps(d)), plan)
    assert rearrange.check(w, d)  # the plan the schema accepts also replays


def test_render_tiling_and_animation(tmp_path):
    w = rearrange.load(os.path.join(HERE, "discs_wedge_corner.json"))
    d = rearrange.plan_to_dict(w, rearrange.solve(w, time_limit=240))
    png = rearrange.render(w, d, tmp_path / "t.png", view="tiling")
    gif = rearrange.render(w, d, tmp_path / "a.gif")
    assert os.path.getsize(png) > 1000 and os.path.getsize(gif) > 1000


def test_cli_robots_min_json(capsys):
    from rearrange.cli import main

    assert main(["robots", os.path.join(HERE, "discs_wedge_corner.json"), "--min",
                 "--json"]) == 0
    assert json.loads(capsys.readouterr().out) == {"min_robots": 2}


def test_cli_robots_msr_json(capsys):
    """P4 on the roadmap: every push is a tandem push, so the bound is at least 2."""
    from rearrange.cli import main

    assert main(["robots", os.path.join(HERE, "discs_wedge_corner.json"), "--msr",
                 "--json"]) == 0
    out = json.loads(capsys.readouterr().out)
    assert out["msr"] >= 2 and len(out["pair"]) == 2


ALCOVE = "discs_alcove_three"


def test_alcove_instance_needs_three_robots():
    """Robots that push the object down the corridor stay behind it and can only push it
    down and to the right; the turn into the goal branch takes one of them and a robot
    that waited in the alcove the object cuts off.  P3 gives 3 with a valid plan, P1 with
    2 is infeasible on the same FTG, and P2 from the three given starts is solved."""
    import dataclasses

    w, m = _solve_and_check(ALCOVE, "min-robots")
    assert m.status.value == "optimal" and m.plan["min_robots"] == 3
    assert m.plan["robot_count"] == 3
    free = dataclasses.replace(w, robot_starts=None, robot_count=None)
    fewer = rearrange.solve(free, "p1", team_size=2, time_limit=240)
    assert fewer.status.value == "infeasible"
    w, r = _solve_and_check(ALCOVE)
    assert r.status.value == "solved" and len(r.plan["robots_start"]) == 3


def test_alcove_corridor_cuts_off_the_alcove():
    """With the object in the corridor the robots behind it and the alcove are in
    different components of Q_R^free; with the object in the start room they are one."""
    from shapely.geometry import Point

    w = rearrange.load(os.path.join(HERE, ALCOVE + ".json"))
    behind, alcove = (5.0, 7.6), (9.0, 2.6)
    comps = robot_components(w, (6.5, 6.47))
    assert len(comps) == 2
    assert not any(c.contains(Point(behind)) and c.contains(Point(alcove)) for c in comps)
    comps = robot_components(w, w.object_start)
    assert any(c.contains(Point(behind)) and c.contains(Point(alcove)) for c in comps)


@pytest.mark.slow
def test_alcove_answer_survives_denser_roadmaps_and_the_walk_model():
    """The answer is not an artefact of a sparse roadmap: 300 samples and other seeds
    still need 3 robots; the CP-SAT walk model, over walks of at most 16 pushes, also
    needs 3 and finds none for 2."""
    import dataclasses

    from rearrange.solver.multirobot.optimize import min_robots_prepared
    from rearrange.solver.multirobot.prepare import prepared
    from rearrange.solver.multirobot.walk import _solve, relevant

    w = rearrange.load(os.path.join(HERE, ALCOVE + ".json"))
    w = dataclasses.replace(w, robot_starts=None, robot_count=None)
    pts = [w.object_start, w.object_goal]
    for samples, seed in ((300, 0), (None, 1), (150, 2)):
        prep = prepared(with_prm(w, samples, None, seed), pts, Budget(600))
        assert min_robots_prepared(prep, 0, 1, Budget(600)) == ("found", 3)
    prep = prepared(with_prm(w), pts, Budget(600))
    nodes, ds, dg = relevant(prep, 0, 1)
    out, dec = _solve(prep, 0, 1, 16, Budget(300), 0, {}, ds, dg, team=None, team_max=32,
                      minimize=True, start_counts=None)
    assert out.status == "optimal" and dec["team"] == 3
    out, dec = _solve(prep, 0, 1, 16, Budget(300), 0, {}, ds, dg, team=2, team_max=2,
                      minimize=False, start_counts=None)
    assert out.status == "infeasible" and dec is None
