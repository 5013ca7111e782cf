"""A feature-space order for the composite search, in the manner of FESS (Shoham &
Schaeffer, "The FESS algorithm: a feature based approach to single-agent search", IEEE
Conference on Games 2020), beyond the paper.

FESS projects every state onto a small vector of features and spreads the search over the
cells of that feature space instead of following one heuristic: a state that opens a new
combination of features is looked at early, however poor its bound.  Kept here, as cheap
grid versions of FESS's features:

* **packing** -- bodies on a goal they may end on (FESS counts the boxes packed along its
  packing order; here every filled goal counts);
* **connectivity** -- the number of separate regions of free floor the bodies cut the
  world into (as in FESS: fewer means the robot reaches more);
* **room connectivity** -- bodies standing in a doorway (a free cell walled on two opposite
  sides, open on the other two), FESS's count of rooms cut off from each other made local.

FESS's fourth feature (boxes "out of plan") and its move advisors are not kept.  The order
is a priority function for :func:`~rearrange.solver.push.composite.composite_search`:
``(times the state's feature cell was handed out before, bound)``.  Handing the least used
cell next is the round-robin over feature cells of FESS's main loop (a cell is charged when
a state is queued in it); within a cell the state of least bound goes first, where FESS asks
its advisors.  It runs as one queue beside the novelty and greedy ones (``weight="fess"``,
:data:`~rearrange.solver.push.composite.FESS_PORTFOLIO`).  Only the order of expansion
changes: every pruning and guarantee of the search stays.
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.label import label4


class FeatureOrder:
    """``order(g, anchors, h, moved) -> (uses of the feature cell, h)``.

    The search tells the order which state it expands (:meth:`expanding`, with that
    state's labelled floor); a child's connectivity is then the parent's, updated for the
    one push locally: the cell the body left joins the regions around it (exact, from the
    parent's labels), and the cell it entered splits its region into as many parts as it
    has separate arcs of free floor in its eight neighbours (an upper estimate: the arcs
    may meet further off).  No labelling per child: an order only needs a good guess."""

    def __init__(self, world, goals, free0: np.ndarray, shapes, step: dict):
        self.H, self.W = world.shape
        self.goals = goals  # per body, the flat goal anchors it may end on
        self.free0 = free0
        self.shapes = shapes
        self.applies = all(len(s) == 1 for s in shapes)
        self.doors = _doorways(free0.reshape(self.H, self.W))
        W = self.W
        self.ring = _ring(W)
        self.uses: dict = {}
        self._parent: tuple | None = None  # (anchors, labels, regions) of the state being expanded

    def expanding(self, anchors, lab, regions: int) -> None:
        self._parent = (anchors, lab, regions)

    def _regions(self, anchors, moved) -> int | None:
        par = self._parent
        if par is None or not self.applies or len(moved) != 1:
            return None
        old, lab, regions = par
        i = moved[0]
        b, e = old[i], anchors[i]  # the body left b and entered e
        W = self.W
        if not all(0 < x // W < self.H - 1 and 0 < x % W < W - 1 for x in (b, e)):
            return None  # the neighbours would leave the grid
        near = {lab[q] for q in (b - W, b + W, b - 1, b + 1) if lab[q]}
        regions += 1 - len(near)
        # free floor of the child around e: b is free now, e blocked
        occ = set(anchors)

        def free(q):
            return q == b or (bool(self.free0[q]) and q not in occ)

        arcs = _arcs([free(e + o) for o in self.ring])
        return regions + max(arcs - 1, 0)

    def features(self, anchors, moved=()) -> tuple:
        on = 0
        for i, a in enumerate(anchors):
            if a in self.goals[i]:
                on += 1
        regions = self._regions(anchors, moved)
        if regions is None:
            free = self.free0.copy()
            free[[a + s for i, a in enumerate(anchors) for s in self.shapes[i]]] = False
            regions = label4(free.reshape(self.H, self.W))[1]
        closed = sum(1 for a in anchors if a in self.doors)
        return on, regions, closed

    def __call__(self, g, anchors, h, moved=()):
        cell = self.features(anchors, moved)
        n = self.uses.get(cell, 0)
        self.uses[cell] = n + 1
        return (n, h)


def _doorways(free: np.ndarray) -> frozenset:
    """Flat cells of free floor walled on two opposite sides and open on the other two:
    the one-wide passages between parts of the world."""
    H, W = free.shape
    out = set()
    for r in range(1, H - 1):
        for c in range(1, W - 1):
            if not free[r, c]:
                continue
            ns = not free[r - 1, c] and not free[r + 1, c] and free[r, c - 1] and free[r, c + 1]
            ew = not free[r, c - 1] and not free[r, c + 1] and free[r - 1, c] and free[r + 1, c]
            if ns or ew:
                out.add(r * W + c)
    return frozenset(out)


def _ring(W: int) -> tuple:
    """Flat offsets of the eight neighbours, clockwise from the upper left."""
    return (-W - 1, -W, -W + 1, 1, W + 1, W, W - 1, -1)


def _arcs(ring) -> int:
    """Separate arcs of free cells around a cell (``ring``: its eight neighbours clockwise
    from the upper left, free or not) that hold a 4-neighbour: two 4-neighbours are in one
    arc when the corner between them is free.  Blocking the cell splits its region into at
    most that many parts (each part holds a 4-neighbour, and the 4-neighbours of one arc
    stay joined through the ring)."""
    arcs = 0
    for k in range(1, 8, 2):
        if ring[k] and not (ring[k - 1] and ring[(k - 2) % 8]):
            arcs += 1
    if arcs == 0 and any(ring[k] for k in range(1, 8, 2)):
        arcs = 1  # one arc all round the ring
    return arcs


def arcs_around(free, e: int, W: int) -> int:
    """:func:`_arcs` of flat cell ``e`` of a free-floor array (``e`` off the rim)."""
    return _arcs([bool(free[e + o]) for o in _ring(W)])
