"""The benchmark curve of the two multirobot engines (explicit propagation, CP-SAT walk
model) as a picture, from the results ``benchmarks/multirobot.py --scale`` wrote.

    python benchmarks/multirobot_plot.py [--results benchmarks/results/multirobot_scale.json]
                                          [--out docs/img/multirobot_scale.png]

Three panels, query time against size, a line per engine (and per obstacle count in the
first): P1 for a team of n robots against n on the random lattice worlds; P3 and P4 against
the number of obstacles; P3 and "one robot fewer" (P1 for the needed team minus one)
against the robots a staircase needs.  A query that ran out of its time limit is drawn at
the limit with an open marker (it is a lower bound on the time, not a measurement).  Worlds
of one obstacle count are averaged (time of the mean; a limit if any of them hit it).
"""
from __future__ import annotations

import argparse
import json
import os
import statistics

HERE = os.path.dirname(os.path.abspath(__file__))
ENGINES = (("propagation", "propagation", "tab:blue"), ("cpsat", "CP-SAT model", "tab:red"))


def _point(rows, answer_key, time_key, limit):
    """(mean time, hit the limit?) over ``rows`` for one query."""
    times = [r[time_key] for r in rows if time_key in r]
    if not times:
        return None
    hit = any(r.get(answer_key) == "limit" for r in rows)
    return (limit if hit else statistics.fmean(times)), hit


def _draw(ax, xs, points, label, color, style="-"):
    xs_ok = [x for x, p in zip(xs, points) if p is not None]
    ps = [p for p in points if p is not None]
    if not ps:
        return
    ax.plot(xs_ok, [t for t, _ in ps], style, color=color, label=label, alpha=0.8)
    for x, (t, hit) in zip(xs_ok, ps):
        ax.plot([x], [t], "o", color=color, mfc="white" if hit else color, ms=5)


def plot(data: dict, out: str) -> str:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows, limit = data["rows"], float(data["limit"])
    fig, ax = plt.subplots(1, 3, figsize=(14, 4.2))

    p12 = [r for r in rows if r["question"] == "P1/P2"]
    obstacles = sorted({r["obstacles"] for r in p12})
    teams = sorted({r["team"] for r in p12})
    styles = ("-", "--", ":", "-.")
    for i, k in enumerate(obstacles):
        for eng, name, color in ENGINES:
            pts = [_point([r for r in p12 if r["obstacles"] == k and r["team"] == n],
                          f"p1_{eng}", f"t_p1_{eng}", limit) for n in teams]
            _draw(ax[0], teams, pts, f"{name}, {k} obstacles", color, styles[i % 4])
    ax[0].set(xlabel="robots in the team", ylabel="P1 time (s)",
              title="P1 for a team of n (random lattice worlds)", yscale="log")

    p34 = [r for r in rows if r["question"] == "P3/P4"]
    obs = sorted({r["obstacles"] for r in p34})
    for q, style in (("p3", "-"), ("p4", "--")):
        for eng, name, color in ENGINES:
            pts = [_point([r for r in p34 if r["obstacles"] == k], f"{q}_{eng}",
                          f"t_{q}_{eng}", limit) for k in obs]
            _draw(ax[1], obs, pts, f"{q.upper()} {name}", color, style)
    ax[1].set(xlabel="obstacles", ylabel="time (s)", yscale="log",
              title="P3 (fewest robots) and P4 (MSR)")

    st = [r for r in rows if r["question"] == "stairs" and
          isinstance(r.get("p3_propagation"), int)]
    need = [r["p3_propagation"] for r in st]
    for q, key, style in (("P3", "p3", "-"), ("one fewer", "p1_fewer", "--")):
        for eng, name, color in ENGINES:
            pts = [_point([r], f"{key}_{eng}", f"t_{key}_{eng}", limit) for r in st]
            _draw(ax[2], need, pts, f"{q}, {name}", color, style)
    ax[2].set(xlabel="robots the staircase needs", ylabel="time (s)", yscale="log",
              title="Staircases: P3, and one robot fewer")

    for a in ax:
        a.axhline(limit, color="grey", lw=0.8, ls=":")
        a.grid(alpha=0.3)
        a.legend(fontsize=7)
    fig.suptitle(f"multirobot engines, {limit:g} s limit per query (open marker: hit the "
                 f"limit); {data.get('note', '')}", fontsize=9)
    fig.tight_layout()
    os.makedirs(os.path.dirname(os.path.abspath(out)), exist_ok=True)
    fig.savefig(out, dpi=100)
    plt.close(fig)
    return out


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--results", default=os.path.join(HERE, "results",
                                                      "multirobot_scale.json"))
    ap.add_argument("--out", default=os.path.join(HERE, "..", "docs", "img",
                                                  "multirobot_scale.png"))
    a = ap.parse_args(argv)
    with open(a.results) as fh:
        data = json.load(fh)
    print("written", plot(data, a.out))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
