"""The push planner on the 3-10 movable mazes of ``vs_classical.py``: this tree against
another checkout (``--before DIR``), run in turn in the same run, with each solve's
outcome, pushes, stage times and composite-search counters.

``benchmarks/startup.py`` times the same solves as whole processes only; this table says
also what each solve returned, so that a slower row can be told apart from one that ran
to its limit in both trees (where the time is the time it took to give up), and where the
time went (ELPLAN's stages, the composite fallback, its states expanded).

Every plan is replayed by ``rearrange check`` (this tree's checker).  ``--variant
LABEL=OPTIONS`` adds this tree run with extra ``rearrange solve`` options (e.g.
``nopack=--no-packing``), in the same rotation.

    python benchmarks/push_small.py --before /tmp/rearrange-before     # the committed run
"""
from __future__ import annotations

import argparse
import hashlib
import json
import os
import resource
import shlex
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

HERE = Path(__file__).resolve().parent
sys.path.insert(0, str(HERE))
sys.path.insert(0, str(HERE.parent))

from vs_classical import machine_note, make_problems, parse_sizes  # noqa: E402


def solve_once(tree: Path, instance: Path, opts: list[str], limit: float, plan: Path,
               checker: Path) -> dict:
    """One whole ``rearrange solve`` process of ``tree``: its wall time, status, pushes,
    stage times and counters, and whether ``rearrange check`` replays the plan valid."""
    env = dict(os.environ, PYTHONPATH=str(tree))
    t = time.perf_counter()
    r0 = resource.getrusage(resource.RUSAGE_CHILDREN)
    subprocess.run([sys.executable, "-m", "rearrange", "solve", str(instance), "--quiet",
                    "--time-limit", str(limit), "--out", str(plan), *opts], env=env,
                   stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL, cwd=str(tree))
    wall = time.perf_counter() - t
    r1 = resource.getrusage(resource.RUSAGE_CHILDREN)
    cpu = r1.ru_utime + r1.ru_stime - r0.ru_utime - r0.ru_stime
    row = {"wall": wall, "cpu": cpu, "status": "crashed"}
    if plan.exists():
        d = json.loads(plan.read_text())
        st = d.get("stats", {})
        row.update(status=d.get("status"), pushes=d.get("n_pushes"),
                   plan_calls=st.get("plan_calls"), expanded=st.get("astar_expanded"),
                   t_elplan=sum(st.get(k, 0.0) for k in
                                ("time_precedence", "time_perturb", "time_search")),
                   t_astar=st.get("time_astar"),
                   moves=hashlib.sha1((d.get("moves") or "").encode()).hexdigest()[:12])
        if d.get("moves"):  # a plan: the independent checker replays it
            env = dict(os.environ, PYTHONPATH=str(checker))
            ok = subprocess.run([sys.executable, "-m", "rearrange", "check", str(instance),
                                 str(plan)], env=env, cwd=str(checker),
                                stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL)
            row["valid"] = ok.returncode == 0
        plan.unlink()
    return row


def cell(rows: list[dict]) -> str:
    r = rows[0]
    st = r["status"]
    med = statistics.median(x["wall"] for x in rows)
    cpu = statistics.median(x["cpu"] for x in rows)
    txt = f"{st} {med:.2f}s (cpu {cpu:.2f}s)"
    if r.get("pushes"):
        txt += f" {r['pushes']}p"
    if r.get("valid") is False:
        txt += " INVALID"
    if r.get("expanded") is not None:
        txt += f" (A* {r['t_astar']:.1f}s, {r['expanded']} exp.)"
    if len({x["status"] for x in rows}) > 1 or len({x.get("moves") for x in rows}) > 1:
        txt += " [runs differ]"
    return txt


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--before", required=True, help="a checkout of the tree to compare with")
    ap.add_argument("--variant", action="append", default=[],
                    help="LABEL=OPTIONS: this tree with extra solve options")
    ap.add_argument("--movables", default="3-10")
    ap.add_argument("--per-size", type=int, default=2)
    ap.add_argument("--runs", type=int, default=1)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=60.0)
    ap.add_argument("--out", default=str(HERE / "results" / "push_small"))
    args = ap.parse_args(argv)
    after, before = HERE.parent, Path(args.before).resolve()
    configs = [("before", before, []), ("after", after, [])]
    for v in args.variant:
        label, _, opts = v.partition("=")
        configs.append((label, after, shlex.split(opts)))
    table = []
    with tempfile.TemporaryDirectory() as tmp:
        problems = make_problems(parse_sizes(args.movables), args.per_size, args.seed, 16, 24,
                                 Path(tmp))
        for n, path, _ in problems:
            runs: dict = {c[0]: [] for c in configs}
            for _ in range(args.runs):
                for label, tree, opts in configs:
                    runs[label].append(solve_once(tree, path, opts, args.time_limit,
                                                  Path(tmp) / "plan.json", after))
            table.append({"n": n, "instance": path.stem, "runs": runs})
            print(f"  {path.stem}: " + " | ".join(f"{k}: {cell(v)}" for k, v in runs.items()),
                  flush=True)
    labels = [c[0] for c in configs]
    lines = ["# Push planner on the 3-10 movable mazes, before and after", "",
             f"Command: `python benchmarks/push_small.py {' '.join(argv or sys.argv[1:])}`", "",
             f"Problems: `make_problems({args.movables}, {args.per_size}, {args.seed}, 16, 24)` of "
             f"`vs_classical.py`; `rearrange solve --time-limit {args.time_limit:g}` as whole "
             f"processes, the trees in turn; median of {args.runs} run(s); 'before' is "
             f"`{before}`. A cell: status, wall seconds, pushes, and for a composite "
             "fallback its time and states expanded; `cpu`: user + system seconds of the solve "
             "process, steadier than wall time on a loaded machine. `[runs differ]`: the runs' status or "
             "moves differ.", "",
             "| instance | " + " | ".join(labels) + " | " +
             " | ".join(f"{lab} / before (wall, cpu)" for lab in labels[1:]) + " |",
             "|" + " --- |" * (1 + 2 * len(labels) - 1)]
    ratios: dict = {lab: [] for lab in labels[1:]}
    cpu_ratios: dict = {lab: [] for lab in labels[1:]}
    for row in table:
        b = statistics.median(x["wall"] for x in row["runs"]["before"])
        bc = statistics.median(x["cpu"] for x in row["runs"]["before"])
        rs = []
        for lab in labels[1:]:
            a = statistics.median(x["wall"] for x in row["runs"][lab])
            ac = statistics.median(x["cpu"] for x in row["runs"][lab])
            ratios[lab].append(a / b)
            cpu_ratios[lab].append(ac / bc)
            rs.append(f"{a / b:.2f}, {ac / bc:.2f}")
        lines.append(f"| {row['instance']} | " +
                     " | ".join(cell(row["runs"][lab]) for lab in labels) + " | " +
                     " | ".join(rs) + " |")
    lines += ["", "Median of the per-instance ratios (wall): " +
              ", ".join(f"{lab} {statistics.median(v):.2f}" for lab, v in ratios.items()) +
              "; worst: " + ", ".join(f"{lab} {max(v):.2f}" for lab, v in ratios.items()) +
              ". CPU (user + system of the solve process): median " +
              ", ".join(f"{lab} {statistics.median(v):.2f}" for lab, v in cpu_ratios.items()) +
              "; worst: " + ", ".join(f"{lab} {max(v):.2f}" for lab, v in cpu_ratios.items()) +
              ".",
              "", machine_note(), ""]
    text = "\n".join(lines)
    print(text)
    out = Path(args.out)
    out.parent.mkdir(parents=True, exist_ok=True)
    out.with_suffix(".md").write_text(text)
    out.with_suffix(".json").write_text(json.dumps(table, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
