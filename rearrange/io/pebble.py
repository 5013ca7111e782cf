"""Read ``kind: "pebble-shelf"`` instance files (schema in docs/pebble.md).

Lengths are metres, angles in the file are degrees (joint configurations in plan files are
radians).  Every problem raises :class:`~rearrange.errors.InstanceError` naming the file, the
field and what is wrong: overlapping start or goal discs, discs outside the shelf or in an
obstacle, poses the arm cannot grasp, a safe configuration that is not clear.

Stable poses are a list, or ``{"count": n, "seed": s}`` to sample ``n`` collision-free,
graspable poses; the start and goal poses are always stable poses too.

Schema (defaults in brackets)::

    kind              "pebble-shelf"
    shelf             {"interior": [xmin, ymin, xmax, ymax], "wall": [0.02], "sides": [true]}
    obstacles         [boxes [xmin, ymin, xmax, ymax] | [[x, y], ...] | "POLYGON((...))"]  [[]]
    disc_radius       r
    arm               {"base": [[0, 0]], "base_angle": [90], "links": [l1, l2, l3, ...],
                       "widths": [[0.04, ...]], "limits": [[[-180, 180], ...]],
                       "gripper": {"finger_length": [0.09], "finger_width": [0.02],
                                   "gap": [0.012]}}
    safe              q_s, one angle per joint
    approach_angles   [[60, 75, 90, 105, 120]]
    retract           [0.08]    retract_levels  [2]    margin  [0.004]
    poses             [[x, y], ...] | {"count": n, "seed": s}                         [[]]
    start, goal       [[x, y], ...] (k each)
    roadmap           {"transit_samples": [120], "transfer_samples": [120], "seed": [0]}
    name, comment     free text; grid: goal poses of benchmarks/pebble.py (ignored here)
"""
from __future__ import annotations

import math
from typing import NoReturn

import numpy as np

from rearrange.errors import InstanceError
from rearrange.geometry.arm import Gripper, PlanarArm
from rearrange.geometry.shelf import Shelf, ShelfWorld
from rearrange.geometry.shelf_geom import box_polygon


def load_pebble(data: dict, source: str | None = None) -> ShelfWorld:
    def fail(where, problem) -> NoReturn:
        raise InstanceError(source, where, problem)

    def num_list(value, where, length=None):
        if not isinstance(value, (list, tuple)) or not all(
                isinstance(v, (int, float)) and not isinstance(v, bool) for v in value):
            fail(where, "expected a list of numbers")
        if length is not None and len(value) != length:
            fail(where, f"expected {length} numbers, got {len(value)}")
        return [float(v) for v in value]

    def number(d, key, where, default=None, positive=True):
        v = d.get(key, default)
        if v is None:
            fail(f"field '{where}'", "missing")
        if not isinstance(v, (int, float)) or isinstance(v, bool):
            fail(f"field '{where}'", "expected a number")
        if positive and v <= 0:
            fail(f"field '{where}'", "must be positive")
        return float(v)

    sh = data.get("shelf")
    if not isinstance(sh, dict):
        fail("field 'shelf'", "missing or not an object")
    interior = num_list(sh.get("interior"), "field 'shelf.interior'", 4)
    if interior[2] <= interior[0] or interior[3] <= interior[1]:
        fail("field 'shelf.interior'", "expected [xmin, ymin, xmax, ymax] with min < max")
    shelf = Shelf(tuple(interior), number(sh, "wall", "shelf.wall", 0.02),
                  bool(sh.get("sides", True)))
    radius = number(data, "disc_radius", "disc_radius")
    obstacles = tuple(_polygon(o, f"obstacles[{i}]", fail)
                      for i, o in enumerate(data.get("obstacles", [])))

    a = data.get("arm")
    if not isinstance(a, dict):
        fail("field 'arm'", "missing or not an object")
    links = num_list(a.get("links"), "field 'arm.links'")
    if len(links) < 3:
        fail("field 'arm.links'", "need at least three links (the last carries the gripper)")
    widths = num_list(a.get("widths", [0.04] * len(links)), "field 'arm.widths'", len(links))
    limits = a.get("limits", [[-180, 180]] * len(links))
    if not isinstance(limits, list) or len(limits) != len(links):
        fail("field 'arm.limits'", f"expected {len(links)} [min, max] pairs (degrees)")
    lims = []
    for i, lim in enumerate(limits):
        lo, hi = num_list(lim, f"field 'arm.limits[{i}]'", 2)
        if lo >= hi:
            fail(f"field 'arm.limits[{i}]'", "min must be below max")
        lims.append((math.radians(lo), math.radians(hi)))
    g = a.get("gripper", {})
    gripper = Gripper(number(g, "finger_length", "arm.gripper.finger_length", 0.09),
                      number(g, "finger_width", "arm.gripper.finger_width", 0.02),
                      number(g, "gap", "arm.gripper.gap", 0.012), radius)
    arm = PlanarArm(tuple(num_list(a.get("base", [0, 0]), "field 'arm.base'", 2)),
                    math.radians(number(a, "base_angle", "arm.base_angle", 90, positive=False)),
                    tuple(links), tuple(widths), tuple(lims), gripper)
    margin = number(data, "margin", "margin", 0.004)
    if gripper.gap <= margin:
        fail("field 'arm.gripper.gap'", f"must exceed the collision margin {margin}")
    safe = [math.radians(v) for v in num_list(data.get("safe"), "field 'safe'", len(links))]
    angles = tuple(math.radians(v) for v in num_list(
        data.get("approach_angles", [60, 75, 90, 105, 120]), "field 'approach_angles'"))
    roadmap = data.get("roadmap", {})
    if not isinstance(roadmap, dict):
        fail("field 'roadmap'", "expected an object")

    levels = data.get("retract_levels", 2)
    if not isinstance(levels, int) or isinstance(levels, bool) or levels < 1:
        fail("field 'retract_levels'", "expected a positive integer")
    proto = ShelfWorld(shelf, obstacles, radius, arm, tuple(safe), (), (), (), angles,
                       number(data, "retract", "retract", 0.08), margin, levels, dict(roadmap),
                       source, dict(data))
    if not proto.config_free(np.asarray(safe), held=False):
        fail("field 'safe'", "the safe configuration collides with the shelf or an obstacle")

    from rearrange.io import LOAD_BUDGET

    budget = LOAD_BUDGET.get()

    def check_disc(p, where):
        if budget is not None:
            budget.check("checking stable poses")
        problem = proto.disc_problem(p, margin=proto.margin)
        if problem:
            fail(where, f"{problem} at ({p[0]:g}, {p[1]:g}) (stable poses keep the "
                        f"collision margin {proto.margin:g} from walls and obstacles)")
        if _safe_hits(proto, safe, p):
            fail(where, f"the safe configuration touches the disc at ({p[0]:g}, {p[1]:g})")
        if not proto.grasps(p):
            fail(where, f"unreachable: no collision-free grasp of the disc at ({p[0]:g}, {p[1]:g})")

    arrangements = {}
    for name in ("start", "goal"):
        arr = data.get(name)
        if not isinstance(arr, list) or not arr:
            fail(f"field '{name}'", "expected a non-empty list of [x, y] poses")
        pts = [tuple(num_list(p, f"field '{name}[{i}]'", 2)) for i, p in enumerate(arr)]
        for i, p in enumerate(pts):
            check_disc(p, f"field '{name}[{i}]'")
            for j in range(i):
                if math.dist(p, pts[j]) < 2 * radius + margin + 1e-9:
                    fail(f"field '{name}[{i}]'", f"disc overlaps {name}[{j}] (or is closer "
                                                 f"than the collision margin {margin:g})")
        arrangements[name] = pts
    if len(arrangements["start"]) != len(arrangements["goal"]):
        fail("field 'goal'", f"{len(arrangements['goal'])} poses but start has "
                             f"{len(arrangements['start'])} (k must agree)")

    spec = data.get("poses", [])
    if isinstance(spec, dict):
        count = int(number(spec, "count", "poses.count"))
        poses = _sample_poses(proto, safe, count, int(spec.get("seed", 0)))
    elif isinstance(spec, list):
        poses = []
        for i, p in enumerate(spec):
            p = tuple(num_list(p, f"field 'poses[{i}]'", 2))
            check_disc(p, f"field 'poses[{i}]'")
            poses.append(p)
    else:
        fail("field 'poses'", "expected a list of [x, y] or {\"count\": n, \"seed\": s}")
    index: dict = {}
    for p in poses + arrangements["start"] + arrangements["goal"]:
        key = (round(p[0], 9), round(p[1], 9))
        index.setdefault(key, len(index))
    allp = tuple(index)
    start = tuple(sorted(index[(round(x, 9), round(y, 9))] for x, y in arrangements["start"]))
    goal = tuple(sorted(index[(round(x, 9), round(y, 9))] for x, y in arrangements["goal"]))
    return ShelfWorld(shelf, obstacles, radius, arm, tuple(safe), allp, start, goal, angles,
                      proto.retract, margin, levels, dict(roadmap), source, dict(data))


def _safe_hits(world, safe, p) -> bool:
    a, b, rad = world.arm.capsules(np.asarray(safe))
    from rearrange.geometry.shelf_geom import capsule_disc_hits

    return bool(capsule_disc_hits(a, b, rad + world.margin, np.asarray([p], float),
                                  world.radius).any())


#: Candidates drawn for ``poses: {"count": n}``: at most this many per pose asked, plus a
#: constant (the bundled shelves need at most 13 per pose); bounds a loader's work.
SAMPLES_PER_POSE = 20


def _sample_poses(world, safe, count, seed):
    """``count`` stable poses, uniform in the shelf, free of obstacles, graspable, not hit by
    q_s, and at least 0.75 radius apart (so no two are near duplicates); at most
    ``SAMPLES_PER_POSE * count + 100`` candidates are tried, under the loading command's
    budget."""
    from rearrange.io import LOAD_BUDGET

    budget = LOAD_BUDGET.get()
    rng = np.random.default_rng(seed)
    x0, y0, x1, y1 = world.shelf.interior
    r = world.radius
    out = []
    for _ in range(SAMPLES_PER_POSE * count + 100):
        if len(out) == count:
            break
        if budget is not None:
            budget.check("sampling stable poses")
        p = (round(float(rng.uniform(x0 + r, x1 - r)), 4), round(float(rng.uniform(y0 + r, y1 - r)), 4))
        if any(math.dist(p, o) < 0.75 * r for o in out) or world.disc_problem(p, margin=world.margin):
            continue
        if _safe_hits(world, safe, p) or not world.grasps(p):
            continue
        out.append(p)
    return out


def _polygon(spec, where, fail):
    """An obstacle: a box ``[xmin, ymin, xmax, ymax]``, a coordinate list, or WKT."""
    if isinstance(spec, str):
        import shapely.wkt

        try:
            geom = shapely.wkt.loads(spec)
        except Exception as exc:  # shapely raises several types for bad WKT
            fail(f"field '{where}'", f"bad WKT: {exc}")
        if geom.geom_type != "Polygon":
            fail(f"field '{where}'", "WKT must be a POLYGON")
        return tuple(map(tuple, np.asarray(geom.exterior.coords)[:-1]))
    if isinstance(spec, list) and len(spec) == 4 and all(isinstance(v, (int, float)) for v in spec):
        if spec[2] <= spec[0] or spec[3] <= spec[1]:
            fail(f"field '{where}'", "box needs xmin < xmax and ymin < ymax")
        return tuple(map(tuple, box_polygon(spec)))
    if isinstance(spec, list) and len(spec) >= 3 and all(
            isinstance(p, list) and len(p) == 2 for p in spec):
        return tuple((float(x), float(y)) for x, y in spec)
    fail(f"field '{where}'", "expected a box [xmin, ymin, xmax, ymax], a list of [x, y], or WKT")


#: Collision checks the replay of one plan may need (configurations sampled along its
#: motions, a step of ``margin / 4`` apart): a bound on the work a plan file can ask for.
MAX_CHECK_SAMPLES = 5_000_000


def parse_actions(world, plan: dict, source=None) -> list:
    """A pebble plan's ``actions`` -> ``[(reach, transfer, retract)]`` float arrays, each
    a non-empty list of joint configurations of the instance's arm (radians), for
    :func:`rearrange.geometry.shelf_check.replay`.  The dense replay's size is counted
    first: a plan needing more than :data:`MAX_CHECK_SAMPLES` collision checks is a
    :class:`PlanError` naming the motion, before anything is sampled."""
    from rearrange.errors import PlanError

    actions = plan.get("actions")
    if not isinstance(actions, list):
        raise PlanError(source, "field 'actions'", "missing or not a list")
    out = []
    n = world.arm.dof
    step = world.margin / 4
    total = 0
    for i, a in enumerate(actions):
        if not isinstance(a, dict):
            raise PlanError(source, f"field 'actions[{i}]'", "expected an object")
        segs = []
        for name in ("reach", "transfer", "retract"):
            where = f"field 'actions[{i}].{name}'"
            try:
                arr = np.asarray(a.get(name), dtype=float)
            except (TypeError, ValueError):
                raise PlanError(source, where, "expected a list of joint vectors") from None
            if arr.ndim != 2 or arr.shape[1] != n or len(arr) < 1:
                raise PlanError(source, where,
                                f"expected a non-empty list of {n}-joint configurations")
            if not np.isfinite(arr).all():
                raise PlanError(source, where, "a joint value is not a finite number")
            held = name == "transfer"
            if len(arr) > 1:
                move = np.abs(np.diff(arr, axis=0)) @ world.arm.sweep_bound(held)
                total += int(np.ceil(move / step).clip(min=1).sum())
            if total > MAX_CHECK_SAMPLES:
                raise PlanError(source, where, f"the motions up to here need more than "
                                               f"{MAX_CHECK_SAMPLES} collision checks (limit, "
                                               "see docs/input_limits.md)")
            segs.append(arr)
        out.append(tuple(segs))
    return out
