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
