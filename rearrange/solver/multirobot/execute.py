"""Robot trajectories for an FTG walk, under a one-robot-at-a-time execution model.

The paper leaves the robots' paths to "a multirobot path planner" once the assignment of
robots to components is known (Sec. 5, 7.2).  Here, before each push of the walk:

1. the pushing robot transits, inside its component, to a contact position on the
   object's trailing face from which it can push the whole segment;
2. every other robot whose component is touched transits to a *safe* position: free with
   the object at both ends, outside the region the object sweeps, and in the component
   the assignment sends it to;
3. the object and the pusher translate together (a push step).

Robots move one at a time and, as in the paper (Sec. 3: interchangeable robots, packing
density not limiting), robots do not collide with one another, only with obstacles and
the object.  When no safe position exists for a long segment the segment is halved and
each half is executed in turn (inside one stratum the components deform continuously).
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.boxes_arrangement import robot_grid
from rearrange.geometry.boxes_decomposition import canonical_labels

MAX_DEPTH = 12


class ExecutionError(RuntimeError):
    """The walk could not be turned into trajectories (a bug, never an expected outcome)."""


def execute(dec, walk, robots: list) -> tuple[list, list]:
    """Trajectories for ``walk`` (from :func:`search.search`) starting from robot positions
    ``robots`` (units).  Returns (steps, object_path) with world coordinates."""
    robots = [tuple(map(float, p)) for p in robots]
    steps: list = []
    uw = dec.uw
    object_path = [uw.world(dec.strata[walk[0][0][0]].rep)]
    for state, edge, team, flow in walk:
        if edge is None:
            break
        if len(team) != 1:
            raise ExecutionError(f"a box world push has one pusher, not {len(team)}")
        pusher = team[0]
        q1, q2 = dec.strata[edge.u].rep, dec.strata[edge.v].rep
        g1 = dec.grid(q1)
        comps = [g1.component_of(p) - 1 for p in robots]
        if tuple(comps.count(k) for k in range(dec.strata[edge.u].ncomp)) != state[1]:
            raise ExecutionError(f"robots {comps} do not match assignment {state[1]}")
        b, c = pusher
        r_push = min(r for r in range(len(robots)) if comps[r] == b)
        targets = {r_push: c}
        pool: dict[int, list[int]] = {}  # component -> its non-pushing robots
        for r in range(len(robots)):
            if r != r_push:
                pool.setdefault(comps[r], []).append(r)
        for k, t, n in flow:
            for _ in range(n):
                targets[pool[k].pop(0)] = t
        _push(dec, q1, q2, edge.d, r_push, (b, c), targets, robots, steps, 0)
        object_path.append(uw.world(q2))
    return steps, object_path


def _push(dec, q1, q2, d, r_push, pusher_comps, targets, robots, steps, depth):
    uw = dec.uw
    both = robot_grid(uw, [q1, q2])
    lab1 = canonical_labels(both, 0, robot_grid(uw, [q1]))
    lab2 = canonical_labels(both, 1, robot_grid(uw, [q2]))
    safe = (lab1 > 0) & (lab2 > 0)
    lo = (min(q1[0], q2[0]), min(q1[1], q2[1]))
    hi = (max(q1[0], q2[0]), max(q1[1], q2[1]))
    sw = (lo[0] - uw.wr, lo[1] - uw.hr, hi[0] + uw.wm, hi[1] + uw.hm)
    i0, i1 = both.xi(sw[0]) + 1, both.xi(sw[2])
    j0, j1 = both.yi(sw[1]) + 1, both.yi(sw[3])
    safe[i0:i1, j0:j1] = False
    plans = {}
    for r, t in sorted(targets.items()):
        if r == r_push:
            continue
        k = lab1[both.cell_of(robots[r])] - 1
        cells = list(zip(*np.nonzero(safe & (lab1 == k + 1) & (lab2 == t + 1))))
        if not cells:
            break
        plans[r] = [tuple(map(int, x)) for x in cells]
    else:
        contact = _contact(dec, both, q1, q2, d, lab1, lab2, pusher_comps)
        _transit(both, r_push, contact, robots, steps)
        for r, cells in plans.items():
            _transit(both, r, cells, robots, steps)
        delta = (q2[0] - q1[0], q2[1] - q1[1])
        p = robots[r_push]
        robots[r_push] = (p[0] + delta[0], p[1] + delta[1])
        steps.append({"type": "push", "robot": r_push, "object_to": uw.world(q2)})
        return
    if depth >= MAX_DEPTH:
        raise ExecutionError(f"no safe position for robot {r} pushing {q1} -> {q2}")
    mid = ((q1[0] + q2[0]) / 2, (q1[1] + q2[1]) / 2)
    if dec.locate(mid) == dec.locate(q2):
        mid_targets = dict(targets)
    else:  # the middle lies in q1's stratum: components there are q1's
        g1 = dec.grid(q1)
        mid_targets = {r: g1.component_of(robots[r]) - 1 for r in targets}
        mid_targets[r_push] = pusher_comps[0]
    _push(dec, q1, mid, d, r_push, (pusher_comps[0], mid_targets[r_push]), mid_targets,
          robots, steps, depth + 1)
    _push(dec, mid, q2, d, r_push, (mid_targets[r_push], pusher_comps[1]), targets,
          robots, steps, depth + 1)


def _contact(dec, both, q1, q2, d, lab1, lab2, pusher_comps):
    """Cells on the trailing line at q1 from which a robot of component b pushes to q2 and
    ends in component c (the contact interval is read in the open part of the segment)."""
    b, c = pusher_comps
    open_k = 1 if dec.strata[dec.locate(q2)].dim > dec.strata[dec.locate(q1)].dim else 0
    line = []
    for cell in both.contact_cells(open_k, d):
        starts = both.on_trailing_line(cell, q1, d)
        ends = both.on_trailing_line(cell, q2, d)
        if lab1[starts] == b + 1 and lab2[ends] == c + 1:
            line.append(starts)
    if not line:
        raise ExecutionError(f"no contact position pushing {q1} -> {q2} in {d}")
    return line


def _transit(grid, r, cells, robots, steps):
    start = grid.cell_of(robots[r])
    if start in set(cells):
        return
    path = grid.path(0, start, cells)
    if path is None:
        raise ExecutionError(f"robot {r} cannot reach its target")
    pts = [robots[r]] + [grid.rep(*c) for c in path]
    robots[r] = tuple(map(float, pts[-1]))
    world = [grid.uw.world(p) for p in pts]
    steps.append({"type": "transit", "robot": r, "path": _simplify(world)})


def _simplify(pts):
    """Drop repeated and collinear intermediate points (same path, fewer vertices)."""
    out = []
    for p in pts:
        if out and out[-1] == p:
            continue
        if len(out) >= 2:
            a, b = out[-2], out[-1]
            if (b[0] - a[0]) * (p[1] - b[1]) == (b[1] - a[1]) * (p[0] - b[0]) and \
                    (b[0] - a[0]) * (p[0] - b[0]) + (b[1] - a[1]) * (p[1] - b[1]) >= 0:
                out[-1] = p
                continue
        out.append(p)
    return out
