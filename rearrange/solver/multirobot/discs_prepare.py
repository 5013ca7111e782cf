"""A disc world prepared for P1-P4: its exact EC decomposition (Sec. 7.1) and its PRM FTG
(Sec. 7.2, 7.3), behind the :class:`~rearrange.solver.multirobot.prepare.PreparedProblem`
protocol, so that existence, synthesis, minimum robots and MSR run on it unchanged.

PRM parameters are part of the world value (``prm_samples``, ``prm_radius``, ``prm_seed``
of :class:`PRMWorld`), because preparations are cached per world: a method given other
parameters prepares another world.
"""
from __future__ import annotations

import dataclasses
import math

import shapely

from rearrange.geometry.discs import DiscWorld, component_of
from rearrange.geometry.discs_decomposition import decompose, node_labels
from rearrange.solver.multirobot import prepare as P
from rearrange.solver.multirobot.discs_execute import ExecutionError, execute
from rearrange.solver.multirobot.eg import ec_name
from rearrange.solver.multirobot.ftg_prm import build_prm_ftg


@dataclasses.dataclass(frozen=True)
class PRMWorld:
    """A disc world with the roadmap's parameters (``None``: the defaults)."""

    world: DiscWorld
    samples: int | None = None
    radius: float | None = None
    seed: int = 0

    def __getattr__(self, name):  # the questions read the world's fields
        return getattr(self.world, name)


def with_prm(world, samples=None, radius=None, seed=0) -> PRMWorld:
    base = world.world if isinstance(world, PRMWorld) else world
    return PRMWorld(base, samples, radius, seed)


class DiscPrepared:
    """Decomposition and PRM FTG of a disc world cut through ``points``."""

    def __init__(self, pw, points=(), budget=None):
        if isinstance(pw, DiscWorld):
            pw = PRMWorld(pw)
        self.pw = pw
        self.world = w = pw.world
        self.dec = decompose(w, budget)
        self.ftg = build_prm_ftg(w, points, pw.samples, pw.radius, pw.seed, budget,
                                 fixed=_narrow_tiles(self.dec, pw))
        self.nodes = list(range(len(points)))
        for v, data in self.ftg.nodes(data=True):
            ec, comp = node_labels(self.dec, data["pos"], data["comps"], budget)
            data["ec"], data["ec_comp"] = ec, comp

    def stats(self) -> dict:
        return {"tiles": len(self.dec.tiles), "ecs": len(self.dec.ecs),
                "wedges": len(self.dec.wedges), "prm_samples": self.ftg.graph["samples"],
                "prm_radius": round(self.ftg.graph["radius"], 6),
                "ftg_nodes": self.ftg.number_of_nodes(),
                "ftg_edges": self.ftg.number_of_edges()}

    def place_robots(self, node, counts) -> list:
        """Robots spread over their components, at least a robot diameter apart."""
        w = self.world
        comps = self.ftg.nodes[node]["comps"]
        out: list = []
        for k, m in enumerate(counts):
            if not m:
                continue
            room = comps[k].buffer(-max(10 * w.tolerance, 1e-3 * w.robot_radius))
            cands = _grid_points(room, w.robot_radius)
            for p in [(room.representative_point().x, room.representative_point().y)] + cands:
                if len([q for q in out if q[2] == k]) == m:
                    break
                if all(math.dist(p, q[:2]) >= 2 * w.rr * 1.01 for q in out):
                    out.append((p[0], p[1], k))
            if len([q for q in out if q[2] == k]) < m:
                raise ExecutionError(f"component {k} has no room for {m} robots")
        return [(x, y) for x, y, _ in out]

    def counts_of(self, node, robots) -> tuple:
        comps = self.ftg.nodes[node]["comps"]
        counts = [0] * len(comps)
        for p in robots:
            k = component_of(comps, p)
            if k is None:
                raise ExecutionError(f"robot at {p} is not in Q_R^free")
            counts[k] += 1
        return tuple(counts)

    def given_robots(self):
        s = self.world.robot_starts
        return None if s is None else [tuple(p) for p in s]

    def execute(self, walk, robots):
        return execute(self.world, self.ftg, walk, robots)

    def to_world(self, p) -> list:
        return [float(p[0]), float(p[1])]

    def node_point(self, node) -> list:
        return list(self.ftg.nodes[node]["pos"])

    def locate(self, point):
        """The FTG node at ``point`` (sample positions are exact), else ``None``."""
        for v, data in self.ftg.nodes(data=True):
            if tuple(data["pos"]) == tuple(map(float, point)):
                return v
        return None

    def node_names(self, node):
        data = self.ftg.nodes[node]
        if data["ec"] is None:
            return "?", [f"n{node}.{k + 1}" for k in range(data["ncomp"])]
        e = ec_name(data["ec"])
        return e, [f"{e}{c + 1}" if c is not None else f"{e}?{k + 1}"
                   for k, c in enumerate(data["ec_comp"])]


def _narrow_tiles(dec, pw) -> list:
    """Points of the tiles smaller than the area a sample stands for on average: random
    samples miss them, and every EC must be reachable by the roadmap."""
    from rearrange.solver.multirobot.ftg_prm import default_radius

    r = default_radius(pw.world) if pw.radius is None else pw.radius
    return [t.rep for t in dec.tiles if t.polygon.area < math.pi * r * r / 12]


def _grid_points(region, pitch) -> list:
    import numpy as np

    if region.is_empty:
        return []
    x0, y0, x1, y1 = region.bounds
    xs = np.arange(x0, x1 + pitch, pitch)
    ys = np.arange(y0, y1 + pitch, pitch)
    gx, gy = np.meshgrid(xs, ys, indexing="ij")
    ok = shapely.contains_xy(region, gx, gy)
    return [(float(x), float(y)) for x, y in zip(gx[ok], gy[ok])]


P.register(DiscWorld, DiscPrepared)
P.register(PRMWorld, DiscPrepared)
