"""The FTG of a polygonal disc world by a probabilistic roadmap (Lindzey et al. 2014,
Sec. 7.2, "Polygonal Environment", and Sec. 7.3).

Nodes are object configurations sampled in Q_M^free (plus the query's start and goal,
connected "in the same way as the randomly sampled configurations").  Two nodes closer than
the connection radius are joined by a directed edge u -> v when the straight object motion
is free and the *inverse manipulation model* for tandem pushing places two robots that can
make it: with contact normals n1, n2 (robot to object centre) the object moves along
a n1 + b n2 with 0 < a, b < 1 (Sec. 7), and the pushers translate with it.  Candidate
normals are the motion direction turned by each of :data:`ANGLES` to either side; a
placement is kept when both pushers' swept discs are free, they do not overlap each other,
and each can reach its contact from Q_R^free (a stand-off point just outside the object's
disc, whose component is the pusher's component).  The edge's pusher teams are the
distinct ((b1, c1), (b2, c2)) of the kept placements (start component at u, end component
at v of each pusher), its relation the conservation of robots of the motion
(:func:`rearrange.geometry.discs.relation`).

Narrow passages.  Besides the uniform samples, the narrow part of Q_M^free (what an
opening by R_R removes: corridors with less than a robot diameter of play, where the
object's path is forced) gets its own stream at :data:`NARROW_BOOST` times the density,
and every tile of the decomposition smaller than the area a sample stands for gets its
point as a node (``fixed``), as the axis-aligned FTG has a node per tile.

Determinism and monotonicity.  Candidates are drawn in fixed batches from
``numpy.random.default_rng(seed)`` (and ``seed + 1`` for the narrow stream) and the
accepted ones form one stream each, so ``n`` samples are always a prefix of ``n + 1``.
Edges join *all* pairs within the radius (no k-nearest cut), and an edge's presence and
labels depend on its two ends only, so the FTG of ``n`` samples is a subgraph of the FTG
of more (as sets of configurations; node numbers shift): more samples never lose a
solution.
"""
from __future__ import annotations

import functools
import math

import networkx as nx
import numpy as np
import shapely
from scipy.spatial import cKDTree

from rearrange.geometry.discs import (DiscWorld, relation, robot_components,
                                      segment_free, spaces)
from rearrange.solver.multirobot.ftg import FTGEdge

#: Angles (degrees) between the motion direction and a contact normal that are tried.
ANGLES = (15.0, 30.0, 45.0, 60.0)
#: Candidates drawn per batch of the sample stream (fixed: the stream must not depend on n).
BATCH = 256
#: Density of samples in narrow passages relative to the uniform samples.
NARROW_BOOST = 8
#: Most samples a roadmap may ask for (a documented limit, not a tuning knob).
MAX_SAMPLES = 5000


def default_radius(world: DiscWorld) -> float:
    """Connection radius: twice the object-plus-robot radius."""
    return 2.0 * (world.object_radius + world.robot_radius)


def default_samples(world: DiscWorld, radius: float) -> int:
    """About a dozen neighbours per sample on average, at least 60 (the tiles' points are
    nodes too)."""
    area = spaces(world).object_free.area
    return int(min(MAX_SAMPLES, max(60, math.ceil(12 * area / (math.pi * radius ** 2)))))


def sample_stream(world: DiscWorld, n: int, seed: int, budget=None, region=None) -> list:
    """The first ``n`` configurations of the seeded stream of samples of ``region``
    (default Q_M^free)."""
    region = spaces(world).object_free if region is None else region
    if n <= 0 or region.is_empty:
        return []
    x0, y0, x1, y1 = region.bounds
    rng = np.random.default_rng(seed)
    out: list = []
    tries = 0
    while len(out) < n:
        if budget is not None:
            budget.check("PRM sampling")
        xy = rng.random((BATCH, 2))
        xs, ys = x0 + xy[:, 0] * (x1 - x0), y0 + xy[:, 1] * (y1 - y0)
        ok = shapely.contains_xy(region, xs, ys)
        out += [(float(x), float(y)) for x, y, k in zip(xs, ys, ok) if k]
        tries += 1
        if tries > 10_000 and not out:
            break
    return out[:n]


@functools.lru_cache(maxsize=16)
def narrow_region(world: DiscWorld):
    """The narrow passages of Q_M^free: what a morphological opening by R_R removes
    (corridors where the object has less than a robot diameter of play).  Uniform
    sampling rarely lands there, and they are where the object's path is forced."""
    qm = spaces(world).object_free
    opened = qm.buffer(-world.robot_radius).buffer(world.robot_radius)
    return qm.difference(opened)


def narrow_samples(world: DiscWorld, n: int) -> int:
    """Samples of the narrow region: NARROW_BOOST times the density of the uniform ones."""
    area = spaces(world).object_free.area
    return int(min(MAX_SAMPLES, math.ceil(NARROW_BOOST * n * narrow_region(world).area /
                                          area))) if area > 0 else 0


def _rot(v, deg):
    c, s = math.cos(math.radians(deg)), math.sin(math.radians(deg))
    return (c * v[0] - s * v[1], s * v[0] + c * v[1])


def tandem_coefficients(v, n1, n2):
    """(a, b) with v = a n1 + b n2 (``None`` when n1, n2 are parallel)."""
    det = n1[0] * n2[1] - n1[1] * n2[0]
    if abs(det) < 1e-12:
        return None
    a = (v[0] * n2[1] - v[1] * n2[0]) / det
    b = (n1[0] * v[1] - n1[1] * v[0]) / det
    return a, b


def placements(world: DiscWorld, v) -> list:
    """Contact normal pairs (n1, n2) for motion direction ``v`` (unit) that the tandem
    model allows and that keep the two pushers apart."""
    return [(_rot(v, al), _rot(v, -be)) for al, be in angle_pairs(world)]


@functools.lru_cache(maxsize=64)
def angle_pairs(world: DiscWorld) -> tuple:
    """The (alpha, beta) of :data:`ANGLES` whose normals n1 = v turned by alpha, n2 = v
    turned by -beta satisfy 0 < a, b < 1 and keep the pushers a robot diameter apart;
    both conditions are invariant under rotation, so they are decided once."""
    d = world.object_radius + world.robot_radius
    out = []
    for al in ANGLES:
        for be in ANGLES:
            n1, n2 = _rot((1.0, 0.0), al), _rot((1.0, 0.0), -be)
            ab = tandem_coefficients((1.0, 0.0), n1, n2)
            if ab is None or not (0 < ab[0] < 1 and 0 < ab[1] < 1):
                continue
            if d * math.dist(n1, n2) < 2 * world.rr:
                continue
            out.append((al, be))
    return tuple(out)


def standoff(world: DiscWorld) -> float:
    """Distance from the object's centre of a pusher's stand-off point: just outside the
    planner's (inflated) object disc, so that the stand-off is in Q_R^free."""
    return world.rm + world.rr + 4 * world.tolerance + 1e-6 * world.robot_radius


def pusher_geometry(world: DiscWorld, q1, q2, n):
    """(contact at q1, contact at q2, stand-off at q1, stand-off at q2) of a pusher with
    contact normal ``n`` for the motion q1 -> q2."""
    d = world.object_radius + world.robot_radius
    s = standoff(world)
    c1 = (q1[0] - d * n[0], q1[1] - d * n[1])
    c2 = (q2[0] - d * n[0], q2[1] - d * n[1])
    s1 = (q1[0] - s * n[0], q1[1] - s * n[1])
    s2 = (q2[0] - s * n[0], q2[1] - s * n[1])
    return c1, c2, s1, s2


def pusher_teams(world: DiscWorld, q1, q2, comps1, comps2) -> dict:
    """{team: (n1, n2) aligned with the team's pairs} for the push q1 -> q2.  The swept
    paths of all candidate placements are tested at once (vectorised shapely)."""
    length = math.dist(q1, q2)
    v = ((q2[0] - q1[0]) / length, (q2[1] - q1[1]) / length)
    cands = placements(world, v)
    if not cands:
        return {}
    normals = np.array([n for pair in cands for n in pair])          # (2K, 2)
    d = world.object_radius + world.robot_radius
    so = standoff(world)
    a, b = np.array(q1), np.array(q2)
    s1, c1 = a - so * normals, a - d * normals
    c2, s2 = b - d * normals, b - so * normals
    paths = shapely.linestrings(np.stack([s1, c1, c2, s2], axis=1))
    ok = shapely.contains(spaces(world).robot_free, paths)
    comp1 = _components_at(comps1, s1)
    comp2 = _components_at(comps2, s2)
    teams: dict = {}
    for k in range(len(cands)):
        i, j = 2 * k, 2 * k + 1
        if not (ok[i] and ok[j]) or min(comp1[i], comp1[j], comp2[i], comp2[j]) < 0:
            continue
        pairs = sorted([((int(comp1[i]), int(comp2[i])), cands[k][0]),
                        ((int(comp1[j]), int(comp2[j])), cands[k][1])], key=lambda x: x[0])
        teams.setdefault(tuple(p for p, _ in pairs), tuple(n for _, n in pairs))
    return teams


def _components_at(comps, pts) -> np.ndarray:
    """Index of the component containing each point (-1: none)."""
    out = np.full(len(pts), -1)
    if len(comps) == 1:  # stand-offs are in F_R outside the object's disc: in Q_R^free
        out[:] = 0
        return out
    for k, c in enumerate(comps):
        out[shapely.contains_xy(c, pts[:, 0], pts[:, 1]) & (out < 0)] = k
    return out


def build_prm_ftg(world: DiscWorld, points=(), samples=None, radius=None, seed=0,
                  budget=None, fixed=()) -> nx.DiGraph:
    """The PRM FTG: node attributes ``pos``, ``ncomp``, ``comps`` (the polygons of
    Q_R^free there); edge attributes ``edge`` (:class:`FTGEdge`, teams of two) and
    ``normals`` ({team: (n1, n2)}).  Nodes 0 .. len(points)-1 are ``points``, then the
    ``fixed`` configurations (the tiles' points: every tile of the decomposition, however
    narrow, has a node, as in the axis-aligned FTG of Sec. 7.2), then the samples."""
    radius = default_radius(world) if radius is None else float(radius)
    n = default_samples(world, radius) if samples is None else int(samples)
    pts = [tuple(map(float, p)) for p in points] + [tuple(map(float, p)) for p in fixed]
    uniform = sample_stream(world, n, seed, budget)
    narrow = sample_stream(world, narrow_samples(world, n), seed + 1, budget,
                           narrow_region(world))
    pts += uniform + narrow  # each stream a prefix of its stream for larger n
    g = nx.DiGraph(radius=radius, samples=n, seed=seed)
    for i, q in enumerate(pts):
        if budget is not None:
            budget.tick("PRM nodes", 64)
        comps = robot_components(world, q)
        g.add_node(i, pos=q, ncomp=len(comps), comps=comps)
    if len(pts) < 2:
        return g
    tree = cKDTree(np.array(pts))
    for i, j in sorted(tree.query_pairs(radius)):
        if budget is not None:
            budget.check("PRM edges")
        qi, qj = pts[i], pts[j]
        if qi == qj or not segment_free(world, qi, qj, "object"):
            continue
        ci, cj = g.nodes[i]["comps"], g.nodes[j]["comps"]
        fwd = pusher_teams(world, qi, qj, ci, cj)
        bwd = pusher_teams(world, qj, qi, cj, ci)
        if not fwd and not bwd:
            continue
        rel = relation(world, qi, qj, ci, cj, budget=budget)
        length = math.dist(qi, qj)
        for (u, v, teams, r) in ((i, j, fwd, rel), (j, i, bwd, {(b, a) for a, b in rel})):
            if not teams:
                continue
            qu, qv = pts[u], pts[v]
            d = ((qv[0] - qu[0]) / length, (qv[1] - qu[1]) / length)
            g.add_edge(u, v, edge=FTGEdge(u, v, d, tuple(sorted(teams)),
                                          tuple(sorted(r)), length), normals=teams)
    return g
