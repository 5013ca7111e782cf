"""Two runs of ``benchmarks/sokoban.py`` on one collection, side by side: solved counts, the
levels only one of them solved, and per-level times where either took long.

Each run is a directory of ``sokoban_<stem>*.csv`` files (a whole collection, or its parts
written with ``--levels-range``); levels are matched by number and variant.  A level counts
as solved only when its plan replayed valid in the checker.

    python benchmarks/sokoban_compare.py BEFORE_DIR AFTER_DIR --stem microban \\
        --out benchmarks/results/sokoban_microban_60s.md
"""
from __future__ import annotations

import argparse
import csv
from pathlib import Path


def load(run: Path, stem: str) -> dict:
    rows = {}
    for path in sorted(run.glob(f"sokoban_{stem}*.csv")):
        if path.stem.endswith("_records"):
            continue
        with open(path, newline="") as fh:
            for r in csv.DictReader(fh):
                rows[(int(r["level"]), r["variant"])] = r
    return rows


def solved(r) -> bool:
    return r is not None and r["elplan_status"] in ("solved", "optimal") and r["elplan_valid"] == "True"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("before")
    ap.add_argument("after")
    ap.add_argument("--stem", default="microban")
    ap.add_argument("--names", default="before,after", help="the two columns' names")
    ap.add_argument("--slow", type=float, default=5.0, help="list levels slower than this")
    ap.add_argument("--title", default=None)
    ap.add_argument("--out", default=None, help="also write the table here (markdown)")
    a = ap.parse_args(argv)
    nb, na = a.names.split(",")
    B, A = load(Path(a.before), a.stem), load(Path(a.after), a.stem)
    keys = sorted(set(B) | set(A))
    lines = [f"# {a.title or 'Sokoban ' + a.stem + ': two runs'}", ""]
    lines += [f"| variant | levels | solved ({nb}) | solved ({na}) | only {nb} | only {na} |",
              "|---|---|---|---|---|---|"]
    for v in sorted({k[1] for k in keys}):
        ks = [k for k in keys if k[1] == v]
        sb = {k for k in ks if solved(B.get(k))}
        sa = {k for k in ks if solved(A.get(k))}
        lines.append(f"| {v} | {len(ks)} | {len(sb)} | {len(sa)} | "
                     f"{', '.join(str(k[0]) for k in sorted(sb - sa)) or '-'} | "
                     f"{', '.join(str(k[0]) for k in sorted(sa - sb)) or '-'} |")
    lines += ["", f"Levels that took over {a.slow:g} s in either run (seconds; `limit`: not "
              "solved in the time limit):", "",
              f"| level | variant | boxes | {nb} | {na} | pushes {nb} | pushes {na} |",
              "|---|---|---|---|---|---|---|"]

    def cell(r):
        if r is None:
            return "-"
        return f"{float(r['elplan_seconds']):.1f}" if solved(r) else r["elplan_status"]

    for k in keys:
        b, x = B.get(k), A.get(k)
        secs = [float(r["elplan_seconds"]) for r in (b, x) if r is not None]
        if not secs or (max(secs) <= a.slow and solved(b) and solved(x)):
            continue
        boxes = (x or b)["boxes"]
        lines.append(f"| {k[0]} | {k[1]} | {boxes} | {cell(b)} | {cell(x)} | "
                     f"{b['elplan_pushes'] if solved(b) else '-'} | "
                     f"{x['elplan_pushes'] if solved(x) else '-'} |")
    text = "\n".join(lines) + "\n"
    print(text)
    if a.out:
        Path(a.out).write_text(text)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
