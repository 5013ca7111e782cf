"""Shared fixtures of the pebble tests: the tiny shelf and its roadmap, built once per test
session in a temporary cache directory."""
from __future__ import annotations

from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TINY = ROOT / "instances" / "pebble" / "tiny.json"


@pytest.fixture(scope="session")
def tiny_world():
    import rearrange

    return rearrange.load(TINY)


@pytest.fixture(scope="session")
def pebble_cache(tmp_path_factory):
    return tmp_path_factory.mktemp("pebble-cache")


@pytest.fixture(scope="session")
def tiny_roadmap(tiny_world, pebble_cache):
    from rearrange.solver.pebble.cache import roadmap_for

    return roadmap_for(tiny_world, pebble_cache)[0]


@pytest.fixture(scope="session")
def tiny_search(tiny_roadmap):
    from rearrange.solver.pebble.mcp import ConflictSearch

    return ConflictSearch(tiny_roadmap)
