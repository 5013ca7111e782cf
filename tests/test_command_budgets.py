"""Every command holds ``--time-limit`` as a whole process: on an instance it cannot finish,
it stops with a status (exit 1) within the limit + 1 s of wall time, counted by the
caller from before the process starts, so start-up and imports are inside the budget.
Each case is a kind of work that once ran past its budget: a lower bound and a packing
order over a 200 x 200 room, the relaxed reachability of 289 bodies, parsing and replaying a
million-move plan, a roadmap build, a decomposition, drawing an animation."""
import importlib.util
import json
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
LIMIT = 1.0


def _room(size, bodies=(), goals=()):
    rows = [["#"] * size] + [["#"] + [" "] * (size - 2) + ["#"] for _ in range(size - 2)] \
        + [["#"] * size]
    goal = [r[:] for r in rows]
    rows[1][1] = "@"
    for (r, c), (gr, gc), name in zip(bodies, goals, "ABCDEFGHIJ"):
        rows[r][c] = name
        goal[gr][gc] = name
    return {"kind": "grid-push", "map": ["".join(r) for r in rows],
            "goal": ["".join(r) for r in goal]}


@pytest.fixture(scope="module")
def slow(tmp_path_factory):
    d = tmp_path_factory.mktemp("slow")
    files = {}

    def put(name, data):
        files[name] = d / name
        files[name].write_text(json.dumps(data))

    put("room.json", _room(200, [(5, 5)], [(197, 197)]))
    crowd = _room(40)
    crowd["bodies"] = {f"b{k}": [[3 + 2 * (k // 17), 3 + 2 * (k % 17)]] for k in range(289)}
    crowd["goal_bodies"] = {n: [[c[0][0], c[0][1] + 1]] for n, c in crowd["bodies"].items()}
    put("crowd.json", crowd)
    put("long.json", {"status": "solved", "moves": ("r" * 150 + "l" * 150) * 3330})
    # a body already home and a robot that wanders: a valid plan, slow only to draw
    put("still.json", _room(200, [(5, 5)], [(5, 5)]))
    put("wander.json", {"status": "solved", "moves": ("r" * 150 + "l" * 150) * 60})
    shelf = json.loads((ROOT / "instances" / "pebble" / "shelf20.json").read_text())
    shelf["roadmap"].update(transit_samples=1500, transfer_samples=1500)
    put("shelf.json", shelf)
    obstacles = [[x, y, x + 1, y + 1] for x in range(3, 57, 4) for y in range(3, 37, 4)]
    put("boxes.json", {"kind": "multirobot-boxes", "workspace": [0, 0, 60, 40],
                       "obstacles": obstacles,
                       "object": {"size": [1, 1], "start": [0, 0], "goal": [59, 39]},
                       "robots": {"size": [1, 1], "count": 3}})
    files["dir"] = d
    return files


CASES = {
    "solve": lambda f: ["solve", f["room.json"], "--out", f["dir"] / "plan.json"],
    "classify": lambda f: ["classify", f["crowd.json"]],
    "check": lambda f: ["check", f["room.json"], f["long.json"]],
    "render": lambda f: ["render", f["room.json"], f["long.json"], "--out", f["dir"] / "a.gif"],
    "render-drawing": lambda f: ["render", f["still.json"], f["wander.json"], "--out",
                                 f["dir"] / "w.gif"],
    "roadmap": lambda f: ["roadmap", f["shelf.json"], "--cache", f["dir"] / "cache"],
    "render-roadmap": lambda f: ["render", f["shelf.json"], "--view", "roadmap", "--out",
                                 f["dir"] / "r.png"],
    "robots": lambda f: ["robots", f["boxes.json"], "--min"],
    # the 3-D arm (the optional [arm] extra): grasps found while loading, the roadmap
    "solve-arm": lambda f: ["solve", ROOT / "instances" / "pebble" / "arm_cavity30.json",
                            "--out", f["dir"] / "arm.json"],
}
ARM = {"solve-arm"}


@pytest.mark.parametrize("case", sorted(CASES))
def test_a_command_stops_within_its_time_limit_as_a_whole_process(slow, case):
    if case in ARM and importlib.util.find_spec("pybullet") is None:
        pytest.skip("needs the optional [arm] extra")
    argv = [str(a) for a in CASES[case](slow)] + ["--time-limit", str(LIMIT)]
    t0 = time.perf_counter()
    env = dict(os.environ, REARRANGE_CACHE=str(slow["dir"] / f"cache-{case}"))  # empty
    r = subprocess.run([sys.executable, "-m", "rearrange", *argv], capture_output=True,
                       text=True, cwd=slow["dir"], env=env)
    took = time.perf_counter() - t0
    assert r.returncode == 1, (r.returncode, r.stdout[-400:], r.stderr[-400:])
    assert "limit" in r.stdout.lower(), r.stdout[-400:]
    assert "Traceback" not in r.stderr
    assert took < LIMIT + 1.0, f"{case}: {took:.2f} s for a {LIMIT:g} s limit"
    if case.startswith("render"):  # a picture cut short is not written, not even half
        assert not any(p.suffix in (".gif", ".png") for p in slow["dir"].iterdir())
