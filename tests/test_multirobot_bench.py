"""Smoke test of benchmarks/multirobot.py (two tiny worlds; the full sweep is not a test)."""
import importlib.util
import json
import os

PATH = os.path.join(os.path.dirname(__file__), "..", "benchmarks", "multirobot.py")


def test_benchmark_quick(tmp_path):
    spec = importlib.util.spec_from_file_location("bench_multirobot", PATH)
    mod = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(mod)
    out = tmp_path / "r.json"
    assert mod.main(["--quick", "--out", str(out)]) == 0
    rows = json.loads(out.read_text())["rows"]
    assert rows and all(r["agree"] is not False for r in rows)
