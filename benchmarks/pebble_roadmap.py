"""Build the manipulation roadmaps of the bundled pebble-shelf worlds (no cache) and report
build time, vertices, edges and conflict-table size (Krontiris et al. 2014 Sec. VII: 20 poses
-> 517 vertices and 6032 edges; 30 poses -> 684 and 9628).

    python benchmarks/pebble_roadmap.py [INSTANCE ...]

Writes benchmarks/results/pebble_roadmap.json and .md.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

PAPER = {"shelf20": (517, 6032), "cavity30": (684, 9628)}


def main(argv=None):
    import rearrange
    from rearrange.io import write_json_atomic, write_text_atomic
    from rearrange.solver.pebble.cache import roadmap_params
    from rearrange.solver.pebble.roadmap import build_roadmap

    paths = argv or [str(ROOT / "instances/pebble/shelf20.json"),
                     str(ROOT / "instances/pebble/cavity30.json")]
    rows = []
    for path in paths:
        w = rearrange.load(path)
        t = time.perf_counter()
        rm = build_roadmap(w, **roadmap_params(w))
        s = rm.summary()
        s.update(instance=Path(path).stem, build_time=round(time.perf_counter() - t, 2),
                 conflict_bytes=int(rm.hits.shape[0] * ((rm.hits.shape[1] + 7) // 8)),
                 mean_conflicts_per_edge=round(float(rm.hits.sum(1).mean()), 2),
                 paper=PAPER.get(Path(path).stem))
        rows.append(s)
    head = ("| instance | poses | vertices | edges | conflict entries | bytes | mean/edge | "
            "build s | paper (V, E) |\n|---|---|---|---|---|---|---|---|---|\n")
    body = "".join(f"| {r['instance']} | {r['poses']} | {r['vertices']} | {r['edges']} | "
                   f"{r['conflict_entries']} | {r['conflict_bytes']} | "
                   f"{r['mean_conflicts_per_edge']} | {r['build_time']} | {r['paper']} |\n"
                   for r in rows)
    cmd = "python benchmarks/pebble_roadmap.py " + " ".join(argv or [])
    text = f"Command: `{cmd.strip()}`\n\n" + head + body
    print(text)
    write_json_atomic(ROOT / "benchmarks/results/pebble_roadmap.json",
                      {"command": cmd.strip(), "rows": rows})
    write_text_atomic(ROOT / "benchmarks/results/pebble_roadmap.md", text)


if __name__ == "__main__":
    main(sys.argv[1:])
