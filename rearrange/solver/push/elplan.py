"""ELPLAN: Perturb-Configuration() followed by LPLAN (Sec. VII).

Perturb-Configuration (Sec. VII-A) repeatedly picks, among the bodies the robot can reach
and that were not handled yet, the one with the largest β(M) = out-degree in the initial
precedence graph (the number of bodies it stands in the way of), and moves it with
Perturb() to a placement of its ε-neighbourhood, until the union of the initial and goal
precedence graphs has no cycle.

Perturb() (Sec. VII-B) enumerates the ε-neighbourhood by forward propagation in pushing
distance from the current robot and body configuration (the others frozen), nearest
first, and accepts the first placement that

1. opens the way for the bodies it blocked, and
2. blocks no body that could reach its goal — together: β(M) becomes 0;
3. is realizable by pushing (it was reached by the propagation);
4. is not a trap point (the body can still be pushed home from it, alone), unless it is
   the goal;

and that closes no 2-cycle with a body already in Handled.  The ε-neighbourhood is the
set of placements whose anchor lies within ε cells of the current one in both axes
(Chebyshev distance; the robot is one cell, so ε = 3 is the paper's 3 robot diameters).
"""
from __future__ import annotations

from dataclasses import dataclass, field

from rearrange.geometry.grid import Config, GridWorld
from rearrange.solver.push.digraph import Digraph, is_directed_acyclic_graph
from rearrange.solver.push.lplan import Segment, robot_distance
from rearrange.solver.push.precedence import (PrecedenceContext, add_reason,
                                              goal_precedence_graph,
                                              initial_precedence_graph, union)
from rearrange.solver.push.search import CostMap, ForwardSearch, walk_distances
from rearrange.solver.push.space import PushSpace, frozen_blocked


@dataclass
class Perturbation:
    body: str
    start: tuple
    to: tuple
    pushes: int
    beta: int | None  # None: a parking push of the serial planner, chosen without β

    def to_dict(self):
        return {"body": self.body, "from": list(self.start), "to": list(self.to),
                "pushes": self.pushes, "beta": self.beta}


@dataclass
class PerturbOutcome:
    success: bool
    config: Config
    segments: list = field(default_factory=list)
    perturbations: list = field(default_factory=list)
    gi: Digraph | None = None
    gg: Digraph | None = None
    reason: str = ""


def reachable(world: GridWorld, anchors, robot) -> set[int]:
    """Reachable(): the bodies the robot can touch by flooding its free space."""
    H, W = world.shape
    free = frozen_blocked(world, anchors, -1).inverted().flat
    dist = walk_distances(free, W, robot[0] * W + robot[1])
    out = set()
    for i, (b, a) in enumerate(zip(world.bodies, anchors)):
        for r, c in b.cells(a):
            if any(world.in_bounds(q) and q[0] * W + q[1] in dist
                   for q in ((r - 1, c), (r + 1, c), (r, c - 1), (r, c + 1))):
                out.add(i)
                break
    return out


def _refresh(world, graph: Digraph, kind: str, ctx: PrecedenceContext, cand: int):
    """Recompute the edges of one partial graph that enter or leave ``cand`` (Sec. VII-B:
    only those can change when cand moves)."""
    name = world.bodies[cand].name
    for u, v in list(graph.in_edges(name)) + list(graph.out_edges(name)):
        graph.remove_edge(u, v)
    for j in range(world.n):
        if j == cand:
            continue
        for i, jj in ((cand, j), (j, cand)):
            if kind == "initial":
                if ctx.blocks(i, ctx.anchors[i], jj):
                    bi, bj = world.bodies[i].name, world.bodies[jj].name
                    add_reason(graph, bi, bj, {"test": "initial", "frozen": bi, "at": "start",
                                               "pushed": bj})
            elif world.group_of[i] is None and ctx.blocks(i, world.bodies[i].goal, jj):
                bi, bj = world.bodies[i].name, world.bodies[jj].name
                add_reason(graph, bj, bi, {"test": "goal", "frozen": bi, "at": "goal",
                                           "pushed": bj})


class PerturbConfiguration:
    """Procedure Perturb-Configuration of Sec. VII-A, with Perturb() of Sec. VII-B."""

    def __init__(self, world: GridWorld, config: Config, epsilon: int, budget, stats: dict,
                 jobs: int = 1, gi=None, gg=None, choice: str = "beta",
                 persist: bool = False):
        self.world, self.config, self.eps = world, config, epsilon
        # persist: when Perturb() finds no admissible placement for a candidate, try the
        # next one instead of giving up (the paper returns FAILURE)
        self.persist = persist
        self.choice = choice  # "beta": Sec. VII-A's greedy rule; "fvs": perturb_choice
        self.budget, self.stats, self.jobs = budget, stats, jobs
        self.gi = gi if gi is not None else initial_precedence_graph(
            world, config.anchors, jobs=jobs, stats=stats, budget=budget)
        self.gg = gg if gg is not None else goal_precedence_graph(
            world, config.anchors, jobs=jobs, stats=stats, budget=budget)
        self._trap_maps: dict = {}

    def beta(self, i: int) -> int:
        return self.gi.out_degree(self.world.bodies[i].name)

    def run(self, force: bool = False) -> PerturbOutcome:
        w = self.world
        handled: set[int] = set()
        tried: set[int] = set()  # with persist: bodies Perturb() found no placement for
        segments: list = []
        perts: list = []
        first = True
        while True:
            if self.budget.expired():
                return PerturbOutcome(False, self.config, segments, perts, self.gi, self.gg,
                                      "time limit")
            if is_directed_acyclic_graph(union(self.gi, self.gg)) and not (force and first):
                return PerturbOutcome(True, self.config, segments, perts, self.gi, self.gg)
            first = False
            reach = reachable(w, self.config.anchors, self.config.robot) - handled - tried
            if not reach:
                return PerturbOutcome(False, self.config, segments, perts, self.gi, self.gg,
                                      "no reachable body left to perturb")
            cand = None
            if self.choice == "fvs":
                from rearrange.solver.push.perturb_choice import choose_fvs

                cand = choose_fvs(self, reach, handled)
            if cand is None:
                D = max(self.beta(i) for i in reach)
                if D == 0:
                    return PerturbOutcome(False, self.config, segments, perts, self.gi,
                                          self.gg, "every reachable body has β = 0 but "
                                          "cycles remain")
                cand = self._select([i for i in reach if self.beta(i) == D])
            got = self.perturb(cand, handled)
            if got is None and self.persist:
                tried.add(cand)  # beyond the paper: go on with the next candidate
                continue
            if got is None:
                return PerturbOutcome(False, self.config, segments, perts, self.gi, self.gg,
                                      f"no admissible perturbation of {w.bodies[cand].name} "
                                      f"within ε = {self.eps}")
            seg, pert = got
            segments.append(seg)
            perts.append(pert)
            handled.add(cand)

    def _select(self, cands):
        """select(): deterministic — the nearest to the robot, then by name."""
        w = self.world
        H, W = w.shape
        free = frozen_blocked(w, self.config.anchors, -1).inverted().flat
        dist = walk_distances(free, W, self.config.robot[0] * W + self.config.robot[1])

        def d(i):
            return robot_distance(w, self.config.anchors, i, dist)

        return min(cands, key=lambda i: (d(i), w.bodies[i].name))

    def _not_trap(self, cand: int, q, robot: int) -> bool:
        """Condition 4: from q, with the robot where the perturbing push leaves it, the body
        can still be pushed to a goal (alone).  The robot's side matters: a body pushed
        into a pocket may seal off the only cell it could be pushed back from."""
        w = self.world
        goals = w.goal_anchors(cand)
        if q in goals:
            return True
        b = w.bodies[cand]
        cm = self._trap_maps.get(cand)
        if cm is None:
            sp = PushSpace(frozen_blocked(w, [None] * w.n, cand), b)
            cm = CostMap(sp, [sp.flat(g) for g in goals])
            self._trap_maps[cand] = cm
        return cm.cost_from(q[0] * w.shape[1] + q[1], robot) is not None

    def perturb(self, cand: int, handled: set):
        """Perturb(): the nearest admissible placement of the ε-neighbourhood, pushed to."""
        w = self.world
        cfg = self.config
        b = w.bodies[cand]
        sp = PushSpace(frozen_blocked(w, cfg.anchors, cand), b)
        a0, r0 = sp.flat(cfg.anchors[cand]), sp.flat(cfg.robot)
        (qr, qc), e = cfg.anchors[cand], self.eps
        allowed = {sp.flat((r, c)) for r in range(qr - e, qr + e + 1)
                   for c in range(qc - e, qc + e + 1) if 0 <= r < sp.H and 0 <= c < sp.W}
        fs = ForwardSearch(sp, [(a0, sp.labels(a0)[r0])], allowed=allowed)
        best: dict[int, tuple] = {}
        for node, dist in fs.dist.items():
            if node[0] != a0 and (node[0] not in best or (dist, node) < best[node[0]]):
                best[node[0]] = (dist, node)
        self.stats["perturb_placements"] = self.stats.get("perturb_placements", 0) + len(best)
        base = PrecedenceContext(w, cfg.anchors, self.stats)
        for dist, node in sorted(best.values()):
            if self.budget.expired():
                return None
            q = sp.cell(node[0])
            if not self._not_trap(cand, q, fs.robot_cell(node, r0)):
                continue
            anchors = list(cfg.anchors)
            anchors[cand] = q
            ctx = PrecedenceContext(w, anchors, self.stats)
            ctx._sweeps.update(base._sweeps)  # others' sweeps do not depend on cand's place
            ctx._sweeps.pop((cand, cfg.anchors[cand]), None)
            if any(ctx.blocks(cand, q, j) for j in range(w.n) if j != cand):
                continue  # conditions 1 and 2: β(cand) must drop to zero
            if any(self._two_cycle(ctx, cand, h) for h in handled):
                continue
            path = fs.path_to(a0, r0, node)
            if path is None:
                continue
            beta_before = self.beta(cand)
            self.config = Config(sp.cell(path.robot), tuple(anchors))
            _refresh(w, self.gi, "initial", ctx, cand)
            _refresh(w, self.gg, "goal", ctx, cand)
            seg = Segment(b.name, path.moves, path.pushes, kind="perturb", goal=q)
            return seg, Perturbation(b.name, cfg.anchors[cand], q, path.pushes, beta_before)
        return None

    def _two_cycle(self, ctx: PrecedenceContext, cand: int, h: int) -> bool:
        """Would cand and a handled body h precede each other in the updated union graph?"""
        w = self.world
        hn, cn = w.bodies[h].name, w.bodies[cand].name
        # cand -> h: (IPG) cand at q blocks h — excluded by β = 0 — or (GPG) cand cannot
        # get home while h stands at its goal
        c_before_h = w.group_of[h] is None and ctx.blocks(h, w.bodies[h].goal, cand)
        if not c_before_h:
            return False
        # h -> cand: (IPG) h where it stands blocks cand, or (GPG, unchanged) h cannot get
        # home while cand stands at its goal
        return ctx.blocks(h, ctx.anchors[h], cand) or self.gg.has_edge(hn, cn)
