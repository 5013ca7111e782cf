"""The RPG reach table (rpg_reach.py) against the sparse labelling it replaces: every set of
empty poses, every vertex; and the bounded minimum-conflict search built on it against the
one that labels each blocking set."""
import itertools

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from test_pebble_fixtures import (  # noqa: F401
    TINY,
    pebble_cache,
    tiny_roadmap,
    tiny_search,
    tiny_world,
)

from rearrange.solver.pebble.mcp import mask_of
from rearrange.solver.pebble.roadmap import TRANSIT
from rearrange.solver.pebble.rpg_reach import ReachTable


def _pose_set(data, P, least=2):
    return sorted(data.draw(st.sets(st.integers(0, P - 1), min_size=least, max_size=P)))


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_reach_table_matches_labelling_for_every_empty_set(tiny_world, tiny_search, data):
    P = len(tiny_world.poses)
    poses = _pose_set(data, P, least=1)
    size = data.draw(st.integers(0, min(3, len(poses))))
    table = ReachTable(tiny_search, poses, size)
    transit = np.flatnonzero(tiny_search.rm.mode == TRANSIT)
    for s in range(size + 1):
        for empty in itertools.combinations(poses, s):
            blocked = mask_of(set(poses) - set(empty))
            truth = tiny_search._transit_reach(blocked)
            bit = table.bit(empty)
            got = np.array([table.under(v) >> bit & 1 for v in transit], dtype=bool)
            assert np.array_equal(got, truth[transit]), (poses, empty)


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_small_conflict_sets_match_labelling(tiny_world, tiny_search, data):
    """Same answer (the same set: the first smallest in combinations order) as trying each
    set with one connectivity labelling per blocking set; and the free-path pre-test never
    rejects a pair that has a free path."""
    P = len(tiny_world.poses)
    poses = _pose_set(data, P)
    p, p2 = data.draw(st.lists(st.sampled_from(poses), min_size=2, max_size=2, unique=True))
    others = sorted(set(poses) - {p, p2})
    bound = data.draw(st.integers(1, 4))
    got = tiny_search._small_conflict_set(p, p2, others, bound)
    want = tiny_search._small_conflict_set_by_labelling(p, p2, others, bound)
    assert got == want
    table = tiny_search.rpg_reach(poses, max(1, bound))
    if tiny_search.free_path(p, p2, others) is not None:
        assert tiny_search.maybe_free(table, p, p2)
