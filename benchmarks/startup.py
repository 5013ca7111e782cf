"""Whole-process time of a small solve: ``rearrange solve`` on the 3-10 movable mazes of
``vs_classical.py``, this tree against another checkout (``--before DIR``) in the same run.

Each instance is solved ``--runs`` times by each tree in turn (A B A B ...), whole process,
wall clock; the table gives per-size medians and the median of the per-instance ratios
after/before, so that a machine whose speed drifts during the run still compares fairly.
A ``python -c "import numpy"`` row gives the floor every tree pays, ``python -c pass`` the
interpreter's own.  CPU seconds (user + system, of the child) are given beside the wall
clock: on a machine shared with other jobs they move less than the wall clock does.

Bytecode: an installed package has its ``.pyc`` files, so by default (``--bytecode
cached``) both trees run with their bytecode cached, in a fresh ``PYTHONPYCACHEPREFIX``
directory of this run (nothing is written into either tree), warmed by one untimed run and
``compileall`` of each tree; ``--bytecode source`` keeps the caller's environment (with
``PYTHONDONTWRITEBYTECODE`` set, every process compiles every module it imports from
source, about 0.05 s of a small solve).

    git worktree add /tmp/rearrange-before <commit>
    python benchmarks/startup.py --before /tmp/rearrange-before      # the committed run
"""
from __future__ import annotations

import argparse
import json
import os
import resource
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


def child_env(tree: Path | None, pycache: Path | None) -> dict:
    env = dict(os.environ)
    if tree is not None:
        env["PYTHONPATH"] = str(tree)
    if pycache is not None:
        env.pop("PYTHONDONTWRITEBYTECODE", None)
        env["PYTHONPYCACHEPREFIX"] = str(pycache)
    return env


def timed(cmd, env, cwd=None) -> tuple[float, float]:
    """(wall seconds, CPU seconds of the child) of one whole process."""
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    t = time.perf_counter()
    subprocess.run(cmd, env=env, stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=cwd)
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    return wall, (r1.ru_utime - r0.ru_utime) + (r1.ru_stime - r0.ru_stime)


def run_once(tree: Path, instance: Path, pycache: Path | None) -> tuple[float, float]:
    return timed([sys.executable, "-m", "rearrange", "solve", str(instance), "--quiet",
                  "--time-limit", "60"], child_env(tree, pycache), cwd=str(tree))


def floor_once(code: str, pycache: Path | None) -> float:
    return timed([sys.executable, "-c", code], child_env(None, pycache))[0]


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="a checkout of the tree to compare with")
    ap.add_argument("--movables", default="3-10")
    ap.add_argument("--per-size", type=int, default=2)
    ap.add_argument("--runs", type=int, default=5)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--bytecode", choices=("cached", "source"), default="cached",
                    help="cached: both trees with their .pyc (as installed); source: the "
                         "caller's environment as it is")
    ap.add_argument("--out", default=str(HERE / "results" / "startup"))
    args = ap.parse_args(argv)
    after, before = HERE.parent, Path(args.before).resolve()
    rows, ratios, floors, bare = [], [], [], []
    load0 = os.getloadavg()[0]
    with tempfile.TemporaryDirectory() as tmp:
        pycache = Path(tmp) / "pycache" if args.bytecode == "cached" else None
        problems = make_problems(parse_sizes(args.movables), args.per_size, args.seed, 16, 24,
                                 Path(tmp))
        if pycache is not None:  # warm the bytecode of both trees and of what they import
            for tree in (before, after):
                subprocess.run([sys.executable, "-m", "compileall", "-q", str(tree / "rearrange")],
                               env=child_env(None, pycache), stdout=subprocess.DEVNULL)
                run_once(tree, problems[0][1], pycache)
            floor_once("import numpy", pycache)
        for n, path, _ in problems:
            a, b, ca, cb = [], [], [], []
            for _ in range(args.runs):
                w, c = run_once(before, path, pycache)
                b.append(w)
                cb.append(c)
                w, c = run_once(after, path, pycache)
                a.append(w)
                ca.append(c)
                floors.append(floor_once("import numpy", pycache))
                bare.append(floor_once("pass", pycache))
            ma, mb = statistics.median(a), statistics.median(b)
            rows.append({"n": n, "instance": path.name, "before": mb, "after": ma,
                         "before_cpu": statistics.median(cb), "after_cpu": statistics.median(ca),
                         "pairs": [[x, y] for x, y in zip(b, a)]})
            ratios.append(ma / mb)
            print(f"  n={n:2d} {path.name}: before {mb:.3f} s, after {ma:.3f} s (cpu "
                  f"{statistics.median(cb):.3f}, {statistics.median(ca):.3f})", flush=True)
    head = ("| {} | before (median s) | after (median s) | after / before | "
            "before CPU s | after CPU s |")
    lines = ["# Start-up: whole-process time of a small solve", "",
             f"Command: `python benchmarks/startup.py {' '.join(argv or sys.argv[1:])}` "
             f"(bytecode: {args.bytecode})", "",
             head.format("movables | instances"), "| --- " * 7 + "|"]

    def row(label, rs, ratio=None):
        mb = statistics.median(r["before"] for r in rs)
        ma = statistics.median(r["after"] for r in rs)
        cb = statistics.median(r["before_cpu"] for r in rs)
        ca = statistics.median(r["after_cpu"] for r in rs)
        ratio = ratio or f"{ma / mb:.2f}"
        return f"| {label} | {mb:.3f} | {ma:.3f} | {ratio} | {cb:.3f} | {ca:.3f} |"

    for n in sorted({r["n"] for r in rows}):
        rs = [r for r in rows if r["n"] == n]
        lines.append(row(f"{n} | {len(rs)}", rs))
    all_a = statistics.median(r["after"] for r in rows)
    lines += [row(f"all | {len(rows)}", rows,
                  f"{statistics.median(ratios):.2f} (median of ratios)"), "",
              "Per instance (each a median of the runs, before and after in turn):", "",
              head.format("instance"), "| --- " * 6 + "|"]
    lines += [row(r["instance"], [r]) for r in rows]
    lines += ["", f"Floors: `python -c \"import numpy\"` median {statistics.median(floors):.3f} s, "
              f"`python -c pass` median {statistics.median(bare):.3f} s.",
              f"Target: a small solve's whole process at most {TARGET:g} s (median); "
              f"measured {all_a:.3f} s: {'met' if all_a <= TARGET else 'NOT met'}.", "",
              machine_note() + f" Load average at the start {load0:.1f}.", ""]
    text = "\n".join(lines)
    print(text)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(text)
    out.with_suffix(".json").write_text(json.dumps(
        {"bytecode": args.bytecode, "rows": rows, "floor_median": statistics.median(floors),
         "python_floor_median": statistics.median(bare),
         "ratio_median": statistics.median(ratios)}, indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
