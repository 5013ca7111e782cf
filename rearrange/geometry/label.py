"""4-connected component labelling of a boolean grid, numbered as ``scipy.ndimage.label``.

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
"""
from __future__ import annotations

import functools
from typing import TYPE_CHECKING, Any, Callable

import numpy as np

if TYPE_CHECKING:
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


def label4(free: np.ndarray) -> tuple[np.ndarray, int]:
    """``(labels, count)``: labels 1..count of the 4-connected components of ``free``
    (a 2-D boolean array), 0 on blocked cells."""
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
    parent = list(range(nruns + 1))
    for b, a in zip(run_of[cells].tolist(), run_of[cells + W].tolist()):
        # b: the upper run (smaller number), a: the lower; roots are the smallest run
        while parent[a] != a:
            parent[a] = a = parent[parent[a]]
        while parent[b] != b:
            parent[b] = b = parent[parent[b]]
        if a < b:
            parent[b] = a
        elif b < a:
            parent[a] = b
    label = [0] * (nruns + 1)
    count = 0
    for r in range(1, nruns + 1):
        p = parent[r]
        if p == r:
            count += 1
            label[r] = count
        else:
            label[r] = label[p]    # p < r: already numbered
    # np.take, not fancy indexing: out of memory (a search at its memory limit), numpy's
    # fancy indexing was seen to crash the process where take raises MemoryError
    lab = np.take(np.array(label, dtype=np.int32), run_of)
    lab[~flat] = 0
    return lab.reshape(H, W), count


#: Bytes of label arrays one :class:`BlockedRegions` keeps (a 200 x 200 room has 40,000
#: placements of a body, 160 kB of labels each: kept unbounded, they took 6 GB).
REGIONS_CACHE_BYTES = 256 * 2**20


class BlockedRegions:
    """The robot's regions on a flat free-cell array with a body's cells blocked: the
    labels (flat, 0 = blocked) for each placement ``key``, whose blocked cells
    ``cells_of(key)`` gives (the key itself by default: a one-cell body), computed once and
    kept within
    :data:`REGIONS_CACHE_BYTES`, oldest out.  Each new labelling first checks ``budget``
    (a :class:`~rearrange.budget.Budget`; ``None``: unlimited), since labelling is the
    costly step of every search over placements and robot regions."""

    def __init__(self, free: np.ndarray, H: int, W: int, budget: Budget | None = None,
                 where: str = "", cells_of: Callable[[Any], Any] | None = None) -> None:
        self.free = np.asarray(free, dtype=bool).ravel()
        self.H, self.W = H, W
        self.budget = budget
        self.where = where
        self.cells_of = cells_of
        self._labels: dict = {}
        self._cap = max(1, REGIONS_CACHE_BYTES // max(1, H * W * 4))

    def __len__(self) -> int:
        return len(self._labels)

    def at(self, key: Any) -> np.ndarray:
        """The labels with the placement ``key``'s cells blocked (looked up first: this is on
        every search's hot path, so the cells are computed only on a miss)."""
        lab = self._labels.get(key)
        if lab is None:
            if self.budget is not None:
                self.budget.check(self.where)
            if len(self._labels) >= self._cap:
                self._labels.pop(next(iter(self._labels)))
            free = self.free.copy()
            free[key if self.cells_of is None else self.cells_of(key)] = False
            lab = label4(free.reshape(self.H, self.W))[0].ravel()
            self._labels[key] = lab
        return lab
