"""Our plans' push counts on Sokoban levels against the fewest pushes, from Fast Downward's
A* with LM-cut on the push-cost export (``lmcut-pushes``: each push costs 1, each walk step 0,
so its plan has the fewest pushes of any plan).

Each level is imported unlabelled, solved by our default method (ELPLAN with its fallback,
through the batch layer as in ``benchmarks/sokoban.py``) and by the optimal configuration,
each under its own time limit; where both finish, the ratio is our pushes over the optimum.
Every plan, ours and Fast Downward's, is replayed by ``rearrange check``.  Needs the
optional ``bench`` extra (``pip install -e '.[bench]'``).

    python benchmarks/sokoban_optimal.py ../shared/data/sokoban/Microban.xsb \\
        --levels-range 1-40 --time-limit 60 --opt-time-limit 60
"""
from __future__ import annotations

import argparse
import csv
import json
import statistics
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))

from sokoban import run_all  # noqa: E402
from vs_classical import command_line, machine_note, run_peer  # noqa: E402

#: Where both finish, a plan with at most this many times the fewest pushes counts as near.
NEAR = 1.2


def main(argv=None) -> int:
    from rearrange.io.files import write_json_atomic
    from rearrange.io.grid_push import load_grid_push
    from rearrange.io.pddl import fast_downward_driver
    from rearrange.io.xsb import level_to_instance, parse_level_ranges, read_levels

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("levels", help="an XSB collection")
    ap.add_argument("--levels-range", default=None, metavar="A-B,C",
                    help="only these levels (1-based)")
    ap.add_argument("--time-limit", type=float, default=60.0, help="ours, per level")
    ap.add_argument("--opt-time-limit", type=float, default=60.0,
                    help="the optimal configuration, per level")
    ap.add_argument("--jobs", type=int, default=1, help="local worker processes (ours)")
    ap.add_argument("--opt-from", default=None, metavar="CSV",
                    help="take the optimum from an earlier run's CSV (Fast Downward's answer "
                         "does not change with our planner) instead of running it again")
    ap.add_argument("--option", action="append", default=[], metavar="NAME=VALUE",
                    help="an option of our method, as JSON (e.g. improve=0)")
    ap.add_argument("--workdir", default="/tmp/sokoban_optimal")
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"
                                         / "sokoban_optimal"))
    a = ap.parse_args(argv)
    driver = fast_downward_driver()
    if driver is None:
        print("sokoban_optimal: Fast Downward is not installed (pip install -e '.[bench]')",
              file=sys.stderr)
        return 2
    levels = read_levels(a.levels)
    chosen = [i + 1 for i in (parse_level_ranges(a.levels_range, len(levels), "--levels-range")
                              if a.levels_range else range(len(levels)))]
    work = Path(a.workdir)
    work.mkdir(parents=True, exist_ok=True)
    options = {k: json.loads(v) for k, _, v in (o.partition("=") for o in a.option)}
    earlier = {}
    if a.opt_from:
        with open(a.opt_from, newline="") as fh:
            earlier = {int(r["level"]): r for r in csv.DictReader(fh)}
    rows, runs = [], []
    for n in chosen:
        title, board = levels[n - 1]
        data = level_to_instance(board, title)
        path = work / f"level_{n:03d}.json"
        write_json_atomic(path, data)
        rows.append({"level": n, "boxes": len(data.get("bodies", {})), "path": path,
                     "world": load_grid_push(data, str(path))})
        runs.append((str(n), data, "elplan", a.time_limit, options))
    for row, res in zip(rows, run_all(runs, a.jobs, None, work / "ours_records.jsonl")):
        ok = res["status"] in ("solved", "optimal") and res["valid"]
        row.update(ours_status=res["status"] if ok or res["valid"] is None else "invalid",
                   ours_seconds=res["seconds"], ours_pushes=res["pushes"] if ok else None)
    for row in rows:
        if row["level"] in earlier:
            e = earlier[row["level"]]
            row.update(opt_status=e["opt_status"], opt_seconds=float(e["opt_seconds"]),
                       opt_pushes=int(e["opt_pushes"]) if e["opt_pushes"] else None)
        else:
            peer = run_peer("lmcut-pushes", row["world"], row["path"], work, a.opt_time_limit,
                            driver)
            ok = peer["status"] == "solved" and peer.get("valid")
            row.update(opt_status=peer["status"] if ok or "valid" not in peer else "invalid",
                       opt_seconds=peer["time"], opt_pushes=peer.get("pushes") if ok else None)
        both = row["ours_pushes"] is not None and row["opt_pushes"]
        row["ratio"] = row["ours_pushes"] / row["opt_pushes"] if both else None
        print(f"{row['level']:4d} boxes={row['boxes']:2d} ours {row['ours_status']:8s} "
              f"{row['ours_pushes']!s:>5} pushes {row['ours_seconds']:6.2f}s | optimum "
              f"{row['opt_status']:10s} {row['opt_pushes']!s:>5} {row['opt_seconds']:6.2f}s"
              + (f" | ratio {row['ratio']:.2f}" if row["ratio"] else ""), flush=True)
    write(rows, a, command_line("sokoban_optimal.py",
                                argv if argv is not None else sys.argv[1:]))
    return 0


def write(rows, a, command: str) -> None:
    out = Path(a.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    keys = ["level", "boxes", "ours_status", "ours_seconds", "ours_pushes", "opt_status",
            "opt_seconds", "opt_pushes", "ratio"]
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=keys, extrasaction="ignore")
        wr.writeheader()
        wr.writerows(rows)
    ratios = [r["ratio"] for r in rows if r["ratio"]]
    near = sum(x <= NEAR + 1e-9 for x in ratios)
    lines = [f"# Push counts against the fewest pushes: {Path(a.levels).name}\n",
             f"Command: `{command}`\n",
             f"Ours: ELPLAN with its fallback{''.join(', ' + o for o in a.option)}, "
             f"{a.time_limit:g} s a level; the optimum: Fast "
             f"Downward A* with LM-cut on the push-cost export, "
             + (f"taken from {a.opt_from} (its limits)" if a.opt_from else
                f"{a.opt_time_limit:g} s and 2 GB a level") + ". Both "
             f"plans replayed by the checker. {machine_note()}\n",
             "| levels | ours solved | optimum found | both | median ratio | worst ratio "
             f"| within {NEAR}x |", "|---|---|---|---|---|---|---|",
             f"| {len(rows)} | {sum(r['ours_pushes'] is not None for r in rows)} | "
             f"{sum(bool(r['opt_pushes']) for r in rows)} | {len(ratios)} | "
             + (f"{statistics.median(ratios):.3f} | {max(ratios):.3f} | {near}/{len(ratios)} |"
                if ratios else "– | – | – |"),
             "", "Per level (pushes; seconds):", "",
             "| level | boxes | ours | optimum | ratio |", "|---|---|---|---|---|"]
    for r in rows:
        ours = (f"{r['ours_pushes']} ({r['ours_seconds']:.1f} s)" if r["ours_pushes"]
                is not None else f"{r['ours_status']} ({r['ours_seconds']:.1f} s)")
        opt = (f"{r['opt_pushes']} ({r['opt_seconds']:.1f} s)" if r["opt_pushes"]
               else f"{r['opt_status']} ({r['opt_seconds']:.1f} s)")
        lines.append(f"| {r['level']} | {r['boxes']} | {ours} | {opt} | "
                     + (f"{r['ratio']:.2f} |" if r["ratio"] else "– |"))
    md = "\n".join(lines) + "\n"
    out.with_suffix(".md").write_text(md)
    print(md)


if __name__ == "__main__":
    raise SystemExit(main())
