"""Whole-process time of a small solve: ``rearrange solve`` on the 3-10 movable mazes of
``vs_classical.py``, this tree against another checkout (``--before DIR``) in the same run.

Each instance is solved ``--runs`` times by each tree in turn (A B A B ...), whole process,
wall clock; the table gives per-size medians and the median of the per-instance ratios
after/before, so that a machine whose speed drifts during the run still compares fairly.
A ``python -c "import numpy"`` row gives the floor every tree pays.

    git worktree add /tmp/rearrange-before <commit>
    python benchmarks/startup.py --before /tmp/rearrange-before      # the committed run
"""
from __future__ import annotations

import argparse
import json
import os
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from vs_classical import (machine_note, make_problems,  # noqa: E402
                          parse_sizes)

TARGET = 0.2


def run_once(tree: Path, instance: Path) -> float:
    env = dict(os.environ, PYTHONPATH=str(tree))
    t = time.perf_counter()
    subprocess.run([sys.executable, "-m", "rearrange", "solve", str(instance), "--quiet",
                    "--time-limit", "60"], env=env, stdout=subprocess.DEVNULL,
                   stderr=subprocess.DEVNULL, cwd=str(tree))
    return time.perf_counter() - t


def floor_once() -> float:
    t = time.perf_counter()
    subprocess.run([sys.executable, "-c", "import numpy"])
    return time.perf_counter() - t


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="a checkout of the tree to compare with")
    ap.add_argument("--movables", default="3-10")
    ap.add_argument("--per-size", type=int, default=2)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(HERE / "results" / "startup"))
    args = ap.parse_args(argv)
    after, before = HERE.parent, Path(args.before).resolve()
    rows, ratios, floors = [], [], []
    with tempfile.TemporaryDirectory() as tmp:
        problems = make_problems(parse_sizes(args.movables), args.per_size, args.seed, 16, 24,
                                 Path(tmp))
        for n, path, _ in problems:
            a, b = [], []
            for _ in range(args.runs):
                b.append(run_once(before, path))
                a.append(run_once(after, path))
                floors.append(floor_once())
            ma, mb = statistics.median(a), statistics.median(b)
            rows.append({"n": n, "instance": path.name, "before": mb, "after": ma})
            ratios.append(ma / mb)
            print(f"  n={n:2d} {path.name}: before {mb:.3f} s, after {ma:.3f} s", flush=True)
    lines = ["# Start-up: whole-process time of a small solve", "",
             f"Command: `python benchmarks/startup.py {' '.join(argv or sys.argv[1:])}`", "",
             "| movables | instances | before (median s) | after (median s) | after / before |",
             "| --- | --- | --- | --- | --- |"]
    for n in sorted({r["n"] for r in rows}):
        rs = [r for r in rows if r["n"] == n]
        mb = statistics.median(r["before"] for r in rs)
        ma = statistics.median(r["after"] for r in rs)
        lines.append(f"| {n} | {len(rs)} | {mb:.3f} | {ma:.3f} | {ma / mb:.2f} |")
    all_b = statistics.median(r["before"] for r in rows)
    all_a = statistics.median(r["after"] for r in rows)
    lines += [f"| all | {len(rows)} | {all_b:.3f} | {all_a:.3f} | "
              f"{statistics.median(ratios):.2f} (median of ratios) |", "",
              f"Floor, `python -c \"import numpy\"`: median {statistics.median(floors):.3f} s.",
              f"Target: a small solve's whole process at most {TARGET:g} s (median); "
              f"measured {all_a:.3f} s: {'met' if all_a <= TARGET else 'NOT met'}.", "",
              machine_note(), ""]
    text = "\n".join(lines)
    print(text)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(text)
    out.with_suffix(".json").write_text(json.dumps(
        {"rows": rows, "floor_median": statistics.median(floors),
         "ratio_median": statistics.median(ratios)}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
