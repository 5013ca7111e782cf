"""Detours of the growth (Sec. IV-A's minimum-conflict paths put to work between the trees):
the blockers of a move against a brute force over the sets of poses to empty, and every step
of a detour a single conflict-free move (the RPG built around it then holds that move as a
free edge)."""
from __future__ import annotations

import itertools

import numpy as np
import pytest
from hypothesis import assume, given, settings
from hypothesis import strategies as st
from test_pebble_fixtures import pebble_cache, tiny_roadmap, tiny_search, tiny_world  # noqa: F401

from rearrange.solver.pebble.mcp import mask_of


def _hg(world, search):
    from rearrange.solver.pebble.hypergraph import HyperGraph

    return HyperGraph(search, world.pose_overlap, world.k)


def _arrangement(world, data, least=1):
    """A drawn set of poses no two of which overlap (as every arrangement)."""
    P = len(world.poses)
    arr = data.draw(st.lists(st.integers(0, P - 1), min_size=least, max_size=6, unique=True))
    assume(not any(world.pose_overlap[a, b] for a, b in itertools.combinations(arr, 2)))
    return tuple(sorted(arr))


@settings(max_examples=150, deadline=None)
@given(st.data())
def test_blockers_against_brute_force(tiny_world, tiny_search, data):
    """The blockers of ``p -> z`` are the poses overlapping ``z`` and a smallest set of other
    poses whose emptying frees the move (below the bound), or None when no such set exists;
    the path they come with touches no pose left standing."""
    from rearrange.solver.pebble.detour import BOUND, blockers

    arr = _arrangement(tiny_world, data)
    P = len(tiny_world.poses)
    p = data.draw(st.sampled_from(arr))
    z = data.draw(st.sampled_from([q for q in range(P) if q not in arr] or [None]))
    assume(z is not None)
    rest = set(arr) - {p}
    over = {q for q in rest if tiny_world.pose_overlap[z, q]}
    others = sorted(rest - over)
    brute = next((set(s) for n in range(BOUND) for s in itertools.combinations(others, n)
                  if tiny_search.free_path_exists(p, z, set(others) - set(s))), None)
    got = blockers(_hg(tiny_world, tiny_search), arr, p, z)
    assert (got is None) == (brute is None)
    if got is not None:
        block, touched = got
        assert block >= over and len(block) == len(over) + len(brute)
        assert tiny_search.free_path_exists(p, z, rest - block)
        assert not touched & mask_of(rest - block)


@settings(max_examples=100, deadline=None)
@given(st.data())
def test_detour_steps_are_free_moves(tiny_world, tiny_search, data):
    """Each step of a detour moves one object to a pose beside the others along a free
    path; a step that ends a stacked move makes exactly that move."""
    from rearrange.solver.pebble.detour import detour_step, start_detour

    hg = _hg(tiny_world, tiny_search)
    P = len(tiny_world.poses)
    arr = _arrangement(tiny_world, data, least=2)
    target = _arrangement(tiny_world, data)
    assume(set(target) - set(arr))
    rng = np.random.default_rng(data.draw(st.integers(0, 3)))
    stack = start_detour(hg, arr, target, rng)
    for _ in range(8):
        if not stack:
            break
        step = detour_step(hg, arr, stack, list(range(P)), set(target), rng)
        if step is None:
            break
        blank, after, left = step
        (moved,) = set(arr) - set(after)
        assert set(after) == set(arr) - {moved} | {blank} and blank not in arr
        assert not any(tiny_world.pose_overlap[blank, q] for q in set(arr) - {moved})
        assert tiny_search.free_path_exists(moved, blank, set(arr) - {moved})
        # moves taken off the stack: made already (or void) before the step, except the
        # deepest one, which the step may have made (and then pushed nothing); moves pushed:
        # the way of a blocker that could not move freely
        before = set(arr)
        old, new = [tuple(x) for x in stack], [tuple(x) for x in left]
        same = next((i for i, (x, y) in enumerate(zip(old, new)) if x != y),
                    min(len(old), len(new)))
        popped, pushed = old[same:], new[same:]
        assert all(x[0] not in before or x[1] in before for x in popped[1:])
        if popped and popped[0][0] in before and popped[0][1] not in before:
            assert not pushed and popped[0] == (moved, blank)
        arr, stack = after, left


@pytest.mark.slow
def test_crowded_trial_solved_through_gap_detours(pebble_cache, monkeypatch):  # noqa: F811
    """The k = 12 trial whose growth stalled one pose from the goal tree for 560 RPGs without
    a detour (b = 3, trial 6 of the benchmark's randomized grid on grid_wide): with the
    frontier counting selections per gap it is solved, and the plan replays valid."""
    import importlib.util

    from test_pebble_fixtures import ROOT

    import rearrange
    from rearrange.io.pebble import load_pebble

    monkeypatch.setenv("REARRANGE_CACHE", str(pebble_cache))
    spec = importlib.util.spec_from_file_location("pebble_bench", ROOT / "benchmarks" / "pebble.py")
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    base = rearrange.load(ROOT / "instances/pebble/grid_wide.json")
    world = load_pebble(bench.grid_data(12, 6, base), "grid k=12 trial=6")
    result = rearrange.solve(world, "rpg", time_limit=300, seed=6, b=3)
    assert result.status.value == "solved"
    assert bool(rearrange.check(world, result))
