"""Build the manipulation roadmaps of the bundled pebble-shelf worlds (no cache) and report
build time, vertices, edges and conflict-table size (Krontiris et al. 2014 Sec. VII: 20 poses
-> 517 vertices and 6032 edges; 30 poses -> 684 and 9628).

    python benchmarks/pebble_roadmap.py [INSTANCE ...]
    python benchmarks/pebble_roadmap.py --profile instances/pebble/arm_grid.json

Writes benchmarks/results/pebble_roadmap.json and .md; ``--profile`` builds a reduced roadmap
of one world (its stable poses, 15 + 15 samples) under cProfile and writes where the time goes
to benchmarks/results/pebble_roadmap_profile.md.
"""
from __future__ import annotations

import json
import sys
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))

PAPER = {"shelf20": (517, 6032), "cavity30": (684, 9628)}


def profile(path, samples: int = 15):
    """A reduced build under cProfile: the share of the time in each hot function, and the
    edge checks' samples per edge and cost per sample."""
    import cProfile
    import io
    import pstats

    import rearrange
    from rearrange.io import write_text_atomic
    from rearrange.solver.pebble.roadmap import build_roadmap

    w = rearrange.load(path)
    counts = {"samples": 0}
    scene = w.scene
    if hasattr(scene, "clearance_static"):
        inner = scene.clearance_static

        def counted(*a, **k):
            counts["samples"] += 1
            return inner(*a, **k)
        scene.clearance_static = counted
    prof = cProfile.Profile()
    t = time.perf_counter()
    prof.enable()
    rm = build_roadmap(w, transit_samples=samples, transfer_samples=samples)
    prof.disable()
    total = time.perf_counter() - t
    stats = pstats.Stats(prof)
    rows = []
    for (file, line, name), (_, calls, tottime, cumtime, _) in stats.stats.items():
        rows.append((tottime, calls, cumtime, f"{Path(file).name}:{line}({name})"))
    rows.sort(reverse=True)
    edges = int((rm.kind == 0).sum())
    out = io.StringIO()
    cmd = f"python benchmarks/pebble_roadmap.py --profile {path}"
    out.write(f"Command: `{cmd}`\n\nMachine: 2 cores shared with other engineers' jobs "
              f"(wall clock, under cProfile).\n\nReduced build of {Path(path).stem}: "
              f"{len(w.poses)} poses, {samples} + {samples} samples -> {len(rm.q)} vertices, "
              f"{len(rm.edges)} edges, {total:.1f} s; {counts['samples']} configurations "
              f"checked in the edge walks ({counts['samples'] / max(1, edges):.1f} per kept "
              f"edge, {1e3 * total / max(1, counts['samples']):.2f} ms each).\n\n"
              "| function | calls | own s | share | cumulative s |\n|---|---|---|---|---|\n")
    for tottime, calls, cumtime, name in rows[:12]:
        out.write(f"| {name} | {calls} | {tottime:.2f} | {tottime / total:.0%} | "
                  f"{cumtime:.2f} |\n")
    print(out.getvalue())
    write_text_atomic(ROOT / "benchmarks/results/pebble_roadmap_profile.md", out.getvalue())


def main(argv=None):
    argv = sys.argv[1:] if argv is None else argv
    if argv[:1] == ["--profile"]:
        return profile(argv[1])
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
    main()
