"""4-connected component labelling of a boolean grid, numbered as ``scipy.ndimage.label``.

Why not always ``scipy.ndimage.label``: importing any of scipy pulls in its array-API layer,
which imports most of numpy's submodules; on a small pushing problem that import cost
several times the whole search (see ``benchmarks/startup.py``).  Small grids are labelled
here by runs: every row's runs of free cells, the vertical contacts between runs of
neighbouring rows (one vectorized pass), and a union-find over the runs (networkx's
``UnionFind``).  Larger grids, where the labelling itself dominates and the import is
paid once, go to scipy.  Both number the components in raster order of their first cell,
as ``scipy.ndimage.label`` does, so the choice never changes a plan (a test checks it on
random grids).

>>> import numpy as np
>>> lab, n = label4(np.array([[1, 1, 0], [0, 0, 0], [1, 0, 1]], dtype=bool))
>>> lab.tolist(), n
([[1, 1, 0], [0, 0, 0], [2, 0, 3]], 3)
"""
from __future__ import annotations

import numpy as np

#: Grids with more cells than this are labelled by scipy.
SCIPY_ABOVE = 4096


def label4(free: np.ndarray) -> tuple[np.ndarray, int]:
    """``(labels, count)``: labels 1..count of the 4-connected components of ``free``
    (a 2-D boolean array), 0 on blocked cells."""
    if free.size > SCIPY_ABOVE:
        from scipy import ndimage

        lab, n = ndimage.label(free, structure=_four())
        return lab, int(n)
    return _label_runs(np.asarray(free, dtype=bool))


def _four():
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
    from networkx.utils import UnionFind

    runs = UnionFind(range(nruns))
    # vertical contacts: a free cell over a free cell joins their runs
    both = np.zeros_like(free)
    both[1:] = free[1:] & free[:-1]
    below = np.flatnonzero(both.ravel())
    if below.size:
        keys = np.unique(run_of[below] * nruns + run_of[below - W])
        for key in keys.tolist():
            runs.union(*divmod(key, nruns))
    # runs are in raster order: numbering each component when its first run is met
    # numbers components by their first cell
    label_of_run = np.zeros(nruns, dtype=np.int32)
    seen: dict[int, int] = {}
    for r in range(nruns):
        label_of_run[r] = seen.setdefault(runs[r], len(seen) + 1)
    count = len(seen)
    out = np.where(flat, label_of_run[np.maximum(run_of, 0)], 0).astype(np.int32)
    return out.reshape(H, W), count
