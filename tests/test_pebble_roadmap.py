"""The manipulation roadmap, its conflict tables and cache, and minimum-conflict paths
(against brute force)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from test_pebble_fixtures import TINY, pebble_cache, tiny_roadmap, tiny_search, tiny_world  # noqa: F401
from rearrange.solver.pebble.roadmap import GRASP, SWITCH, TRANSFER, TRANSIT, check_edges


def test_roadmap_structure(tiny_world, tiny_roadmap):
    rm = tiny_roadmap
    assert rm.mode[rm.safe] == TRANSIT and np.allclose(rm.q[rm.safe], tiny_world.safe)
    # every transition state is a transit/transfer pair with one configuration
    for u, v in rm.edges[rm.kind == SWITCH]:
        assert {rm.mode[u], rm.mode[v]} == {TRANSIT, TRANSFER}
        assert np.allclose(rm.q[u], rm.q[v]) and rm.pose[u] == rm.pose[v] >= 0
    # move edges stay within one subset
    mv = rm.edges[rm.kind != SWITCH]
    assert (rm.mode[mv[:, 0]] == rm.mode[mv[:, 1]]).all()
    # the q_s row of the conflict table is empty: q_s is clear of every stable pose
    assert not tiny_world.pose_hits(rm.q[rm.safe], held=False).any()


def test_roadmap_connects_safe_to_every_pose(tiny_world, tiny_search):
    """From q_s the transit subset reaches a grasp of every stable pose, and every pose can be
    picked and placed somewhere with the shelf otherwise empty."""
    from scipy.sparse import coo_matrix
    from scipy.sparse.csgraph import connected_components

    rm = tiny_search.rm
    e = rm.edges[tiny_search.transit_e]
    g = coo_matrix((np.ones(len(e)), (e[:, 0], e[:, 1])), shape=(len(rm.q),) * 2)
    _, comp = connected_components(g, directed=False)
    for p in range(len(tiny_world.poses)):
        grasps = rm.grasp_vertices(p, TRANSIT)
        assert len(grasps) and (comp[grasps] == comp[rm.safe]).any(), p
    from rearrange.solver.pebble.reach import reachable_poses

    assert reachable_poses(tiny_search) == list(range(len(tiny_world.poses)))


def test_conflict_table_matches_recheck(tiny_world, tiny_roadmap):
    """Re-checking a sample of edges reproduces validity and the conflict sets."""
    rm = tiny_roadmap
    idx = np.flatnonzero(rm.kind != SWITCH)[::37]
    ok, hits = check_edges(tiny_world, rm.q, rm.mode, [tuple(rm.edges[i]) for i in idx])
    assert ok.all()
    assert (hits == rm.hits[idx]).all()


def test_cache_round_trip(tiny_world, tiny_roadmap, pebble_cache):
    from rearrange.solver.pebble.cache import cache_path, load_roadmap, roadmap_for, save_roadmap

    path = cache_path(tiny_world, pebble_cache)
    assert path.exists()
    back = load_roadmap(path)
    for k, v in tiny_roadmap.arrays().items():
        assert np.array_equal(getattr(back, k), v), k
    again, cached = roadmap_for(tiny_world, pebble_cache)
    assert cached and again.key == tiny_world.key
    other = path.with_name("copy.npz")
    save_roadmap(back, other)
    assert np.array_equal(load_roadmap(other).hits, tiny_roadmap.hits)


def _brute_min_conflicts(search, p, p2, others):
    """Smallest S of `others` such that some path avoids every pose of others - S."""
    for size in range(len(others) + 1):
        for s in itertools.combinations(sorted(others), size):
            if search.free_path(p, p2, set(others) - set(s)) is not None:
                return size
    return None


def _conflicts_of(search, path, others):
    """Recompute a path's conflict set from the roadmap's table (and check its legality)."""
    rm = search.rm
    edge = {}
    for e, (u, v) in enumerate(rm.edges):
        edge[(int(u), int(v))] = edge[(int(v), int(u))] = e
    out = set()
    for seg, forbid in ((path.reach, path.pick), (path.transfer, None), (path.retract, path.place)):
        for u, v in zip(seg[:-1], seg[1:]):
            hit = set(np.flatnonzero(rm.hits[edge[(u, v)]]))
            assert forbid not in hit
            out |= hit & set(others)
    assert rm.pose[path.reach[-1]] == path.pick and rm.role[path.reach[-1]] == GRASP
    assert rm.pose[path.retract[0]] == path.place
    assert path.reach[0] == path.retract[-1] == rm.safe
    return out


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_minimum_conflict_path_is_minimum(tiny_world, tiny_search, data):
    P = len(tiny_world.poses)
    p, p2 = data.draw(st.lists(st.integers(0, P - 1), min_size=2, max_size=2, unique=True))
    others = data.draw(st.sets(st.integers(0, P - 1).filter(lambda x: x not in (p, p2)),
                               max_size=5))
    path = tiny_search.minimum_conflict_path(p, p2, others)
    best = _brute_min_conflicts(tiny_search, p, p2, others)
    if best is None:
        assert path is None
        return
    assert path is not None and len(path.conflicts) == best
    assert _conflicts_of(tiny_search, path, others) == set(path.conflicts)
    rev = path.reversed()
    assert rev.pick == p2 and rev.place == p


@pytest.mark.parametrize("name", ["shelf20", "cavity30"])
def test_bundled_worlds_load(name):
    import rearrange

    w = rearrange.load(TINY.parent / f"{name}.json")
    assert len(w.poses) == {"shelf20": 20, "cavity30": 30}[name]


@settings(max_examples=40, deadline=None)
@given(st.data())
def test_contracted_label_setting_is_exact(tiny_world, tiny_search, data):
    """The exact search itself (without the greedy shortcut) against brute force."""
    P = len(tiny_world.poses)
    p, p2 = data.draw(st.lists(st.integers(0, P - 1), min_size=2, max_size=2, unique=True))
    others = sorted(data.draw(st.sets(st.integers(0, P - 1).filter(lambda x: x not in (p, p2)),
                                      max_size=6)))
    best = _brute_min_conflicts(tiny_search, p, p2, others)
    found = tiny_search._min_conflict_set(p, p2, others, bound=len(others) + 1)
    if best is None:
        assert found is None
    else:
        assert found is not None and len(found) == best
        assert tiny_search.free_path(p, p2, set(others) - found) is not None


@settings(max_examples=60, deadline=None)
@given(st.data())
def test_bounded_minimum_conflict_path_is_minimum_below_its_bound(tiny_world, tiny_search, data):
    """With a bound (CREATE_RPG's blank count), the path has the fewest conflicts whenever
    that least number is below the bound, and there is none otherwise: both bounded searches
    (sets tried one by one for small bounds, the per-RPG contracted graph beyond) against
    brute force."""
    P = len(tiny_world.poses)
    p, p2 = data.draw(st.lists(st.integers(0, P - 1), min_size=2, max_size=2, unique=True))
    others = data.draw(st.sets(st.integers(0, P - 1).filter(lambda x: x not in (p, p2)),
                               max_size=6))
    bound = data.draw(st.integers(1, 6))
    best = _brute_min_conflicts(tiny_search, p, p2, others)
    path = tiny_search.minimum_conflict_path(p, p2, others, bound)
    if best is None or best >= bound:
        assert path is None
        return
    assert path is not None and len(path.conflicts) == best
    assert _conflicts_of(tiny_search, path, others) == set(path.conflicts)
    found = tiny_search.rpg_conflicts(set(others) | {p, p2}).smallest(p, p2, bound)
    assert found is not None and len(found) == best
    assert tiny_search.free_path(p, p2, set(others) - found) is not None
