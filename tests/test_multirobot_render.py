"""Rendering smoke tests: every view and the animation produce their files."""
import os

import pytest

import rearrange
from rearrange.solver.multirobot.planner import synthesize

DOORWAY = os.path.join(os.path.dirname(__file__), "..", "instances", "multirobot",
                       "doorway.json")


@pytest.mark.parametrize("view", ["tiling", "eg", "ftg"])
def test_views(tmp_path, view):
    world = rearrange.load(DOORWAY)
    out = tmp_path / f"{view}.png"
    rearrange.render(world, None, str(out), view=view)
    assert out.stat().st_size > 1000


def test_plan_picture_and_animation(tmp_path):
    world = rearrange.load(DOORWAY)
    result = synthesize(world)
    for name in ("plan.svg", "plan.gif"):
        out = tmp_path / name
        rearrange.render(world, result, str(out))
        assert out.stat().st_size > 1000
