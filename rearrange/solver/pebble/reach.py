"""Which stable poses the arm can pick up from, and put down on, with nothing else on the shelf
(roadmap connectivity from q_s, Sec. V's reachability assumption)."""
from __future__ import annotations


def reachable_poses(search) -> list:
    """Poses ``p`` with a conflict-free three-segment path from ``p`` to some pose, or from some
    pose to ``p``, with every other pose empty."""
    P = search.rm.n_poses
    out = []
    for p in range(P):
        if any(search.free_path(p, p2, ()) is not None or search.free_path(p2, p, ()) is not None
               for p2 in range(P) if p2 != p):
            out.append(p)
    return out
