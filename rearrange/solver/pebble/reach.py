"""Which stable poses the arm can pick up from, and put down on, with nothing else on the shelf
(roadmap connectivity from q_s, Sec. V's reachability assumption)."""
from __future__ import annotations


def reachable_poses(search) -> list:
    """Poses ``p`` with a conflict-free three-segment path from ``p`` to some other pose with
    every other pose empty (paths reverse, so the object can also be brought to ``p``)."""
    P = search.rm.n_poses
    return [p for p in range(P)
            if any(search.free_path(p, p2, ()) is not None for p2 in range(P) if p2 != p)]
