"""Multirobot FTG benchmark: time of the decomposition, FTG construction and each query
(P1-P4) against world complexity (number of obstacles), and against the brute-force
oracle (P3 minimum robots) on the worlds where it finishes.

    python benchmarks/multirobot.py [--quick] [--seed S]

Prints a table and writes benchmarks/results/multirobot.json.
"""
from __future__ import annotations

import argparse
import json
import os
import random
import sys
import time

sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), ".."))

from rearrange.geometry.boxes import BoxWorld  # noqa: E402
from rearrange.geometry.boxes_decomposition import Decomposition  # noqa: E402
from rearrange.solver.multirobot.bruteforce import Oracle  # noqa: E402
from rearrange.solver.multirobot.ftg import feasible_transition_graph  # noqa: E402
import rearrange  # noqa: E402
from rearrange.solver.multirobot.planner import prepare, prepared  # noqa: E402


def random_world(rng, k, w=12, h=8):
    """An integer world with ``k`` random obstacles and a free start and goal."""
    while True:
        obs = []
        for _ in range(k):
            x, y = rng.randrange(w - 1), rng.randrange(h - 1)
            obs.append((x, y, x + rng.randint(1, 3), min(h, y + rng.randint(1, 3))))
        base = BoxWorld((0, 0, w, h), tuple(obs), (1, 1), (0, 0), None, (1, 1))
        o = Oracle(base)
        spots = sorted(o.objects)
        if len(spots) < 2:
            continue
        s, g = rng.sample(spots, 2)
        free = sorted(Oracle(BoxWorld((0, 0, w, h), tuple(obs), (1, 1), s, g, (1, 1)))
                      .free(s))
        starts = tuple(rng.sample(free, 2)) if len(free) >= 2 else None
        return BoxWorld((0, 0, w, h), tuple(obs), (1, 1), s, g, (1, 1),
                        robot_count=len(starts) if starts else None, robot_starts=starts)


def float_world(rng, k, w=12.0, h=8.0):
    """A world with ``k`` obstacles at arbitrary coordinates (many more critical lines than
    a lattice world of the same size); no brute-force comparison is possible on it."""
    from rearrange.geometry.boxes import unit_world

    while True:
        obs = []
        for _ in range(k):
            x, y = round(rng.uniform(0, w - 1), 2), round(rng.uniform(0, h - 1), 2)
            obs.append((x, y, round(min(w, x + rng.uniform(0.3, 2.5)), 2),
                        round(min(h, y + rng.uniform(0.3, 2.5)), 2)))
        size, rsize = (1.1, 0.9), (0.8, 0.7)
        uw = unit_world(BoxWorld((0, 0, w, h), tuple(obs), size, (0, 0), None, rsize))
        spots = [(x / 2, y / 2) for x in range(0, int(2 * (w - size[0])) + 1)
                 for y in range(0, int(2 * (h - size[1])) + 1)
                 if uw.object_free(uw.point((x / 2, y / 2)))]
        if len(spots) >= 2:
            s, g = rng.sample(spots, 2)
            return BoxWorld((0, 0, w, h), tuple(obs), size, s, g, rsize)


def timed(fn, *args, **kw):
    t = time.perf_counter()
    out = fn(*args, **kw)
    return out, time.perf_counter() - t


def run(quick=False, seed=0, limit=30.0):
    rng = random.Random(seed)
    rows = []
    sizes = [0, 2] if quick else [0, 1, 2, 4, 6, 8]
    per = 1 if quick else 3
    worlds = [("lattice", k, random_world(rng, k)) for k in sizes for _ in range(per)]
    if not quick:
        worlds += [("float", k, float_world(rng, k)) for k in (2, 4, 6)]
        import glob

        here = os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "instances",
                            "multirobot")
        for path in sorted(glob.glob(os.path.join(here, "*.json"))):
            w = rearrange.load(path)
            worlds.append((w.name, len(w.obstacles), w))
    for family, k, w in worlds:
        uw = w.units
        pts = [uw.point(w.object_start), uw.point(w.object_goal)]
        dec, t_dec = timed(Decomposition, uw, pts)
        ftg, t_ftg = timed(feasible_transition_graph, dec)
        prepare(w), prepared(w, ())  # warm the cache: query times below exclude building
        p1, t_p1 = timed(rearrange.solve, w, "p1", robots=1, time_limit=limit)
        p2, t_p2 = timed(rearrange.solve, w, "ftg", time_limit=limit)
        p3, t_p3 = timed(rearrange.solve, w, "min-robots", time_limit=limit)
        p4, t_p4 = timed(rearrange.solve, w, "msr", time_limit=limit)
        if family != "float":
            oracle, t_or = timed(Oracle(w).min_robots, 2, max_states=150000)
        else:
            oracle, t_or = "n/a", 0.0
        ftg_min = p3.plan["min_robots"] if p3.plan else None
        agree = None
        if oracle not in (None, "n/a"):
            agree = ftg_min == oracle or (oracle == "more" and (ftg_min is None
                                                                 or ftg_min > 2))
        rows.append({"family": family, "obstacles": k, "tiles": len(dec.tiles),
                     "strata": len(dec.strata), "ecs": len(dec.ecs),
                     "ftg_edges": ftg.number_of_edges(),
                     "t_decomposition": t_dec, "t_ftg": t_ftg, "t_p1": t_p1,
                     "t_p2": t_p2, "t_p3": t_p3, "t_p4": t_p4, "t_bruteforce": t_or,
                     "p1": p1.status.value, "p2": p2.status.value, "min_robots": ftg_min,
                     "msr": p4.plan["msr"] if p4.plan else p4.status.value,
                     "bruteforce_min": oracle if oracle is not None else "gave up",
                     "agree": agree})
    return rows


def table(rows):
    head = ("world", "obs", "tiles", "strata", "ECs", "edges", "dec s", "ftg s", "P1 s", "P2 s",
            "P3 s", "P4 s", "brute s", "min", "brute", "msr")
    lines = [" ".join(f"{h:>7}" if n else f"{h:>16}" for n, h in enumerate(head))]
    for r in rows:
        vals = (r["family"], r["obstacles"], r["tiles"], r["strata"], r["ecs"], r["ftg_edges"],
                f"{r['t_decomposition']:.3f}", f"{r['t_ftg']:.3f}", f"{r['t_p1']:.3f}",
                f"{r['t_p2']:.3f}", f"{r['t_p3']:.3f}", f"{r['t_p4']:.3f}",
                f"{r['t_bruteforce']:.3f}", str(r["min_robots"]), str(r["bruteforce_min"]),
                str(r["msr"]))
        lines.append(" ".join(f"{v:>7}" if n else f"{v:>16}"
                              for n, v in enumerate(vals)))
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=os.path.join(os.path.dirname(os.path.abspath(__file__)),
                                                  "results", "multirobot.json"))
    args = ap.parse_args(argv)
    rows = run(args.quick, args.seed)
    print(table(rows))
    disagree = [r for r in rows if r["agree"] is False]
    print(f"FTG vs brute force (min robots, cap 2): {sum(r['agree'] is True for r in rows)} "
          f"agree, {len(disagree)} disagree, "
          f"{sum(r['agree'] is None and r['bruteforce_min'] == 'gave up' for r in rows)} "
          f"brute force gave up")
    os.makedirs(os.path.dirname(args.out), exist_ok=True)
    with open(args.out, "w") as fh:
        json.dump({"seed": args.seed, "quick": args.quick, "rows": rows}, fh, indent=1)
    return 1 if disagree else 0


if __name__ == "__main__":
    raise SystemExit(main())
