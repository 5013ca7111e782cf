"""Benchmarks of the pebble-graph planner (Krontiris et al. 2014, Sec. VII).

    python benchmarks/pebble.py                      # the reduced sweep committed in results/
    python benchmarks/pebble.py --k 2 3 4 6 8 10 12 --b 1 2 3 4 --trials 10 --time-limit 600
                                                     # the paper's sweep (hours)

* randomized grid: a random start drawn from the pose set, the goal fills the 4 x 3 grid of
  ``instances/pebble/grid.json`` from the back row; success ratio, mean time, trajectory length
  before and after smoothing, hyper-nodes;
* non-monotone benchmark 1 (``platform4``, shelf without sides, k = 4) and 2 (``cavity30``, two
  obstacles forming a narrow cavity, k = 3), over ``b``;
* the baseline: complete breadth-first search over unlabelled arrangements of the pose set on
  the same roadmap (``--baseline-time-limit``), with the ratios of times and plan lengths.

Every solve runs through the batch layer (``--jobs`` local workers or ``--scheduler`` a
Dask cluster); the raw records are kept in ``pebble_records.jsonl``.  Writes
``benchmarks/results/pebble.json``, ``pebble.md`` and ``pebble.png``.
"""
from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))


SPACING = 0.13     # start discs this far apart (centres, m), leaving the gripper room


def grid_world(k: int, trial: int, base):
    """A trial world: the grid world's pose set, a random start (discs at least ``SPACING``
    apart, as objects are put down with room for a gripper between them), the first k grid
    poses."""
    import numpy as np

    from rearrange.io.pebble import load_pebble

    data = json.loads(Path(base.source).read_text())
    grid = [tuple(g) for g in data["grid"]][:k]
    poses = sorted(set(tuple(p) for p in base.poses) | set(tuple(g) for g in data["grid"]))
    rng = np.random.default_rng(1000 * k + trial)
    world = load_pebble({**data, "poses": [list(p) for p in poses], "start": [list(g) for g in grid],
                         "goal": [list(g) for g in grid]}, "grid")
    # for large k the shelf may not fit k discs that far apart: relax towards the margin
    minimum = 2 * world.radius + world.margin + 1e-6
    start = []
    for spacing in (SPACING, 0.11, minimum):
        for _ in range(1000):
            start, order = [], rng.permutation(len(world.poses))
            for i in order:
                if all(np.hypot(*np.subtract(world.poses[i], world.poses[j])) >= spacing
                       for j in start):
                    start.append(int(i))
                if len(start) == k:
                    break
            if len(start) == k:
                break
        if len(start) == k:
            break
    if len(start) < k:
        raise SystemExit(f"grid world: cannot place {k} start discs on {len(world.poses)} poses")
    data.update(poses=[list(p) for p in poses], start=[list(world.poses[i]) for i in start],
                goal=[list(g) for g in grid], name=f"grid-k{k}-t{trial}")
    return load_pebble(data, f"grid k={k} trial={trial}")


def run_all(cases, jobs=1, scheduler=None, records=None):
    """Every ``(world, method, time_limit, seed, options)`` through the batch layer, one
    row each, in order.  The roadmaps are built (or loaded) here first, into the cache the
    workers read: they are offline work (Sec. VI)."""
    from rearrange.batch import Task, run_batch
    from rearrange.solver.pebble.cache import roadmap_for

    for w in {w.key: w for w, *_ in cases}.values():
        roadmap_for(w)
    tasks = [Task(f"{i}:{w.data.get('name') or w.source}:{m}:seed{seed}", data=w.data,
                  method=m, time_limit=tl, seed=seed, options=opts)
             for i, (w, m, tl, seed, opts) in enumerate(cases)]
    recs = run_batch(tasks, records, jobs=jobs, scheduler=scheduler, keep_plans=True,
                     overwrite=True)
    rows = []
    for (world, *_), rec in zip(cases, recs):
        st = {**rec["counters"], **rec["times"]}
        row = {"status": rec["status"], "time": rec["times"].get("time", rec["wall"]),
               **{k: st.get(k) for k in ("hyper_nodes", "rpgs", "actions", "length",
                                         "length_before_smoothing", "states")}}
        if rec["status"] in ("solved", "optimal"):
            row["valid"] = rec["check"] == "valid"
            row["max_moves_of_one_object"] = max_moves_per_object(world,
                                                                  rec["plan"]["actions"])
        rows.append(row)
    return rows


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
           "mean_time": mean("time"), "all_valid": all(r.get("valid") for r in ok)}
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
    ap.add_argument("--skip", nargs="*", default=[], choices=["grid", "nonmonotone", "baseline"])
    ap.add_argument("--world", default=str(ROOT / "instances/pebble/grid.json"),
                    help="the randomized-grid world (its 'grid' field lists the goal poses)")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results"))
    ap.add_argument("--jobs", type=int, default=1, help="local worker processes")
    ap.add_argument("--scheduler", default=None, help="a Dask scheduler, tcp://HOST:PORT")
    args = ap.parse_args(argv)

    import rearrange
    from rearrange.io import write_json_atomic, write_text_atomic

    command = "python benchmarks/pebble.py " + " ".join(argv if argv is not None else sys.argv[1:])
    base = rearrange.load(args.world)
    results = {"command": command.strip(), "grid": {}, "nonmonotone": {}, "baseline": {}}
    cases, where = [], []   # every solve, and the table cell it belongs to
    if "grid" not in args.skip:
        for k in args.k:
            for b in args.b:
                for t in range(args.trials):
                    cases.append((grid_world(k, t, base), "rpg", args.time_limit, t, {"b": b}))
                    where.append(("grid", f"k={k} b={b}", {"k": k, "b": b}))
    if "nonmonotone" not in args.skip:
        for name, bs in (("platform4", args.b), ("cavity30", [b for b in args.b if b <= 3])):
            w = rearrange.load(ROOT / f"instances/pebble/{name}.json")
            for b in bs:
                for t in range(args.trials):
                    cases.append((w, "rpg", args.time_limit, t, {"b": b}))
                    where.append(("nonmonotone", f"{name} b={b}", {"b": b}))
    if "baseline" not in args.skip:
        pairs = [(f"grid k={k}", grid_world(k, 0, base)) for k in args.k]
        if "nonmonotone" not in args.skip:
            pairs += [(n, rearrange.load(ROOT / f"instances/pebble/{n}.json"))
                      for n in ("platform4", "cavity30")]
        for name, w in pairs:
            cases += [(w, "rpg", args.time_limit, 0, {"b": 2}),
                      (w, "search", args.baseline_time_limit, 0, {})]
            where += [("baseline", name, "rpg"), ("baseline", name, "search")]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    rows = run_all(cases, args.jobs, args.scheduler, out / "pebble_records.jsonl")
    cells: dict = {}
    for (section, label, extra), row in zip(where, rows):
        cells.setdefault((section, label), []).append((extra, row))
    for (section, label), got in cells.items():
        if section == "baseline":
            rpg, bfs = got[0][1], got[1][1]
            row = {"rpg": rpg, "search": bfs}
            if rpg["status"] == "solved" and bfs["status"] == "optimal":
                row["time_ratio_search_over_rpg"] = round(bfs["time"] / rpg["time"], 3)
                row["length_ratio_rpg_over_search"] = round(rpg["length"] / bfs["length"], 3)
                row["actions_rpg_vs_search"] = [rpg["actions"], bfs["actions"]]
            results["baseline"][label] = row
            print(f"baseline {label}: {json.dumps(row)}", flush=True)
        else:
            trial_rows = [r for _, r in got]
            results[section][label] = {**got[0][0], **summarise(trial_rows), "rows": trial_rows}
            print(f"{'grid ' if section == 'grid' else ''}{label}: {summarise(trial_rows)}",
                  flush=True)
    write_json_atomic(out / "pebble.json", results)
    write_text_atomic(out / "pebble.md", to_markdown(results, args))
    plot(results, out / "pebble.png")


def to_markdown(res, args) -> str:
    lines = [f"Command: `{res['command']}`", "",
             f"Reduced sweep: k in {args.k}, b in {args.b}, {args.trials} trials, "
             f"{args.time_limit:g} s limit per trial (the paper: k up to 8, b = 1..4, 10 trials, "
             "600 s).", "", "## Randomized grid", "",
             ]
    lines += _table(["k", "b", "success", "mean time s", "length before", "after",
                     "reduction", "hyper-nodes"],
                    [[s["k"], s["b"], f"{s['success']:.2f}", s["mean_time"],
                      s.get("length_before"), s.get("length_after"), s.get("reduction"),
                      s.get("hyper_nodes")] for s in res["grid"].values()])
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
