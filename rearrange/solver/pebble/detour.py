"""Clearing the way between the two trees' closest arrangements (growth of Sec. IV-D).

On a crowded shelf the two trees of hyper-nodes come within one or two poses of each other in
seconds and stall there: the object that would close the gap (from pose ``p`` of one tree's
arrangement ``A`` to pose ``z`` of the other's) has no free path, because the arm, reaching or
carrying it, sweeps over other objects -- often far from both poses (a profile of a failing
``k = 12`` trial: ``45 -> 47`` at the right end of the shelf needs poses 14 and 20, on the left
half, empty).  Every arrangement that empties them holds fewer of the other tree's poses than
``A``, so growth aimed at the nearest arrangement never makes it; an RPG with a random blank
makes it only by chance.

A *detour* is a short chain of RPGs, each grown around the arrangement the previous one
reached (Alg. 2 with a chosen seed and blank poses), that carries out the clearing the
minimum-conflict path (Sec. IV-A) asks for: the move ``p -> z`` and the poses it conflicts with
(and those overlapping ``z``) are the *blockers*; each step moves one blocker to a parking pose
it reaches with the others standing, off the path's way, until ``p -> z`` is free, and then
makes that move.  A blocker that cannot move freely gets the same treatment in turn (its own
cheapest move pushed on a small stack).  The RPGs and their hyper-edges are the ordinary ones
(CREATE_RPG, CONNECT_NODE, CONNECT_SIBLINGS): the detour only chooses seeds and blank poses, so
the plan is still extracted from the hyper-graph, and the objects parked on the way are put
back by the directed growth that follows (their poses are the other tree's).
"""
from __future__ import annotations

from rearrange.solver.pebble.mcp import mask_of

#: blocker sets of this many poses or more are not cleared (the bounded minimum-conflict
#: search of :mod:`mcp` on the RPG-sized reach table stays cheap up to here)
BOUND = 4
#: moves stacked on one detour: the move that closes the gap and blockers of blockers
DEPTH = 3
#: parking poses tried per blocker when none is reached freely (each a bounded search)
PARKING = 8


def blockers(hg, arrangement, p: int, z: int):
    """``(poses, touched)``: the poses of ``arrangement`` that must be empty for its object on
    ``p`` to move to ``z`` -- those overlapping ``z`` and a minimum conflict set of fewer than
    :data:`BOUND` poses -- and the bit mask of the poses that path's edges hit; None when no
    such set exists."""
    rest = set(arrangement) - {p}
    overlapping = {q for q in rest if hg.overlap[z, q]}
    path = hg.search.minimum_conflict_path(p, z, rest - overlapping, bound=BOUND,
                                           budget=hg.budget)
    if path is None:
        return None
    return frozenset(path.conflicts) | overlapping, hg.search._touched(path)


def parking(hg, arrangement, c: int, avoid, candidates, prefer, rng) -> list:
    """Poses for the object on ``c`` beside ``arrangement`` (overlapping none of its other
    poses), none of ``avoid``, in random order with those of ``prefer`` first."""
    taken = set(arrangement) - {c}
    free = [int(r) for r in candidates if r not in taken and r != c and r not in avoid
            and not any(hg.overlap[r, q] for q in taken)]
    free = [free[i] for i in rng.permutation(len(free))] if free else []
    return [r for r in free if r in prefer] + [r for r in free if r not in prefer]


def detour_step(hg, arrangement, stack, candidates, prefer, rng):
    """The next step of a detour from ``arrangement``: ``(blank, after, stack)`` -- the blank
    pose the RPG around ``arrangement`` needs for the step, the arrangement the step reaches
    and the moves still to make -- or None when the detour is stuck.  ``stack`` lists the
    intended moves ``(p, z)``, the one to make first last; ``prefer`` (the other tree's poses)
    are tried first as parking poses."""
    arrangement = tuple(sorted(arrangement))
    stack = list(stack)
    while stack:
        p, z = stack[-1]
        if p not in arrangement or z in arrangement:
            stack.pop()                       # made, or no longer meaningful
            continue
        found = blockers(hg, arrangement, p, z)
        if found is None:
            return None
        block, touched = found
        if not block:                         # the way is clear: the move itself
            return z, _moved(arrangement, p, z), stack[:-1]
        # poses the move sweeps (and z) must stay empty: no blocker is parked there
        avoid = {q for q in candidates if touched >> int(q) & 1} | {z} | \
            {q for q in candidates if hg.overlap[z, q]}
        taken = mask_of(arrangement)
        order = [int(c) for c in rng.permutation(sorted(block))]
        for c in order:
            for r in parking(hg, arrangement, c, avoid, candidates, prefer, rng):
                if hg.search._exists(c, r, taken & ~(1 << c)):
                    return r, _moved(arrangement, c, r), stack
        if len(stack) == DEPTH:
            return None
        # no blocker moves freely: the one whose own move has the fewest blockers goes next
        best = None
        for c in order:
            for r in parking(hg, arrangement, c, avoid, candidates, prefer, rng)[:PARKING]:
                sub = blockers(hg, arrangement, c, r)
                if sub is not None and (best is None or len(sub[0]) < best[0]):
                    best = (len(sub[0]), c, r)
        if best is None:
            return None
        stack.append(best[1:])
    return None


def _moved(arrangement, p: int, z: int) -> tuple:
    return tuple(sorted(set(arrangement) - {p} | {z}))


def closing_moves(arrangement, target, rng) -> list:
    """The moves that would close the gap from ``arrangement`` to ``target`` one pose at a
    time, in random order: one pose of ``arrangement`` off the target to one of the target's
    not held."""
    out = [(int(p), int(z)) for p in sorted(set(arrangement) - set(target))
           for z in sorted(set(target) - set(arrangement))]
    return [out[i] for i in rng.permutation(len(out))] if out else []


def start_detour(hg, arrangement, target, rng):
    """The stack of a new detour from ``arrangement`` towards ``target``: the closing move
    with the fewest blockers (ties in random order), or None when every one has
    :data:`BOUND` or more."""
    best = None
    for p, z in closing_moves(arrangement, target, rng):
        found = blockers(hg, arrangement, p, z)
        if found is not None and (best is None or len(found[0]) < best[0]):
            best = (len(found[0]), p, z)
    return None if best is None else [best[1:]]


def swept(hg, arrangement, p: int, z: int) -> set:
    """The poses off ``arrangement`` and ``z`` that the free path ``p -> z`` (with the other
    objects standing) sweeps: an RPG around the step keeps its other blanks off them, since
    CREATE_RPG counts every pose of the RPG as occupied when it tests an edge."""
    path = hg.search.free_path(p, z, set(arrangement) - {p})
    if path is None:
        return set()
    touched = hg.search._touched(path)
    return {q for q in range(hg.overlap.shape[0]) if touched >> q & 1} - set(arrangement) - {z}
