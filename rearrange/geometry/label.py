"""4-connected component labelling of a boolean grid, numbered as ``scipy.ndimage.label``.

Two labellers, for the two kinds of caller.  :func:`label_cells` labels flat bytes in pure
Python and returns a list: the pushing spaces of the small-problem path (ELPLAN, LPLAN,
the precedence tests) use it, so that a small solve never imports numpy, and read its
labels cell by cell, where a list is faster than an array.  :func:`label4` labels numpy
arrays for the composite search, which works on whole arrays.

Why not always ``scipy.ndimage.label``: importing any of scipy pulls in its array-API layer,
which imports most of numpy's submodules; on a small pushing problem that import cost
several times the whole search (see ``benchmarks/startup.py``).  Small grids are labelled
here by runs: every row's runs of free cells, the vertical contacts between runs of
neighbouring rows (one vectorized pass), and a union-find over the runs whose roots are
each component's first run.  It is a plain list: networkx's ``UnionFind`` made the
labelling eight times slower than scipy's, and the composite search, which labels at every
expansion, twice as slow on the 7- and 8-movable mazes.  The run labeller still takes
about 1.7 times scipy's time on a 16 x 24 maze, so scipy takes over once the labelling is
seen to matter: on grids above :data:`SCIPY_ABOVE` cells, and after :data:`SCIPY_AFTER`
labellings in one process.  Both number the components in
raster order of their first cell, as ``scipy.ndimage.label`` does, so the choice never
changes a plan (a test checks it on random grids).

>>> import numpy as np
>>> lab, n = label4(np.array([[1, 1, 0], [0, 0, 0], [1, 0, 1]], dtype=bool))
>>> lab.tolist(), n
([[1, 1, 0], [0, 0, 0], [2, 0, 3]], 3)
>>> label_cells(bytes([1, 1, 0, 0, 0, 0, 1, 0, 1]), 3, 3)
([1, 1, 0, 0, 0, 0, 2, 0, 3], 3)
"""
from __future__ import annotations

import functools
import re
from array import array
from typing import TYPE_CHECKING, Any, Callable, Iterable, Union

if TYPE_CHECKING:
    import numpy as np

    from rearrange.budget import Budget

#: Grids with more cells than this are labelled by scipy.
SCIPY_ABOVE = 4096
#: After this many labellings in a process, scipy labels every grid.  A solve that labels
#: fewer never imports scipy, whose import took 0.4-0.8 s on the loaded machine (far more
#: than the 0.2 s of a quiet one); a longer one pays the import once and then labels at
#: scipy's speed.  Against a tree that always used scipy, the worst case is a solve just
#: past this count: this many times the runs' extra ~9 us a grid (16 x 24), about 0.2 s.
SCIPY_AFTER = 20000

_calls = 0


_RUNS = re.compile(rb"\x01+")


def label_cells(free: bytes | bytearray, H: int, W: int) -> tuple[list[int], int]:
    """``(labels, count)`` of flat cells (``free[r * W + c]`` 1 where free, 0 where
    blocked): a flat list of labels 1..count, numbered like :func:`label4`, 0 on blocked
    cells.

    By runs, as :func:`label4`'s small-grid path: the rows are joined with one blocked
    cell between them, so that one regular-expression scan finds every row's runs of free
    cells; two runs of neighbouring rows touch when their column intervals overlap, found
    by a merge over the (sorted) runs; a union-find over the runs keeps each component's
    first run as its root.  About 1.5 times the numpy run labeller's time on a 16 x 24
    maze, and no import (``benchmarks/startup.py``).
    """
    Wp = W + 1
    padded = b"\x00".join([free[r * W:(r + 1) * W] for r in range(H)])
    spans = [m.span() for m in _RUNS.finditer(padded)]
    n = len(spans)
    contacts = []
    j = 0
    for i, (s, e) in enumerate(spans):
        lo, hi = s + Wp, e + Wp          # the interval below this run
        while j < n and spans[j][1] <= lo:
            j += 1
        k = j
        while k < n and spans[k][0] < hi:
            contacts.append((i, k))
            k += 1
    label, count = _number_runs(n, contacts)
    lab = [0] * (H * W)
    for i, (s, e) in enumerate(spans):
        v = label[i]
        r = s // Wp                      # back to unpadded cells
        lab[s - r:e - r] = [v] * (e - s)
    return lab, count


def _number_runs(nruns: int, contacts: Iterable[tuple[int, int]],
                 first: int = 0) -> tuple[list[int], int]:
    """``(label, count)``: the component label 1..count of each run ``first`` ..
    ``first + nruns - 1`` (runs numbered in raster order), given the pairs of runs that
    touch; a union-find whose roots are the smallest run, so that components are numbered
    in the raster order of their first cell, as ``scipy.ndimage.label`` numbers them."""
    parent = list(range(first + nruns))
    for a, b in contacts:
        while parent[a] != a:
            parent[a] = a = parent[parent[a]]
        while parent[b] != b:
            parent[b] = b = parent[parent[b]]
        if a < b:
            parent[b] = a
        elif b < a:
            parent[a] = b
    label = [0] * (first + nruns)
    count = 0
    for r in range(first, first + nruns):
        p = parent[r]
        if p == r:
            count += 1
            label[r] = count
        else:
            label[r] = label[p]    # p < r: already numbered
    return label, count


def label4(free: np.ndarray) -> tuple[np.ndarray, int]:
    """``(labels, count)``: labels 1..count of the 4-connected components of ``free``
    (a 2-D boolean array), 0 on blocked cells."""
    import numpy as np

    global _calls
    _calls += 1
    if free.size > SCIPY_ABOVE or _calls > SCIPY_AFTER:
        from scipy import ndimage

        lab, n = ndimage.label(free, structure=_four())
        return lab.astype(np.int32, copy=False), int(n)
    return _label_runs(np.asarray(free, dtype=bool))


def preload() -> None:
    """Import scipy's labeller now.  A long-lived worker that limits its memory calls this
    first: the import a long search makes after :data:`SCIPY_AFTER` labellings would
    otherwise come under the limit, where a failed allocation in an extension module's
    initialisation can kill the process instead of raising ``MemoryError``."""
    _four()


@functools.cache
def _four() -> np.ndarray:
    from scipy import ndimage

    return ndimage.generate_binary_structure(2, 1)


def _label_runs(free: np.ndarray) -> tuple[np.ndarray, int]:
    import numpy as np

    H, W = free.shape
    free = np.ascontiguousarray(free, dtype=bool)
    flat = free.ravel()
    starts = flat.copy()
    starts[1:] &= ~flat[:-1]
    starts[::W] = flat[::W]
    run_of = np.cumsum(starts, dtype=np.int32)      # 1-based run number of every cell
    nruns = int(run_of[-1])
    if nruns == 0:
        return np.zeros((H, W), dtype=np.int32), 0
    # vertical contacts; within a row the contacts of one pair of runs are contiguous,
    # so the first cell of each stretch stands for the pair (two intervals overlap once)
    both = flat[W:] & flat[:-W]
    first = both.copy()
    first[1:] &= ~both[:-1]
    first[::W] = both[::W]
    cells = np.flatnonzero(first)
    label, count = _number_runs(nruns, zip(run_of[cells].tolist(), run_of[cells + W].tolist()),
                                first=1)
    # np.take, not fancy indexing: out of memory (a search at its memory limit), numpy's
    # fancy indexing was seen to crash the process where take raises MemoryError
    lab = np.take(np.array(label, dtype=np.int32), run_of)
    lab[~flat] = 0
    return lab.reshape(H, W), count


#: Bytes of labels one :class:`BlockedRegions` keeps (a 200 x 200 room has 40,000
#: placements of a body, up to 160 kB of labels each: kept unbounded, they took 6 GB).
REGIONS_CACHE_BYTES = 256 * 2**20


#: The labels of one placement as kept: ``bytes`` (a label a byte) while a grid has fewer
#: than 256 regions, else an ``array('I')``.  A list held 8 bytes a cell; indexing either is
#: as fast, and a cell's label is an ``int`` all the same.
Labels = Union[bytes, "array[int]"]


def compact(lab: list[int], count: int) -> Labels:
    """A label list in the form :class:`BlockedRegions` keeps (:data:`Labels`)."""
    return bytes(lab) if count < 256 else array("I", lab)


def _mutable(lab: Labels) -> bytearray | array:
    """A copy to set cells in (then :func:`_frozen`)."""
    return bytearray(lab) if isinstance(lab, bytes) else array("I", lab)


def _frozen(lab: bytearray | array) -> Labels:
    return bytes(lab) if isinstance(lab, bytearray) else lab


def free_bytes(free: Any) -> bytes:
    """Flat 0/1 bytes of a boolean grid: bytes, a :class:`~rearrange.geometry.grid.BoolGrid`
    (its cells), or a numpy array."""
    if isinstance(free, (bytes, bytearray)):
        return bytes(free)
    flat = getattr(free, "flat", None)
    if isinstance(flat, bytes):
        return flat
    return free.astype(bool).tobytes()


class BlockedRegions:
    """The robot's regions on flat free cells with a body's cells blocked: the labels
    (flat :data:`Labels`, 0 = blocked; :func:`label_cells`) for each placement ``key``, whose
    blocked cells ``cells_of(key)`` gives (the key itself by default: a one-cell body), computed
    once and kept within :data:`REGIONS_CACHE_BYTES`, oldest out.  Each new labelling first
    checks ``budget`` (a :class:`~rearrange.budget.Budget`; ``None``: unlimited), since
    labelling is the costly step of every search over placements and robot regions.
    The labels of one placement are shared (across spaces, too): callers only read them."""

    def __init__(self, free: Any, H: int, W: int, budget: Budget | None = None,
                 where: str = "", cells_of: Callable[[Any], Any] | None = None) -> None:
        self.free = free_bytes(free)
        self.H, self.W = H, W
        self.budget = budget
        self.where = where
        self.cells_of = cells_of
        self._labels: dict = {}
        self._cap = max(1, REGIONS_CACHE_BYTES // max(1, H * W * 4))
        self._base: tuple[Labels, dict[int, int]] | None = None

    def __len__(self) -> int:
        return len(self._labels)

    def at(self, key: Any) -> Labels:
        """The labels with the placement ``key``'s cells blocked (looked up first: this is on
        every search's hot path, so the cells are computed only on a miss)."""
        lab = self._labels.get(key)
        if lab is None:
            if self.budget is not None:
                self.budget.check(self.where)
            if len(self._labels) >= self._cap:
                self._labels.pop(next(iter(self._labels)))
            cells = [key] if self.cells_of is None else list(self.cells_of(key))
            free = bytearray(self.free)
            for c in cells:
                free[c] = 0
            shared = (bytes(free), self.W)
            lab = _shared.get(shared)
            if lab is None:
                lab = self._uncut(cells)
                if lab is None:
                    lab = compact(*label_cells(free, self.H, self.W))
                if len(_shared) * max(1, self.H * self.W * 5) >= SHARED_CACHE_BYTES:
                    _shared.pop(next(iter(_shared)))
                _shared[shared] = lab
            self._labels[key] = lab
        return lab

    def _uncut(self, cells: list[int]) -> Labels | None:
        """The labels with ``cells`` blocked when they cut no region, else None.

        Most placements of a body leave its region in one piece.  Then the labels are the
        unblocked grid's with the body's cells set to 0, and a small test says so: the free
        cells next to the body are connected in the body's bounding box grown by one cell
        (any path through the body's cells goes from one of them to another, and can go
        round inside the box instead).  The numbering stays the same too, unless the body
        covers its region's first cell; that case, a region split, and cells in two regions
        (or touching none) are labelled in full."""
        H, W, free = self.H, self.W, self.free
        if self._base is None:
            base = compact(*label_cells(free, H, W))
            first: dict[int, int] = {}
            for c, v in enumerate(base):
                if v and v not in first:
                    first[v] = c
            self._base = (base, first)
        base, first = self._base
        if not cells:
            return None
        if len(cells) == 1:
            return self._uncut_one(cells[0], base, first)
        blocked = set(cells)
        region = base[cells[0]]
        if region == 0 or first[region] in blocked or any(base[c] != region for c in cells):
            return None
        rows = [c // W for c in cells]
        cols = [c % W for c in cells]
        r0, r1 = max(min(rows) - 1, 0), min(max(rows) + 1, H - 1)
        c0, c1 = max(min(cols) - 1, 0), min(max(cols) + 1, W - 1)
        near = set()
        for c, col in zip(cells, cols):
            for q, ok in ((c - W, c >= W), (c + W, c + W < H * W), (c - 1, col > 0),
                          (c + 1, col < W - 1)):
                if ok and free[q] and q not in blocked:
                    near.add(q)
        if not near:
            return None
        start = next(iter(near))
        seen, stack, left = {start}, [start], len(near) - 1
        while stack and left:
            c = stack.pop()
            r, col = divmod(c, W)
            for q, ok in ((c - W, r > r0), (c + W, r < r1), (c - 1, col > c0),
                          (c + 1, col < c1)):
                if ok and q not in seen and free[q] and q not in blocked:
                    seen.add(q)
                    stack.append(q)
                    if q in near:
                        left -= 1
        if left:
            return None
        lab = _mutable(base)
        for c in cells:
            lab[c] = 0
        return _frozen(lab)

    def _uncut_one(self, c: int, base: Labels, first: dict[int, int]) -> Labels | None:
        """:meth:`_uncut` for a one-cell body, by the 3 x 3 box's pattern alone."""
        region = base[c]
        if region == 0 or first[region] == c:
            return None
        H, W, free = self.H, self.W, self.free
        r, col = divmod(c, W)
        up, down, left, right = r > 0, r < H - 1, col > 0, col < W - 1
        ring = 0    # bit i: the i-th cell round the body, clockwise from the one above
        if up:
            ring |= free[c - W] | (right and free[c - W + 1]) << 1 | \
                (left and free[c - W - 1]) << 7
        if right:
            ring |= free[c + 1] << 2
        if down:
            ring |= (right and free[c + W + 1]) << 3 | free[c + W] << 4 | \
                (left and free[c + W - 1]) << 5
        if left:
            ring |= free[c - 1] << 6
        if not _ring_connected()[ring]:
            return None
        lab = _mutable(base)
        lab[c] = 0
        return _frozen(lab)


@functools.cache
def _ring_connected() -> tuple[bool, ...]:
    """For each pattern of the 8 cells round a cell (bit i: the i-th clockwise from the one
    above), whether its free edge-neighbours (bits 0, 2, 4, 6) are at least one and all in
    one run of free cells round the ring (neighbours in the ring touch by an edge)."""
    out = []
    for ring in range(256):
        free = [(ring >> i) & 1 for i in range(8)]
        edges = [i for i in (0, 2, 4, 6) if free[i]]
        if not edges:
            out.append(False)
            continue
        seen, stack = {edges[0]}, [edges[0]]
        while stack:
            i = stack.pop()
            for j in ((i + 1) % 8, (i - 1) % 8):
                if free[j] and j not in seen:
                    seen.add(j)
                    stack.append(j)
        out.append(all(i in seen for i in edges))
    return tuple(out)


#: Bytes of label lists kept across every :class:`BlockedRegions` of a process, by the
#: blocked cells themselves.  The planners build a pushing space per body and per frozen
#: configuration, and many of them block the same cells at some placement (body i at a
#: with j frozen at b, body j at b with i frozen at a): on the small mazes of
#: ``benchmarks/vs_classical.py`` 40-55 % of the labellings of a solve repeat one already
#: made.
SHARED_CACHE_BYTES = 64 * 2**20
_shared: dict[tuple[bytes, int], Labels] = {}
