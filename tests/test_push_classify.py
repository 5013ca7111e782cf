"""``rearrange classify`` under a budget: a default time limit (so it cannot run unbounded),
one budget shared by its stages, and a limit that runs out gives a status, not a crash."""
from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

import pytest

import rearrange
from rearrange.solver.push.classify import DEFAULT_TIME_LIMIT, classify

ROOT = Path(__file__).resolve().parents[1]
INSTANCES = sorted((ROOT / "instances" / "push").glob("*.json"))


def run(*args):
    return subprocess.run([sys.executable, "-m", "rearrange", *map(str, args)],
                          capture_output=True, text=True, cwd=ROOT, timeout=120)


@pytest.mark.parametrize("path", INSTANCES, ids=lambda p: p.stem)
def test_a_spent_budget_gives_limit_statuses(path):
    out = classify(rearrange.load(path), time_limit=1e-6)
    json.dumps(out)  # what --json prints
    if out["status"] == "infeasible":  # a test before any search needs no budget
        assert out["class"] == "infeasible" and out["linear"] is False
        assert "even with no other body present" in out["evidence"][0]
        return
    assert out["status"] == "limit"
    assert out["class"] == "not shown" and out["linear"] is None and out["beta"] is None
    assert any("budget" in e or "time limit" in e for e in out["evidence"])


def test_cli_tiny_limit_prints_the_status_and_exits_1():
    path = ROOT / "instances" / "push" / "p5_eps_linear.json"
    r = run("classify", path, "--time-limit", "1e-6")
    assert r.returncode == 1 and r.stderr == ""
    lines = r.stdout.splitlines()
    assert lines[:2] == ["class: not shown",
                         "status: limit (the 1e-06 s budget ran out; see --time-limit)"]
    assert "linear: undecided" in lines
    assert "beta (IPG out-degree): not computed (time limit)" in lines
    r = run("classify", path, "--time-limit", "1e-6", "--json")
    assert r.returncode == 1 and json.loads(r.stdout)["status"] == "limit"


def test_default_limit_is_used_and_documented(monkeypatch):
    import inspect

    from rearrange.cli import build_parser, main
    from rearrange.solver.push import classify as module

    assert DEFAULT_TIME_LIMIT == inspect.signature(classify).parameters["time_limit"].default
    args = build_parser().parse_args(["classify", "x.json"])
    assert args.time_limit == DEFAULT_TIME_LIMIT
    helptext = run("classify", "--help").stdout
    assert f"(default {DEFAULT_TIME_LIMIT:g})" in " ".join(helptext.split())
    seen = {}

    def spy(world, **kw):  # the CLI hands the default down when no --time-limit is given
        seen.update(kw)
        return {"class": "flat", "status": "solved", "evidence": [], "linear": True,
                "mpg_edges": 0, "beta": {}, "perturbations": []}

    monkeypatch.setattr(module, "classify", spy)
    assert main(["classify", str(ROOT / "instances" / "push" / "p1_flat.json")]) == 0
    assert seen["budget"].time_limit == DEFAULT_TIME_LIMIT


def test_within_the_default_limit_a_bundled_instance_is_classified():
    out = classify(rearrange.load(ROOT / "instances" / "push" / "p5_eps_linear.json"))
    assert out["status"] == "solved" and out["class"] == "ε-linear"
    assert out["linear"] is False and out["beta"] == {"A": 1, "B": 1, "C": 1, "D": 1}
