"""Read ``kind: "pebble-arm"`` instance files (schema ``rearrange/io/schemas/pebble-arm.json``,
described in docs/pebble_arm.md).

Lengths are metres; angles in the file are degrees (joint configurations in plan files are
radians).  Every problem raises :class:`~rearrange.errors.InstanceError` naming the file and
the field: a number that is not finite, a size over its limit (:data:`LIMITS`), a URDF that
is neither a file nor a ``pybullet_data`` name, cylinders off the board or overlapping, poses
the arm cannot grasp, a safe configuration that collides.

Schema (defaults in brackets)::

    kind              "pebble-arm"
    robot             {"urdf": ["franka_panda/panda.urdf"]  (path, relative to the instance
                       file, or a pybullet_data name), "base": [[0, 0, 0]], "base_yaw": [0],
                       "joints": [null: the revolute joints], "tool_link": [panda_grasptarget],
                       "fingers": [{"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}]}
    shelf             {"board": [xmin, ymin, xmax, ymax], "z": board top, "clear": free height,
                       "wall": [0.02], "sides": [true], "top": [true], "cabinet": [false]}
                      (opens towards -x; the board is a slab, or a cabinet down to the floor)
    obstacles         [[xmin, ymin, zmin, xmax, ymax, zmax], ...]                      [[]]
    cylinder          {"radius": [0.025], "height": [0.12]}
    safe              q_s, one angle per arm joint (degrees)
    approach_angles   [[-30, -15, 0, 15, 30]]  yaw of the horizontal approach (degrees)
    grasp_height [height/2]  retract [0.05]  retract_levels [2]  lift [0.02]
    margin [0.008]  resolution [margin]  ik_seeds [3]  max_grasps [4] (per pose)
    poses             [[x, y], ...] | {"count": n, "seed": s}                         [[]]
    start, goal       [[x, y], ...] (k each)
    roadmap           {"transit_samples": [120], "transfer_samples": [120], "seed": [0]}
    name, comment     free text; grid: goal poses of benchmarks/pebble.py (ignored here)
"""
from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import replace
from pathlib import Path
from typing import Any, NoReturn

import numpy as np

from rearrange.errors import InstanceError

#: documented limits on sizes (bigger files are rejected, not attempted)
LIMITS = {"poses": 200, "objects": 64, "obstacles": 100, "approach_angles": 36,
          "retract_levels": 5, "ik_seeds": 32, "grasps": 64, "samples": 20000, "joints": 16}
PANDA: dict[str, Any] = {
    "urdf": "franka_panda/panda.urdf", "tool_link": "panda_grasptarget",
    "fingers": {"panda_finger_joint1": 0.04, "panda_finger_joint2": 0.04}}


def resolve_urdf(name: str, source, fail: Callable[[str, str], NoReturn]) -> str:
    """A URDF path (absolute, or relative to the instance file) or a ``pybullet_data`` name."""
    p = Path(name)
    cands = [p] if p.is_absolute() else (
        [Path(source).parent / p] if source else []) + [Path.cwd() / p]
    try:
        import pybullet_data

        cands.append(Path(pybullet_data.getDataPath()) / name)
    except ImportError:
        fail("field 'robot.urdf'", "the pebble-arm world needs PyBullet: "
                                   "pip install 'rearrange[arm]'")
    for c in cands:
        if c.is_file():
            return str(c.resolve())
    fail("field 'robot.urdf'", f"{name!r} is neither a file nor a pybullet_data name")


def load_pebble_arm(data: dict, source: str | None = None):
    from rearrange.geometry.shelf3d import ArmWorld, Robot, ShelfBoxes

    def fail(where: str, problem: str) -> NoReturn:
        raise InstanceError(source, where, problem)

    def num(value, where):
        if not isinstance(value, (int, float)) or isinstance(value, bool):
            fail(f"field '{where}'", "expected a number")
        if not math.isfinite(value):
            fail(f"field '{where}'", f"must be finite, got {value!r}")
        return float(value)

    def number(d, key, where, default=None, positive=True):
        v = d.get(key, default)
        if v is None:
            fail(f"field '{where}'", "missing")
        v = num(v, where)
        if positive and v <= 0:
            fail(f"field '{where}'", "must be positive")
        return v

    def num_list(value, where, length=None, limit=None):
        if not isinstance(value, list):
            fail(f"field '{where}'", "expected a list of numbers")
        if limit is not None and len(value) > limit:
            fail(f"field '{where}'", f"{len(value)} entries, over the limit of {limit}")
        if length is not None and len(value) != length:
            fail(f"field '{where}'", f"expected {length} numbers, got {len(value)}")
        return [num(v, f"{where}[{i}]") for i, v in enumerate(value)]

    def integer(d, key, where, default, lo, hi):
        v = d.get(key, default)
        if not isinstance(v, int) or isinstance(v, bool):
            fail(f"field '{where}'", "expected a whole number")
        if not lo <= v <= hi:
            fail(f"field '{where}'", f"must be within [{lo}, {hi}], got {v}")
        return v

    def obj(d, key, required=True):
        v = d.get(key, None if required else {})
        if not isinstance(v, dict):
            fail(f"field '{key}'", "missing or not an object")
        return v

    r = obj(data, "robot", required=False)
    urdf_name = r.get("urdf", PANDA["urdf"])
    if not isinstance(urdf_name, str) or not urdf_name:
        fail("field 'robot.urdf'", "expected a path or a pybullet_data name")
    urdf = resolve_urdf(urdf_name, source, fail)
    panda = Path(urdf).name == Path(PANDA["urdf"]).name     # by name or by path
    tool = r.get("tool_link", PANDA["tool_link"] if panda else None)
    if not isinstance(tool, str):
        fail("field 'robot.tool_link'", "expected the name of the URDF's tool link")
    fingers = r.get("fingers", PANDA["fingers"] if panda else {})
    if not isinstance(fingers, dict):
        fail("field 'robot.fingers'", "expected {joint name: open position}")
    fingers = tuple((str(k), num(v, f"robot.fingers.{k}")) for k, v in sorted(fingers.items()))
    joints = r.get("joints")
    if joints is not None and (not isinstance(joints, list) or not all(
            isinstance(j, str) for j in joints) or len(joints) > LIMITS["joints"]):
        fail("field 'robot.joints'", f"expected up to {LIMITS['joints']} joint names")
    robot = Robot(urdf, tuple(num_list(r.get("base", [0, 0, 0]), "robot.base", 3)),
                  math.radians(number(r, "base_yaw", "robot.base_yaw", 0, positive=False)),
                  tuple(joints) if joints else None, tool, fingers)

    sh = obj(data, "shelf")
    board = num_list(sh.get("board"), "shelf.board", 4)
    if board[2] <= board[0] or board[3] <= board[1]:
        fail("field 'shelf.board'", "expected [xmin, ymin, xmax, ymax] with min < max")
    for flag in ("sides", "top", "cabinet"):
        if not isinstance(sh.get(flag, flag != "cabinet"), bool):
            fail(f"field 'shelf.{flag}'", "must be true or false")
    shelf = ShelfBoxes(tuple(board), number(sh, "z", "shelf.z"), number(sh, "clear", "shelf.clear"),
                       number(sh, "wall", "shelf.wall", 0.02), sh.get("sides", True),
                       sh.get("top", True), sh.get("cabinet", False))
    obst = data.get("obstacles", [])
    if not isinstance(obst, list) or len(obst) > LIMITS["obstacles"]:
        fail("field 'obstacles'", f"expected a list of at most {LIMITS['obstacles']} boxes")
    obstacles = []
    for i, b in enumerate(obst):
        v = num_list(b, f"obstacles[{i}]", 6)
        if not all(v[j] < v[j + 3] for j in range(3)):
            fail(f"field 'obstacles[{i}]'", "expected [xmin, ymin, zmin, xmax, ymax, zmax]")
        obstacles.append((tuple(v[:3]), tuple(v[3:])))
    cyl = obj(data, "cylinder", required=False)
    radius = number(cyl, "radius", "cylinder.radius", 0.025)
    height = number(cyl, "height", "cylinder.height", 0.12)

    angles = num_list(data.get("approach_angles", [-30, -15, 0, 15, 30]), "approach_angles",
                      limit=LIMITS["approach_angles"])
    if not angles:
        fail("field 'approach_angles'", "need at least one approach angle")
    margin = number(data, "margin", "margin", 0.008)
    if margin > 0.1:
        fail("field 'margin'", f"at most 0.1 m, got {margin:g}")
    resolution = number(data, "resolution", "resolution", margin)
    if not 0.001 <= resolution <= margin:
        fail("field 'resolution'", f"must be within [0.001, margin = {margin:g}] m")
    rm = data.get("roadmap", {})
    if not isinstance(rm, dict):
        fail("field 'roadmap'", "expected an object")
    for key in ("transit_samples", "transfer_samples"):
        integer(rm, key, f"roadmap.{key}", 120, 0, LIMITS["samples"])
    integer(rm, "seed", "roadmap.seed", 0, 0, 2 ** 32 - 1)
    grasp_h = number(data, "grasp_height", "grasp_height", height / 2)
    if grasp_h >= height:
        fail("field 'grasp_height'", f"must be below the cylinder's height {height:g}")

    world = ArmWorld(robot, shelf, tuple(obstacles), radius, height, (), (), (), (),
                     tuple(math.radians(a) for a in angles), grasp_h,
                     number(data, "retract", "retract", 0.05),
                     integer(data, "retract_levels", "retract_levels", 2, 1,
                             LIMITS["retract_levels"]),
                     number(data, "lift", "lift", 0.02), margin, resolution,
                     integer(data, "ik_seeds", "ik_seeds", 3, 1, LIMITS["ik_seeds"]),
                     integer(data, "max_grasps", "max_grasps", 4, 1, LIMITS["grasps"]),
                     dict(rm), source, dict(data))
    try:
        dof = len(world.scene.joints)
    except (KeyError, ValueError) as exc:
        fail("field 'robot'", f"the URDF has no such joint or link: {exc}")
    except Exception as exc:  # PyBullet reports a bad URDF as pybullet.error
        fail("field 'robot.urdf'", f"PyBullet cannot load it: {exc}")
    safe = tuple(math.radians(v) for v in num_list(data.get("safe"), "safe", dof))

    arr = {}
    for name in ("start", "goal"):
        pts = data.get(name)
        if not isinstance(pts, list) or not pts:
            fail(f"field '{name}'", "expected a non-empty list of [x, y] poses")
        if len(pts) > LIMITS["objects"]:
            fail(f"field '{name}'", f"{len(pts)} objects, over the limit of {LIMITS['objects']}")
        arr[name] = [tuple(num_list(p, f"{name}[{i}]", 2)) for i, p in enumerate(pts)]
        for i, p in enumerate(arr[name]):
            for j in range(i):
                if math.dist(p, arr[name][j]) < 2 * radius + margin + 1e-9:
                    fail(f"field '{name}[{i}]'", f"cylinder overlaps {name}[{j}] (or is closer "
                                                 f"than the collision margin {margin:g})")
    if len(arr["start"]) != len(arr["goal"]):
        fail("field 'goal'", f"{len(arr['goal'])} poses but start has {len(arr['start'])}")
    spec = data.get("poses", [])
    sampled = isinstance(spec, dict)
    if sampled:
        count = integer(spec, "count", "poses.count", None, 1, LIMITS["poses"])
        rng = np.random.default_rng(integer(spec, "seed", "poses.seed", 0, 0, 2 ** 32 - 1))
        x0, y0, x1, y1 = board
        listed: list[tuple[float, ...]] = []
        for _ in range(50 * count):
            if len(listed) == 3 * count:
                break
            p = (round(float(rng.uniform(x0 + radius, x1 - radius)), 4),
                 round(float(rng.uniform(y0 + radius, y1 - radius)), 4))
            if all(math.dist(p, o) >= 0.75 * radius for o in listed) and \
                    not world.disc_problem(p, margin):
                listed.append(p)
    elif isinstance(spec, list):
        if len(spec) > LIMITS["poses"]:
            fail("field 'poses'", f"{len(spec)} poses, over the limit of {LIMITS['poses']}")
        listed = [tuple(num_list(p, f"poses[{i}]", 2)) for i, p in enumerate(spec)]
    else:
        fail("field 'poses'", "expected a list of [x, y] or {\"count\": n, \"seed\": s}")
    where: dict[tuple, str | None] = {}  # pose key -> the field that names it
    for name in ("start", "goal"):
        for i, p in enumerate(arr[name]):
            where.setdefault(_key(p), f"{name}[{i}]")
    for i, p in enumerate(listed):
        where.setdefault(_key(p), None if sampled else f"poses[{i}]")
    allp = list(where)
    if len(allp) > LIMITS["poses"]:
        fail("field 'poses'", f"{len(allp)} stable poses, over the limit of {LIMITS['poses']}")
    world = replace(world, safe=safe, poses=tuple(allp))
    if not world.config_free(np.asarray(safe), held=False):
        fail("field 'safe'", "the safe configuration collides with the shelf or an obstacle")
    safe_hits = world.pose_hits(np.asarray(safe), held=False)
    from rearrange.io import LOAD_BUDGET

    budget = LOAD_BUDGET.get()  # the command's: a pose's grasps are many IK solves
    keep, extra = [], 0
    for i, p in enumerate(allp):
        if where[p] is None and extra >= count:
            continue                  # enough sampled poses: the rest are not looked at
        if budget is not None:
            budget.check("loading: the stable poses' grasps")
        why = world.disc_problem(p, margin)
        if not why and safe_hits[i]:
            why = "the safe configuration touches the cylinder"
        if not why and not world.grasps(p):
            why = "unreachable: no collision-free side grasp"
        if why and where[p] is not None:
            fail(f"field '{where[p]}'", f"{why} at ({p[0]:g}, {p[1]:g})")
        if not why:
            keep.append(p)
            extra += where[p] is None
    if sampled:
        world = _carry(world, replace(world, poses=tuple(keep)), ("_grasp_memo",))
    index = {p: i for i, p in enumerate(world.poses)}
    out = replace(world, start=tuple(sorted(index[_key(p)] for p in arr["start"])),
                  goal=tuple(sorted(index[_key(p)] for p in arr["goal"])))
    return _carry(world, out, ("_grasp_memo", "scene", "_sweep", "key"))


def _carry(old, new, names):
    """Reuse ``old``'s computed properties that do not depend on what changed (the PyBullet
    scene is costly to load)."""
    for n in names:
        if n in old.__dict__:
            new.__dict__[n] = old.__dict__[n]
    return new


def _key(p) -> tuple:
    return (round(float(p[0]), 9), round(float(p[1]), 9))
