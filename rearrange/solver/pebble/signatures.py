"""Signatures (Krontiris et al. 2014, Sec. IV-B): how many objects each connected component of
an RPG holds.  All arrangements of an RPG with one signature reach one another."""
from __future__ import annotations

import itertools


def generate_signatures(sizes, k: int) -> list:
    """Every signature an RPG whose components have ``sizes`` poses can attain with ``k``
    objects: tuples ``s`` with ``0 <= s[i] <= sizes[i]`` and ``sum(s) == k`` (Alg. 2, line 2;
    any such count is attainable because a pumped arrangement has no overlapping poses).

    >>> generate_signatures([2, 1], 2)
    [(1, 1), (2, 0)]
    """
    out = []

    def rec(i, left, acc):
        if i == len(sizes):
            if left == 0:
                out.append(tuple(acc))
            return
        rest = sum(sizes[i + 1:])
        for c in range(max(0, left - rest), min(sizes[i], left) + 1):
            rec(i + 1, left - c, acc + [c])

    rec(0, k, [])
    return sorted(out)


def signature_of(components, arrangement) -> tuple:
    """The signature of an arrangement (``components``: list of pose sets)."""
    arr = set(arrangement)
    return tuple(len(arr & c) for c in components)


def brute_force_signatures(components, k: int) -> list:
    """All signatures by enumerating every k-subset of the poses (for tests)."""
    poses = sorted(set().union(*components)) if components else []
    return sorted({signature_of(components, a) for a in itertools.combinations(poses, k)})


def arrangement_with(components, signature, rng=None, must=(), avoid=(), prefer=()) -> tuple | None:
    """An arrangement with ``signature`` holding every pose of ``must`` and none of ``avoid``
    (random if ``rng`` is given, else the smallest poses), or None.  Poses of ``prefer`` are
    taken first within each component (the arrangement of the signature nearest to a target
    arrangement)."""
    must, avoid, prefer = set(must), set(avoid), set(prefer)
    out = []
    for comp, count in zip(components, signature):
        need = must & comp
        free = sorted(comp - must - avoid)
        if len(need) > count or len(need) + len(free) < count:
            return None
        extra = count - len(need)
        if prefer and extra:
            first = [p for p in free if p in prefer]
            rest = [p for p in free if p not in prefer]
            if rng is not None:
                first = [int(p) for p in rng.permutation(first)] if first else []
                rest = [int(p) for p in rng.permutation(rest)] if rest else []
            pick = (first + rest)[:extra]
        else:
            pick = list(rng.choice(free, size=extra, replace=False)) if rng is not None and extra \
                else free[:extra]
        out += sorted(need) + [int(p) for p in pick]
    return tuple(sorted(out))
