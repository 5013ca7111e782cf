"""4-connected component labelling of a boolean grid, numbered as ``scipy.ndimage.label``.

Why not always ``scipy.ndimage.label``: importing any of scipy pulls in its array-API layer,
which imports most of numpy's submodules; on a small pushing problem that import cost
several times the whole search (see ``benchmarks/startup.py``).  So a process labels here,
by runs, until labelling has paid for the import: every row's runs of free cells, the
vertical contacts between runs of neighbouring rows (one vectorized pass), and a union-find
over the runs.  After :data:`SCIPY_AFTER` labellings, and on any grid larger than
:data:`SCIPY_ABOVE` cells, it goes to scipy.  Both number the components in raster order
of their first cell, as ``scipy.ndimage.label`` does, so the choice never changes a plan
(a test checks it on random grids).

Why the union-find is a plain list and not networkx's ``UnionFind``: on the 16 x 24 mazes
of ``benchmarks/vs_classical.py`` (about 60 % free) a labelling took 234 us with
networkx's (a dict per set, a call per ``union``), 51 us with the list, 15 us with
``scipy.ndimage.label``; a pushing search labels once per body position it reaches, so
the 4.5x was the difference between a small maze's search taking 0.5 s or 0.1 s.

>>> import numpy as np
>>> lab, n = label4(np.array([[1, 1, 0], [0, 0, 0], [1, 0, 1]], dtype=bool))
>>> lab.tolist(), n
([[1, 1, 0], [0, 0, 0], [2, 0, 3]], 3)
"""
from __future__ import annotations

import numpy as np

#: Grids with more cells than this are labelled by scipy.
SCIPY_ABOVE = 4096
#: After this many labellings in one process, scipy's import (about 0.15 s) has paid for
#: itself against the 36 us a labelling it saves.
SCIPY_AFTER = 4096

_calls = 0


def label4(free: np.ndarray) -> tuple[np.ndarray, int]:
    """``(labels, count)``: labels 1..count of the 4-connected components of ``free``
    (a 2-D boolean array), 0 on blocked cells."""
    global _calls
    _calls += 1
    if free.size > SCIPY_ABOVE or _calls > SCIPY_AFTER:
        from scipy import ndimage

        lab, n = ndimage.label(free, structure=_four())
        return lab, int(n)
    return _label_runs(np.asarray(free, dtype=bool))


def _four() -> np.ndarray:
    from scipy import ndimage

    return ndimage.generate_binary_structure(2, 1)


def _label_runs(free: np.ndarray) -> tuple[np.ndarray, int]:
    H, W = free.shape
    flat = free.ravel()
    # a run starts at a free cell whose left neighbour is blocked or beyond the row
    left = np.zeros_like(free)
    left[:, 1:] = free[:, :-1]
    starts = (free & ~left).ravel()
    run_of = np.cumsum(starts) - 1           # run index of every cell (valid where free)
    nruns = int(starts.sum())
    if nruns == 0:
        return np.zeros((H, W), dtype=np.int32), 0
    # vertical contacts: a free cell over a free cell joins their runs.  The root of a set
    # is always its smallest run (union keeps the smaller root), so numbering roots in run
    # order numbers components by their first cell in raster order, as scipy does.
    parent = list(range(nruns))
    both = np.zeros_like(free)
    both[1:] = free[1:] & free[:-1]
    below = np.flatnonzero(both.ravel())
    if below.size:
        for a, b in set(zip(run_of[below].tolist(), run_of[below - W].tolist())):
            while parent[a] != a:
                parent[a] = a = parent[parent[a]]
            while parent[b] != b:
                parent[b] = b = parent[parent[b]]
            if a < b:
                parent[b] = a
            elif b < a:
                parent[a] = b
    label_of_run = [0] * nruns
    count = 0
    for r in range(nruns):
        root = r
        while parent[root] != root:
            root = parent[root]
        if root == r:
            count += 1
            label_of_run[r] = count
        else:
            label_of_run[r] = label_of_run[root]
    labels = np.array(label_of_run, dtype=np.int32)
    out = np.where(flat, labels[np.maximum(run_of, 0)], 0).astype(np.int32)
    return out.reshape(H, W), count
