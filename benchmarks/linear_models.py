"""LPLAN's DFS against the SAT order model, and greedy-β against FVS perturbation.

Families:

* ``maze``: the paper-style random problems of Sec. IX (``generate_maze``), non-trivial;
* ``meadows``: two open meadows split by a wall with k one-cell gaps; every gap holds a
  body at the start (a cork, whose goal is in a meadow) and another at the goal (a plug,
  which starts in a meadow); the other bodies cross from one meadow to the other.  No
  single body blocks another (the gaps are many), so the precedence graph is nearly
  edgeless and LPLAN is "no more than a DFS" (Sec. VI-D); what fails are combinations
  (all gaps plugged before a crosser has passed).

Both linear searches run with the same time limit; LPLAN with the paper's budget of n^3
Plan() calls (and our default pruning).  Then ELPLAN perturbs with the paper's greedy
maximum-β rule and with a minimum feedback vertex set, on the problems whose MPG has a
cycle.  Prints Markdown tables and writes benchmarks/results/linear_models.{json,md}.

    python benchmarks/linear_models.py                 # the full run (a few minutes)
    python benchmarks/linear_models.py --quick         # a smoke run
"""
from __future__ import annotations

import argparse
import json
import random
import statistics
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rearrange.geometry.maze import MazeSpec  # noqa: E402
from rearrange.geometry.grid import replay  # noqa: E402
from rearrange.io.grid_push import load_grid_push  # noqa: E402
from rearrange.solver.push.generate import generate_maze  # noqa: E402
import rearrange  # noqa: E402
from rearrange.solver.push.planners import static_infeasibility  # noqa: E402

NAMES = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz"


def meadow_world(n: int, gaps: int, seed: int, width: int = 6):
    """One problem of the meadows family with n bodies (n >= 2 * gaps), or None when the
    draw is statically infeasible."""
    rng = random.Random(f"meadows/{n}/{gaps}/{seed}")
    H = 2 * gaps + 3
    W = 2 * width + 3
    wall = width + 1
    grid = [["#" if r in (0, H - 1) or c in (0, W - 1) or c == wall else " "
             for c in range(W)] for r in range(H)]
    gap_rows = [2 + 2 * g for g in range(gaps)]
    for r in gap_rows:
        grid[r][wall] = " "
    left = [(r, c) for r in range(2, H - 2) for c in range(2, wall - 1)]
    right = [(r, c) for r in range(2, H - 2) for c in range(wall + 2, W - 2)]
    starts, goals = {}, {}
    free_s, free_g = set(left) | set(right), set(left) | set(right)

    def draw(pool, taken):
        opts = sorted(set(pool) & taken)
        if not opts:
            raise ValueError("no room")
        cell = rng.choice(opts)
        taken.discard(cell)
        return cell

    try:
        for k in range(n):
            name = NAMES[k]
            if k < gaps:  # a cork: in a gap at the start
                starts[name] = (gap_rows[k], wall)
                goals[name] = draw(left + right, free_g)
            elif k < 2 * gaps:  # a plug: in a gap at the goal
                starts[name] = draw(left + right, free_s)
                goals[name] = (gap_rows[k - gaps], wall)
            else:  # a crosser: from one meadow to the other
                a, b = (left, right) if rng.random() < 0.5 else (right, left)
                starts[name] = draw(a, free_s)
                goals[name] = draw(b, free_g)
        robot = draw(left + right, free_s)
    except ValueError:
        return None
    m = [row[:] for row in grid]
    g = [row[:] for row in grid]
    for name, (r, c) in starts.items():
        m[r][c] = name
    for name, (r, c) in goals.items():
        g[r][c] = name
    m[robot[0]][robot[1]] = "@"
    world = load_grid_push({"kind": "grid-push", "map": ["".join(r) for r in m],
                            "goal": ["".join(r) for r in g]}, f"meadows n={n} #{seed}")
    return None if static_infeasibility(world) else world


def meadow_family(sizes, per_size, seed=0):
    out = []
    for n in sizes:
        gaps = max(2, min(5, n // 5))
        k = 0
        made = 0
        while made < per_size and k < 50 * per_size:
            w = meadow_world(n, gaps, seed * 1000 + k, width=max(7, n // 3 + 2))
            k += 1
            if w is not None:
                out.append(w)
                made += 1
    return out


def run_linear(world, time_limit):
    row = {"n": world.n}
    for tag, fn in (("dfs", "lplan"), ("sat", "sat-linear")):
        t = time.perf_counter()
        r = rearrange.solve(world, fn, time_limit=time_limit, flat_check=0)
        st = r.stats
        if r:
            assert replay(world, r.plan["moves"]), (tag, world)
        decided = bool(r) or r.status.value == "infeasible" or (
            r.status.value == "unknown" and any(e.startswith("not linear")
                                                for e in r.plan["evidence"]))
        row.update({f"{tag}_solved": bool(r), f"{tag}_decided": decided,
                    f"{tag}_status": r.status.value,
                    f"{tag}_pushcpath": st.get("pushcpath_calls", 0),
                    f"{tag}_plan_calls": st.get("plan_calls", 0),
                    f"{tag}_order_tests": st.get("order_ispushable_calls", 0),
                    f"{tag}_solver_calls": st.get("solver_calls", 0),
                    f"{tag}_clauses": st.get("clauses_learned", 0),
                    f"{tag}_t_solver": st.get("time_solver", 0.0),
                    f"{tag}_time": time.perf_counter() - t})
        row["mpg_edges"] = st.get("mpg_edges", 0)
    return row


def run_perturb(world, time_limit):
    row = {"n": world.n}
    for tag in ("beta", "fvs"):
        t = time.perf_counter()
        r = rearrange.solve(world, "elplan", time_limit=time_limit, flat_check=0, perturb_choice=tag,
                         fallback=False)
        if r:
            assert replay(world, r.plan["moves"])
        row.update({f"{tag}_solved": bool(r), f"{tag}_class": r.plan["class"],
                    f"{tag}_perturbed": len(r.plan["perturbations"]) if r else None,
                    f"{tag}_moves": r.plan["n_moves"] if r else None,
                    f"{tag}_time": time.perf_counter() - t})
    return row


def _mean(xs):
    xs = [x for x in xs if x is not None]
    return round(statistics.mean(xs), 2) if xs else "-"


def linear_table(rows_by_family) -> str:
    out = ["| family | n | problems | MPG edges | method | solved | decided | PushCPath() "
           "| IsPushable() (order checks) | solver calls | clauses | solver time s "
           "| total time s |",
           "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for fam, rows in rows_by_family.items():
        for n in sorted({r["n"] for r in rows}):
            rs = [r for r in rows if r["n"] == n]
            for tag, label in (("dfs", "LPLAN DFS"), ("sat", "SAT model")):
                out.append(
                    f"| {fam} | {n} | {len(rs)} | {_mean([r['mpg_edges'] for r in rs])} "
                    f"| {label} | {sum(r[f'{tag}_solved'] for r in rs)} "
                    f"| {sum(r[f'{tag}_decided'] for r in rs)} "
                    f"| {_mean([r[f'{tag}_pushcpath'] for r in rs])} "
                    f"| {_mean([r[f'{tag}_order_tests'] for r in rs])} "
                    f"| {_mean([r[f'{tag}_solver_calls'] for r in rs])} "
                    f"| {_mean([r[f'{tag}_clauses'] for r in rs])} "
                    f"| {_mean([r[f'{tag}_t_solver'] for r in rs])} "
                    f"| {_mean([r[f'{tag}_time'] for r in rs])} |")
    return "\n".join(out)


def perturb_table(rows) -> str:
    out = ["| n | problems | rule | solved | bodies perturbed | plan moves | time s |",
           "|---|---|---|---|---|---|---|"]
    for n in sorted({r["n"] for r in rows}):
        rs = [r for r in rows if r["n"] == n]
        for tag, label in (("beta", "greedy max β (Sec. VII-A)"), ("fvs", "minimum FVS")):
            out.append(f"| {n} | {len(rs)} | {label} | {sum(r[f'{tag}_solved'] for r in rs)} "
                       f"| {_mean([r[f'{tag}_perturbed'] for r in rs])} "
                       f"| {_mean([r[f'{tag}_moves'] for r in rs])} "
                       f"| {_mean([r[f'{tag}_time'] for r in rs])} |")
    both = [r for r in rows if r["beta_solved"] and r["fvs_solved"]]
    if both:
        out.append(f"\nOn the {len(both)} problems both rules solve: bodies perturbed "
                   f"{_mean([r['beta_perturbed'] for r in both])} (β) vs "
                   f"{_mean([r['fvs_perturbed'] for r in both])} (FVS); plan moves "
                   f"{_mean([r['beta_moves'] for r in both])} vs "
                   f"{_mean([r['fvs_moves'] for r in both])}.")
    return "\n".join(out)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--quick", action="store_true", help="a smoke run: tiny sizes")
    ap.add_argument("--time-limit", type=float, default=10.0, help="per problem and method")
    ap.add_argument("--per-size", type=int, default=6)
    ap.add_argument("--seed", type=int, default=0)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results" / "linear_models"))
    args = ap.parse_args(argv)
    maze_sizes = (4,) if args.quick else (5, 8, 11)
    meadow_sizes = (8,) if args.quick else (8, 12, 16, 22, 30)
    per = 1 if args.quick else args.per_size
    tl = min(args.time_limit, 3.0) if args.quick else args.time_limit
    mazes = [w for n in maze_sizes
             for w in generate_maze(MazeSpec(movables=n), per * (1 if args.quick else 3),
                                    args.seed)]
    meadows = meadow_family(meadow_sizes, per, args.seed)
    t0 = time.perf_counter()
    lin = {"maze": [run_linear(w, tl) for w in mazes],
           "meadows": [run_linear(w, tl) for w in meadows]}
    # the candidates for ε-linear plans: proved not linear by the order model
    eps = [w for w, r in zip(mazes, lin["maze"]) if r["sat_decided"] and not r["sat_solved"]]
    pert = [run_perturb(w, tl) for w in eps]
    t1 = linear_table(lin)
    t2 = perturb_table(pert) if pert else "(no problem with a cyclic MPG)"
    text = (f"## Linear search: LPLAN DFS vs SAT order model (time limit {tl} s each)\n\n{t1}"
            f"\n\n## Perturbation choice on the non-linear maze problems\n\n{t2}\n\n"
            f"wall time {time.perf_counter() - t0:.1f} s, seed {args.seed}\n")
    print(text)
    out = Path(args.out)
    if not args.quick:
        out.parent.mkdir(parents=True, exist_ok=True)
        out.with_suffix(".md").write_text(text)
        out.with_suffix(".json").write_text(json.dumps(
            {"time_limit": tl, "seed": args.seed, "linear": lin, "perturb": pert}, indent=1))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
