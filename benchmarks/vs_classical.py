"""Our push planner vs. a domain-independent classical planner (Fast Downward), side by side.

Random maze problems (Sec. IX's generator, 16x24 by default) are solved by

* ours: the batch layer (``rearrange.batch``, ``--jobs``/``--scheduler``; default ELPLAN;
  raw records in ``<out>_records.jsonl``), and
* Fast Downward (PyPI ``up-fast-downward``) on ``rearrange export pddl``'s STRIPS task,
  with ``lama-first`` (satisficing) and optimal configurations: ``lmcut`` (A* with LM-cut,
  optimal in moves since every action costs 1) and ``lmcut-pushes`` (the same on the
  ``--cost pushes`` export: optimal in pushes),

every plan is replayed by the checker of ``rearrange check`` (ours in the batch worker,
Fast Downward's by ``python -m rearrange check`` after
:func:`rearrange.io.pddl.plan_to_moves`), and the table reports solved counts, median
times, the per-instance time ratio ours/theirs and plan lengths.  A peer's
time is the export plus its driver process (translate + search), both wall clock.

    python benchmarks/vs_classical.py --peers lama,lmcut,lmcut-pushes --time-limit 30 \
        --opt-time-limit 30 --opt-max-movables 4           # the committed run
    python benchmarks/vs_classical.py --movables 3-10 --per-size 10 --time-limit 300
"""
from __future__ import annotations

import argparse
import csv
import os
import signal
import statistics
import subprocess
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

#: Fast Downward's driver exit codes (driver/returncodes.py) -> our words
FD_CODES = {0: "solved", 10: "infeasible", 11: "infeasible", 12: "unsolved",
            20: "memory", 21: "time", 22: "memory", 23: "time", 24: "time"}
#: every whole process is killed this long after its time limit (wall clock): ours checks
#: its own budget in wall time, Fast Downward's limit is CPU time, which on a shared
#: machine runs slower than the clock
GRACE = 5.0
#: Fast Downward configurations: (driver options, export cost); "lmcut-pushes" is A* with
#: LM-cut on the export with free walks, i.e. optimal in pushes like the basic planner
PEERS = {"lama": (["--alias", "lama-first"], "moves"),
         "lmcut": (["--alias", "seq-opt-lmcut"], "moves"),
         "lmcut-pushes": (["--alias", "seq-opt-lmcut"], "pushes")}
OPTIMAL = {"lmcut", "lmcut-pushes"}


def parse_sizes(text: str) -> list[int]:
    """``3-10,20,30`` -> [3, 4, ..., 10, 20, 30]."""
    out = []
    for part in text.split(","):
        lo, _, hi = part.partition("-")
        out += range(int(lo), int(hi or lo) + 1)
    return out


def make_problems(sizes, per_size, seed, rows, cols, outdir: Path,
                  family: str = "maze") -> list[tuple]:
    """Generate (and write) the problems: [(n, path, world), ...], deterministic."""
    from rearrange.geometry.maze import FAMILIES, MazeSpec
    from rearrange.io.files import write_json_atomic
    from rearrange.io.grid_push import load_grid_push, to_dict
    from rearrange.solver.push.generate import generate_maze

    out = []
    for n in sizes:
        spec = MazeSpec(rows=rows, cols=cols, movables=n, **FAMILIES[family])
        for k, world in enumerate(generate_maze(spec, per_size, seed)):
            d = to_dict(world)
            d["name"] = f"maze n={n} seed={seed} #{k}"
            path = outdir / f"maze_n{n:02d}_s{seed}_{k:03d}.json"
            write_json_atomic(path, d)
            out.append((n, path, load_grid_push(d, str(path))))
    return out


def timed(cmd, cwd, limit: float) -> tuple[float, int | None, str]:
    """Run a whole process (own process group, so a wall-clock overrun kills its
    children too): (seconds, return code or None on the wall limit, output)."""
    env = dict(os.environ, PYTHONPATH=str(ROOT) + os.pathsep + os.environ.get("PYTHONPATH", ""))
    t0 = time.perf_counter()
    proc = subprocess.Popen(cmd, cwd=cwd, env=env, stdout=subprocess.PIPE,
                            stderr=subprocess.STDOUT, text=True, start_new_session=True)
    try:
        out, _ = proc.communicate(timeout=limit)
        return time.perf_counter() - t0, proc.returncode, out
    except subprocess.TimeoutExpired:
        os.killpg(proc.pid, signal.SIGKILL)
        out, _ = proc.communicate()
        return time.perf_counter() - t0, None, out


def check_plan(instance: Path, plan: Path) -> bool:
    """``rearrange check`` as its own process: the independent judge of every plan."""
    _, code, _ = timed([sys.executable, "-m", "rearrange", "check", str(instance), str(plan)],
                       ROOT, 120)
    return code == 0


def lengths(moves: str | None):
    if not moves:
        return None, None
    return len(moves), sum(ch.isupper() for ch in moves)


def run_ours(problems, workdir: Path, limit: float, method: str | None = None, jobs=1,
             scheduler=None, records=None) -> list[dict]:
    """Our planner on every problem file through the batch layer (a worker process each,
    the package imported once per worker): one row each, in order.  The time is the
    record's wall clock in the worker (load, solve and the checker's replay), without an
    interpreter's start-up; validity is the record's verdict of the same checker as
    ``rearrange check``."""
    from rearrange.batch import Task, run_batch

    tasks = [Task(path.stem, file=str(path), method=method, time_limit=limit)
             for _, path, _ in problems]
    rows = []
    for rec in run_batch(tasks, records, jobs=jobs, scheduler=scheduler, keep_plans=True,
                         overwrite=True, plans_dir=workdir / "ours_plans"):
        plan = rec["plan"] or {}
        row = {"planner": f"ours-{method or 'elplan'}", "time": rec["wall"] or
               (2 * limit + 10), "status": rec["status"] if rec["wall"] is not None
               else "wall-limit"}
        row["states"] = rec["counters"].get("states")
        row["moves"], row["pushes"] = lengths(plan.get("moves"))
        if plan.get("moves"):
            row["valid"] = rec["check"] == "valid"
        rows.append(row)
    return rows


def run_peer(name: str, world, instance: Path, workdir: Path, limit: float, driver) -> dict:
    from rearrange.io.files import write_json_atomic
    from rearrange.io.pddl import plan_to_moves, write_pddl

    run = workdir / f"{instance.stem}.{name}"
    run.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    options, cost = PEERS[name]
    write_pddl(world, run, cost=cost)
    export = time.perf_counter() - t0
    cmd = [sys.executable, driver, "--overall-time-limit", f"{int(limit)}s",
           "--overall-memory-limit", "2G"] + options + ["domain.pddl", "problem.pddl"]
    secs, code, _ = timed(cmd, run, limit + GRACE)
    row = {"planner": f"fd-{name}", "time": export + secs, "export": export,
           "status": "wall-limit" if code is None else FD_CODES.get(code, f"exit {code}")}
    if code == 0 and (run / "sas_plan").exists():
        moves = plan_to_moves(world, (run / "sas_plan").read_text(), str(run / "sas_plan"))
        plan = run / "plan.json"
        write_json_atomic(plan, {"status": "solved", "moves": moves})
        row["moves"], row["pushes"] = lengths(moves)
        row["valid"] = check_plan(instance, plan)
    return row


def med(xs):
    xs = [x for x in xs if x is not None]
    return statistics.median(xs) if xs else None


def fmt(x, digits=2):
    if x is None:
        return "–"
    return f"{x:.{digits}f}" if isinstance(x, float) else str(x)


def write_results(rows, planners, command, out: Path, notes: list[str], extra_cols=()):
    """The CSV (one row per instance and planner) and the Markdown summary."""
    out.parent.mkdir(parents=True, exist_ok=True)
    cols = ["n", "instance", "planner", "status", "valid", "time", "export", "moves",
            "pushes"] + list(extra_cols)
    with open(out.with_suffix(".csv"), "w", newline="") as fh:
        w = csv.DictWriter(fh, fieldnames=cols, extrasaction="ignore")
        w.writeheader()
        for r in rows:
            w.writerow({k: (round(v, 3) if isinstance(v, float) else v) for k, v in r.items()})
    base = planners[0]
    by = {(r["instance"], r["planner"]): r for r in rows}
    sizes = sorted({r["n"] for r in rows})
    ok = lambda r: r is not None and r.get("valid") is True  # noqa: E731
    head = ["n", "problems"] + [f"solved {p}" for p in planners] + \
        [f"median s {p}" for p in planners] + \
        [f"median ratio {base}/{p}" for p in planners[1:]] + \
        [f"median moves/pushes {p}" for p in planners] + \
        [f"median {c} {p}" for c in extra_cols for p in planners]
    lines = ["| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for n in sizes:
        insts = sorted({r["instance"] for r in rows if r["n"] == n})
        cells = [str(n), str(len(insts))]
        for p in planners:  # solved, and proofs that no plan exists
            inf = sum((by.get((i, p)) or {}).get("status") == "infeasible" for i in insts)
            ran = any((i, p) in by for i in insts)
            cells.append("not run" if not ran else str(sum(ok(by.get((i, p))) for i in insts))
                         + (f" (+{inf} infeasible)" if inf else ""))
        # times of solved runs only: an unsolved run's time is the limit, not a measurement
        cells += [fmt(med([by[(i, p)]["time"] for i in insts if ok(by.get((i, p)))]))
                  for p in planners]
        for p in planners[1:]:
            ratios = [by[(i, base)]["time"] / by[(i, p)]["time"] for i in insts
                      if ok(by.get((i, base))) and ok(by.get((i, p)))]
            cells.append(fmt(med(ratios)))
        for p in planners:
            sol = [by[(i, p)] for i in insts if ok(by.get((i, p)))]
            mv, pu = med([r["moves"] for r in sol]), med([r["pushes"] for r in sol])
            cells.append("–" if mv is None else f"{fmt(mv, 0)}/{fmt(pu, 0)}")
        for c in extra_cols:
            cells += [fmt(med([by[(i, p)].get(c) for i in insts if by.get((i, p))]), 0)
                      for p in planners]
        lines.append("| " + " | ".join(cells) + " |")
    per = ["| instance | " + " | ".join(planners) + " |", "|---|" + "---|" * len(planners)]
    for inst in sorted({r["instance"] for r in rows}):
        cells = []
        for p in planners:
            r = by.get((inst, p))
            if r is None:
                cells.append("not run")
            elif ok(r):
                cells.append(f"{r['time']:.2f}s {r['moves']}/{r['pushes']}")
            else:
                cells.append(f"{r['status']}{' INVALID' if r.get('valid') is False else ''} "
                             f"{r['time']:.1f}s")
        per.append(f"| {inst} | " + " | ".join(cells) + " |")
    text = "\n".join(lines)
    md = [f"# {out.stem}", "", "Command:", "", "```", command, "```", "", *notes, "",
          text, "", "Per instance (solved: whole-process seconds, moves/pushes):", "",
          "\n".join(per), ""]
    out.with_suffix(".md").write_text("\n".join(md))
    return text


def record(rows: list, row: dict, n: int, path: Path) -> None:
    """Keep one run's row and print it as it comes (runs take minutes)."""
    row.update(n=n, instance=path.stem)
    rows.append(row)
    print(f"n={n:2d} {path.stem} {row['planner']:12s} {row['status']:10s} "
          f"{row['time']:7.2f}s moves={row.get('moves')} pushes={row.get('pushes')} "
          + (f"states={row['states']} " if row.get("states") is not None else "")
          + f"valid={row.get('valid')}", flush=True)


def command_line(script: str, argv) -> str:
    return f"python benchmarks/{script} " + " ".join(argv if argv is not None else sys.argv[1:])


def problems_note(args) -> str:
    return (f"Problems: `generate_maze(MazeSpec(rows={args.rows}, cols={args.cols}, "
            f"movables=n, **FAMILIES[{getattr(args, 'family', 'maze')!r}]), {args.per_size}, "
            f"seed={args.seed})`; "
            "time limit "
            f"{args.time_limit:g} s per run, each Fast Downward process killed {GRACE:g} s "
            "after its limit (wall clock; ours is stopped by the batch layer at twice its "
            "limit + 10 s)")


def machine_note() -> str:
    import platform

    return (f"Machine: {platform.machine()}, {os.cpu_count()} cores shared with other jobs "
            f"(load average at the end {os.getloadavg()[0]:.1f}), Python "
            f"{platform.python_version()}.")


def main(argv=None) -> int:
    from rearrange.io.pddl import fast_downward_driver

    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--movables", default="3-10,20,30", help="sizes, e.g. 3-10,20,30")
    ap.add_argument("--per-size", type=int, default=2, help="problems per size")
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--family", choices=["maze", "open"], default="maze",
                    help="generator parameters (rearrange.geometry.maze.FAMILIES)")
    ap.add_argument("--rows", type=int, default=16)
    ap.add_argument("--cols", type=int, default=24)
    ap.add_argument("--time-limit", type=float, default=60.0, help="per run, seconds")
    ap.add_argument("--opt-time-limit", type=float, default=60.0,
                    help="per run of the optimal configuration")
    ap.add_argument("--opt-max-movables", type=int, default=None,
                    help="run the optimal configuration only up to this many movables")
    ap.add_argument("--peers", default="lama,lmcut",
                    help=f"Fast Downward configurations, of {', '.join(PEERS)}")
    ap.add_argument("--out", default=str(ROOT / "benchmarks/results/vs_classical"))
    ap.add_argument("--workdir", default=None, help="keep instances, PDDL and plans here")
    ap.add_argument("--jobs", type=int, default=1, help="worker processes for our planner")
    ap.add_argument("--scheduler", default=None,
                    help="run our planner on this Dask scheduler (tcp://HOST:PORT)")
    args = ap.parse_args(argv)
    driver = fast_downward_driver()
    if driver is None:
        print("Fast Downward not found: pip install up-fast-downward", file=sys.stderr)
        return 2
    peers = [p for p in args.peers.split(",") if p]
    if any(p not in PEERS for p in peers):
        ap.error(f"--peers: known configurations are {', '.join(PEERS)}")
    planners = ["ours-elplan"] + [f"fd-{p}" for p in peers]
    work = Path(args.workdir or tempfile.mkdtemp(prefix="vs_classical_"))
    problems = make_problems(parse_sizes(args.movables), args.per_size, args.seed,
                             args.rows, args.cols, work, args.family)
    rows = []
    ours = run_ours(problems, work, args.time_limit, jobs=args.jobs, scheduler=args.scheduler,
                    records=Path(args.out).with_name(Path(args.out).name + "_records.jsonl"))
    for (n, path, world), mine in zip(problems, ours):
        for row in [mine] + [
                run_peer(p, world, path, work,
                         args.opt_time_limit if p in OPTIMAL else args.time_limit, driver)
                for p in peers if p not in OPTIMAL or args.opt_max_movables is None
                or n <= args.opt_max_movables]:
            record(rows, row, n, path)
    command = command_line("vs_classical.py", argv)
    notes = [problems_note(args) + f" (optimal configuration {args.opt_time_limit:g} s"
             + (f", run up to n = {args.opt_max_movables}" if args.opt_max_movables else "")
             + "); Fast Downward from up-fast-downward, memory limit 2 GB.",
             "Times are wall clock (ours: the batch record's, in a worker process that "
             "imported the package once: load, solve and check, no interpreter start-up; "
             "Fast Downward: export + driver as whole processes); medians over solved runs; ratio = ours / theirs "
             "per instance solved by both, then the median (< 1: ours is faster). Solved = "
             "the plan replays valid in `rearrange check`.", machine_note()]
    print(write_results(rows, planners, command, Path(args.out), notes))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
