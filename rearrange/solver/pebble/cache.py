"""The roadmap cache: ``<cache>/pebble/roadmap-<key>.npz``, keyed by a hash of the world and
of the roadmap parameters, so that online planning loads R instead of rebuilding it.

The cache directory is ``$REARRANGE_CACHE`` if set, else ``.cache`` in the current directory
(gitignored).  Files are written atomically (a unique temporary name, then a rename) and carry
a SHA-256 digest of their arrays: a file that is truncated, bit-flipped, or otherwise cannot be
read and verified is discarded and rebuilt, never trusted.
"""
from __future__ import annotations

import hashlib
import os
from pathlib import Path

import numpy as np

from rearrange.solver.pebble.roadmap import Roadmap, build_roadmap

FORMAT = 3          # bump when the roadmap's construction or the file layout changes


class DamagedCache(ValueError):
    """A cache file that cannot be read back exactly as it was written."""


def _digest(arrays: dict) -> str:
    h = hashlib.sha256()
    for name in sorted(arrays):
        a = np.ascontiguousarray(arrays[name])
        h.update(name.encode())
        h.update(str(a.dtype).encode())
        h.update(str(a.shape).encode())
        h.update(a.tobytes())
    return h.hexdigest()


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
    import tempfile

    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    arrays = {k: v for k, v in rm.arrays().items() if k != "hits"}
    arrays.update(key=np.array(rm.key), build_time=np.array(rm.build_time),
                  hits=np.packbits(rm.hits, axis=1), n_poses=np.array(rm.hits.shape[1]))
    fd, tmp = tempfile.mkstemp(dir=str(path.parent), prefix=f".{path.name}.", suffix=".tmp")
    try:
        with os.fdopen(fd, "wb") as fh:
            np.savez_compressed(fh, digest=np.array(_digest(arrays)), **arrays)
        os.replace(tmp, path)
    except BaseException:
        if os.path.exists(tmp):
            os.unlink(tmp)
        raise


#: What reading a damaged ``.npz`` raises: a bad zip directory, a short member, a bad
#: deflate stream, a header numpy cannot parse, a missing array.
_READ_ERRORS = (OSError, EOFError, ValueError, KeyError, IndexError, TypeError)


def load_roadmap(path) -> Roadmap:
    """Read and verify a cache file; :class:`DamagedCache` when it is not what was saved."""
    import zipfile
    import zlib

    try:
        with np.load(path, allow_pickle=False) as z:
            arrays = {k: z[k] for k in z.files if k != "digest"}
            digest = str(z["digest"])
    except (zipfile.BadZipFile, zlib.error, *_READ_ERRORS) as exc:
        raise DamagedCache(f"{path}: {type(exc).__name__}: {exc}") from None
    if _digest(arrays) != digest:
        raise DamagedCache(f"{path}: digest mismatch")
    try:
        hits = np.unpackbits(arrays["hits"], axis=1, count=int(arrays["n_poses"])).astype(bool)
        return Roadmap(arrays["q"], arrays["mode"], arrays["role"], arrays["pose"],
                       arrays["edges"], arrays["kind"], arrays["length"], hits,
                       key=str(arrays["key"]), build_time=float(arrays["build_time"]))
    except _READ_ERRORS as exc:
        raise DamagedCache(f"{path}: {type(exc).__name__}: {exc}") from None


def roadmap_for(world, cache_dir=None, use_cache: bool = True, progress=None, budget=None):
    """The world's roadmap, from the cache when it is there: ``(roadmap, cached: bool)``."""
    path = cache_path(world, cache_dir)
    if use_cache and path.exists():
        try:
            rm = load_roadmap(path)
            if rm.key == world.key:
                return rm, True
        except DamagedCache:
            try:
                path.unlink()          # discarded, and rebuilt below
            except OSError:
                pass
    rm = build_roadmap(world, progress=progress, budget=budget, **roadmap_params(world))
    if use_cache:
        save_roadmap(rm, path)
    return rm, False
