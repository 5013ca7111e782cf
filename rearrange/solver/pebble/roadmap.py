"""The manipulation roadmap R(V, E) and its offline conflict tables (Krontiris et al. 2014,
Sec. VI), built once per world and cached.

Vertices are single-object states ``(q, type)``: ``q_s``; for every stable pose and every
grasping configuration from IK a *transit* and a *transfer* state with the same ``q`` joined
by a mode-switch edge; transit *retraction* states (gripper backed off along the approach, a
short chain of them so that deep narrow places are left in a straight line) and, the planar
counterpart of the paper's "raised" state, transfer retraction states (the held disc drawn
back along the approach).  The transit and transfer subsets are then explored
PRM*-style: free samples, each joined to its ``k = ceil(e (1 + 1/d) log n)`` nearest
neighbours (Karaman & Frazzoli's k-nearest PRM* rule) by straight joint-space edges checked at
the model's resolution.  Offline, every edge gets its *conflict set*: the stable poses whose
object it would hit.  Online planning then does no static collision checking at all.

We do not use OMPL's Python bindings (PyPI ``ompl`` has a cp311 wheel): its PRM* validates one
state at a time through a Python callback, which is far slower than testing all edge samples of
the roadmap in one numpy call, and it has no notion of the mixed transit/transfer vertices or of
the per-edge pose conflict tables this roadmap needs.  A self-contained PRM* keeps the package
free of an extra binary dependency and makes the roadmap a pure function of world and seed.
"""
from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

TRANSIT, TRANSFER = 0, 1                      # vertex types (the paper's T)
SAFE, GRASP, RETRACT, SAMPLE = 0, 1, 2, 3     # vertex roles
MOVE, SWITCH = 0, 1                           # edge kinds


@dataclass
class Roadmap:
    """Arrays: ``q (V, n)``, ``mode (V,)``, ``role (V,)``, ``pose (V,)`` (-1 if none),
    ``edges (E, 2)``, ``kind (E,)``, ``length (E,)``, ``hits (E, P)`` (the conflict table)."""

    q: np.ndarray
    mode: np.ndarray
    role: np.ndarray
    pose: np.ndarray
    edges: np.ndarray
    kind: np.ndarray
    length: np.ndarray
    hits: np.ndarray
    key: str = ""
    build_time: float = 0.0

    @property
    def safe(self) -> int:
        return 0

    @property
    def n_poses(self) -> int:
        return self.hits.shape[1]

    def grasp_vertices(self, p: int, mode: int) -> np.ndarray:
        return np.flatnonzero((self.pose == p) & (self.role == GRASP) & (self.mode == mode))

    def summary(self) -> dict:
        return {"vertices": int(len(self.q)), "edges": int(len(self.edges)),
                "transit_vertices": int((self.mode == TRANSIT).sum()),
                "transfer_vertices": int((self.mode == TRANSFER).sum()),
                "poses": int(self.n_poses),
                "conflict_entries": int(self.hits.sum()),
                "build_time": round(float(self.build_time), 3)}

    def arrays(self) -> dict:
        return {k: getattr(self, k) for k in
                ("q", "mode", "role", "pose", "edges", "kind", "length", "hits")}


def prm_star_k(n: int, d: int) -> int:
    """The k-nearest PRM* rule: ``k = ceil(e (1 + 1/d) log n)``."""
    return max(1, int(math.ceil(math.e * (1 + 1 / d) * math.log(max(n, 2)))))


def build_roadmap(model, *, transit_samples: int = 120, transfer_samples: int = 120,
                  seed: int = 0, progress=None, budget=None) -> Roadmap:
    """Build R for a :class:`~rearrange.solver.pebble.model.ManipulationModel`.

    ``model.grasps`` gives ``(q, chain)`` (one chain of retraction states, used in both
    modes) or ``(q, transit_chain, transfer_chain)`` (the paper's retraction and "raised"
    states apart).  ``budget`` (a :class:`~rearrange.budget.Budget`) is checked per pose and
    per batch of edges."""
    import time

    from scipy.spatial import cKDTree

    t0 = time.perf_counter()
    rng = np.random.default_rng(seed)
    qs, modes, roles, poses = [np.asarray(model.safe, float)], [TRANSIT], [SAFE], [-1]
    fixed = []                                   # (u, v, kind): edges between known states

    def add(q, mode, role, pose):
        qs.append(np.asarray(q, float))
        modes.append(mode)
        roles.append(role)
        poses.append(pose)
        return len(qs) - 1

    for p, point in enumerate(model.pose_array):
        if budget is not None:
            budget.check("roadmap: grasps")
        for qg, *chains in model.grasps(point):
            t = add(qg, TRANSIT, GRASP, p)
            f = add(qg, TRANSFER, GRASP, p)
            fixed.append((t, f, SWITCH))
            if len(chains) == 1:               # one chain: the same states in both modes
                for qr in chains[0]:
                    r = add(qr, TRANSIT, RETRACT, p)
                    fr = add(qr, TRANSFER, RETRACT, p)
                    fixed += [(t, r, MOVE), (f, fr, MOVE)]
                    t, f = r, fr
                continue
            for mode, chain, prev in ((TRANSIT, chains[0], t), (TRANSFER, chains[1], f)):
                for qr in chain:
                    r = add(qr, mode, RETRACT, p)
                    fixed.append((prev, r, MOVE))
                    prev = r
    for mode, count in ((TRANSIT, transit_samples), (TRANSFER, transfer_samples)):
        if budget is not None:
            budget.check("roadmap: samples")
        for q in model.sample_configs(rng, count, held=mode == TRANSFER, budget=budget):
            add(q, mode, SAMPLE, -1)
    q = np.asarray(qs)
    mode_of = np.asarray(modes, dtype=np.int8)

    candidates = {(min(u, v), max(u, v)) for u, v, k in fixed if k == MOVE}
    for m in (TRANSIT, TRANSFER):
        idx = np.flatnonzero(mode_of == m)
        k = min(len(idx) - 1, prm_star_k(len(idx), q.shape[1]))
        if k < 1:
            continue
        _, nn = cKDTree(q[idx]).query(q[idx], k=k + 1)
        for row, i in enumerate(idx):
            for j in idx[nn[row, 1:]]:
                if i != j:
                    candidates.add((int(min(i, j)), int(max(i, j))))
    pairs = sorted(candidates)
    ok, hits = check_edges(model, q, mode_of, pairs, progress, budget=budget)
    kept = [c for c, good in zip(pairs, ok) if good]
    hit_rows = [h for h, good in zip(hits, ok) if good]

    switch = [(u, v) for u, v, k in fixed if k == SWITCH]
    switch_hits = [model.pose_hits(q[u], held=False) for u, _ in switch]
    edges = np.asarray(kept + switch, dtype=np.int64).reshape(-1, 2)
    kind = np.asarray([MOVE] * len(kept) + [SWITCH] * len(switch), dtype=np.int8)
    length = np.linalg.norm(q[edges[:, 0]] - q[edges[:, 1]], axis=1)
    length[kind == SWITCH] = 0.0
    P = len(model.pose_array)
    table = np.asarray(hit_rows + switch_hits, dtype=bool).reshape(-1, P)
    rm = Roadmap(q, mode_of, np.asarray(roles, dtype=np.int8), np.asarray(poses, dtype=np.int64),
                 edges, kind, length, table, key=model.key)
    rm.build_time = time.perf_counter() - t0
    return rm


def check_edges(model, q, mode, pairs, progress=None, chunk: int = 4000, budget=None):
    """Collision-check straight edges at the model's resolution and compute each one's conflict
    set, many samples per numpy call.  Returns ``(ok (E,), hits (E, P))``."""
    P = len(model.pose_array)
    if progress is not None:
        progress.total = max(1, len(pairs))
    ok = np.zeros(len(pairs), dtype=bool)
    hits = np.zeros((len(pairs), P), dtype=bool)
    if hasattr(model, "check_edge"):
        # a model whose queries are one configuration at a time checks edge by edge (and
        # can stop at the first collision)
        for e, (u, v) in enumerate(pairs):
            if budget is not None:  # an edge is many physics queries: check at each
                budget.check("roadmap: edges")
            good, hit = model.check_edge(q[u], q[v], mode[u] == TRANSFER)
            ok[e] = good
            hits[e, sorted(hit)] = True
            if progress is not None:
                progress.update(1)
        return ok, hits
    for m in (TRANSIT, TRANSFER):
        ids = [e for e, (u, v) in enumerate(pairs) if mode[u] == m]
        held = m == TRANSFER
        batch, owners, count = [], [], 0
        for pos, e in enumerate(ids):
            u, v = pairs[e]
            n = model.steps(q[u], q[v], held)
            t = np.linspace(0.0, 1.0, n + 1)[:, None]
            batch.append(q[u] + t * (q[v] - q[u]))
            owners.append(e)
            count += n + 1
            if count >= chunk or pos == len(ids) - 1:
                if budget is not None:
                    budget.check("roadmap: edges")
                sizes = np.array([len(b) for b in batch])
                starts = np.concatenate([[0], np.cumsum(sizes)[:-1]])
                Q = np.concatenate(batch)
                # samples of one edge are contiguous, so reduceat folds them per edge
                free = np.logical_and.reduceat(model.config_free(Q, held), starts)
                hit = np.logical_or.reduceat(model.pose_hits(Q, held), starts, axis=0)
                ok[owners] = free
                hits[owners] = hit
                if progress is not None:
                    progress.update(len(batch))
                batch, owners, count = [], [], 0
    return ok, hits
