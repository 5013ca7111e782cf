"""Shared fixtures of the pebble tests: the tiny shelf and its roadmap, built once per test
run in a temporary cache directory (the module is imported once, so the caches below are
shared by every test module that imports these fixtures)."""
from __future__ import annotations

import atexit
import functools
import shutil
import tempfile
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parent.parent
TINY = ROOT / "instances" / "pebble" / "tiny.json"


@functools.lru_cache(maxsize=None)
def _cache_dir() -> Path:
    path = Path(tempfile.mkdtemp(prefix="pebble-cache-"))
    atexit.register(shutil.rmtree, path, True)
    return path


@functools.lru_cache(maxsize=None)
def _world():
    import rearrange

    return rearrange.load(TINY)


@functools.lru_cache(maxsize=None)
def _roadmap():
    from rearrange.solver.pebble.cache import roadmap_for

    return roadmap_for(_world(), _cache_dir())[0]


@functools.lru_cache(maxsize=None)
def _search():
    from rearrange.solver.pebble.mcp import ConflictSearch

    return ConflictSearch(_roadmap())


@pytest.fixture(scope="session")
def tiny_world():
    return _world()


@pytest.fixture(scope="session")
def pebble_cache():
    return _cache_dir()


@pytest.fixture(scope="session")
def tiny_roadmap():
    return _roadmap()


@pytest.fixture(scope="session")
def tiny_search():
    return _search()
