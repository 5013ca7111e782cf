"""The pushing space of one body with every other body frozen (Sec. IV, Sec. VI-B).

A node is ``(anchor, region)``: the body's placement and the connected component of the
robot's free space around it (:func:`~rearrange.geometry.label.label4`, 4-connected).  Two robot cells of
one component are equivalent for pushing, since the robot walks freely between them; so
the search runs over placements times components, as good Sokoban solvers do, instead of
over every robot cell.  Anchors and cells are flat indices ``r * W + c`` on the hot path.

The contact configurations of the paper's All-Contacts() are, up to that equivalence, the
components the robot can stand in when the body reaches its goal.
"""
from __future__ import annotations

import numpy as np

from rearrange.geometry.grid import DIRECTIONS, Body, GridWorld
from rearrange.geometry.label import BlockedRegions

DIR_ORDER = ("u", "l", "r", "d")  # a fixed order keeps every search deterministic


def frozen_blocked(world: GridWorld, anchors, skip: int) -> np.ndarray:
    """Walls plus every body except ``skip`` frozen at ``anchors`` (FREEZE of Sec. VI-B).
    ``anchors[i] is None`` leaves body i out of the world."""
    blocked = np.array(world.walls, dtype=bool, copy=True)
    for i, (b, a) in enumerate(zip(world.bodies, anchors)):
        if i == skip or a is None:
            continue
        for dr, dc in b.shape:
            blocked[a[0] + dr, a[1] + dc] = True
    return blocked


def contact_offsets(body: Body) -> dict[str, list[tuple[int, int]]]:
    """Per direction, the robot cells (offsets from the anchor) from which a push is
    legal: adjacent behind one of the body's cells, and allowed by the contact rule."""
    shape_set = set(body.shape)
    out = {}
    for name in DIR_ORDER:
        d = DIRECTIONS[name]
        offs = set()
        for s in body.shape:
            o = (s[0] - d[0], s[1] - d[1])
            # Body.allows works on absolute cells: anchor (0, 0) makes o absolute
            if o not in shape_set and body.allows(o, (0, 0), d):
                offs.add(o)
        out[name] = sorted(offs)
    return out


class PushSpace:
    """Nodes, successors and predecessors of one body's pushing space on a frozen grid."""

    def __init__(self, blocked: np.ndarray, body: Body):
        self.blocked = blocked
        self.H, self.W = blocked.shape
        self.body = body
        self.free = ~blocked
        H, W = self.H, self.W
        maxr = max(r for r, _ in body.shape)
        maxc = max(c for _, c in body.shape)
        fits = np.zeros((H, W), dtype=bool)
        if maxr < H and maxc < W:
            fits[: H - maxr, : W - maxc] = True
            for dr, dc in body.shape:
                fits[: H - maxr, : W - maxc] &= self.free[dr: H - maxr + dr, dc: W - maxc + dc]
        self.fits = fits.ravel()
        self.shape_flat = np.array([dr * W + dc for dr, dc in body.shape], dtype=np.int64)
        self.contacts = contact_offsets(body)
        self.step = {name: DIRECTIONS[name][0] * W + DIRECTIONS[name][1] for name in DIR_ORDER}
        # the label arrays are the space's memory: kept within a byte bound, oldest out
        shape = self.shape_flat
        self._regions = BlockedRegions(self.free, H, W, where="pushing-space search",
                                       cells_of=lambda a: a + shape)

    # -- geometry ------------------------------------------------------------------
    def flat(self, cell) -> int:
        return cell[0] * self.W + cell[1]

    def cell(self, p: int) -> tuple[int, int]:
        return divmod(p, self.W)

    def can_place(self, a: int) -> bool:
        return 0 <= a < self.H * self.W and bool(self.fits[a])

    def body_cells(self, a: int) -> np.ndarray:
        return a + self.shape_flat

    @property
    def budget(self):
        """A Budget, checked at every labelling (the costly step); None: unlimited."""
        return self._regions.budget

    @budget.setter
    def budget(self, budget) -> None:
        self._regions.budget = budget

    def labels(self, a: int) -> np.ndarray:
        """Robot components (flat label array, 0 = blocked) with the body at anchor a."""
        return self._regions.at(a)

    def contact_cell(self, a: int, off) -> int | None:
        """Flat robot cell for a contact offset, or None when it leaves the grid."""
        ar, ac = divmod(a, self.W)
        r, c = ar + off[0], ac + off[1]
        if 0 <= r < self.H and 0 <= c < self.W:
            return r * self.W + c
        return None

    # -- transitions -----------------------------------------------------------------
    def successors(self, a: int, k: int):
        """Yield ``(direction, contact cell, new anchor, new region, robot after)`` for every
        push from node (a, k)."""
        lab = self.labels(a)
        for name in DIR_ORDER:
            a2 = a + self.step[name]
            ar, ac = divmod(a, self.W)
            dr, dc = DIRECTIONS[name]
            if not (0 <= ar + dr < self.H and 0 <= ac + dc < self.W) or not self.fits[a2]:
                continue
            lab2 = None
            for off in self.contacts[name]:
                p = self.contact_cell(a, off)
                if p is None or lab[p] != k:
                    continue
                if lab2 is None:
                    lab2 = self.labels(a2)
                q = p + self.step[name]
                yield name, p, a2, int(lab2[q]), q

    def predecessors(self, a2: int, k2: int):
        """Yield ``(prev anchor, prev region, direction, contact cell)`` of every push that
        ends in node (a2, k2): the reverse transitions of the cost-mapping phase."""
        lab2 = self.labels(a2)
        for name in DIR_ORDER:
            dr, dc = DIRECTIONS[name]
            ar, ac = divmod(a2, self.W)
            if not (0 <= ar - dr < self.H and 0 <= ac - dc < self.W):
                continue
            a = a2 - self.step[name]
            if not self.fits[a]:
                continue
            lab = None
            for off in self.contacts[name]:
                p = self.contact_cell(a, off)
                if p is None:
                    continue
                q = p + self.step[name]
                if lab2[q] != k2:
                    continue
                if lab is None:
                    lab = self.labels(a)
                if lab[p] == 0:
                    continue
                yield a, int(lab[p]), name, p

    def regions_touching(self, a: int) -> list[int]:
        """Components at anchor a that contain at least one contact cell."""
        lab = self.labels(a)
        ks = set()
        for name in DIR_ORDER:
            for off in self.contacts[name]:
                p = self.contact_cell(a, off)
                if p is not None and lab[p]:
                    ks.add(int(lab[p]))
        return sorted(ks)
