"""Precedence graphs: MPG (Sec. VI-B), IPG and GPG (Sec. VII-A), as
:class:`~rearrange.solver.push.digraph.Digraph` (networkx's interface, without its import).

For every ordered pair (M_i, M_j):

* the *initial* test freezes M_i at its current placement and asks IsPushable(M_j) from
  its current placement to its goal; a failure means M_i must move first: edge i -> j;
* the *goal* test freezes M_i at its goal; a failure means M_j must be home before M_i
  arrives: edge j -> i.

The IPG keeps the initial tests, the GPG the goal tests, the MPG both.  Each edge records
why it exists in its ``reasons`` attribute.  The tests are independent: ``jobs > 1`` runs
them in parallel processes.  A test is skipped (no edge) when the free body's
unconstrained pushing path never touches the frozen body's cells: that path stays legal.

Interchangeable bodies: M_j's goal is any of its group's goal placements; a goal test
freezing M_i needs M_i's goal, so it is made only for bodies outside groups.
"""
from __future__ import annotations

from rearrange.budget import Budget, LimitReached
from rearrange.geometry.grid import GridWorld
from rearrange.progress import Progress
from rearrange.solver.push.digraph import Digraph
from rearrange.solver.push.pushing import push_heuristic, pushable_in, sweep_in
from rearrange.solver.push.space import PushSpace, frozen_blocked


class PrecedenceContext:
    """Shared, cached pieces of the pairwise tests for one configuration."""

    def __init__(self, world: GridWorld, anchors, stats: dict | None = None):
        self.world = world
        self.anchors = tuple(anchors)
        self.stats = stats if stats is not None else {}
        self._sweeps: dict[tuple, object] = {}
        self._h: dict[int, dict] = {}

    def goals(self, j: int) -> list:
        return list(self.world.goal_anchors(j))

    def heuristic(self, j: int) -> dict:
        """Static lower bound of pushes to M_j's goals (walls only), for A*."""
        if j not in self._h:
            w = self.world
            sp = PushSpace(frozen_blocked(w, [None] * w.n, j), w.bodies[j])
            self._h[j] = push_heuristic(sp, [sp.flat(g) for g in self.goals(j)])
        return self._h[j]

    def sweep(self, j: int):
        """Cells of M_j's unconstrained pushing path (others absent), or None."""
        key = (j, self.anchors[j])
        if key not in self._sweeps:
            w = self.world
            sp = PushSpace(frozen_blocked(w, [None] * w.n, j), w.bodies[j])
            cells = sweep_in(sp, sp.flat(self.anchors[j]), [sp.flat(g) for g in self.goals(j)],
                             self.heuristic(j))
            self._sweeps[key] = None if cells is None else {divmod(c, sp.W) for c in cells}
        return self._sweeps[key]

    def blocks(self, i: int, at, j: int) -> bool:
        """True when M_i frozen at anchor ``at`` makes M_j unpushable to its goal(s)."""
        w = self.world
        sweep = self.sweep(j)
        if sweep is None:  # not pushable even alone: every freeze blocks it
            return True
        if not (set(w.bodies[i].cells(at)) & sweep):
            self.stats["ispushable_skipped"] = self.stats.get("ispushable_skipped", 0) + 1
            return False
        anchors = [None] * w.n
        anchors[i] = at
        sp = PushSpace(frozen_blocked(w, anchors, j), w.bodies[j])
        self.stats["ispushable_calls"] = self.stats.get("ispushable_calls", 0) + 1
        return not pushable_in(sp, sp.flat(self.anchors[j]), [sp.flat(g) for g in self.goals(j)],
                               self.heuristic(j))


def _tests(world: GridWorld, which: str):
    for i in range(world.n):
        for j in range(world.n):
            if i == j:
                continue
            if which in ("initial", "both"):
                yield ("initial", i, j)
            if which in ("goal", "both") and world.group_of[i] is None:
                yield ("goal", i, j)


def _run(ctx: PrecedenceContext, test):
    kind, i, j = test
    at = ctx.anchors[i] if kind == "initial" else ctx.world.bodies[i].goal
    return ctx.blocks(i, at, j)


def _run_chunk(args):
    world, anchors, tests, seconds = args
    budget = Budget(seconds)  # the parent's remaining time, from when the worker starts
    ctx = PrecedenceContext(world, anchors)
    out = []
    for t in tests:
        budget.check("building the precedence graph")
        out.append(_run(ctx, t))
    return out, ctx.stats


def _graph(world: GridWorld, anchors, which: str, jobs: int, stats: dict | None, budget=None,
           progress: bool = False):
    stats = stats if stats is not None else {}
    tests = list(_tests(world, which))
    if budget is not None:
        budget.check("building the precedence graph")
    if jobs > 1 and len(tests) > 8:
        import multiprocessing as mp

        # group the tests by the pushed body, so that each process computes the sweep and
        # heuristic of a body once; deal the bodies round-robin to balance the load
        by_j: dict[int, list] = {}
        for t in tests:
            by_j.setdefault(t[2], []).append(t)
        chunks = [[t for j in sorted(by_j)[k::jobs] for t in by_j[j]] for k in range(jobs)]
        rem = None if budget is None else budget.remaining()
        # a Pool, terminated when done: a ProcessPoolExecutor shut down without waiting
        # left a worker blocked on its empty task pipe, and the process that had made it
        # waited for it at exit for ever (benchmarks/scale.py hung so, now and then)
        pool = mp.get_context("fork").Pool(jobs)
        try:
            # the workers stop themselves at the deadline; the wait gives them a second
            parts = pool.map_async(_run_chunk, [(world, tuple(anchors), c, rem)
                                                for c in chunks], chunksize=1).get(
                timeout=None if rem is None else rem + 1.0)
        except mp.TimeoutError:
            raise LimitReached("time", "building the precedence graph") from None
        finally:
            pool.terminate()
            pool.join()
        results: dict = {}
        for chunk, (vals, st) in zip(chunks, parts):
            results.update(zip(chunk, vals))
            for k, v in st.items():
                stats[k] = stats.get(k, 0) + v
        answers = [results[t] for t in tests]
    else:
        ctx = PrecedenceContext(world, anchors, stats)
        answers = []
        bar = Progress(len(tests), "precedence tests", quiet=not progress)
        for t in tests:
            if budget is not None and budget.expired():
                bar.close()
                raise LimitReached("time", "building the precedence graph")
            answers.append(_run(ctx, t))
            if len(answers) % 16 == 0:
                bar.update(16)
        bar.close()
    g = Digraph()
    g.add_nodes_from(b.name for b in world.bodies)
    for (kind, i, j), blocked in zip(tests, answers):
        if not blocked:
            continue
        bi, bj = world.bodies[i].name, world.bodies[j].name
        if kind == "initial":
            add_reason(g, bi, bj, {"test": "initial", "frozen": bi, "at": "start", "pushed": bj})
        else:
            add_reason(g, bj, bi, {"test": "goal", "frozen": bi, "at": "goal", "pushed": bj})
    return g


def add_reason(g: Digraph, u: str, v: str, reason: dict) -> None:
    if g.has_edge(u, v):
        g[u][v]["reasons"].append(reason)
    else:
        g.add_edge(u, v, reasons=[reason])


def initial_precedence_graph(world: GridWorld, anchors=None, *, jobs: int = 1,
                             stats: dict | None = None, budget=None) -> Digraph:
    """IPG (Sec. VII-A): the precedences that follow from the initial configuration."""
    return _graph(world, anchors or world.start.anchors, "initial", jobs, stats, budget)


def goal_precedence_graph(world: GridWorld, anchors=None, *, jobs: int = 1,
                          stats: dict | None = None, budget=None) -> Digraph:
    """GPG (Sec. VII-A): the precedences that follow from the goal configuration."""
    return _graph(world, anchors or world.start.anchors, "goal", jobs, stats, budget)


def maximal_precedence_graph(world: GridWorld, anchors=None, *, jobs: int = 1,
                             stats: dict | None = None, budget=None,
                             progress: bool = False) -> Digraph:
    """MPG (Sec. VI-B): both freeze tests for each ordered pair; the union of IPG and GPG.

    ``budget`` (a :class:`~rearrange.budget.Budget`) stops construction with LimitReached;
    ``progress`` shows a bar on a terminal.
    """
    return _graph(world, anchors or world.start.anchors, "both", jobs, stats, budget,
                  progress)


def union(*graphs: Digraph | None) -> Digraph:
    """The ∪^graph operator of Perturb-Configuration(): nodes and edges, reasons merged
    (``None``, a partial graph not built, adds nothing)."""
    g = Digraph()
    for h in graphs:
        if h is None:
            continue
        g.add_nodes_from(h.nodes)
        for u, v, data in h.edges(data=True):
            for r in data.get("reasons", []):
                add_reason(g, u, v, dict(r))
    return g


def describe_edge(g: Digraph, u: str, v: str) -> str:
    """One line of why u must precede v."""
    parts = []
    for r in g[u][v]["reasons"]:
        parts.append(f"{r['pushed']} cannot reach its goal while {r['frozen']} stands at its "
                     f"{r['at']}")
    return f"{u} -> {v}: " + "; ".join(parts)
