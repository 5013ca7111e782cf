"""The roadmap cache: ``<cache>/pebble/roadmap-<key>.npz``, keyed by a hash of the world and
of the roadmap parameters, so that online planning loads R instead of rebuilding it.

The cache directory is ``$REARRANGE_CACHE`` if set, else ``.cache`` in the current directory
(gitignored).  Files are written atomically; a file that cannot be read is rebuilt.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from rearrange.solver.pebble.roadmap import Roadmap, build_roadmap

FORMAT = 2          # bump when the roadmap's construction changes


def roadmap_params(world) -> dict:
    r = dict(world.roadmap)
    return {"transit_samples": int(r.get("transit_samples", 120)),
            "transfer_samples": int(r.get("transfer_samples", 120)),
            "seed": int(r.get("seed", 0))}


def cache_path(world, cache_dir=None) -> Path:
    base = Path(cache_dir or os.environ.get("REARRANGE_CACHE") or ".cache")
    params = roadmap_params(world)
    tag = f"{world.key}-{FORMAT}-{sorted(params.items())}"
    key = hashlib.sha256(tag.encode()).hexdigest()[:20]
    return base / "pebble" / f"roadmap-{key}.npz"


def save_roadmap(rm: Roadmap, path) -> None:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    tmp = path.with_name(f".{path.name}.{os.getpid()}.tmp.npz")
    np.savez_compressed(tmp, key=np.array(rm.key), build_time=np.array(rm.build_time),
                        hits=np.packbits(rm.hits, axis=1), n_poses=np.array(rm.hits.shape[1]),
                        **{k: v for k, v in rm.arrays().items() if k != "hits"})
    os.replace(tmp, path)


def load_roadmap(path) -> Roadmap:
    with np.load(path) as z:
        hits = np.unpackbits(z["hits"], axis=1, count=int(z["n_poses"])).astype(bool)
        return Roadmap(z["q"], z["mode"], z["role"], z["pose"], z["edges"], z["kind"],
                       z["length"], hits, key=str(z["key"]), build_time=float(z["build_time"]))


def roadmap_for(world, cache_dir=None, use_cache: bool = True, progress=None, budget=None):
    """The world's roadmap, from the cache when it is there: ``(roadmap, cached: bool)``."""
    path = cache_path(world, cache_dir)
    if use_cache and path.exists():
        try:
            rm = load_roadmap(path)
            if rm.key == world.key:
                return rm, True
        except (OSError, ValueError, KeyError):
            pass                       # a damaged cache file is rebuilt below
    rm = build_roadmap(world, progress=progress, budget=budget, **roadmap_params(world))
    if use_cache:
        save_roadmap(rm, path)
    return rm, False
