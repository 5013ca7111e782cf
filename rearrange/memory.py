"""The process's memory limit: the operating system's address-space limit, so that work
which outgrows its share fails with ``MemoryError`` (reported as ``Status.LIMIT`` with
``limit: "memory"``) instead of taking the machine down.

>>> default_memory_limit_mb() > 0
True
"""
from __future__ import annotations

import os

#: The share of the machine's memory a command may use unless told otherwise.
DEFAULT_SHARE = 0.75
#: Below this a Python process with numpy and OR-Tools loaded cannot do anything useful.
MIN_MB = 256.0


def total_memory_mb() -> float:
    try:
        return os.sysconf("SC_PAGE_SIZE") * os.sysconf("SC_PHYS_PAGES") / 2**20
    except (ValueError, OSError, AttributeError):  # not a POSIX system: no limit known
        return float("inf")


def default_memory_limit_mb() -> float:
    return DEFAULT_SHARE * total_memory_mb()


def apply_memory_limit(mb: float | None) -> float | None:
    """Limit this process's data to ``mb`` MB (``None``: the default share); returns the
    limit in force.  A value that is not a positive finite number is an error."""
    import math

    from rearrange.errors import InstanceError

    if mb is not None and not (math.isfinite(mb) and mb >= MIN_MB):
        raise InstanceError(None, "option --memory-limit",
                            f"must be a number of MB >= {MIN_MB:g}, not {mb:g}")
    limit = default_memory_limit_mb() if mb is None else float(mb)
    if not math.isfinite(limit):
        return None
    try:
        import resource
    except ImportError:  # no resource module (not POSIX): nothing to enforce with
        return None
    # RLIMIT_DATA counts the heap and private mappings (what numpy and the searches
    # allocate) but not the shared libraries' address space, which RLIMIT_AS would.
    want = int(limit * 2**20)
    soft, hard = resource.getrlimit(resource.RLIMIT_DATA)
    if hard != resource.RLIM_INFINITY:
        want = min(want, hard)
    resource.setrlimit(resource.RLIMIT_DATA, (want, hard))
    return limit
