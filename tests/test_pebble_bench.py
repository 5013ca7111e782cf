"""Smoke test of the benchmark scripts on the tiny shelf (not a timing test)."""
from __future__ import annotations

import importlib.util
import json

from test_pebble_fixtures import ROOT, TINY, pebble_cache  # noqa: F401


def _module(name):
    spec = importlib.util.spec_from_file_location(name, ROOT / "benchmarks" / f"{name}.py")
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    return mod


def test_benchmark_smoke(tmp_path, pebble_cache, monkeypatch):
    monkeypatch.setenv("REARRANGE_CACHE", str(pebble_cache))
    bench = _module("pebble")
    bench.main(["--grid-file", str(TINY), "--k", "2", "--b", "2", "--trials", "1",
                "--time-limit", "30", "--skip", "nonmonotone", "--out", str(tmp_path)])
    res = json.loads((tmp_path / "pebble.json").read_text())
    grid = res["grid"]["k=2 b=2"]
    assert grid["success"] == 1.0 and grid["all_valid"]
    base = res["baseline"]["grid k=2"]
    assert base["search"]["status"] == "optimal" and base["search"]["valid"]
    assert (tmp_path / "pebble.md").read_text().startswith("Command:")
    assert (tmp_path / "pebble.png").stat().st_size > 1000


def test_the_wide_grid_world_poses_k_12_and_16():
    """k > 8 runs on grid_wide.json: its trials draw k non-overlapping starts, fill the grid
    from the back row, and share the instance file's pose set (so one cached roadmap serves
    every trial); at most 24 objects fit, so k = 16 leaves room for the paper's b <= 4."""
    import rearrange
    from rearrange.io.pebble import load_pebble
    from rearrange.solver.pebble.choose import most_objects

    bench = _module("pebble")
    assert bench.planar_grid_file(8) == "grid.json"
    assert bench.planar_grid_file(12) == bench.planar_grid_file(16) == "grid_wide.json"
    base = rearrange.load(ROOT / "instances/pebble/grid_wide.json")
    assert len(base.poses) == 48 and len(base.data["grid"]) == 24
    assert most_objects(base.pose_overlap, range(len(base.poses))) == 24
    for k in (12, 16):
        w = load_pebble(bench.grid_data(k, 0, base), f"k={k}")
        assert w.key == base.key and w.k == k
        assert [list(w.poses[i]) for i in w.goal] == sorted(base.data["grid"][:k])
        assert not any(w.pose_overlap[i, j] for i in w.start for j in w.start if i != j)
