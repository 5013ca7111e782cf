"""Where the package writes its own small algorithm, it equals the library's on every
input hypothesis draws: the small-grid labellers against ``scipy.ndimage.label`` (the same
numbering, so the choice never changes a plan), the pushing spaces' shortcut for a body
that cuts no region against labelling in full, the bipartite test against brute force."""
from __future__ import annotations

import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st

from rearrange.geometry import label as label_module
from rearrange.geometry.label import (SCIPY_ABOVE, BlockedRegions, _label_runs, label4,
                                      label_cells)
from rearrange.solver.push.matching import matchable


@st.composite
def grids(draw, max_side=12):
    h, w = draw(st.integers(1, max_side)), draw(st.integers(1, max_side))
    cells = draw(st.lists(st.booleans(), min_size=h * w, max_size=h * w))
    return np.array(cells, dtype=bool).reshape(h, w)


@settings(max_examples=300, deadline=None)
@given(grids())
def test_small_grid_labels_equal_scipy(free):
    from scipy import ndimage

    want, n = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    got, m = _label_runs(free)
    assert m == n and (got == want).all()


@settings(max_examples=300, deadline=None)
@given(grids())
def test_flat_labels_equal_scipy(free):
    from scipy import ndimage

    want, n = ndimage.label(free, structure=ndimage.generate_binary_structure(2, 1))
    got, m = label_cells(free.tobytes(), *free.shape)
    assert m == n and got == want.ravel().tolist()


@st.composite
def placements(draw):
    """A grid, a body (a polyomino, or any set of cells: the shortcut must decline what it
    cannot decide) and the anchors to block it at."""
    if draw(st.booleans()):
        free = draw(grids(max_side=9))
    else:   # open rooms with a few walls: where most placements cut nothing
        H, W = draw(st.integers(1, 9)), draw(st.integers(1, 9))
        free = np.ones(H * W, dtype=bool)
        free[draw(st.lists(st.integers(0, H * W - 1), max_size=H * W // 3))] = False
        free = free.reshape(H, W)
    H, W = free.shape
    shape = draw(st.sets(st.tuples(st.integers(0, 2), st.integers(0, 2)), min_size=1,
                         max_size=4))
    anchors = draw(st.lists(st.integers(0, H * W - 1), min_size=1, max_size=8))
    return free, shape, anchors


@settings(max_examples=300, deadline=None)
@given(placements())
def test_regions_of_a_placement_equal_labelling_in_full(case):
    free, shape, anchors = case
    H, W = free.shape

    def cells_of(a):
        r, c = divmod(a, W)
        return [(r + dr) * W + c + dc for dr, dc in shape if r + dr < H and c + dc < W]

    regions = BlockedRegions(free, H, W, cells_of=cells_of)
    for a in anchors:
        blocked = free.ravel().copy()
        blocked[cells_of(a)] = False
        want = label_cells(blocked.tobytes(), H, W)[0]
        assert list(regions.at(a)) == want


def test_large_grids_go_to_scipy_with_the_same_numbering():
    rng = np.random.default_rng(0)
    free = rng.random((80, 80)) < 0.6
    assert free.size > SCIPY_ABOVE
    assert (label4(free)[0] == _label_runs(free)[0]).all()


def test_long_runs_go_to_scipy_with_the_same_numbering(monkeypatch):
    free = np.random.default_rng(1).random((16, 24)) < 0.6
    runs = _label_runs(free)
    monkeypatch.setattr(label_module, "_calls", label_module.SCIPY_AFTER)
    got = label4(free)
    assert label_module._calls > label_module.SCIPY_AFTER
    assert got[1] == runs[1] and (got[0] == runs[0]).all() and got[0].dtype == runs[0].dtype


@settings(max_examples=200, deadline=None)
@given(st.dictionaries(st.integers(0, 4), st.sets(st.integers(10, 14), max_size=4),
                       max_size=5),
       st.sets(st.integers(10, 14)))
def test_matchable_equals_brute_force(adj, goals):
    bodies = sorted(adj)
    usable = sorted(goals)
    brute = any(all(g in adj[b] for b, g in zip(bodies, perm))
                for perm in itertools.permutations(usable, len(bodies))) \
        if len(bodies) <= len(usable) else False
    assert matchable(adj, goals) == brute
