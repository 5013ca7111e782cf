"""The pebble planner on a 7-DOF URDF arm in 3-D (``kind: "pebble-arm"``, PyBullet): parsing
with one-line errors, the roadmap through ``ManipulationModel``, plans replayed by the
independent checker, the cache, the budget and headless rendering."""
from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

pytest.importorskip("pybullet")

import rearrange  # noqa: E402
from rearrange.budget import Budget  # noqa: E402
from rearrange.errors import InstanceError  # noqa: E402
from rearrange.io.pebble_arm import LIMITS, load_pebble_arm  # noqa: E402
from rearrange.result import Status  # noqa: E402

ROOT = Path(__file__).resolve().parent.parent
ONE = ROOT / "instances" / "pebble" / "arm_one.json"


def data_of(path=ONE) -> dict:
    return json.loads(Path(path).read_text())


@pytest.fixture(scope="module")
def one():
    return rearrange.load(ONE)


#: arm_one's roadmap, built by this code (offline work, ~40 s on a loaded machine); the slow
#: test below rebuilds it and compares.  If PyBullet's Panda URDF differs, the key differs
#: and the roadmap is simply rebuilt.
ROADMAP = ROOT / "tests" / "data" / "pebble_arm_one_roadmap.npz"


@pytest.fixture(scope="module")
def solved(one, tmp_path_factory):
    import shutil

    from rearrange.solver.pebble.cache import cache_path
    from rearrange.systems.pebble_arm import solve_rpg_arm

    cache = str(tmp_path_factory.mktemp("cache"))
    target = cache_path(one, cache)
    target.parent.mkdir(parents=True)
    shutil.copy(ROADMAP, target)
    result = solve_rpg_arm(one, budget=Budget(300), seed=0, cache_dir=cache)
    return result, cache


@pytest.mark.slow
def test_the_committed_roadmap_is_what_the_code_builds(one, tmp_path):
    from rearrange.solver.pebble.cache import load_roadmap, roadmap_for

    rm, cached = roadmap_for(one, tmp_path)
    assert not cached
    ref = load_roadmap(ROADMAP)
    for name, a in rm.arrays().items():
        assert np.array_equal(a, ref.arrays()[name]), name


# ------------------------------------------------------------------ parsing
@pytest.mark.parametrize("change, where, words", [
    ({"margin": float("nan")}, "margin", "finite"),
    ({"cylinder": {"radius": float("inf")}}, "cylinder.radius", "finite"),
    ({"start": [[0.6, 0.0]] * (LIMITS["objects"] + 1)}, "start", "limit"),
    ({"obstacles": [[0, 0, 0, 1, 1, 1]] * (LIMITS["obstacles"] + 1)}, "obstacles", "at most"),
    ({"robot": {"urdf": "no_such_robot/arm.urdf"}}, "robot.urdf", "pybullet_data"),
    ({"shelf": {"board": [0.8, 0, 0.5, 0.2], "z": 0.6, "clear": 0.3}}, "shelf.board", "min"),
    ({"resolution": 0.5}, "resolution", "within"),
    ({"safe": [0, 0, 0]}, "safe", "expected 7"),
])
def test_bad_files_are_one_line_errors(change, where, words):
    with pytest.raises(InstanceError) as err:
        load_pebble_arm({**data_of(), **change}, "bad.json")
    text = str(err.value)
    assert text.startswith("bad.json: field '" + where) and words in text and "\n" not in text


def test_unreachable_pose_is_rejected_by_name():
    with pytest.raises(InstanceError, match=r"goal\[0\].*(not on the shelf board|unreachable)"):
        load_pebble_arm({**data_of(), "goal": [[0.79, 0.24]]}, "bad.json")


def test_instance_files_match_the_schema():
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads((ROOT / "rearrange/io/schemas/pebble-arm.json").read_text())
    jsonschema.Draft202012Validator.check_schema(schema)
    v = jsonschema.Draft202012Validator(schema)
    files = sorted((ROOT / "instances" / "pebble").glob("arm_*.json"))
    assert len(files) >= 5
    for f in files:
        v.validate(json.loads(f.read_text()))
    assert not v.is_valid({**data_of(), "unknown_field": 1})


def test_urdf_by_path_gives_the_same_world(one, tmp_path):
    import pybullet_data

    path = Path(pybullet_data.getDataPath()) / "franka_panda" / "panda.urdf"
    d = data_of()
    d["robot"] = {**d["robot"], "urdf": str(path)}
    assert load_pebble_arm(d, str(tmp_path / "x.json")).key == one.key


# ------------------------------------------------------------------ the model
def test_grasps_put_the_tool_at_the_cylinder(one):
    sc = one.scene
    for p in one.poses:
        grasps = one.grasps(p)
        assert grasps, p
        centre = np.array(one.pose_xyz(p))
        centre[2] = one.shelf.z + one.grasp_height
        for q, transit, raised in grasps:
            tool, R = sc.tool_pose(q)
            assert np.linalg.norm(tool - centre) < 1e-4
            assert abs(R[2, 2]) < 1e-4 and abs(abs(R[2, 0]) - 1) < 1e-4    # side grasp
            # retraction: backed off horizontally; raised: the cylinder lifted
            assert sc.tool_pose(transit[0])[0][2] == pytest.approx(centre[2], abs=1e-4)
            assert sc.tool_pose(raised[0])[0][2] == pytest.approx(centre[2] + one.lift, abs=1e-4)
            assert one.config_free(np.array([q, *transit, *raised]), held=False).all()


def test_posture_step_keeps_the_grasp_and_nears_the_rest_pose(one):
    """IK with a rest pose slides each solution along the arm's self-motion: the tool stays
    on the grasp, the solution is no farther from q_s than the plain one, and the solutions
    come nearest to q_s first."""
    sc = one.scene
    safe = np.asarray(one.safe)
    centre = np.array(one.pose_xyz(one.poses[0]))
    centre[2] = one.shelf.z + one.grasp_height
    R = one.grasp_rotation(one.bearing(one.poses[0]), 0)
    rng = np.random.default_rng(5)
    seeds = [sc.lo + (sc.hi - sc.lo) * rng.random(len(sc.lo)) for _ in range(6)]
    plain = sc.ik(centre, R, seeds)
    rested = sc.ik(centre, R, seeds, rest=safe)
    assert plain and rested
    for q in rested:
        tool, Rq = sc.tool_pose(q)
        assert np.linalg.norm(tool - centre) < 1e-4 and np.abs(Rq - R).max() < 1e-3
        assert sc.within_limits(q)
    dist = [float(np.linalg.norm(q - safe)) for q in rested]
    assert dist == sorted(dist)
    assert dist[0] <= min(float(np.linalg.norm(q - safe)) for q in plain) + 1e-9


@pytest.mark.slow
def test_every_stable_pose_of_the_grid_shelf_is_reachable():
    """On arm_grid's roadmap (built, ~5 min on a loaded machine, or from the cache), every
    stable pose has a transit grasp joined to q_s and a transfer grasp in the transfer
    subgraph's largest component, so any pose can be emptied and filled."""
    import networkx as nx

    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.roadmap import MOVE, TRANSFER, TRANSIT

    w = rearrange.load(ROOT / "instances" / "pebble" / "arm_grid.json")
    rm, _ = roadmap_for(w)
    graphs = {m: nx.Graph() for m in (TRANSIT, TRANSFER)}
    for (u, v), kind in zip(rm.edges.tolist(), rm.kind):
        if kind == MOVE:
            graphs[int(rm.mode[u])].add_edge(u, v)
    from_safe = nx.node_connected_component(graphs[TRANSIT], rm.safe)
    main = max(nx.connected_components(graphs[TRANSFER]), key=len)
    for p in range(len(w.poses)):
        assert any(int(v) in from_safe for v in rm.grasp_vertices(p, TRANSIT)), p
        assert any(int(v) in main for v in rm.grasp_vertices(p, TRANSFER)), p


def test_edge_steps_bound_the_motion(one):
    """No point of the arm moves farther than the resolution between samples: the tool point
    of consecutive samples is at most that far apart."""
    q0 = np.asarray(one.safe)
    q1 = one.grasps(one.poses[0])[0][0]
    n = one.steps(q0, q1, held=True)
    pts = [one.scene.tool_pose(q0 + t * (q1 - q0))[0] for t in np.linspace(0, 1, n + 1)]
    assert max(np.linalg.norm(np.diff(pts, axis=0), axis=1)) <= one.resolution + 1e-9


# ------------------------------------------------------------------ solving and checking
def test_solve_and_replay(one, solved):
    result, _ = solved
    assert result.status is Status.SOLVED
    plan = rearrange.plan_to_dict(one, result)
    assert plan["kind"] == "pebble-arm" and plan["actions"]
    report = rearrange.check(one, plan)
    assert report, report
    s = result.stats
    assert s["roadmap_vertices"] > 0 and s["roadmap_edges"] > 0


def test_plan_matches_the_plan_schema(one, solved):
    jsonschema = pytest.importorskip("jsonschema")
    schema = json.loads((ROOT / "rearrange/io/schemas/plan-pebble-arm.json").read_text())
    plan = json.loads(json.dumps(rearrange.plan_to_dict(one, solved[0])))
    jsonschema.Draft202012Validator(schema).validate(plan)


def test_same_seed_same_plan_from_the_cache(one, solved):
    from rearrange.systems.pebble_arm import solve_rpg_arm

    first, cache = solved
    again = solve_rpg_arm(one, budget=Budget(600), seed=0, cache_dir=cache)
    assert again.stats["roadmap_cached"] is True
    assert again.plan["actions"] == first.plan["actions"]


def _plan(one, solved):
    return json.loads(json.dumps(rearrange.plan_to_dict(one, solved[0])))


def test_checker_rejects_a_missed_grasp(one, solved):
    plan = _plan(one, solved)
    a = plan["actions"][0]
    assert len(a["reach"]) >= 2
    a["reach"] = a["reach"][:-1]        # close the gripper one retraction state short
    a["transfer"] = [a["reach"][-1]] + a["transfer"]
    report = rearrange.check(one, plan)
    assert not report and "grasp: no cylinder between the fingers" in report.message


def test_checker_rejects_a_collision_with_the_shelf(one, solved):
    """From the first grasp, pitch the shoulder forward until the hand is in the board; the
    reach that dips there and comes back is refused."""
    plan = _plan(one, solved)
    a = plan["actions"][0]
    grasp = np.asarray(a["reach"][-1])
    bad = None
    for dq in np.linspace(0.02, 0.6, 30):
        q = grasp.copy()
        q[1] += dq
        if one.scene.within_limits(q) and not one.config_free(q, held=False, margin=0.0):
            bad = q
            break
    assert bad is not None
    a["reach"] = a["reach"] + [bad.tolist(), grasp.tolist()]
    report = rearrange.check(one, plan)
    assert not report and "reach: the arm touches" in report.message


def test_the_library_prints_nothing_into_a_commands_output(one, solved, tmp_path):
    """PyBullet writes its build time on the process's standard error when it loads: a
    second line beside a bad input's one error line, noise in every command's output."""
    import subprocess
    import sys

    path = tmp_path / "plan.json"
    path.write_text(json.dumps(_plan(one, solved)))
    r = subprocess.run([sys.executable, "-m", "rearrange", "check", str(ONE), str(path)],
                       capture_output=True, text=True)
    assert (r.returncode, r.stdout, r.stderr) == (0, "valid\n", "")


def test_checker_rejects_a_missing_goal(one, solved):
    plan = _plan(one, solved)
    plan["actions"] = []
    report = rearrange.check(one, plan)
    assert not report and "goal" in report.message


def test_a_time_limit_holds_while_the_roadmap_is_built(tmp_path):
    result = rearrange.solve(rearrange.load(ONE), "rpg", time_limit=1.0,
                             cache_dir=str(tmp_path))
    assert result.status is Status.LIMIT
    assert result.stats["time_total"] < 1.0 + 8.0    # one batch of edges past the limit
    assert not list(tmp_path.rglob("*.npz"))          # nothing half-built is cached


# ------------------------------------------------------------------ rendering
def test_render_png_and_gif(one, solved, tmp_path):
    from PIL import Image

    png, gif = tmp_path / "scene.png", tmp_path / "plan.gif"
    rearrange.render(one, None, png)
    rearrange.render(one, rearrange.plan_to_dict(one, solved[0]), gif)
    with Image.open(png) as im:
        assert im.size == (960, 360)
        assert len(set(np.asarray(im.convert("L")).ravel().tolist())) > 10   # not blank
    with Image.open(gif) as im:
        assert im.n_frames > 5


def test_one_line_errors_from_the_cli(tmp_path, capsys):
    from rearrange.cli import main

    bad = tmp_path / "bad.json"
    bad.write_text(json.dumps({**data_of(), "lift": -1}))
    assert main(["solve", str(bad)]) == 2
    err = capsys.readouterr().err.strip()
    assert err and err.count("\n") == 0 and "lift" in err


# ------------------------------------------------------------------ the roadmap cache
def test_a_corrupt_cache_file_is_discarded_and_rebuilt(tmp_path):
    """Shared with the planar world (same cache code); the planar tiny world builds fast."""
    from rearrange.solver.pebble.cache import cache_path, load_roadmap, roadmap_for

    from rearrange.io.pebble import load_pebble

    data = data_of(ROOT / "instances" / "pebble" / "tiny.json")
    world = load_pebble({**data, "roadmap": {"transit_samples": 15, "transfer_samples": 15}},
                        "tiny.json")
    rm, cached = roadmap_for(world, tmp_path)
    path = cache_path(world, tmp_path)
    assert not cached and path.exists()
    assert roadmap_for(world, tmp_path)[1] is True
    # a truncated file
    path.write_bytes(path.read_bytes()[: path.stat().st_size // 2])
    again, cached = roadmap_for(world, tmp_path)
    assert not cached and np.array_equal(again.edges, rm.edges)
    assert np.array_equal(load_roadmap(path).hits, rm.hits)
    # a readable file whose arrays no longer match their digest
    with np.load(path) as z:
        arrays = {k: z[k] for k in z.files}
    arrays["length"] = arrays["length"] * 2
    with open(path, "wb") as f:
        np.savez_compressed(f, **arrays)
    with pytest.raises(ValueError, match="digest"):
        load_roadmap(path)
    fixed, cached = roadmap_for(world, tmp_path)
    assert not cached and np.allclose(fixed.length, rm.length)
