"""Smoke tests of the push benchmark scripts on one tiny problem each (the real runs are
made by hand; see benchmarks/README.md)."""
from __future__ import annotations

import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
LEVELS = ROOT.parent / "shared" / "data" / "sokoban" / "Microban.xsb"


def run(*args, timeout=240):
    r = subprocess.run([sys.executable, *map(str, args)], capture_output=True, text=True,
                       timeout=timeout, cwd=ROOT)
    assert r.returncode == 0, r.stderr[-2000:]
    return r.stdout


def test_paper_tables_smoke(tmp_path):
    out = run("benchmarks/paper_tables.py", "--per-size", 1, "--sizes", "3-3", "--out",
              tmp_path, "--quiet", "--time-limit", 20)
    md = (tmp_path / "paper_tables.md").read_text()
    assert "Table II" in md and "Table IV" in md and "| Number of movables | 3 |" in md
    assert (tmp_path / "paper_tables.csv").read_text().count("\n") == 2
    assert "Table III" in out


def test_scale_smoke(tmp_path):
    run("benchmarks/scale.py", "--sizes", 10, "--per-size", 1, "--family", "open", "--out",
        tmp_path)
    md = (tmp_path / "scale_open.md").read_text()
    assert "| 10 | 16x24 |" in md


def test_sokoban_smoke(tmp_path):
    if not LEVELS.exists():
        import pytest

        pytest.skip("shared Sokoban data not present")
    out = run("benchmarks/sokoban.py", LEVELS, "--first", 2, "--time-limit", 5, "--out",
              tmp_path)
    assert "| unlabelled | 2 |" in (tmp_path / "sokoban_microban.md").read_text()
    assert "boxes=" in out


def test_sokoban_orders_smoke(tmp_path):
    if not LEVELS.exists():
        import pytest

        pytest.skip("shared Sokoban data not present")
    out = run("benchmarks/sokoban_orders.py", "--levels", "I#1,I#2", "--weights",
              "novelty,fess", "--max-states", 5000, "--data", LEVELS.parent, "--out", tmp_path)
    md = (tmp_path / "sokoban_orders.md").read_text()
    assert "| novelty | 2/2 |" in md and "| fess | 2/2 |" in md and "INVALID" not in md
    assert "| I#1 | 2 |" in out


def test_push_small_smoke(tmp_path):
    """This tree against itself on one 3-movable maze: both solve it, with the same plan
    (the table marks a plan the checker refuses)."""
    run("benchmarks/push_small.py", "--before", ROOT, "--movables", 3, "--per-size", 1,
        "--out", tmp_path / "push_small")
    md = (tmp_path / "push_small.md").read_text()
    row = next(line for line in md.splitlines() if line.startswith("| maze_n03_s0_000 |"))
    assert row.count("solved") == 2 and "INVALID" not in row
    import json

    runs = json.loads((tmp_path / "push_small.json").read_text())[0]["runs"]
    assert runs["before"][0]["valid"] and runs["after"][0]["valid"]
    assert runs["before"][0]["moves"] == runs["after"][0]["moves"]
