"""Exact decomposition of Q_M^free into equivalence classes for disc worlds (Lindzey et al.
2014, Sec. 7.1 and Fig. 6).

Candidate EC boundaries (Fig. 6a, 6c):

* the boundary of Q_M^free itself;
* *connectivity* changes: a robot can pass between the object and an obstacle exactly when
  the gap is a robot's width ("the object's edge is exactly a robot width away from an
  obstacle"), i.e. where the disc of radius R_M + R_R at q_M touches the boundary of F_R.
  Those object positions are on the C-obstacles of a disc of radius R_M + 2 R_R, taken per
  convex piece of the obstacles (see :func:`candidate_curves`).  Sec. 7.1 prints the
  radius as R_R + 2 R_M; the two agree when R_M = R_R, and the property tests (N constant
  on every tile, against sampling) confirm R_M + 2 R_R for unequal radii;
* *existence* changes: a component of Q_R^free disappears when the object reaches a robot
  wedged into a corner, a convex vertex of F_R (Fig. 6c).  Its boundary is the circle of
  radius R_M + R_R around that wedge position.

Their arrangement (``unary_union`` nodes the curves, ``polygonize`` forms the faces, after
snapping every coordinate to the instance's ``tolerance``) tiles Q_M^free; each tile gets
N(q_M) and its components from Q_R^free at a point inside it (Fig. 6b).  Neighbouring tiles
whose components correspond one to one across their shared boundary are joined into ECs
(Fig. 6d); the component relation across every other shared boundary is the conservation
of robots of that EG edge (Sec. 4.1, 4.2).
"""
from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import networkx as nx
import shapely
from shapely.geometry import LineString, Point, Polygon
from shapely.ops import polygonize
from shapely.strtree import STRtree

from rearrange.geometry.discs import (QUAD_SEGS, DiscWorld, component_of, geometry,
                                      is_bijection, parts, relation, robot_components,
                                      spaces)

#: Interior angle (degrees) below which a vertex of F_R is a corner a robot can be wedged in
#: (buffered arcs have vertices of nearly 180 degrees, which are not corners).
WEDGE_ANGLE = 179.0


@dataclass
class Tile:
    """A face of the arrangement: its polygon, a point inside, N and the components there,
    its EC and, per component, the index of the EC component it is."""

    tid: int
    polygon: Polygon  # a face of the arrangement
    rep: tuple
    comps: list
    ec: int = -1
    ec_comp: list = field(default_factory=list)

    @property
    def ncomp(self) -> int:
        return len(self.comps)


@dataclass
class Decomposition:
    """Tiles, ECs and the EG-level relations of a disc world."""

    world: DiscWorld
    curves: dict          # "free" / "connectivity" / "existence" -> list of LineStrings
    wedges: list          # wedge positions (convex vertices of F_R)
    tiles: list
    adjacency: dict       # (t1, t2) with t1 < t2 -> relation across (set of pairs)
    ecs: list             # EC -> list of tile ids
    ec_components: list   # EC -> number of components
    tree: Any = None  # shapely STRtree over the tiles' polygons (no stubs)
    unresolved: list = field(default_factory=list)

    def locate(self, q) -> int | None:
        """The tile containing object position ``q`` (``None`` outside Q_M^free)."""
        pt = Point(q)
        for t in sorted(self.tree.query(pt)):
            if self.tiles[t].polygon.covers(pt):
                return int(t)
        return None


def wedge_positions(world: DiscWorld) -> list:
    """Convex vertices of F_R: where a robot is wedged into a corner (Fig. 6c)."""
    out = []
    for poly in parts(spaces(world).robot_free):
        for k, ring in enumerate([poly.exterior, *poly.interiors]):
            pts = list(ring.coords)[:-1]
            ccw = ring.is_ccw
            # the polygon's interior is left of a ccw exterior and right of a ccw hole
            inside_left = ccw if k == 0 else not ccw
            for i, b in enumerate(pts):
                a, c = pts[i - 1], pts[(i + 1) % len(pts)]
                cross = (b[0] - a[0]) * (c[1] - b[1]) - (b[1] - a[1]) * (c[0] - b[0])
                convex = cross > 0 if inside_left else cross < 0
                if not convex:
                    continue
                u = (a[0] - b[0], a[1] - b[1])
                v = (c[0] - b[0], c[1] - b[1])
                cosang = (u[0] * v[0] + u[1] * v[1]) / (math.hypot(*u) * math.hypot(*v))
                if math.degrees(math.acos(max(-1.0, min(1.0, cosang)))) < WEDGE_ANGLE:
                    out.append((float(b[0]), float(b[1])))
    return sorted(set(out))


def convex_pieces(world: DiscWorld) -> list:
    """The blocked region (obstacles and outside of the workspace) as convex pieces, each
    given as a polygon or, for a half-plane beyond an edge of a convex workspace, as that
    edge (a LineString)."""
    ws, obs = geometry(world)
    out: list = []
    for o in obs:
        if o.convex_hull.area - o.area <= world.tolerance * max(1.0, o.length):
            out.append(o)
        else:  # a non-convex obstacle: its constrained triangulation
            out += [t for t in shapely.get_parts(shapely.constrained_delaunay_triangles(o))
                    if t.area > 0]
    if ws.convex_hull.area - ws.area <= world.tolerance * max(1.0, ws.length):
        c = list(ws.exterior.coords)
        out += [LineString([c[i], c[i + 1]]) for i in range(len(c) - 1)]
    else:
        x0, y0, x1, y1 = ws.bounds
        m = 4 * (world.rr + world.rm) + 1
        outside = shapely.box(x0 - m, y0 - m, x1 + m, y1 + m).difference(ws)
        out += [t for t in shapely.get_parts(shapely.constrained_delaunay_triangles(outside))
                if t.area > 0]
    return out


def candidate_curves(world: DiscWorld) -> dict:
    """The candidate EC boundaries of Sec. 7.1 as linework, by kind.

    Connectivity: the disc of radius R_M + R_R at q_M touches the boundary of F_R.  For
    two convex sets the complement of their union changes topology only when they start
    or stop overlapping, so it suffices to take the C-obstacle boundary (distance
    R_M + 2 R_R) of every *convex piece* of the blocked region (a convex obstacle is one
    piece; a non-convex one is triangulated; the outside of a convex workspace is one
    half-plane per edge, whose curve is the edge's parallel line).  The union of all the
    C-obstacles is not enough: a robot squeezed into a corner is cut off when the object
    touches either wall, and one wall's curve lies inside the other's C-obstacle."""
    sp = spaces(world)
    rings = lambda g: [LineString(r.coords) for p in parts(g) for r in
                       [p.exterior, *p.interiors]]
    radius = world.rm + 2 * world.rr
    zone = sp.object_free.buffer(world.tolerance * 10)
    curves = []
    for piece in convex_pieces(world):
        if piece.geom_type == "LineString":  # a workspace edge: its parallel, inside
            (ax, ay), (bx, by) = piece.coords
            n = math.hypot(bx - ax, by - ay)
            ux, uy = (bx - ax) / n, (by - ay) / n
            ext = 4 * max(sp.free.bounds[2] - sp.free.bounds[0],
                          sp.free.bounds[3] - sp.free.bounds[1])
            for sgn in (1, -1):  # both sides: the zone keeps the one inside
                ox, oy = -uy * radius * sgn, ux * radius * sgn
                curves.append(LineString([(ax - ux * ext + ox, ay - uy * ext + oy),
                                          (bx + ux * ext + ox, by + uy * ext + oy)]))
        else:
            curves.append(piece.buffer(radius, quad_segs=QUAD_SEGS).exterior)
    cut = shapely.intersection(shapely.union_all(curves), zone)
    conn = [g for g in shapely.get_parts(cut) if g.geom_type == "LineString"]
    wedges = wedge_positions(world)
    exist = []
    for w in wedges:
        arc = shapely.intersection(
            Point(w).buffer(world.rm + world.rr, quad_segs=QUAD_SEGS).exterior, zone)
        exist += [g for g in shapely.get_parts(arc) if g.geom_type == "LineString"]
    return {"free": rings(sp.object_free), "connectivity": conn, "existence": exist}


def tiling(world: DiscWorld, curves: dict, budget=None) -> list:
    """The faces of the arrangement of ``curves`` inside Q_M^free (polygons)."""
    sp = spaces(world)
    lines = [c for cs in curves.values() for c in cs]
    if not lines:
        return []
    lines = [shapely.set_precision(c, world.tolerance) for c in lines]
    noded = shapely.union_all(lines)
    if budget is not None:
        budget.check("disc arrangement")
    out = []
    for face in polygonize(noded.geoms if hasattr(noded, "geoms") else [noded]):
        if budget is not None:
            budget.tick("disc tiles", 16)
        if face.area <= world.tolerance ** 2:
            continue
        p = face.representative_point()
        if sp.object_prep.contains(p):
            out.append(face)
    return sorted(out, key=lambda f: (tuple(round(b, 9) for b in f.bounds), f.area))


def _shared(a, b):
    """The linework two faces share (their common boundary, points dropped)."""
    common = shapely.get_parts(a.boundary.intersection(b.boundary))
    lines = [g for g in common if g.geom_type in ("LineString", "MultiLineString")]
    if not lines:
        return LineString()
    return shapely.line_merge(shapely.union_all(lines))


def _across(world, a, b, shared, eps):
    """Points ``eps`` inside tiles ``a`` and ``b`` on either side of their shared boundary
    (``None`` when the tiles are thinner than that there)."""
    seg = shared if shared.geom_type == "LineString" else max(shared.geoms,
                                                             key=lambda g: g.length)
    mid = seg.interpolate(0.5, normalized=True)
    c = list(seg.coords)
    k = min(range(len(c) - 1), key=lambda i: LineString([c[i], c[i + 1]]).distance(mid))
    dx, dy = c[k + 1][0] - c[k][0], c[k + 1][1] - c[k][1]
    n = math.hypot(dx, dy) or 1.0
    for sgn in (1, -1):
        pa = (mid.x - sgn * dy / n * eps, mid.y + sgn * dx / n * eps)
        pb = (mid.x + sgn * dy / n * eps, mid.y - sgn * dx / n * eps)
        if a.polygon.contains(Point(pa)) and b.polygon.contains(Point(pb)):
            return pa, pb
    return None


def _across_relation(world, a, b, shared, budget):
    """The relation across the shared boundary of tiles ``a`` and ``b`` in the tiles'
    own component numbering, or ``None`` when no probe pair resolves it.  Probes start a
    twentieth of a robot radius off the boundary (a component that is about to vanish is
    then still large enough to be seen) and move closer for thin tiles."""
    for frac in (0.05, 0.01, 1e-3):
        eps = max(100 * world.tolerance, frac * world.robot_radius)
        pts = _across(world, a, b, shared, eps)
        if pts is None:
            continue
        ma, ca = _to_rep(world, a, pts[0], budget)
        mb, cb = _to_rep(world, b, pts[1], budget)
        if ma is None or mb is None:
            continue
        rel = relation(world, pts[0], pts[1], ca, cb, budget=budget)
        return {(ma[x], mb[y]) for x, y in rel}
    return None


def _to_rep(world, tile, q, budget):
    """Map of components at ``q`` (inside ``tile``) to components at the tile's point:
    ``None`` when the straight way there does not show a one-to-one correspondence."""
    comps = robot_components(world, q)
    if len(comps) != tile.ncomp:
        return None, comps
    rel = relation(world, q, tile.rep, comps, tile.comps, budget=budget)
    if not is_bijection(rel, len(comps), tile.ncomp):
        return None, comps
    return dict(rel), comps


def decompose(world: DiscWorld, budget=None) -> Decomposition:
    """Tiles with N and components, ECs, and the relations across tile boundaries."""
    curves = candidate_curves(world)
    faces = tiling(world, curves, budget)
    tiles = []
    for t, f in enumerate(faces):
        if budget is not None:
            budget.tick("disc tile components", 8)
        rep = f.representative_point()
        q = (rep.x, rep.y)
        tiles.append(Tile(t, f, q, robot_components(world, q)))
    tree = STRtree([t.polygon for t in tiles])
    adjacency, unresolved = {}, []
    uf = nx.utils.UnionFind(range(len(tiles)))
    links = nx.Graph()
    links.add_nodes_from(range(len(tiles)))
    for t, tile in enumerate(tiles):
        for u in sorted(tree.query(tile.polygon)):
            u = int(u)
            if u <= t:
                continue
            if budget is not None:
                budget.tick("disc adjacency", 8)
            shared = _shared(tile.polygon, tiles[u].polygon)
            if shared.is_empty or shared.length <= 10 * world.tolerance:
                continue
            across = _across_relation(world, tile, tiles[u], shared, budget)
            if across is None:
                unresolved.append((t, u))
                continue  # kept apart: a conservative EC boundary
            adjacency[(t, u)] = across
            if is_bijection(across, tile.ncomp, tiles[u].ncomp):
                uf.union(t, u)
                links.add_edge(t, u, perm=dict(across))
    ecs = sorted((sorted(s) for s in uf.to_sets()), key=lambda s: s[0])
    ec_components = []
    for e, members in enumerate(ecs):
        root = members[0]
        tiles[root].ec, tiles[root].ec_comp = e, list(range(tiles[root].ncomp))
        sub = links.subgraph(members)
        for a, b in nx.bfs_edges(sub, root):
            perm = sub.edges[a, b]["perm"]
            if a > b:
                perm = {v: k for k, v in perm.items()}
            tiles[b].ec = e
            tiles[b].ec_comp = [0] * tiles[b].ncomp
            for k, v in perm.items():
                tiles[b].ec_comp[v] = tiles[a].ec_comp[k]
        ec_components.append(tiles[root].ncomp)
    return Decomposition(world, curves, wedge_positions(world), tiles, adjacency, ecs,
                         ec_components, tree, unresolved)


def equivalence_graph(dec: Decomposition) -> nx.Graph:
    """The EG (Sec. 4.2): ECs with their component names, edges between ECs that share a
    boundary labelled with the component relations across it (EC-component pairs)."""
    from rearrange.solver.multirobot.eg import ec_name

    g = nx.Graph()
    for e, members in enumerate(dec.ecs):
        g.add_node(e, name=ec_name(e), components=[f"{ec_name(e)}{k + 1}" for k in
                                                   range(dec.ec_components[e])],
                   tiles=list(members))
    for (t, u), rel in sorted(dec.adjacency.items()):
        a, b = dec.tiles[t], dec.tiles[u]
        if a.ec == b.ec:
            continue
        pairs = sorted((a.ec_comp[x], b.ec_comp[y]) for x, y in rel)
        if a.ec > b.ec:
            a, b = b, a
            pairs = sorted((y, x) for x, y in pairs)
        if not g.has_edge(a.ec, b.ec):
            g.add_edge(a.ec, b.ec, relations=[])
        if pairs not in g.edges[a.ec, b.ec]["relations"]:
            g.edges[a.ec, b.ec]["relations"].append(pairs)
    return g


def node_labels(dec: Decomposition, q, comps, budget=None):
    """(EC, EC-component index per component) of an object position ``q`` with components
    ``comps``; component indices are ``None`` where the way to the tile's point does not
    show the correspondence."""
    t = dec.locate(q)
    if t is None:
        return None, [None] * len(comps)
    tile = dec.tiles[t]
    if len(comps) == tile.ncomp:
        rel = relation(dec.world, q, tile.rep, comps, tile.comps, budget=budget)
        if is_bijection(rel, len(comps), tile.ncomp):
            m = dict(rel)
            return tile.ec, [tile.ec_comp[m[k]] for k in range(len(comps))]
    return tile.ec, [None] * len(comps)


__all__ = ["Decomposition", "Tile", "decompose", "equivalence_graph", "candidate_curves",
           "wedge_positions", "tiling", "node_labels", "component_of"]
