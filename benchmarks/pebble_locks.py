"""Which goal poses of a randomized-grid trial lock once the goal's back row is full
(Krontiris et al. 2014, Sec. IV-A's conflict sets, applied to the whole arrangement space).

    python benchmarks/pebble_locks.py --k 16 --trial 0 --time-limit 400

A move is one pick-and-place with a conflict-free roadmap path, the other objects standing (the
moves of the complete arrangement search, :mod:`rearrange.solver.pebble.baseline`).  The
script enumerates, breadth-first, every arrangement reachable from the goal by moves that leave
the goal's back row (its poses of largest ``y``) in place -- the *back-fixed component* of the
goal -- and reports

* the goal poses occupied in every arrangement of it: objects that can never leave while the
  back row is full;
* the *exits*: moves out of the component (an object of the back row to a free pose).

Why it matters: in any plan, consider the last move that fills the back row.  Every move after
it keeps the back row full, so it moves no back-row object, and the arrangement it reaches lies
in the goal's back-fixed component.  So the plan passes through an exit, in reverse: the
goal poses locked in the component are filled *before* the back row is completed, and the
back-row pose of the exit is filled last.  On ``grid_wide.json`` at ``k = 16`` (the two back
rows as the goal) this is a fill order no directed growth towards the goal follows: the right
end's middle-row poses must be filled while part of the back row -- on the start, already
occupied -- is empty (docs/pebble.md, "k = 16: a fill order the goal forces").

With ``--from`` (an arrangement, pose indices) the same enumeration runs from it instead (its
back-row objects fixed), and ``--want`` (poses) counts the arrangements that hold them all.
"""
from __future__ import annotations

import argparse
import json
import sys
import time
from collections import Counter, deque
from pathlib import Path

ROOT = Path(__file__).resolve().parent.parent
sys.path.insert(0, str(ROOT))
sys.path.insert(0, str(ROOT / "benchmarks"))


def component(world, search, candidates, root, fixed, deadline):
    """The arrangements reachable from ``root`` by moves of objects off ``fixed``
    (breadth-first), and whether the enumeration finished before ``deadline``."""
    overlap = world.pose_overlap
    seen = {frozenset(root)}
    queue = deque(seen)
    while queue:
        if time.monotonic() > deadline:
            return seen, False
        x = queue.popleft()
        for p in sorted(x - fixed):
            rest = x - {p}
            for z in candidates:
                if z in x or any(overlap[z, o] for o in rest):
                    continue
                y = rest | {z}
                if y not in seen and search.free_path_exists(p, z, rest):
                    seen.add(y)
                    queue.append(y)
    return seen, True


def main(argv=None):
    from pebble import grid_data, planar_grid_file

    import rearrange
    from rearrange.io.pebble import load_pebble
    from rearrange.solver.pebble.cache import roadmap_for
    from rearrange.solver.pebble.mcp import ConflictSearch
    from rearrange.solver.pebble.reach import reachable_poses

    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("--k", type=int, default=16)
    ap.add_argument("--trial", type=int, default=0)
    ap.add_argument("--time-limit", type=float, default=400.0)
    ap.add_argument("--from", dest="start", default=None,
                    help="a JSON list of pose indices to enumerate from instead of the goal")
    ap.add_argument("--want", default=None,
                    help="a JSON list of poses: count the arrangements holding all of them")
    ap.add_argument("--out", default=None, help="write the summary here as JSON")
    args = ap.parse_args(argv)
    base = rearrange.load(ROOT / "instances/pebble" / planar_grid_file(args.k))
    world = load_pebble(grid_data(args.k, args.trial, base), f"grid k={args.k} t={args.trial}")
    search = ConflictSearch(roadmap_for(world)[0])
    candidates = reachable_poses(search)
    goal = frozenset(world.goal)
    top = max(world.poses[g][1] for g in goal)
    back = frozenset(g for g in goal if abs(world.poses[g][1] - top) < 1e-6)
    root = frozenset(json.loads(args.start)) if args.start else goal
    t0 = time.monotonic()
    seen, complete = component(world, search, candidates, root, back & root,
                               t0 + args.time_limit)
    always = sorted(set.intersection(*(set(x) for x in seen)) - back)
    summary = {"k": args.k, "trial": args.trial, "start": sorted(world.start),
               "goal": sorted(goal), "root": sorted(root), "back_row": sorted(back),
               "arrangements": len(seen), "complete": complete,
               "seconds": round(time.monotonic() - t0, 1),
               "occupied_in_every_arrangement_off_the_back_row": always}
    if root == goal:
        exits = Counter()
        for x in seen:
            for b in sorted(back):
                rest = x - {b}
                if any(z not in x and not any(world.pose_overlap[z, o] for o in rest)
                       and search.free_path_exists(b, z, rest) for z in candidates):
                    exits[b] += 1
        summary["exits_by_back_row_pose"] = {str(b): exits[b] for b in sorted(back)}
    if args.want:
        want = frozenset(json.loads(args.want))
        summary["want"] = sorted(want)
        summary["arrangements_holding_want"] = sum(1 for x in seen if want <= x)
    print(json.dumps(summary, indent=1))
    if args.out:
        from rearrange.io import write_json_atomic

        write_json_atomic(Path(args.out), summary)


if __name__ == "__main__":
    main()
