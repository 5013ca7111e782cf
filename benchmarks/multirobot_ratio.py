"""Two runs of the same multirobot benchmark side by side, with the ratio of their times
(a baseline and a change, run back to back on the same machine).

    python benchmarks/multirobot_ratio.py BASE.json NEW.json [--engine cpsat] [--out T.txt]

Reads the results of ``benchmarks/multirobot_discs_engines.py`` (rows by world and
question) or of ``benchmarks/multirobot.py --scale --p4-only`` (rows by obstacles and
world).  A time of a query that hit its limit is a lower bound, so the ratio is one too
(printed as ``>=``, or ``limits`` when both hit it); the answers of the two runs are
printed beside each other.
"""
from __future__ import annotations

import argparse
import json
import sys


def _rows(data, engine):
    out = []
    for r in data["rows"]:
        if "question" in r and "world" in r and f"t_{engine}" in r:  # disc engines
            key = (r["world"], r["question"])
            out.append((key, r[engine], r[f"t_{engine}"]))
        elif f"t_p4_{engine}" in r:  # --scale --p4-only
            key = (f"{r['obstacles']} obstacles #{r['world']}", "p4")
            out.append((key, r[f"p4_{engine}"], r[f"t_p4_{engine}"]))
    return out


def table(base, new, engine="cpsat") -> str:
    b = {k: (a, t) for k, a, t in _rows(base, engine)}
    lines = [f"{'world':>22} {'question':>8} {'base':>8} {'s':>7} {'new':>8} {'s':>7} "
             f"{'speed-up':>9}"]
    for key, ans, t in _rows(new, engine):
        if key not in b:
            continue
        a0, t0 = b[key]
        bound = ">=" if a0 == "limit" and ans != "limit" else \
            "<=" if ans == "limit" and a0 != "limit" else ""
        ratio = "limits" if ans == a0 == "limit" else bound + format(t0 / t, ".2f")
        lines.append(f"{key[0]:>22} {key[1]:>8} {str(a0):>8} {t0:>7.2f} {str(ans):>8} "
                     f"{t:>7.2f} {ratio:>9}")
    return "\n".join(lines)


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("base")
    ap.add_argument("new")
    ap.add_argument("--engine", default="cpsat", choices=("cpsat", "propagation"))
    ap.add_argument("--out", default=None)
    ap.add_argument("--note", default="", help="a line printed under the table")
    args = ap.parse_args(argv)
    with open(args.base) as fh:
        base = json.load(fh)
    with open(args.new) as fh:
        new = json.load(fh)
    text = table(base, new, args.engine)
    loads = [d.get("load_average") for d in (base, new)]
    text += f"\n(load average base {loads[0]}, new {loads[1]}; {args.note})" if args.note \
        else f"\n(load average base {loads[0]}, new {loads[1]})"
    print(text)
    if args.out:
        with open(args.out, "w") as fh:
            fh.write(text + "\n")
    return 0


if __name__ == "__main__":
    sys.exit(main())
