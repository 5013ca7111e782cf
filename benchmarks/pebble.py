"""Benchmarks of the pebble-graph planner (Krontiris et al. 2014, Sec. VII).

    python benchmarks/pebble.py                      # the reduced sweep committed in results/
    python benchmarks/pebble.py --k 2 3 4 6 8 --b 1 2 3 4 --trials 10 --time-limit 600
                                                     # the paper's sweep (hours)
    python benchmarks/pebble.py --method auto --k 12 16 --b 1 2 3 4 --trials 10 \
        --time-limit 300 --skip nonmonotone baseline # beyond the paper, on grid_wide.json
    python benchmarks/pebble.py --world arm --k 2 3 4 6 8 --b 1 2 4 --trials 2 \
        --time-limit 15 --skip baseline              # the 7-DOF arm in 3-D (PyBullet)
    python benchmarks/pebble.py --world arm --k 2 3 4 6 8 --b 1 2 3 4 --trials 10 \
        --time-limit 600 --skip baseline             # ... with the paper's parameters

``--world planar`` is the top-down shelf (``instances/pebble/grid.json``, ``platform4``,
``cavity30``; for k > 8 the randomized grid runs on ``grid_wide.json``, the same shelf twice
as wide, see :data:`PLANAR_GRIDS`); ``--world arm`` the Franka Panda over a 3-D shelf
(``arm_grid``, ``arm_platform4``, ``arm_cavity30``; results in ``pebble_arm.*``, with the
roadmap sizes beside the paper's).

* randomized grid: a random start drawn from the pose set, the goal fills the grid of goal
  poses (4 x 3 in ``grid.json``, 8 x 3 in ``grid_wide.json``) from the back row; success
  ratio, mean time, trajectory length before and after smoothing, hyper-nodes;
* non-monotone benchmark 1 (``platform4``, shelf without sides, k = 4) and 2 (``cavity30``, two
  obstacles forming a narrow cavity, k = 3), over ``b``;
* the baseline: complete breadth-first search over unlabelled arrangements of the pose set on
  the same roadmap (``--baseline-time-limit``), with the ratios of times and plan lengths.

The planar solves run through the batch layer (``--jobs N``, ``--scheduler ADDRESS``; the
raw records go to ``pebble_records.jsonl``); the arm's trials run in this process, as they
share the base world's IK library (see :class:`Sweep`).

Writes ``benchmarks/results/pebble.json``, ``pebble.md`` and ``pebble.png``.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


SPACING = 0.13     # start discs this far apart (centres, m), leaving the gripper room

#: The planar randomized-grid worlds by the largest k each is run for: the paper's shelf up to
#: its k = 8, the same shelf twice as wide (an 8 x 3 goal grid) beyond (docs/pebble.md).
PLANAR_GRIDS = ((8, "grid.json"), (24, "grid_wide.json"))


def planar_grid_file(k: int) -> str:
    """The bundled randomized-grid world for ``k`` objects (see :data:`PLANAR_GRIDS`)."""
    for most, name in PLANAR_GRIDS:
        if k <= most:
            return name
    raise SystemExit(f"no bundled planar grid world takes k = {k} (at most {most})")


def spread_start(poses, k: int, rng, spacings) -> list[int]:
    """k pose indices whose centres are at least a spacing apart, drawn in random order;
    each spacing of ``spacings`` (widest first) gets 1000 draws before the next is tried.
    Fewer than k when even the last spacing does not fit them."""
    import numpy as np

    start: list[int] = []
    for spacing in spacings:
        for _ in range(1000):
            start = []
            for i in rng.permutation(len(poses)):
                if all(np.hypot(*np.subtract(poses[i], poses[j])) >= spacing for j in start):
                    start.append(int(i))
                if len(start) == k:
                    return start
    return start


def grid_world(k: int, trial: int, base):
    """:func:`grid_data`, loaded."""
    from rearrange.io.pebble import load_pebble

    data = grid_data(k, trial, base)
    return load_pebble(data, f"grid k={k} trial={trial}")


def grid_data(k: int, trial: int, base) -> dict:
    """A trial world's instance dict: the grid world's pose set, a random start (discs at least ``SPACING``
    apart, as objects are put down with room for a gripper between them), the first k grid
    poses."""
    import numpy as np

    from rearrange.io.pebble import load_pebble

    data = json.loads(Path(base.source).read_text())
    grid = [tuple(g) for g in data["grid"]][:k]
    if len(grid) < k:
        raise SystemExit(f"grid world: its grid has {len(grid)} goal poses, fewer than k = {k}")
    poses = sorted(set(tuple(p) for p in base.poses) | set(tuple(g) for g in data["grid"]))
    rng = np.random.default_rng(1000 * k + trial)
    world = load_pebble({**data, "poses": [list(p) for p in poses], "start": [list(g) for g in grid],
                         "goal": [list(g) for g in grid]}, "grid")
    # for large k the shelf may not fit k discs that far apart: relax towards the margin
    minimum = 2 * world.radius + world.margin + 1e-6
    start = spread_start(world.poses, k, rng, (SPACING, 0.11, minimum))
    if len(start) < k:
        raise SystemExit(f"grid world: cannot place {k} start discs on {len(world.poses)} poses")
    data.update(poses=[list(p) for p in poses], start=[list(world.poses[i]) for i in start],
                goal=[list(g) for g in grid], name=f"grid-k{k}-t{trial}")
    return data


def reachable_arm_poses(base) -> list:
    """The stable poses of the base arm world with a roadmap path to some other pose
    (:func:`rearrange.solver.pebble.reach.reachable_poses`, on the cached roadmap)."""
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.mcp import ConflictSearch
    from rearrange.solver.pebble.reach import reachable_poses

    if not hasattr(base, "_reachable"):
        object.__setattr__(base, "_reachable",
                           reachable_poses(ConflictSearch(roadmap_for(base)[0])))
    return base._reachable


def arm_grid_world(k: int, trial: int, base):
    """A trial of the 3-D arm's randomized grid: the base world's stable poses and cached
    grasps (no IK again), a random start at least ``SPACING`` apart, the first k grid poses."""
    import numpy as np

    from rearrange.io.pebble_arm import _carry

    index = {tuple(p): i for i, p in enumerate(base.poses)}
    grid = [tuple(g) for g in base.data["grid"] if tuple(g) in index][:k]
    if len(grid) < k:
        raise SystemExit(f"arm grid: only {len(grid)} grid poses are stable poses of "
                         f"{base.source} (list them in its 'poses' to run k = {k})")
    rng = np.random.default_rng(1000 * k + trial)
    minimum = 2 * base.radius + base.margin + 1e-6
    # starts on poses the roadmap reaches (Sec. V's assumption): on arm_grid one stable pose
    # has no roadmap path to or from it, and trials starting there could never be solved
    reach = reachable_arm_poses(base)
    start = [reach[i] for i in spread_start([base.poses[p] for p in reach], k, rng,
                                            (0.11, 0.09, minimum))]
    if len(start) < k:
        raise SystemExit(f"arm grid: cannot place {k} start cylinders")
    from dataclasses import replace

    w = replace(base, start=tuple(sorted(start)), goal=tuple(sorted(index[g] for g in grid)))
    return _carry(base, w, ("_grasp_memo", "scene", "_sweep", "key", "_ik_library"))


ROW_STATS = ("hyper_nodes", "rpgs", "actions", "length", "length_before_smoothing", "states",
             "chosen")


class Sweep:
    """Every solve of a run as one task of the batch layer (:func:`rearrange.batch.run_batch`),
    so that ``--jobs`` and ``--scheduler`` spread them and the raw records are kept
    (``pebble_records.jsonl`` beside the tables).  :meth:`add` returns a slot that
    :meth:`run` fills with the row.

    The 3-D arm's trials are the exception: they share the base world's IK and grasp
    library in memory (built once, minutes of PyBullet work), which an instance file does
    not carry, so they run here in the process, one after the other (:func:`run`)."""

    def __init__(self, args, records: Path):
        self.args, self.records = args, records
        self.tasks: list = []
        self.slots: list = []

    def add(self, world, data, method, time_limit, seed, **opts) -> dict:
        slot: dict = {}
        if data is None:
            slot.update(run(world, method, time_limit, seed, **opts))
            return slot
        from rearrange.batch import Task

        # numbered: the baseline solves a grid trial again, as its own task
        tid = (f"{len(self.tasks):04d} {data.get('name', 'world')}:{method}:"
               f"{json.dumps(opts, sort_keys=True)}:{seed}")
        self.tasks.append(Task(tid, data=data, method=method, time_limit=time_limit, seed=seed,
                               options=dict(opts)))
        self.slots.append((slot, world))
        return slot

    def run(self) -> None:
        if not self.tasks:
            return
        from rearrange.batch import run_batch
        from rearrange.solver.pebble.cache import roadmap_for

        # the roadmaps first, into the cache the workers read: offline work (Sec. VI)
        warm = set()
        for _, world in self.slots:
            if world.key not in warm:
                warm.add(world.key)
                roadmap_for(world)
        records = run_batch(self.tasks, self.records, jobs=self.args.jobs,
                            scheduler=self.args.scheduler, keep_plans=True, overwrite=True,
                            progress=sys.stderr.isatty())
        for rec, (slot, world) in zip(records, self.slots):
            slot.update(row_of(rec, world))


def row_of(rec: dict, world) -> dict:
    """A batch record as a row of the tables: the solve's own time (``time_total``: the
    roadmap comes from the cache, which the worker reads inside it), its counters, the
    checker's verdict."""
    stats = {**rec["counters"], **rec["times"]}
    row = {"status": rec["status"], "time": stats.get("time_total"),
           **{k: stats.get(k) for k in ROW_STATS}}
    if rec["status"] in ("solved", "optimal"):
        row["valid"] = rec["check"] == "valid"
        row["max_moves_of_one_object"] = max_moves_per_object(world, rec["plan"]["actions"])
    if rec.get("error"):
        row["error"] = rec["error"]
    return row


def run(world, method, time_limit, seed, **opts):
    """One solve; the roadmap is built (or loaded) first: it is offline work (Sec. VI)."""
    import rearrange
    from rearrange.solver.pebble.cache import roadmap_for

    roadmap = roadmap_for(world)[0]
    t = time.perf_counter()
    if world.kind == "pebble-arm":
        r = rearrange.solve(world, method, time_limit=time_limit, seed=seed, **opts)
    else:
        r = rearrange.solve(world, method, time_limit=time_limit, seed=seed, roadmap=roadmap,
                            **opts)
    row = {"status": r.status.value, "time": time.perf_counter() - t,
           **{k: r.stats.get(k) for k in ROW_STATS}}
    if r:
        row["valid"] = bool(rearrange.check(world, r))
        row["max_moves_of_one_object"] = max_moves_per_object(world, r.plan["actions"])
    return row


def max_moves_per_object(world, actions) -> int:
    """Follow each object through the plan: the most pick-and-places any one object gets
    (more than one: the plan is non-monotone)."""
    at = {p: i for i, p in enumerate(world.start)}
    count = [0] * world.k
    for a in actions:
        obj = at.pop(a["pick_pose"])
        at[a["place_pose"]] = obj
        count[obj] += 1
    return max(count, default=0)


def summarise(rows):
    ok = [r for r in rows if r["status"] in ("solved", "optimal")]
    mean = lambda key: round(statistics.mean(r[key] for r in ok), 3) if ok else None
    out = {"trials": len(rows), "success": len(ok) / max(1, len(rows)),
           "proved_infeasible": sum(r["status"] == "infeasible" for r in rows),
           "mean_time": mean("time"),
           "max_time": round(max(r["time"] for r in ok), 3) if ok else None,
           "all_valid": all(r.get("valid") for r in ok)}
    if ok and ok[0].get("length_before_smoothing") is not None:
        out.update(length_before=mean("length_before_smoothing"), length_after=mean("length"),
                   hyper_nodes=mean("hyper_nodes"), actions=mean("actions"),
                   max_moves_of_one_object=max(r["max_moves_of_one_object"] for r in ok))
        out["reduction"] = round(1 - out["length_after"] / out["length_before"], 3) \
            if out["length_before"] else 0.0
    elif ok:
        out.update(length_after=mean("length"), actions=mean("actions"))
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--k", type=int, nargs="+", default=[2, 3, 4, 6])
    ap.add_argument("--b", type=int, nargs="+", default=[1, 2, 4])
    ap.add_argument("--trials", type=int, default=2)
    ap.add_argument("--time-limit", type=float, default=20.0)
    ap.add_argument("--baseline-time-limit", type=float, default=20.0)
    ap.add_argument("--method", default="rpg", choices=["rpg", "auto", "search"],
                    help="the method of the randomized-grid and non-monotone runs (auto: the "
                         "package's default, which picks the search or the RPG planner)")
    ap.add_argument("--skip", nargs="*", default=[], choices=["grid", "nonmonotone", "baseline"])
    ap.add_argument("--world", default="planar", choices=["planar", "arm"],
                    help="planar: the top-down shelf; arm: the 7-DOF Panda in 3-D (PyBullet)")
    ap.add_argument("--grid-file", default=None,
                    help="the randomized-grid world (its 'grid' field lists the goal poses)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results"))
    ap.add_argument("--jobs", type=int, default=1,
                    help="batch worker processes (planar; 1 keeps the times comparable)")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler for the solves")
    ap.add_argument("--cases", nargs="+", default=["platform4", "cavity30"],
                    choices=["platform4", "cavity30"], help="the non-monotone benchmarks run")
    ap.add_argument("--merge", nargs="+", default=None, metavar="JSON",
                    help="write one table from the results of earlier runs (a sweep split "
                         "into commands that each fit a time slot) instead of running")
    args = ap.parse_args(argv)
    if args.merge:
        return merge(args)

    import rearrange
    from rearrange.io import load_data, write_json_atomic, write_text_atomic

    arm = args.world == "arm"
    prefix = "arm_" if arm else ""
    grid_file = args.grid_file or str(ROOT / f"instances/pebble/{prefix}grid.json")
    bases: dict = {}          # planar, no --grid-file: each k on its bundled grid world

    def base_for(k):
        if arm or args.grid_file:
            return base
        name = planar_grid_file(k)
        if name not in bases:
            bases[name] = rearrange.load(ROOT / "instances/pebble" / name)
        return bases[name]

    if arm and "baseline" not in args.skip:
        args.skip.append("baseline")           # the arrangement search is planar-only
    command = "python benchmarks/pebble.py " + " ".join(argv if argv is not None else sys.argv[1:])
    base = rearrange.load(grid_file)
    results = {"command": command.strip(), "grid": {}, "nonmonotone": {}, "baseline": {},
               "roadmaps": {}}
    if arm:
        from rearrange.solver.pebble.cache import roadmap_for

        pairs = [("arm_grid", (517, 6032))]
        if "nonmonotone" not in args.skip and "platform4" in args.cases:
            pairs.append(("arm_platform4", (517, 6032)))   # the paper reuses the grid's
        if "nonmonotone" not in args.skip and "cavity30" in args.cases:
            pairs.append(("arm_cavity30", (684, 9628)))
        for name, paper in pairs:
            w = base if name == "arm_grid" else rearrange.load(ROOT / f"instances/pebble/{name}.json")
            rm, cached = roadmap_for(w)
            results["roadmaps"][name] = {**rm.summary(), "cached": cached,
                                         "paper_vertices": paper[0], "paper_edges": paper[1]}
            print(f"roadmap {name}: {results['roadmaps'][name]}", flush=True)
    out = Path(args.out)
    stem = "pebble_arm" if arm else "pebble"
    sweep = Sweep(args, out / f"{stem}_records.jsonl")
    cells = []  # (section, key, fields, slots): summarised once the sweep has run
    if "grid" not in args.skip:
        for k in args.k:
            kbase = base_for(k)
            if not arm and k > len(kbase.data["grid"]):
                print(f"grid k={k}: not run, the grid world has {len(kbase.data['grid'])} goal "
                      "poses", flush=True)
                continue
            for b in args.b:
                opts = {} if args.method == "search" else {"b": b}
                rows = []
                for t in range(args.trials):
                    data = None if arm else grid_data(k, t, kbase)
                    w = arm_grid_world(k, t, kbase) if arm else None
                    if w is None:
                        from rearrange.io.pebble import load_pebble

                        w = load_pebble(data, f"grid k={k} trial={t}")
                    rows.append(sweep.add(w, data, args.method, args.time_limit, t, **opts))
                cells.append(("grid", f"k={k} b={b}", {"k": k, "b": b,
                                                       "world": Path(kbase.source).stem}, rows))
    if "nonmonotone" not in args.skip:
        for name, bs in ((prefix + "platform4", args.b),
                         (prefix + "cavity30", [b for b in args.b if b <= 3])):
            if name[len(prefix):] not in args.cases:
                continue
            path = ROOT / f"instances/pebble/{name}.json"
            w = rearrange.load(path)
            data = None if arm else json.loads(path.read_text())
            for b in bs:
                rows = [sweep.add(w, data, "rpg", args.time_limit, t, b=b)
                        for t in range(args.trials)]
                cells.append(("nonmonotone", f"{name} b={b}", {"b": b}, rows))
    if "baseline" not in args.skip:
        cases = [(f"grid k={k}", grid_data(k, 0, base_for(k))) for k in args.k
                 if k <= len(base_for(k).data["grid"])]
        if "nonmonotone" not in args.skip:
            cases += [(n, json.loads((ROOT / f"instances/pebble/{n}.json").read_text()))
                      for n in ("platform4", "cavity30")]
        pairs_run = []
        for name, data in cases:
            w = load_data(data, name)
            pairs_run.append((name, sweep.add(w, data, "rpg", args.time_limit, 0, b=2),
                              sweep.add(w, data, "search", args.baseline_time_limit, 0)))
    sweep.run()
    for section, key, fields, rows in cells:
        results[section][key] = {**fields, **summarise(rows), "rows": rows}
        print(f"{section} {key}: {summarise(rows)}", flush=True)
    if "baseline" not in args.skip:
        for name, rpg, bfs in pairs_run:
            row = {"rpg": rpg, "search": bfs}
            if rpg["status"] == "solved" and bfs["status"] == "optimal":
                row["time_ratio_search_over_rpg"] = round(bfs["time"] / rpg["time"], 3)
                row["length_ratio_rpg_over_search"] = round(rpg["length"] / bfs["length"], 3)
                row["actions_rpg_vs_search"] = [rpg["actions"], bfs["actions"]]
            results["baseline"][name] = row
            print(f"baseline {name}: {json.dumps(row)}", flush=True)
    write_json_atomic(out / f"{stem}.json", results)
    write_text_atomic(out / f"{stem}.md", to_markdown(results, args))
    plot(results, out / f"{stem}.png")


def merge(args):
    """One table from several result files: the union of their cells (a later file's
    cell replaces an earlier one's), the commands listed."""
    from rearrange.io import write_json_atomic, write_text_atomic

    merged = {"command": [], "grid": {}, "nonmonotone": {}, "baseline": {}, "roadmaps": {},
              "grid_longer": {}}
    for path in args.merge:
        part = json.loads(Path(path).read_text())
        merged["command"].append(part["command"])
        limit = float(part["command"].split("--time-limit")[1].split()[0]) \
            if "--time-limit" in part["command"] else 20.0
        for name, cell in part.get("grid", {}).items():
            cell = {**cell, "time_limit": limit}
            old = merged["grid"].get(name)
            if old is not None and old["time_limit"] != limit:
                merged["grid_longer"][f"{name} limit={limit:g}"] = cell   # kept apart
            else:
                merged["grid"][name] = cell
        for key in ("nonmonotone", "baseline", "roadmaps"):
            merged[key].update(part.get(key, {}))
    ks = sorted({s["k"] for s in merged["grid"].values()})
    bs = sorted({s["b"] for s in merged["grid"].values()} | {s["b"] for s in
                                                              merged["nonmonotone"].values()})
    trials = sorted({s["trials"] for s in merged["grid"].values()})
    limits = sorted({s["time_limit"] for s in merged["grid"].values()})
    out = Path(args.out)
    stem = "pebble_arm" if merged["roadmaps"] else "pebble"
    write_json_atomic(out / f"{stem}.json", merged)
    text = to_markdown({**merged, "command": "`; `".join(merged["command"])},
                       argparse.Namespace(k=ks, b=bs, trials="/".join(map(str, trials)),
                                          time_limit=limits[-1] if limits else float("nan")))
    if merged["grid_longer"]:
        text += "\n## Randomized grid, the same cells with a longer limit\n\n" + "\n".join(
            _table(["k", "b", "limit s", "success", "mean time s", "length before", "after",
                    "hyper-nodes"],
                   [[s["k"], s["b"], s["time_limit"], f"{s['success']:.2f}", s["mean_time"],
                     s.get("length_before"), s.get("length_after"), s.get("hyper_nodes")]
                    for s in merged["grid_longer"].values()])) + "\n"
    write_text_atomic(out / f"{stem}.md", text)
    plot(merged, out / f"{stem}.png")
    print(text)


def to_markdown(res, args) -> str:
    lines = [f"Command: `{res['command']}`", "",
             f"Reduced sweep: k in {args.k}, b in {args.b}, {args.trials} trials, "
             f"{args.time_limit:g} s limit per trial (the paper: k up to 8, b = 1..4, 10 trials, "
             "600 s).", "", "## Randomized grid", "",
             ]
    lines += _table(["world", "k", "b", "success", "proved infeasible", "mean time s",
                     "max time s", "length before", "after", "reduction", "hyper-nodes"],
                    [[s.get("world", "grid"), s["k"], s["b"], f"{s['success']:.2f}",
                      s.get("proved_infeasible"), s["mean_time"], s.get("max_time"),
                      s.get("length_before"), s.get("length_after"), s.get("reduction"),
                      s.get("hyper_nodes")] for s in res["grid"].values()])
    if res.get("roadmaps"):
        lines = ["Machine: 2 cores shared with other engineers' jobs; times are wall clock.",
                 ""] + lines
        lines += ["", "## Roadmaps beside the paper's (Sec. VII)", ""]
        lines += _table(["world", "stable poses", "vertices", "edges", "paper vertices",
                         "paper edges", "build s"],
                        [[n, r["poses"], r["vertices"], r["edges"], r["paper_vertices"],
                          r["paper_edges"], r["build_time"]] for n, r in res["roadmaps"].items()])
        lines += ["", "Paper's Fig. 9 (Baxter, 600 s limit, 10 trials): k = 2, 3, 4, 6 mostly "
                      "solved (high success ratio), k = 8 not within 600 s."]
    lines += ["", "## Non-monotone benchmarks", ""]
    lines += _table(["case", "success", "mean time s", "length before", "after", "actions",
                     "most moves of one object"],
                    [[name, f"{s['success']:.2f}", s["mean_time"], s.get("length_before"),
                      s.get("length_after"), s.get("actions"), s.get("max_moves_of_one_object")]
                     for name, s in res["nonmonotone"].items()])
    lines += ["", "## Baseline (complete BFS over arrangements, same roadmap)", ""]
    lines += _table(["case", "rpg status, s", "search status, s", "search/rpg time",
                     "rpg/search length", "actions rpg, search"],
                    [[name, f"{r['rpg']['status']}, {r['rpg']['time']:.2f}",
                      f"{r['search']['status']}, {r['search']['time']:.2f}",
                      r.get("time_ratio_search_over_rpg"), r.get("length_ratio_rpg_over_search"),
                      r.get("actions_rpg_vs_search")] for name, r in res["baseline"].items()])
    return "\n".join(lines) + "\n"


def _table(head, rows) -> list:
    return ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)] + \
        ["| " + " | ".join(str(v) for v in row) + " |" for row in rows]


def plot(res, path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    from rearrange.io.files import atomic_output

    if not res["grid"]:
        return
    fig, axes = plt.subplots(1, 3, figsize=(12, 3.5))
    bs = sorted({s["b"] for s in res["grid"].values()})
    for b in bs:
        rows = sorted((s for s in res["grid"].values() if s["b"] == b), key=lambda s: s["k"])
        ks = [s["k"] for s in rows]
        axes[0].plot(ks, [s["success"] for s in rows], "o-", label=f"b={b}")
        axes[1].plot(ks, [s["mean_time"] or float("nan") for s in rows], "o-", label=f"b={b}")
        axes[2].plot(ks, [s.get("length_before") or float("nan") for s in rows], "o--",
                     label=f"b={b} before")
        axes[2].plot(ks, [s.get("length_after") or float("nan") for s in rows], "o-",
                     label=f"b={b} after")
    for ax, t in zip(axes, ("success ratio", "mean time (s)", "trajectory length (rad)")):
        ax.set_xlabel("k")
        ax.set_title(t)
        ax.legend(fontsize=6)
    fig.tight_layout()
    with atomic_output(path) as tmp:
        fig.savefig(str(tmp), format="png", dpi=100)
    plt.close(fig)


if __name__ == "__main__":
    main()
