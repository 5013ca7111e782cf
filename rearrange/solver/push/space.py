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

from rearrange.geometry.grid import DIRECTIONS, Body, BoolGrid, GridWorld
from rearrange.geometry.label import BlockedRegions, Labels

DIR_ORDER = ("u", "l", "r", "d")  # a fixed order keeps every search deterministic


def frozen_blocked(world: GridWorld, anchors, skip: int) -> BoolGrid:
    """Walls plus every body except ``skip`` frozen at ``anchors`` (FREEZE of Sec. VI-B).
    ``anchors[i] is None`` leaves body i out of the world."""
    return world.walls.with_cells(
        (a[0] + dr, a[1] + dc) for i, (b, a) in enumerate(zip(world.bodies, anchors))
        if i != skip and a is not None for dr, dc in b.shape)


def fitting_anchors(free: bytes, H: int, W: int, shape) -> bytes:
    """Flat 0/1 bytes: 1 at the anchors where a body of cell offsets ``shape`` lies on free
    cells only (``free`` flat 0/1), inside the grid."""
    maxr = max(r for r, _ in shape)
    maxc = max(c for _, c in shape)
    # the bytes as one integer, so that the AND over the body's cells is a few whole-grid
    # operations, not a loop over cells; a byte shifted in from the next row is cleared
    # below with the anchors whose body leaves the grid
    free_int = int.from_bytes(free, "little")
    acc = free_int
    for dr, dc in shape:
        acc &= free_int >> (8 * (dr * W + dc))
    fits = bytearray(acc.to_bytes(H * W, "little"))
    fits[max(0, H - maxr) * W:] = bytes(min(H, maxr) * W)
    if maxc:
        for r in range(H):
            fits[r * W + max(0, W - maxc): r * W + W] = bytes(min(W, maxc))
    return bytes(fits)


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

    def __init__(self, blocked: BoolGrid, body: Body):
        """``blocked``: a :class:`~rearrange.geometry.grid.BoolGrid` (a numpy array is
        converted).  ``free``, ``fits`` and the labels are flat: cell ``r * W + c``."""
        blocked = BoolGrid.of(blocked)
        self.blocked = blocked
        self.H, self.W = H, W = blocked.shape
        self.body = body
        self.free = blocked.inverted().flat
        self.shape_flat = shape = tuple(dr * W + dc for dr, dc in body.shape)
        self.fits = fitting_anchors(self.free, H, W, body.shape)
        self.contacts = contact_offsets(body)
        self.step = {name: DIRECTIONS[name][0] * W + DIRECTIONS[name][1] for name in DIR_ORDER}
        # per direction: its step and, per contact offset, the offset flat too (the hot
        # loops of the searches check bounds by row and column, then index flat)
        self._pushes = tuple((name, self.step[name], *DIRECTIONS[name],
                              tuple((dr, dc, dr * W + dc) for dr, dc in self.contacts[name]))
                             for name in DIR_ORDER)
        # the label lists are the space's memory: kept within a byte bound, oldest out
        self._regions = BlockedRegions(self.free, H, W, where="pushing-space search",
                                       cells_of=lambda a: [a + s for s in shape])

    # -- geometry ------------------------------------------------------------------
    def flat(self, cell) -> int:
        return cell[0] * self.W + cell[1]

    def cell(self, p: int) -> tuple[int, int]:
        return divmod(p, self.W)

    def can_place(self, a: int) -> bool:
        return 0 <= a < self.H * self.W and self.fits[a] == 1

    def body_cells(self, a: int) -> list[int]:
        return [a + s for s in self.shape_flat]

    @property
    def budget(self):
        """A Budget, checked at every labelling (the costly step); None: unlimited."""
        return self._regions.budget

    @budget.setter
    def budget(self, budget) -> None:
        self._regions.budget = budget

    def labels(self, a: int) -> Labels:
        """Robot components (flat labels, 0 = blocked) with the body at anchor a."""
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
        at = self._regions.at
        lab = at(a)
        H, W, fits = self.H, self.W, self.fits
        ar, ac = divmod(a, W)
        for name, step, dr, dc, offsets in self._pushes:
            if not (0 <= ar + dr < H and 0 <= ac + dc < W):
                continue
            a2 = a + step
            if not fits[a2]:
                continue
            lab2 = None
            for orow, ocol, oflat in offsets:
                if not (0 <= ar + orow < H and 0 <= ac + ocol < W):
                    continue
                p = a + oflat
                if lab[p] != k:
                    continue
                if lab2 is None:
                    lab2 = at(a2)
                q = p + step
                yield name, p, a2, lab2[q], q

    def predecessors(self, a2: int, k2: int):
        """Yield ``(prev anchor, prev region, direction, contact cell)`` of every push that
        ends in node (a2, k2): the reverse transitions of the cost-mapping phase."""
        at = self._regions.at
        lab2 = at(a2)
        H, W, fits = self.H, self.W, self.fits
        r2, c2 = divmod(a2, W)
        for name, step, dr, dc, offsets in self._pushes:
            ar, ac = r2 - dr, c2 - dc
            if not (0 <= ar < H and 0 <= ac < W):
                continue
            a = a2 - step
            if not fits[a]:
                continue
            lab = None
            for orow, ocol, oflat in offsets:
                if not (0 <= ar + orow < H and 0 <= ac + ocol < W):
                    continue
                p = a + oflat
                if lab2[p + step] != k2:
                    continue
                if lab is None:
                    lab = at(a)
                if lab[p] == 0:
                    continue
                yield a, lab[p], name, p

    def regions_touching(self, a: int) -> list[int]:
        """Components at anchor a that contain at least one contact cell."""
        lab = self.labels(a)
        ks = set()
        for name in DIR_ORDER:
            for off in self.contacts[name]:
                p = self.contact_cell(a, off)
                if p is not None and lab[p]:
                    ks.add(lab[p])
        return sorted(ks)
