"""Reproduce Tables II-IV of Ben-Shahar & Rivlin (1998), Sec. IX.

Generates random maze problems (non-trivial: the flat-problem planner fails on each),
solves every problem twice with ELPLAN under the paper's budget of n^3 Plan() calls —
with the maximal precedence graph and with a null one — and writes Markdown and CSV
tables in the layout of Tables II, III and IV, plus plots.  The paper's Plan() is used
(``prune=False``); a third run with our default LPLAN (nogood memoization and forward
checking) is reported beside it.

    python benchmarks/paper_tables.py --per-size 125 --jobs 2      # ~1000 problems
    python benchmarks/paper_tables.py --per-size 10 --jobs 2       # a quick look
"""
from __future__ import annotations

import argparse
import csv
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT))

from rearrange.geometry.maze import MazeSpec  # noqa: E402
from rearrange.progress import Progress  # noqa: E402
from rearrange.solver.push.generate import generate_maze  # noqa: E402

RUNS = {"mpg": dict(precedence=True, prune=False),
        "null": dict(precedence=False, prune=False),
        "ours": dict(precedence=True, prune=True)}


def solve_one(args):
    world, time_limit = args
    import rearrange

    n = world.n
    row = {"n": n}
    for tag, opts in RUNS.items():
        t = time.perf_counter()
        r = rearrange.solve(world, "elplan", time_limit=time_limit, flat_check=0,
                            fallback=False, **opts)
        st = r.stats
        tests = st.get("ispushable_calls", 0) + st.get("ispushable_skipped", 0)
        row.update({
            f"{tag}_solved": bool(r), f"{tag}_class": r.plan["class"],
            f"{tag}_plan_calls": st.get("plan_calls", 0),
            f"{tag}_pushcpath": st.get("pushcpath_calls", 0),
            f"{tag}_tests": tests, f"{tag}_searches": st.get("ispushable_calls", 0),
            f"{tag}_backtracks": st.get("backtracks", 0),
            f"{tag}_budget": bool(st.get("budget_hit")),
            f"{tag}_time": time.perf_counter() - t,
            f"{tag}_t_prec": st.get("time_precedence", 0.0),
            f"{tag}_t_pert": st.get("time_perturb", 0.0),
            f"{tag}_t_search": st.get("time_search", 0.0),
            f"{tag}_moves": r.plan.get("n_moves") if r else None,
        })
        if tag == "mpg":
            row["mpg_edges"] = st.get("mpg_edges", 0)
            ev = " ".join(r.plan["evidence"])
            row["mpg_acyclic"] = "MPG has cycles" not in ev
            row["perturbed"] = bool(r.plan["perturbations"])
    return row


def pct(xs):
    return f"{100 * sum(xs) / len(xs):.0f}%" if xs else "-"


def mean(xs, nd=1):
    return f"{statistics.fmean(xs):.{nd}f}" if xs else "-"


def tables(rows, sizes):
    by = {n: [r for r in rows if r["n"] == n] for n in sizes}
    head = "| Number of movables | " + " | ".join(str(n) for n in sizes) + " | Total avg. |"
    sep = "|---" * (len(sizes) + 2) + "|"

    def line(label, f):
        vals = [f(by[n]) for n in sizes]
        return f"| {label} | " + " | ".join(vals) + f" | {f(rows)} |"

    # Table II: linear = cycle-free MPG and LPLAN (no perturbation) solved it
    def linear(rs):
        return [r["mpg_acyclic"] and r["mpg_solved"] and not r["perturbed"] for r in rs]

    def seq(rs):
        return [r for r, lin in zip(rs, linear(rs)) if not lin]

    out = ["## Table II — execution characteristics (with the MPG, the paper's Plan())", "",
           head, sep,
           line("Percent of linear problems", lambda rs: pct(linear(rs))),
           line("Percent of sequential problems", lambda rs: pct([not x for x in linear(rs)])),
           line("Planning success rate - total", lambda rs: pct([r["mpg_solved"] for r in rs])),
           line("Linearly treated sequential problems",
                lambda rs: pct([r["mpg_acyclic"] and not r["perturbed"] and not r["mpg_solved"]
                                for r in rs])),
           line("Planning success rate - sequential problems",
                lambda rs: pct([r["mpg_solved"] for r in seq(rs)])),
           line("Planning success rate - normalized total", lambda rs: normalized(rs, linear, seq)),
           ""]
    for tag, title in (("mpg", "with precedence graphs"), ("null", "without precedence graphs"),
                       ("ours", "our LPLAN (memoized nogoods + forward checking), with MPG")):
        def bucket(lo, hi):
            return lambda rs: pct([lo <= r[f"{tag}_backtracks"] <= hi(r["n"]) for r in rs])
        out += [f"## Table III — performance {title}", "", head, sep,
                line("Zero Plan() backtracks", bucket(0, lambda n: 0)),
                line("1-n Plan() backtracks", bucket(1, lambda n: n)),
                line("n-n² Plan() backtracks",
                     lambda rs: pct([r["n"] < r[f"{tag}_backtracks"] <= r["n"] ** 2 for r in rs])),
                line("More than n² Plan() backtracks",
                     lambda rs: pct([r[f"{tag}_backtracks"] > r["n"] ** 2 for r in rs])),
                line("Average number of Plan() calls",
                     lambda rs: mean([r[f"{tag}_plan_calls"] for r in rs])),
                line("Average number of PushCPath() calls",
                     lambda rs: mean([r[f"{tag}_pushcpath"] for r in rs])),
                line("Normalized PushCPath() calls (+ all precedence tests)",
                     lambda rs: mean([r[f"{tag}_pushcpath"] + r[f"{tag}_tests"] for r in rs])),
                line("... of which precedence searches actually run",
                     lambda rs: mean([r[f"{tag}_searches"] for r in rs])),
                line("Problems that reached resource limit",
                     lambda rs: pct([r[f"{tag}_budget"] for r in rs])),
                line("Planning success rate", lambda rs: pct([r[f"{tag}_solved"] for r in rs])),
                ""]
    out += ["## Table IV — time performance (with the MPG, the paper's Plan())", "", head, sep,
            line("Total planning time (seconds)", lambda rs: mean([r["mpg_time"] for r in rs], 3)),
            line("For the precedence graph calculation", lambda rs: _share(rs, "mpg_t_prec")),
            line("For the PerturbConfiguration() routine", lambda rs: _share(rs, "mpg_t_pert")),
            line("For the Plan() search routine", lambda rs: _share(rs, "mpg_t_search")), ""]
    return "\n".join(out)


def normalized(rs, linear, seq):
    """%linear + %sequential x success rate on sequential problems (Table II's caption)."""
    if not rs:
        return "-"
    lin = sum(linear(rs)) / len(rs)
    sq = seq(rs)
    rate = sum(r["mpg_solved"] for r in sq) / len(sq) if sq else 0.0
    return f"{100 * (lin + (len(sq) / len(rs)) * rate):.0f}%"


def _share(rs, key):
    tot = sum(r["mpg_t_prec"] + r["mpg_t_pert"] + r["mpg_t_search"] for r in rs)
    return f"{100 * sum(r[key] for r in rs) / tot:.0f}%" if tot else "-"


def plots(rows, sizes, out: Path):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(1, 2, figsize=(10, 4))
    for tag, label in (("mpg", "with MPG"), ("null", "null graph"), ("ours", "ours (pruned)")):
        ax[0].plot(sizes, [100 * statistics.fmean(r[f"{tag}_solved"] for r in rows if r["n"] == n)
                           for n in sizes], marker="o", label=label)
        ax[1].plot(sizes, [statistics.fmean(r[f"{tag}_pushcpath"] for r in rows if r["n"] == n)
                           for n in sizes], marker="o", label=label)
    ax[0].set(xlabel="movables", ylabel="success rate (%)", title="Planning success rate")
    ax[1].set(xlabel="movables", ylabel="mean PushCPath() calls", title="PushCPath() calls",
              yscale="log")
    for a in ax:
        a.legend()
        a.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(out, dpi=110)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--per-size", type=int, default=125, help="problems per number of movables")
    ap.add_argument("--sizes", default="3-10", help="range of movables, e.g. 3-10")
    ap.add_argument("--seed", type=int, default=1998)
    ap.add_argument("--time-limit", type=float, default=60.0, help="per run, seconds")
    ap.add_argument("--jobs", type=int, default=1)
    ap.add_argument("--out", default=str(ROOT / "benchmarks" / "results"))
    ap.add_argument("--quiet", action="store_true")
    a = ap.parse_args(argv)
    lo, _, hi = a.sizes.partition("-")
    sizes = list(range(int(lo), int(hi or lo) + 1))
    t0 = time.perf_counter()
    worlds = []
    with Progress(len(sizes) * a.per_size, "generate", a.quiet) as bar:
        for n in sizes:
            for w in generate_maze(MazeSpec(movables=n), a.per_size, seed=a.seed):
                worlds.append(w)
                bar.update()
    rows = []
    with Progress(len(worlds), "solve", a.quiet) as bar:
        if a.jobs > 1:
            with ProcessPoolExecutor(a.jobs) as ex:
                for row in ex.map(solve_one, [(w, a.time_limit) for w in worlds], chunksize=2):
                    rows.append(row)
                    bar.update()
        else:
            for w in worlds:
                rows.append(solve_one((w, a.time_limit)))
                bar.update()
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    cmd = "python benchmarks/paper_tables.py " + " ".join(argv if argv is not None else sys.argv[1:])
    md = (f"# Tables II-IV reproduced\n\nCommand: `{cmd}`  \n"
          f"{len(rows)} non-trivial problems, {a.per_size} per size, budget n^3 Plan() calls "
          f"and {a.time_limit:g} s per run; wall time {time.perf_counter() - t0:.0f} s.\n\n"
          + tables(rows, sizes))
    (out / "paper_tables.md").write_text(md)
    with open(out / "paper_tables.csv", "w", newline="") as fh:
        wr = csv.DictWriter(fh, fieldnames=list(rows[0]))
        wr.writeheader()
        wr.writerows(rows)
    plots(rows, sizes, out / "paper_tables.png")
    print(md)


if __name__ == "__main__":
    main()
