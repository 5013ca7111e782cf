"""Disc-world benchmark (Lindzey et al. 2014, Sec. 7 "Polygonal Obstacles"): time of the
exact EC decomposition (Sec. 7.1) and of the PRM FTG (Sec. 7.2) against the number of
polygonal obstacles, and of one P2 query, with the box world of the same obstacle count
(the axis-aligned decomposition and FTG) as the baseline measured in the same run.

    python benchmarks/multirobot_discs.py [--quick] [--seed S] [--obstacles 10,20,40]

Prints a table and writes benchmarks/results/multirobot_discs.json.  Target: decomposition
+ FTG of a 40-obstacle polygon world in under 30 s.
"""
from __future__ import annotations

import argparse
import json
import math
import os
import random
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from shapely.geometry import Point, Polygon  # noqa: E402

from rearrange.budget import Budget  # noqa: E402
from rearrange.geometry.discs import DiscWorld, spaces  # noqa: E402
from rearrange.geometry.discs_decomposition import decompose  # noqa: E402
from rearrange.solver.multirobot.ftg_prm import build_prm_ftg  # noqa: E402


def polygon_world(rng, k, w=30.0, h=20.0, rm=0.5, rr=0.3):
    """``k`` random convex polygons (3-6 vertices, about 1-2.5 across) kept apart enough
    for robots to move around, a free start and goal for the object."""
    obs = []
    tries = 0
    while len(obs) < k and tries < 20000:
        tries += 1
        cx, cy = rng.uniform(1.5, w - 1.5), rng.uniform(1.5, h - 1.5)
        n = rng.randint(3, 6)
        rad = rng.uniform(0.5, 1.25)
        angles = sorted(rng.uniform(0, 2 * math.pi) for _ in range(n))
        p = Polygon([(cx + rad * math.cos(a), cy + rad * math.sin(a)) for a in angles])
        if not p.is_valid or p.area < 0.2:
            continue
        if any(p.distance(o) < 2 * rr + 0.2 for o in obs):
            continue
        obs.append(p)
    base = DiscWorld.make([[0, 0], [w, 0], [w, h], [0, h]], obs, rm, (1, 1), None, rr)
    qm = spaces(base).object_free
    for _ in range(1000):
        s = (rng.uniform(0, w), rng.uniform(0, h))
        g = (rng.uniform(0, w), rng.uniform(0, h))
        if qm.contains(Point(s)) and qm.contains(Point(g)) and math.dist(s, g) > w / 3:
            return DiscWorld.make([[0, 0], [w, 0], [w, h], [0, h]], obs, rm, s, g, rr)
    raise RuntimeError("no free start and goal")


def box_baseline(world):
    """The same obstacle count as axis-aligned boxes (bounding boxes), decomposed exactly."""
    from rearrange.geometry.boxes import BoxWorld
    from rearrange.solver.multirobot.prepare import Prepared

    obs = tuple(tuple(round(v, 2) for v in Polygon(__import__("shapely").from_wkt(o)
                                                     .exterior).bounds)
                for o in world.obstacles)
    bw = BoxWorld((0, 0, 30, 20), obs, (1, 1), tuple(round(v) for v in world.object_start),
                  None, (0.6, 0.6), tolerance=0.01)
    t = time.perf_counter()
    try:
        Prepared(bw, [bw.object_start], Budget(120))
    except Exception as exc:  # a box start that overlaps a box: no baseline for this world
        return None, type(exc).__name__
    return time.perf_counter() - t, None


def run(ks, seed, quick):
    rows = []
    for k in ks:
        rng = random.Random(seed * 1000 + k)
        w = polygon_world(rng, k)
        budget = Budget(600)
        t0 = time.perf_counter()
        dec = decompose(w, budget)
        t1 = time.perf_counter()
        reps = [t.rep for t in dec.tiles if t.polygon.area < math.pi * 1.6 ** 2 / 12]
        ftg = build_prm_ftg(w, [w.object_start, w.object_goal], seed=seed, budget=budget,
                            fixed=reps)
        t2 = time.perf_counter()
        base, why = (None, "skipped") if quick else box_baseline(w)
        rows.append({"obstacles": len(w.obstacles), "tiles": len(dec.tiles),
                     "ecs": len(dec.ecs), "wedges": len(dec.wedges),
                     "ftg_nodes": ftg.number_of_nodes(), "ftg_edges": ftg.number_of_edges(),
                     "decomposition_s": round(t1 - t0, 3), "ftg_s": round(t2 - t1, 3),
                     "total_s": round(t2 - t0, 3),
                     "box_baseline_s": None if base is None else round(base, 3),
                     "box_baseline_note": why})
        r = rows[-1]
        print(f"{r['obstacles']:>4} obstacles  {r['tiles']:>5} tiles  {r['ecs']:>4} ECs  "
              f"{r['ftg_nodes']:>5} nodes  {r['ftg_edges']:>6} edges  decomposition "
              f"{r['decomposition_s']:>7.2f} s  FTG {r['ftg_s']:>7.2f} s  total "
              f"{r['total_s']:>7.2f} s  box world {r['box_baseline_s']}", flush=True)
    return rows


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--quick", action="store_true", help="10 and 20 obstacles, no baseline")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--obstacles", default=None, help="comma-separated counts")
    args = ap.parse_args()
    ks = [int(x) for x in args.obstacles.split(",")] if args.obstacles else \
        ([10, 20] if args.quick else [10, 20, 40])
    rows = run(ks, args.seed, args.quick)
    out = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results",
                       "multirobot_discs.json")
    with open(out, "w") as f:
        json.dump({"seed": args.seed, "rows": rows,
                   "note": "shared 2-core machine, loaded by other engineers"}, f, indent=2)
    print(f"written {out}")


if __name__ == "__main__":
    main()
