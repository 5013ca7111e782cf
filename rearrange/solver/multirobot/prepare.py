"""Problem preparation, the layer below P1-P4 (Lindzey et al. 2014, Sec. 4 and 7.3).

P1-P4 (``planner``, ``optimize``, ``msr``, and the CP-SAT walk model) reason over the
Feasible Transition Graph alone.  What they need from a world is stated once, as the
:class:`PreparedProblem` protocol, so that every world that can build an FTG (the
axis-aligned box worlds here, by exact decomposition; polygonal disc worlds, by a PRM,
Sec. 7.2) shares the same queries:

``ftg``
    a ``networkx.DiGraph`` whose nodes are non-negative integers (P4 keeps sets of nodes as
    bitsets) with node attribute ``ncomp``, the number of components of Q_R^free at the
    node, numbered 0 .. ncomp-1, and edge attribute ``edge``, an
    :class:`~rearrange.solver.multirobot.ftg.FTGEdge`: its ``pushers`` are the *pusher
    teams* of the manipulation constraint (each team a tuple of (start component of u, end
    component of v) pairs, one pair per pushing robot), its ``relation`` the component
    pairs robots may move between (conservation of robots), its ``length`` the object
    path length of the push.
``nodes``
    the FTG node of each query point the problem was cut through (start, then goal).
``stats()``
    counters of the preparation (sizes of the decomposition and of the FTG).
``place_robots(node, counts)``, ``counts_of(node, robots)``
    robot positions (in the problem's own coordinates) realising an assignment of robot
    counts to the node's components, and the assignment of given positions.
``given_robots()``
    the instance's robot start positions in those coordinates, or ``None``.
``execute(walk, robots)``
    trajectories for a walk of :func:`search.search` (a list of (state, edge, team, flow))
    from ``robots``: ``(steps, object_path)`` in world coordinates, as plans store them.
``to_world(p)``, ``node_point(node)``, ``locate(point)``
    a robot position in world coordinates; the object position a node stands for; the node
    of an object position in world coordinates (``None`` outside Q_M^free).
``node_names(node)``
    the EC name of a node and the names of its components, for plans and reports.

Each world type registers the factory that prepares it (:func:`register`); the box worlds'
one, :class:`Prepared`, is registered here.  Preparations are cached per (world, points):
instances are immutable, and several questions about one world share one decomposition.
"""
from __future__ import annotations

from typing import Any, Callable, Protocol, Sequence, runtime_checkable

from rearrange.budget import Budget


@runtime_checkable
class PreparedProblem(Protocol):
    """What P1-P4 need from a prepared world (see the module docstring)."""

    ftg: Any
    nodes: list

    def stats(self) -> dict: ...

    def place_robots(self, node: int, counts: Sequence[int]) -> list: ...

    def counts_of(self, node: int, robots: Sequence) -> tuple: ...

    def given_robots(self) -> list | None: ...

    def execute(self, walk: list, robots: list) -> tuple[list, list]: ...

    def to_world(self, p) -> list: ...

    def node_point(self, node: int) -> list: ...

    def locate(self, point) -> int | None: ...

    def node_names(self, node: int) -> tuple[str, list[str]]: ...


def ncomp(prep: PreparedProblem, node: int) -> int:
    """The number of robot components at an FTG node."""
    return prep.ftg.nodes[node]["ncomp"]


def _check_size(world, uw, pts) -> None:
    """Work sized by the file is checked against a documented limit before it starts."""
    from rearrange.errors import InstanceError
    from rearrange.geometry.boxes import MAX_DECOMPOSITION_CELLS, decomposition_size

    strata, cells = decomposition_size(uw, pts)
    if strata * cells > MAX_DECOMPOSITION_CELLS:
        raise InstanceError(world.source, "field 'obstacles'",
                            f"the exact decomposition would label up to {strata:,} object "
                            f"positions' robot grids of {cells:,} cells ({strata * cells:.1e} "
                            f"in all): over the limit of {MAX_DECOMPOSITION_CELLS:.0e} "
                            "(docs/input_limits.md)")


class Prepared:
    """A box world's decomposition and FTG, cut through the query's start and goal
    (Sec. 7.3); implements :class:`PreparedProblem`."""

    def __init__(self, world, points=(), budget=None):
        from rearrange.geometry.boxes_decomposition import Decomposition
        from rearrange.solver.multirobot.ftg import feasible_transition_graph

        self.world = world
        self.uw = world.units
        pts = [self.uw.point(p) for p in points]
        _check_size(world, self.uw, pts)
        self.dec = Decomposition(self.uw, pts, budget)
        self.ftg = feasible_transition_graph(self.dec)
        self.nodes = [self.dec.locate(p) for p in pts]

    def stats(self) -> dict:
        d = self.dec
        return {"tiles": len(d.tiles), "strata": len(d.strata), "ecs": len(d.ecs),
                "ftg_nodes": self.ftg.number_of_nodes(),
                "ftg_edges": self.ftg.number_of_edges()}

    def place_robots(self, node, counts) -> list:
        """Robots of a component are spread over distinct strata of it (several may share
        one; packing is not limiting, Sec. 3)."""
        grid = self.dec.grid(self.dec.strata[node].rep)
        lab = grid.labels(0)
        out = []
        for k, m in enumerate(counts):
            cells = [(i, j) for i in range(lab.shape[0]) for j in range(lab.shape[1])
                     if lab[i, j] == k + 1]
            cells.sort(key=lambda c: (-(c[0] % 2 + c[1] % 2), c))  # tile centroids first
            out += [grid.rep(*cells[r % len(cells)]) for r in range(m)]
        return out

    def counts_of(self, node, robots) -> tuple:
        grid = self.dec.grid(self.dec.strata[node].rep)
        counts = [0] * self.dec.strata[node].ncomp
        for p in robots:
            counts[grid.component_of(p) - 1] += 1
        return tuple(counts)

    def given_robots(self):
        starts = self.world.robot_starts
        return None if starts is None else [self.uw.point(p) for p in starts]

    def execute(self, walk, robots):
        from rearrange.solver.multirobot.execute import execute

        return execute(self.dec, walk, robots)

    def to_world(self, p) -> list:
        return self.uw.world(p)

    def node_point(self, node) -> list:
        return self.uw.world(self.dec.strata[node].rep)

    def locate(self, point):
        return self.dec.locate(self.uw.point(point))

    def node_names(self, node):
        from rearrange.solver.multirobot.eg import component_name, ec_name

        s = self.dec.strata[node]
        return ec_name(s.ec), [component_name(self.dec, node, k) for k in range(s.ncomp)]


#: world type -> factory(world, points, budget) -> PreparedProblem
PREPARERS: dict[type, Callable] = {}


def register(world_type: type, factory: Callable) -> None:
    """Let :func:`prepared` build ``factory(world, points, budget)`` for ``world_type``."""
    PREPARERS[world_type] = factory


def _factory(world) -> Callable:
    for t in type(world).__mro__:
        if t in PREPARERS:
            return PREPARERS[t]
    return Prepared  # box worlds (and anything with the same attributes)


_CACHE: dict = {}
_CACHE_SIZE = 8


def prepared(world, points=(), budget=None) -> PreparedProblem:
    """The preparation of ``world`` cut through ``points``, remembered for the last few
    worlds (instances are immutable)."""
    key = (world, tuple(tuple(p) for p in points))
    if key not in _CACHE:
        prep = _factory(world)(world, points, budget)
        if len(_CACHE) >= _CACHE_SIZE:
            _CACHE.pop(next(iter(_CACHE)))
        _CACHE[key] = prep
    return _CACHE[key]


def prepare(world, with_goal: bool = True, budget=None) -> PreparedProblem:
    """The preparation cut through the object's start (and goal)."""
    pts = [world.object_start] + ([world.object_goal] if with_goal else [])
    return prepared(world, pts, budget)


def setup(world, budget):
    """(budget, prepared world, start node, goal node) for a start-to-goal question;
    ``budget`` is a :class:`Budget` or a number of seconds (``None``: unlimited)."""
    if world.object_goal is None:
        from rearrange.errors import InstanceError

        raise InstanceError(world.source, "field 'object.goal'", "this question needs a goal")
    budget = Budget.of(budget)
    prep = prepare(world, budget=budget)
    start, goal = prep.nodes
    return budget, prep, start, goal

