"""Multirobot FTG benchmark: time of the decomposition, FTG construction and each query
(P1-P4) against world complexity (number of obstacles), and against the brute-force
oracle (P3 minimum robots) on the worlds where it finishes.

    python benchmarks/multirobot.py [--quick] [--seed S]
    python benchmarks/multirobot.py --scale [--quick] [--seed S]

Prints a table and writes benchmarks/results/multirobot.json.  ``--scale`` compares the two
engines (explicit propagation, CP-SAT walk model) on generated worlds with 5-60 obstacles
and teams of 2-30 robots: P1 for the team, P2 from given starts of the team, P3 (fewest
robots) and P4 (MSR); writes benchmarks/results/multirobot_scale.json.
"""
from __future__ import annotations

import argparse

import dataclasses
import json
import os
import random
import sys
import time

import networkx as nx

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
        free = dataclasses.replace(w, robot_starts=None)  # P1 and P3 choose the placement
        p1, t_p1 = timed(rearrange.solve, free, "p1", robots=1, time_limit=limit)
        p2, t_p2 = timed(rearrange.solve, w, "ftg", time_limit=limit)
        p3, t_p3 = timed(rearrange.solve, free, "min-robots", time_limit=limit)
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


SCALE_WORLDS = ((5, 12, 8), (20, 20, 12), (40, 24, 16), (60, 30, 20))
SCALE_TEAMS = (2, 5, 10, 20, 30)


def _p3_p4(row: dict, w, limit, p4_only=False) -> None:
    """P3 (fewest robots) and P4 (minimum sufficient robots) by each engine, answers and
    times into ``row``."""
    for eng in ("propagation", "cpsat"):
        if not p4_only:
            r, t = _run("min-robots", w, limit, engine=eng)
            row[f"p3_{eng}"], row[f"t_p3_{eng}"] = _answer(r, "min_robots"), t
        r, t = _run("msr", w, limit, engine=eng)
        row[f"p4_{eng}"], row[f"t_p4_{eng}"] = _answer(r, "msr"), t


def _run(method, w, limit, **kw):
    if method in ("p1", "min-robots", "shortest"):  # they choose where the robots start
        w = dataclasses.replace(w, robot_starts=None)
    if method != "msr":  # (P4 reads the preparation warmed by the caller)
        prepare(w)  # one preparation serves every question and both engines: not timed
    t = time.perf_counter()
    r = rearrange.solve(w, method, time_limit=limit, **kw)
    return r, time.perf_counter() - t


def _answer(r, key=None):
    if r.status.value == "limit":
        return "limit"
    if key and r.plan:
        return r.plan.get(key)
    return r.status.value


def scale(quick=False, seed=0, limit=20.0, p4_only=False):
    """Both engines on worlds with growing obstacles and teams (see the module doc)."""
    rng = random.Random(seed)
    worlds = SCALE_WORLDS[:2] if quick else SCALE_WORLDS
    teams = SCALE_TEAMS[:3] if quick else SCALE_TEAMS
    rows = []
    for k, w_, h_ in worlds:
        for rep in range(1 if quick else 2):
            while True:  # a world whose goal some FTG path reaches (else all is trivial)
                w = random_world(rng, k, w_, h_)
                prep, t_prep = timed(prepare, w)
                if prep.nodes[1] in nx.descendants(prep.ftg, prep.nodes[0]):
                    break
            prepared(w, ())
            row = {"obstacles": k, "world": rep, "ftg_nodes": prep.ftg.number_of_nodes(),
                   "ftg_edges": prep.ftg.number_of_edges(), "t_prepare": t_prep}
            _p3_p4(row, w, limit, p4_only)
            rows.append(dict(row, question="P3/P4", team=None))
            for n in teams:
                trow = {"obstacles": k, "world": rep, "question": "P1/P2", "team": n}
                starts = _starts(w, prep, n, rng)  # (drawn with --p4-only too: same worlds)
                if p4_only:
                    continue
                wn = dataclasses.replace(w, robot_count=n, robot_starts=starts)
                for eng in ("propagation", "cpsat"):
                    r, t = _run("p1", wn, limit, robots=n, engine=eng)
                    trow[f"p1_{eng}"], trow[f"t_p1_{eng}"] = _answer(r), t
                    r, t = _run("ftg", wn, limit, engine=eng)
                    trow[f"p2_{eng}"], trow[f"t_p2_{eng}"] = _answer(r), t
                rows.append(trow)
    return rows


def staircase(corners):
    """A unit corridor leaving a 3x3 room down a staircase with ``corners`` turns, a nook
    behind every turn (instances/multirobot/make_instances.py): each turn needs a robot
    already waiting in its nook, so the world needs about one robot per turn."""
    sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..",
                                    "instances", "multirobot"))
    from make_instances import carve, room, rows_of

    from rearrange.io.multirobot import from_ascii, parse

    top = 2 * corners + 4
    free = room(1, top - 1, 3, top + 1)
    steps = ([("D", 2), ("E", 2)] * (corners // 2 + 1))[:corners]
    end = carve(free, (3, top), [("E", 2)] + steps)
    return parse(from_ascii(rows_of(free, (2, top), end), f"staircase{corners}", ""))


STAIRS = (1, 4, 9, 19, 29)


def stairs(quick=False, limit=20.0):
    """P1 for the needed team and one fewer, P3 and P4, both engines, on staircases that
    need 2-30 robots."""
    rows = []
    for c in (STAIRS[:3] if quick else STAIRS):
        w = staircase(c)
        prep, t_prep = timed(prepare, w)
        prepared(w, ())
        row = {"question": "stairs", "corners": c, "obstacles": len(w.obstacles),
               "ftg_nodes": prep.ftg.number_of_nodes(), "t_prepare": t_prep}
        _p3_p4(row, w, limit)
        need = row["p3_propagation"]
        if isinstance(need, int):
            for n, key in ((need, "p1_enough"), (need - 1, "p1_fewer")):
                for eng in ("propagation", "cpsat"):
                    r, t = _run("p1", w, limit, robots=n, engine=eng)
                    row[f"{key}_{eng}"], row[f"t_{key}_{eng}"] = _answer(r), t
        rows.append(row)
    return rows


def stairs_table(rows):
    head = ("turns", "obs", "nodes", "P3 prop", "s", "P3 cp", "s", "P4 prop", "s", "P4 cp",
            "s", "P1(n) prop", "s", "P1(n) cp", "s", "P1(n-1) prop", "s", "P1(n-1) cp", "s")
    lines = [" ".join(f"{h:>8}" for h in head)]
    for r in rows:
        vals = [r["corners"], r["obstacles"], r["ftg_nodes"]]
        for key in ("p3", "p4", "p1_enough", "p1_fewer"):
            for eng in ("propagation", "cpsat"):
                v = r.get(f"{key}_{eng}", "-")
                t = r.get(f"t_{key}_{eng}")
                vals += [v, "-" if t is None else f"{t:.2f}"]
        lines.append(" ".join(f"{str(v):>8}" for v in vals))
    return "\n".join(lines)


def _starts(w, prep, n, rng):
    """``n`` robot starts on free cells with the object at its start (world units)."""
    cells = sorted(Oracle(w).free(tuple(int(v) for v in w.object_start)))
    return tuple(rng.choice(cells) for _ in range(n))


def scale_table(rows):
    lines = []
    head = ("obs", "nodes", "edges", "P3 prop", "s", "P3 cp", "s", "P4 prop", "s", "P4 cp",
            "s")
    lines.append(" ".join(f"{h:>8}" for h in head))
    for r in rows:
        if r["question"] != "P3/P4":
            continue
        vals = (r["obstacles"], r["ftg_nodes"], r["ftg_edges"], r["p3_propagation"],
                f"{r['t_p3_propagation']:.2f}", r["p3_cpsat"], f"{r['t_p3_cpsat']:.2f}",
                r["p4_propagation"], f"{r['t_p4_propagation']:.2f}", r["p4_cpsat"],
                f"{r['t_p4_cpsat']:.2f}")
        lines.append(" ".join(f"{str(v):>8}" for v in vals))
    lines.append("")
    head = ("obs", "team", "P1 prop", "s", "P1 cp", "s", "P2 prop", "s", "P2 cp", "s")
    lines.append(" ".join(f"{h:>10}" for h in head))
    for r in rows:
        if r["question"] != "P1/P2":
            continue
        vals = (r["obstacles"], r["team"], r["p1_propagation"], f"{r['t_p1_propagation']:.2f}",
                r["p1_cpsat"], f"{r['t_p1_cpsat']:.2f}", r["p2_propagation"],
                f"{r['t_p2_propagation']:.2f}", r["p2_cpsat"], f"{r['t_p2_cpsat']:.2f}")
        lines.append(" ".join(f"{str(v):>10}" for v in vals))
    return "\n".join(lines)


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
    ap.add_argument("--scale", action="store_true", help="both engines, teams of 2-30")
    ap.add_argument("--limit", type=float, default=20.0, help="seconds per query (--scale)")
    ap.add_argument("--p4-only", action="store_true",
                    help="with --scale: only P4, both engines, on the same lattice worlds "
                         "(multirobot_scale_p4.json)")
    ap.add_argument("--out", default=None)
    args = ap.parse_args(argv)
    results = os.path.join(os.path.dirname(os.path.abspath(__file__)), "results")
    if args.scale and args.p4_only:
        load = os.getloadavg()[0]
        rows = [r for r in scale(args.quick, args.seed, args.limit, p4_only=True)
                if r["question"] == "P3/P4"]
        lines = [f"{'obs':>5} {'nodes':>6} {'edges':>6} {'P4 prop':>8} {'s':>7} "
                 f"{'P4 cp':>8} {'s':>7}"]
        for r in rows:
            lines.append(f"{r['obstacles']:>5} {r['ftg_nodes']:>6} {r['ftg_edges']:>6} "
                         f"{str(r['p4_propagation']):>8} {r['t_p4_propagation']:>7.2f} "
                         f"{str(r['p4_cpsat']):>8} {r['t_p4_cpsat']:>7.2f}")
        load = (round(load, 2), round(os.getloadavg()[0], 2))
        text = "\n".join(lines) + (f"\n(limit {args.limit:g} s a query; load average "
                                   f"{load[0]} at the start, {load[1]} at the end, 2 cores "
                                   "shared with other engineers' jobs)")
        print(text)
        out = args.out or os.path.join(results, "multirobot_scale_p4.json")
        with open(os.path.splitext(out)[0] + ".txt", "w") as fh:
            fh.write(text + "\n")
        with open(out, "w") as fh:
            json.dump({"seed": args.seed, "limit": args.limit, "load_average": load,
                       "note": "2 cores shared with other engineers' jobs", "rows": rows},
                      fh, indent=1)
        return 0
    if args.scale:
        rows = scale(args.quick, args.seed, args.limit)
        srows = stairs(args.quick, args.limit)
        text = scale_table(rows) + "\n\n" + stairs_table(srows)
        print(text)
        rows += srows
        out = args.out or os.path.join(results, "multirobot_scale.json")
        with open(os.path.splitext(out)[0] + ".txt", "w") as fh:
            fh.write(text + "\n")
        os.makedirs(os.path.dirname(out), exist_ok=True)
        with open(out, "w") as fh:
            json.dump({"seed": args.seed, "quick": args.quick, "limit": args.limit,
                       "note": "2 cores shared with other engineers' jobs", "rows": rows},
                      fh, indent=1)
        return 0
    args.out = args.out or os.path.join(results, "multirobot.json")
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
