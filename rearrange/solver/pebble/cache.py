"""The roadmap cache: ``<cache>/pebble/roadmap-<key>.npz``, keyed by a hash of the world and
of the roadmap parameters, so that online planning loads R instead of rebuilding it.

The cache directory is ``$REARRANGE_CACHE`` if set, else ``.cache`` in the current directory
(gitignored).  Files are written atomically and carry a digest of their arrays; on load the
digest and the arrays' shapes are verified against the world, and a file that cannot be read
or fails the check is deleted and rebuilt.
"""
from __future__ import annotations

import hashlib
import os
import zipfile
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
                        digest=np.array(digest(rm)),
                        hits=np.packbits(rm.hits, axis=1), n_poses=np.array(rm.hits.shape[1]),
                        **{k: v for k, v in rm.arrays().items() if k != "hits"})
    os.replace(tmp, path)


def digest(rm: Roadmap) -> str:
    """SHA-256 over the roadmap's arrays (values, dtypes and shapes)."""
    h = hashlib.sha256()
    for name, a in sorted(rm.arrays().items()):
        a = np.ascontiguousarray(a)
        h.update(f"{name}:{a.dtype.str}:{a.shape}".encode())
        h.update(a.tobytes())
    return h.hexdigest()


def load_roadmap(path) -> Roadmap:
    with np.load(path) as z:
        hits = np.unpackbits(z["hits"], axis=1, count=int(z["n_poses"])).astype(bool)
        rm = Roadmap(z["q"], z["mode"], z["role"], z["pose"], z["edges"], z["kind"],
                     z["length"], hits, key=str(z["key"]), build_time=float(z["build_time"]))
        stored = str(z["digest"]) if "digest" in z.files else None
    if stored is not None and stored != digest(rm):
        raise ValueError("roadmap cache digest mismatch")
    return rm


def verify(rm: Roadmap, world) -> bool:
    """The cached roadmap fits the world: its key, the number of stable poses, the arm's
    dimension (from q_s), and edges naming existing vertices."""
    V = len(rm.q)
    return (rm.key == world.key and rm.hits.shape == (len(rm.edges), len(world.pose_array))
            and rm.q.ndim == 2 and rm.q.shape[1] == len(world.safe)
            and all(len(a) == V for a in (rm.mode, rm.role, rm.pose))
            and len(rm.kind) == len(rm.edges) == len(rm.length)
            and (len(rm.edges) == 0 or (rm.edges.min() >= 0 and rm.edges.max() < V))
            and bool(np.all(np.isfinite(rm.q))))


def roadmap_for(world, cache_dir=None, use_cache: bool = True, progress=None, budget=None):
    """The world's roadmap, from the cache when it is there: ``(roadmap, cached: bool)``."""
    path = cache_path(world, cache_dir)
    if use_cache and path.exists():
        try:
            rm = load_roadmap(path)
            if verify(rm, world):
                return rm, True
        except (OSError, ValueError, KeyError, EOFError, zipfile.BadZipFile):
            pass                       # a damaged cache file is discarded and rebuilt below
        path.unlink(missing_ok=True)
    rm = build_roadmap(world, progress=progress, budget=budget, **roadmap_params(world))
    if use_cache:
        save_roadmap(rm, path)
    return rm, False
