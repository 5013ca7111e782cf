"""A small push solve imports only what it needs: ``rearrange solve`` of a small maze, in a
fresh process, loads no numpy, networkx, scipy, OR-Tools, PySAT, matplotlib, shapely or
jsonschema (each costs 0.05-0.3 s of start-up, more than such a solve's search; see
``benchmarks/startup.py``), nor fastjsonschema: the instance's schema check ships
compiled (``rearrange.io.compile_schemas``).  It imports no third-party package at all."""
from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
#: What a small grid-push solve may import beyond the standard library.
ALLOWED: set[str] = set()

CHILD = r"""
import json, sys
before = set(sys.modules)   # after site: what the interpreter's environment loads anyway
from rearrange.cli import main
code = main(sys.argv[1:])
new = {m.split(".")[0] for m in set(sys.modules) - before}
print(json.dumps({"code": code, "new": sorted(new - set(sys.stdlib_module_names))}))
"""


def _imports(args, cwd) -> tuple[int, set]:
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    out = subprocess.run([sys.executable, "-c", CHILD, *map(str, args)], cwd=cwd, env=env,
                         capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    got = json.loads(out.stdout.strip().splitlines()[-1])
    return got["code"], set(got["new"]) - {"rearrange"}


@pytest.fixture(scope="module")
def mazes(tmp_path_factory):
    """Small mazes of the start-up benchmark's family (16 x 24, 3-4 movables)."""
    from rearrange.geometry.maze import FAMILIES, MazeSpec
    from rearrange.io.grid_push import to_dict
    from rearrange.solver.push.generate import generate_maze

    d = tmp_path_factory.mktemp("mazes")
    paths = []
    for n in (3, 4):
        spec = MazeSpec(rows=16, cols=24, movables=n, **FAMILIES["maze"])
        for k, world in enumerate(generate_maze(spec, 2, 0)):
            p = d / f"maze_{n}_{k}.json"
            p.write_text(json.dumps(to_dict(world)))
            paths.append(p)
    return paths


def test_small_push_solves_import_no_heavy_package(mazes, tmp_path):
    for p in mazes:
        code, new = _imports(["solve", p, "--quiet", "--time-limit", "60",
                              "--out", tmp_path / "plan.json"], tmp_path)
        assert code == 0, p
        assert new <= ALLOWED, f"{p.name}: a small solve imported {sorted(new - ALLOWED)}"
        from rearrange.io.plans import load_plan

        # the plan it wrote is replayed by the independent checker
        import rearrange

        inst = rearrange.load(p)
        assert rearrange.check(inst, load_plan(tmp_path / "plan.json", inst.kind))


def test_instance_files_solve_without_heavy_packages(tmp_path):
    """The small shipped push instances that ELPLAN solves (perturbations included)."""
    import rearrange
    from rearrange.io.plans import load_plan

    for name in ("p1_flat.json", "p2_linear.json", "p4_eps_linear.json"):
        path = ROOT / "instances" / "push" / name
        code, new = _imports(["solve", path, "--quiet", "--out", tmp_path / "plan.json"],
                             tmp_path)
        assert code == 0, name
        assert new <= ALLOWED, f"{name}: imported {sorted(new - ALLOWED)}"
        inst = rearrange.load(path)
        assert rearrange.check(inst, load_plan(tmp_path / "plan.json", inst.kind)), name


def test_command_table_names_the_module_of_every_command():
    """``cli.COMMANDS`` (which module a command line needs) is what the modules
    register, and a parser built for one command parses it as the whole parser does."""
    import argparse
    import importlib

    from rearrange import cli

    registered = {}
    for m in cli.COMMAND_MODULES:
        sub = argparse.ArgumentParser().add_subparsers()
        importlib.import_module(m).register(sub, [])
        registered.update({name: m for name in sub.choices})
    assert registered == cli.COMMANDS
    argv = ["solve", "x.json", "--method", "astar", "--max-states", "10", "--quiet"]
    assert vars(cli.build_parser("solve").parse_args(argv)) == \
        vars(cli.build_parser().parse_args(argv))
