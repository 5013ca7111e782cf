"""Search of the composite configuration space CCS (Sec. II, IV): the basic planner.

States are ``(anchors of every body, robot region)``: the robot region is canonicalized
to its smallest cell, since the robot walks freely inside it.  Pushes may move a line of
up to ``max_chain`` touching bodies (m-sequential plans, Def. 3).

Uninformed (``heuristic=None``), the search is breadth-first in pushes: complete and
optimal in the number of pushes, exponential in the number of bodies -- the paper's basic
planner, the uninformed baseline of the benchmarks and the brute-force oracle of the
tests.  With the lower bound of :mod:`~rearrange.solver.push.ccs_heuristic` it is A*
(``weight`` 1: still optimal in pushes, and dead ends are cut) or weighted A*
(``weight`` > 1: plans at most ``weight`` times the fewest pushes, found much sooner);
``weight=None`` is greedy best-first and ``"novelty"`` best-first width search
(:class:`Novelty`), ELPLAN's fallback; ``macros`` adds greedy multi-push steps
(:func:`_rollout`).  Beyond the paper: this is what solves the problems outside the
ε^k-linear classes (docs/push_search.md).
"""
from __future__ import annotations

import gc
import heapq
import os
import struct
from array import array

import numpy as np

from rearrange.geometry.grid import DIRECTIONS, GridWorld, natural_key
from rearrange.geometry.label import label4
from rearrange.progress import Progress
from rearrange.result import Status
from rearrange.solver.push.lplan import Segment
from rearrange.solver.push.search import walk_moves
from rearrange.solver.push.space import DIR_ORDER, contact_offsets

_PAGE = os.sysconf("SC_PAGE_SIZE") if hasattr(os, "sysconf") else 4096


class _CCS:
    """The composite world on flat indices: occupancy, robot regions and pushes."""

    def __init__(self, world: GridWorld):
        self.world = world
        self.H, self.W = world.shape
        self.free0 = ~np.asarray(world.walls, dtype=bool).ravel()
        self.shapes = [[dr * self.W + dc for dr, dc in b.shape] for b in world.bodies]
        self.step = {n: DIRECTIONS[n][0] * self.W + DIRECTIONS[n][1] for n in DIR_ORDER}
        self._moves: dict = {}
        # contact offsets per body and direction, relative to the anchor, as (dr, dc)
        self.contacts = [contact_offsets(b) for b in world.bodies]
        # bodies looked at by name, not by listing: equal-priority states are then queued
        # in the same order however a caller listed the bodies (for a loaded file, the same)
        self.order = sorted(range(world.n), key=lambda i: natural_key(world.bodies[i].name))

    def occupancy(self, anchors) -> list:
        occ = [-1] * (self.H * self.W)
        for i, a in enumerate(anchors):
            for s in self.shapes[i]:
                occ[a + s] = i
        return occ

    def free(self, anchors) -> np.ndarray:
        free = self.free0.copy()
        free[[a + s for i, a in enumerate(anchors) for s in self.shapes[i]]] = False
        return free

    def labels(self, anchors) -> np.ndarray:
        lab, _ = label4(self.free(anchors).reshape(self.H, self.W))
        return lab.ravel()

    def chain(self, occ, anchors, first: int, name: str):
        """Bodies moved by pushing ``first`` in direction ``name``, or None if illegal."""
        dr, dc = DIRECTIONS[name]
        step = self.step[name]
        H, W = self.H, self.W
        chain, frontier = [first], [first]
        while frontier:
            nxt = []
            for i in frontier:
                for s in self.shapes[i]:
                    r, c = divmod(anchors[i] + s, W)
                    if not (0 <= r + dr < H and 0 <= c + dc < W):
                        return None
                    dest = anchors[i] + s + step
                    if not self.free0[dest]:
                        return None
                    j = occ[dest]
                    if j >= 0 and j not in chain:
                        chain.append(j)
                        nxt.append(j)
                        if len(chain) > self.world.max_chain:
                            return None
            frontier = nxt
        return chain

    def moves_at(self, i: int, a: int) -> list:
        """The pushes body i at anchor a may take, before the other bodies are looked at:
        ``(direction, contact cells, cells the body moves into)`` for every direction in
        which it fits between the walls (cached: a search revisits few placements)."""
        out = self._moves.get((i, a))
        if out is None:
            H, W = self.H, self.W
            ar, ac = divmod(a, W)
            cells = {a + s for s in self.shapes[i]}
            out = []
            for name in DIR_ORDER:
                dr, dc = DIRECTIONS[name]
                lead = []
                for s in self.shapes[i]:
                    r, c = divmod(a + s, W)
                    if not (0 <= r + dr < H and 0 <= c + dc < W):
                        break
                    dest = a + s + self.step[name]
                    if not self.free0[dest]:
                        break
                    if dest not in cells:
                        lead.append(dest)
                else:
                    contacts = [r * W + c for r, c in ((ar + o[0], ac + o[1])
                                                       for o in self.contacts[i][name])
                                if 0 <= r < H and 0 <= c < W and self.free0[r * W + c]]
                    if contacts:
                        out.append((name, contacts, lead))
            self._moves[(i, a)] = out
        return out

    @staticmethod
    def clear(occ, lead) -> bool:
        """No body in the cells a lone body moves into."""
        return all(occ[x] < 0 for x in lead)

    def pushes(self, anchors, occ, lab, k):
        """Yield ``(contact cell, direction, new anchors, robot after, bodies moved)`` of
        every legal push the robot can make from region k (``lab`` a list of labels)."""
        single = self.world.max_chain == 1
        for i in self.order:
            for name, contacts, lead in self.moves_at(i, anchors[i]):
                cells = [p for p in contacts if lab[p] == k]
                if not cells:
                    continue
                if single:
                    if not self.clear(occ, lead):
                        continue
                    new = anchors[:i] + (anchors[i] + self.step[name],) + anchors[i + 1:]
                    ch = [i]
                else:
                    ch = self.chain(occ, anchors, i, name)
                    if ch is None:
                        continue
                    new = list(anchors)
                    for j in ch:
                        new[j] += self.step[name]
                    new = tuple(new)
                # the robot ends in the cell it pushed into; with a polyomino that cell
                # (and so its region) depends on the contact
                for p in cells:
                    yield p, name, new, p + self.step[name], ch

    def solved(self, anchors, lab, k) -> bool:
        w = self.world
        if w.robot_goal is not None and lab[w.robot_goal[0] * self.W + w.robot_goal[1]] != k:
            return False
        for i, b in enumerate(w.bodies):
            if w.group_of[i] is None and anchors[i] != b.goal[0] * self.W + b.goal[1]:
                return False
        for members in w.groups:
            want = sorted(w.bodies[j].goal[0] * self.W + w.bodies[j].goal[1] for j in members)
            if want != sorted(anchors[j] for j in members):
                return False
        return True


def composite_search(world: GridWorld, budget, max_states: int | None = 3_000_000,
                     heuristic=None, weight: float | str | None = 1.0, macros: bool = False,
                     progress: bool = False, max_memory: float | None = None,
                     deadlocks: bool = True, corrals: bool = True, packing: bool = True,
                     tunnels: bool = True, learned: bool = False, bound: int | None = None):
    """Returns ``(status, segments, stats)``; status OPTIMAL, SOLVED, INFEASIBLE or LIMIT
    (the time, ``max_states`` generated states or ``max_memory`` megabytes of the process
    ran out: ``stats["limit"]`` says which).

    ``heuristic`` (a :class:`~rearrange.solver.push.ccs_heuristic.PushLowerBound`: per-body
    terms of a lower bound, None for a dead end) guides the search; without one it is
    breadth-first.  ``weight``: a number (weighted A*), None (greedy) or ``"novelty"``.
    ``deadlocks`` adds the freeze and frozen-matching tests of
    :mod:`~rearrange.solver.push.deadlock` (with a heuristic; they only cut states with no
    plan, so every guarantee stays); ``corrals`` expands only the pushes of an unsettled
    PI-corral when there is one (:mod:`~rearrange.solver.push.corral`: a plan of the fewest
    pushes survives, so every guarantee stays); ``packing`` adds goal macros along a
    packing order (:mod:`~rearrange.solver.push.packing`: extra successors, so
    completeness stays; not at weight 1); ``tunnels`` pushes a body on through a one-wide
    tunnel as one step (:mod:`~rearrange.solver.push.tunnel`: a plan of the fewest pushes
    survives; not at weight 1); ``learned`` (with ``deadlocks``) adds the deadlock patterns
    a bounded sub-search proves during the search (:mod:`~rearrange.solver.push.learned`:
    they only cut states with no plan).  OPTIMAL is claimed only when the search is uninformed
    or A* with weight 1 (the heuristic must then be consistent).

    ``bound`` (A* at weight 1 with a heuristic): only plans of fewer pushes are wanted, so a
    state whose pushes so far plus its lower bound reach it is cut (counted as a dead end);
    INFEASIBLE then says that no plan has fewer than ``bound`` pushes.
    """
    # the search makes millions of small objects and no reference cycles: the cyclic
    # collector would only walk them over and over (a third of the time at 20 bodies)
    enabled = gc.isenabled()
    gc.disable()
    # a terminal shows what holds the search: states generated against max_states, or
    # else the process's megabytes against max_memory
    by_states = _bar_by_states(max_states, max_memory)
    if by_states:
        total = int(max_states or 0)
    else:
        # not by states: max_states is None, so max_memory is not (see _bar_by_states)
        assert max_memory is not None
        total = int(max_memory)
    bar = Progress(total, "composite search, " + ("states" if by_states else "MB"),
                   quiet=not progress)
    try:
        return _search(world, budget, max_states, heuristic, weight, macros, bar, max_memory,
                       deadlocks, corrals, packing, tunnels, learned, bound)
    finally:
        bar.close()
        if enabled:
            gc.enable()


def rss_mb() -> float:
    """Resident memory of this process in megabytes (Linux ``/proc``; elsewhere the peak
    from ``getrusage``, an upper bound of the current one)."""
    try:
        with open("/proc/self/statm") as fh:
            return int(fh.read().split()[1]) * _PAGE / 2 ** 20
    except OSError:
        import resource
        return resource.getrusage(resource.RUSAGE_SELF).ru_maxrss / 1024


_DIR_INDEX = {name: k for k, name in enumerate(DIR_ORDER)}


class _Pack:
    """States packed as bytes: anchors and the robot's region or cell as unsigned integers
    of 2 or 4 bytes, the bound's terms as 4-byte ones (a group's term is a sum).  A tuple of
    20 anchors above 256 holds about 760 bytes of Python objects; its packing 73.  One push
    is an int (contact cell and direction), a macro's pushes bytes."""

    def __init__(self, cells: int, n: int, n_terms: int):
        code = "H" if cells < 1 << 16 else "I"
        self.code = code
        self._state = struct.Struct(f"<{n + 1}{code}")
        self._terms = struct.Struct(f"<{n_terms}I")

    def key(self, anchors, last: int) -> bytes:
        return self._state.pack(*anchors, last)

    def unkey(self, key: bytes) -> tuple:
        """``(anchors, last)`` of a packed state."""
        t = self._state.unpack(key)
        return t[:-1], t[-1]

    def terms(self, terms) -> bytes:
        return self._terms.pack(*terms) if terms else b""

    def unterms(self, packed: bytes) -> tuple:
        return self._terms.unpack(packed) if packed else ()

    @staticmethod
    def push(p: int, name: str) -> int:
        return p << 2 | _DIR_INDEX[name]

    def steps(self, steps) -> bytes:
        return array(self.code, [x for p, name in steps
                                 for x in (p, _DIR_INDEX[name])]).tobytes()

    def unsteps(self, packed) -> list:
        if isinstance(packed, int):
            return [(packed >> 2, DIR_ORDER[packed & 3])]
        a = array(self.code, packed)
        return [(a[k], DIR_ORDER[a[k + 1]]) for k in range(0, len(a), 2)]


def _bar_by_states(max_states, max_memory) -> bool:
    """Whether the progress bar counts generated states (else the process's megabytes)."""
    return max_states is not None or max_memory is None


def _search(world, budget, max_states, heuristic, weight, macros, bar, max_memory, deadlocks,
            corrals, packing, tunnels=True, learned=False, bound=None):
    by_states = _bar_by_states(max_states, max_memory)
    if bound is not None and (heuristic is None or weight != 1 or macros):
        raise ValueError("a bound on the pushes needs A* at weight 1 with a lower bound")
    ccs = _CCS(world)
    W = ccs.W
    n_terms = len(heuristic.singles) + len(world.groups) if heuristic is not None else 0
    pack = _Pack(ccs.H * W, world.n, n_terms)
    macros = macros and heuristic is not None  # a macro follows the bound
    start = tuple(a[0] * W + a[1] for a in world.start.anchors)
    robot0 = world.robot[0] * W + world.robot[1]
    freeze = None
    if deadlocks and heuristic is not None:
        from rearrange.solver.push.deadlock import FreezeTest
        freeze = FreezeTest(world, heuristic)
        if not freeze.applies:
            freeze = None
    fbounds = None
    if freeze is not None:
        from rearrange.solver.push.frozen import FrozenBounds
        fbounds = FrozenBounds(world, heuristic, budget)
    corral = None
    if corrals:
        from rearrange.solver.push.corral import CorralPruning
        corral = CorralPruning(world, ccs.contacts)
        if not corral.applies:
            corral = None
    packer = None
    if packing and heuristic is not None and weight != 1:
        from rearrange.solver.push.packing import PackingMacros
        packer = PackingMacros(world, budget)
        if not packer.applies:
            packer = None

    tunnel = None
    if tunnels and heuristic is not None and weight != 1:
        from rearrange.solver.push.tunnel import TunnelMacros
        tunnel = TunnelMacros(world)
        if not (tunnel.applies and tunnel.any):
            tunnel = None
    table = None
    if learned and freeze is not None:
        from rearrange.solver.push.learned import DeadlockTable
        table = DeadlockTable(world, budget)
        if not table.applies:
            table = None

    orders = _orders(world, ccs, heuristic, weight)
    # orders that read the expanded state's floor (the feature-space order)
    watchers = [o for o in orders if hasattr(o, "expanding")]

    # the tests' counters are kept (0) where a test does not apply: one set of keys
    stats = {"states": 0, "expanded": 0, "generated": 1, "dead_ends": 0,
             "deadlocks_freeze": 0, "deadlocks_corral": 0, "corral_pruned": 0,
             "goal_macros": 0, "tunnel_macros": 0, "deadlocks_learned": 0,
             "deadlocks_frozen_bound": 0}

    def priority(g, anchors, robot, old=None, moved=(), frozen=0, occ=None, parent=()):
        """(priority, heuristic terms, frozen bodies), or None for a dead end."""
        if heuristic is None:
            return [order(g, anchors, 0) for order in orders], None, 0
        hb = heuristic
        if frozen:
            if any(frozen >> i & 1 for i in moved):
                return None  # a frozen body moved: no plan does that (the freeze proof)
            hb = fbounds.get(anchors, frozen)
        terms = hb.terms(anchors, robot, old, moved)
        if terms is None:
            return None
        if freeze is not None:
            before = frozen
            dead, frozen = freeze.dead(anchors, moved if old is not None else
                                       range(len(anchors)), frozen, robot,
                                       fbounds.live(anchors, frozen))
            if dead:
                stats["deadlocks_freeze"] += 1
                return None
            while frozen != before:
                # the frozen bodies are walls from here on: the smaller problem's bound,
                # and its dead placements may freeze more bodies, any of them
                terms = fbounds.get(anchors, frozen).terms(anchors, robot)
                if terms is None:
                    stats["deadlocks_frozen_bound"] += 1
                    return None
                before = frozen
                dead, frozen = freeze.dead(anchors, range(len(anchors)), frozen, robot,
                                           fbounds.live(anchors, frozen))
                if dead:
                    stats["deadlocks_frozen_bound"] += 1
                    return None
            if table is not None and old is not None and \
                    table.dead(anchors, moved[0], occ, parent[moved[0]]):
                stats["deadlocks_learned"] += 1
                return None
        h = hb.bound(terms)
        if bound is not None and g + h >= bound:
            return None  # no plan through here has fewer than ``bound`` pushes
        return [order(g, anchors, h, moved) for order in orders], terms, frozen

    pr0 = priority(0, start, robot0)
    if pr0 is None:
        stats["dead_ends"] = 1
        return Status.INFEASIBLE, [], stats
    # one queue per order; entries: (priority, tie, g, packed anchors + robot cell, packed
    # terms, frozen bodies, parent key, the packed pushes [(contact cell, direction), ...]
    # from it).  Several orders take turns, one expansion each, over one closed set (the
    # alternation of Roeger & Helmert 2010): a state any of them likes is expanded soon.
    heaps: list[list] = [[] for _ in orders]

    def queue(prs, *entry):
        for hp, p in zip(heaps, prs):
            heapq.heappush(hp, (p,) + entry)

    queue(pr0[0], 0, 0, pack.key(start, robot0), pack.terms(pr0[1]), pr0[2], None, b"")
    turns = PORTFOLIO_TURNS if weight == "portfolio" and len(heaps) > 1 else \
        tuple(range(len(heaps)))
    turn = 0
    closed: dict = {}  # key (packed anchors + region) -> (parent key, packed pushes)
    touched: set = set()
    tie = 0
    goal_key = None
    check_memory = max_memory is not None
    max_memory = max_memory if check_memory else float("inf")
    while True:
        heap = heaps[turns[turn]]
        if not heap:
            live = [hp for hp in heaps if hp]
            if not live:
                break
            heap = live[0]
        if budget.expired() or (max_states is not None and stats["generated"] > max_states):
            stats["states"] = len(closed)
            stats["limit"] = "time" if budget.expired() else "states"
            return Status.LIMIT, [], stats
        _, _, g, packed, pterms, frozen, parent, steps = heapq.heappop(heap)
        if packed in touched:
            continue  # the same push reached again: its region is known to be closed
        touched.add(packed)
        anchors, robot = pack.unkey(packed)
        occ = ccs.occupancy(anchors)
        lab = ccs.labels(anchors)
        k = int(lab[robot])
        key = pack.key(anchors, int(np.argmax(lab == k)))
        lab = lab.tolist()  # Python lists index faster than arrays, cell by cell
        if key in closed:
            continue
        closed[key] = (parent, steps)
        turn = (turn + 1) % len(turns)
        for o in watchers:
            o.expanding(anchors, lab, max(lab))
        if ccs.solved(anchors, lab, k):
            goal_key = key
            break
        stats["expanded"] += 1
        if stats["expanded"] % 1024 == 1:  # the first expansion, then every 1024
            mb = rss_mb() if check_memory else 0.0
            if bar.enabled:
                bar.update((stats["generated"] if by_states else int(mb)) - bar.done)
            if mb > max_memory:
                # the states held (queue, closed and seen sets) are the memory: stop before
                # the operating system stops the process
                stats["states"] = len(closed)
                stats["limit"] = "memory"
                return Status.LIMIT, [], stats
        terms = pack.unterms(pterms) if heuristic is not None else None
        allowed = None if corral is None else corral.restrict(anchors, occ, lab, k)
        if allowed is not None:
            stats["corral_pruned"] += 1
            if not allowed:
                stats["deadlocks_corral"] += 1
                continue
        for p2, name2, new, q, moved in ccs.pushes(anchors, occ, lab, k):
            if allowed is not None and (moved[0], name2) not in allowed:
                continue
            run = tunnel.run(occ, moved[0], new[moved[0]], name2) if tunnel else None
            if run:
                # pushed on through the tunnel: the robot ends behind the body
                i, d = moved[0], ccs.step[name2]
                steps2 = pack.steps([(p2, name2)] + [(c - 2 * d, name2) for c in run])
                new = new[:i] + (run[-1],) + new[i + 1:]
                q = run[-1] - d
                stats["tunnel_macros"] += 1
            else:
                steps2 = pack.push(p2, name2)
            g2 = g + 1 + (len(run) if run else 0)
            pr = priority(g2, new, q, terms, moved, frozen, occ, anchors)
            if pr is None:
                stats["dead_ends"] += 1
                continue
            tie += 1
            stats["generated"] += 1
            queue(pr[0], tie, g2, pack.key(new, q), pack.terms(pr[1]), pr[2], key, steps2)
            if macros and len(moved) == 1 and not run:
                roll = _rollout(ccs, heuristic, new, q, moved[0], pr[1])
                if roll is not None:
                    new2, q2, terms2, more = roll
                    fr2 = pr[2]
                    if freeze is not None:
                        dead, fr2 = freeze.dead(new2, moved, fr2, q2)
                        if dead:
                            continue
                    tie += 1
                    stats["macros"] = stats.get("macros", 0) + 1
                    h2 = heuristic.bound(terms2)
                    queue([order(g + 1 + len(more), new2, h2, moved)
                           for order in orders],
                          tie, g + 1 + len(more), pack.key(new2, q2), pack.terms(terms2),
                          fr2, key, pack.steps([(p2, name2)] + more))
        target = packer.next_goal(anchors) if packer is not None else None
        if target is not None:
            if parent is None:
                movers: list | range = ccs.order
            else:  # the body the last push moved: one cell beyond the robot
                p0, name0 = pack.unsteps(steps)[-1]
                movers = [occ[p0 + 2 * ccs.step[name0]]]
            for i in movers:
                pushes = packer.macro(anchors, lab, k, i, target)
                if not pushes:
                    continue
                new = anchors[:i] + (target,) + anchors[i + 1:]
                p_last, name_last = pushes[-1]
                q = p_last + ccs.step[name_last]
                pr = priority(g + len(pushes), new, q, terms, (i,), frozen, occ, anchors)
                if pr is None:
                    stats["dead_ends"] += 1
                    continue
                tie += 1
                stats["generated"] += 1
                stats["goal_macros"] += 1
                queue(pr[0], tie, g + len(pushes), pack.key(new, q), pack.terms(pr[1]),
                      pr[2], key, pack.steps(pushes))
    stats["states"] = len(closed)
    if goal_key is None:
        return Status.INFEASIBLE, [], stats
    optimal = heuristic is None or (weight == 1 and not macros)
    return (Status.OPTIMAL if optimal else Status.SOLVED), \
        [_rebuild(ccs, closed, goal_key, pack)], stats


def _rollout(ccs, heuristic, anchors, robot, i, terms):
    """A macro-push: keep pushing body i, from the robot's region each time, while a push
    lowers its term of the bound -- the nonpreemptive pushes of Sec. VI made greedy and
    interruptible.  Returns ``(anchors, robot, terms, pushes)`` or None (group members,
    whose term is the group's, and bodies that cannot improve)."""
    pos = heuristic.position.get(i)
    if pos is None:
        return None
    steps = []
    while terms[pos] > 0:
        lab = ccs.labels(anchors)
        k = lab[robot]
        occ = ccs.occupancy(anchors)
        for name, contacts, lead in ccs.moves_at(i, anchors[i]):
            cells = [p for p in contacts if lab[p] == k]
            if not cells or not ccs.clear(occ, lead):
                continue
            new = anchors[:i] + (anchors[i] + ccs.step[name],) + anchors[i + 1:]
            q = cells[0] + ccs.step[name]
            t = heuristic.terms(new, q, terms, [i])
            if t is not None and t[pos] < terms[pos]:
                steps.append((cells[0], name))
                anchors, robot, terms = new, q, t
                break
        else:
            break
    return (anchors, robot, terms, steps) if steps else None


def _breadth_first(g, anchors, h, moved=()):
    return (g, 0)


#: The orders ``weight="portfolio"`` alternates: best-first width search, then greedy.
PORTFOLIO = ("novelty", None)
#: The queue each expansion is taken from, in turn (indices into PORTFOLIO).
PORTFOLIO_TURNS = (0, 1)
#: The orders of ``weight="fess"``: the feature-space order beside the portfolio's two.
FESS_PORTFOLIO = ("novelty", None, "fess")


def _orders(world, ccs, heuristic, weight) -> list:
    """The priority functions ``order(g, anchors, h, moved)`` of the search's queues: one,
    or for ``weight="portfolio"`` those of :data:`PORTFOLIO` and for ``weight="fess"`` those
    of :data:`FESS_PORTFOLIO`, taking turns."""
    if heuristic is None:
        return [_breadth_first]
    out: list = []
    for w in (PORTFOLIO if weight == "portfolio" else FESS_PORTFOLIO if weight == "fess"
              else (weight,)):
        if w == "novelty":
            W = ccs.W
            goals = [{g[0] * W + g[1] for g in world.goal_anchors(i)} for i in range(world.n)]
            out.append(Novelty(goals, ccs.H * W))
        elif w == "fess":
            from rearrange.solver.push.fess import FeatureOrder
            W = ccs.W
            goals = [{g[0] * W + g[1] for g in world.goal_anchors(i)} for i in range(world.n)]
            out.append(FeatureOrder(world, goals, ccs.free0, ccs.shapes, ccs.step))
        else:
            out.append(_weighted(w))
    return out


def _weighted(weight):
    """Weighted A*'s priority ``g + weight h`` (greedy, ``h``, for weight None), ties to
    the lower bound."""
    def order(g, anchors, h, moved=()):
        return ((h if weight is None else g + weight * h), h)
    return order


class Novelty:
    """Best-first width search's order (Lipovetzky & Geffner 2017, BFWS(f5)-like).

    States are partitioned by (bound h, bodies on a goal).  Within its partition a state
    has novelty 1 when it puts some body on a cell where no state of the partition had
    it, novelty 2 when a body just pushed meets another body's placement for the first
    time (the pairs a push can make new), else 3; the order is (novelty, h).  Blind to
    the bound's plateaus, this spreads the search over placements instead of reshuffling
    the same few bodies (measured on the random mazes: docs/push_search.md)."""

    def __init__(self, goals, cells: int | None = None):
        self.goals = goals  # per body, the flat goal anchors it may end on
        # an atom (body i at anchor a) is the int i * cells + a, a pair of atoms the int
        # atom * n_atoms + atom: sets of small ints hash and compare faster than tuples
        self.cells = cells if cells is not None else 1 + max(
            (g for gs in goals for g in gs), default=0)
        self.atoms: dict = {}
        self.pairs: dict = {}

    def __call__(self, g, anchors, h, moved=()):
        goals = self.goals
        on = 0
        for i, a in enumerate(anchors):
            if a in goals[i]:
                on += 1
        key = (h, on)
        C = self.cells
        atoms = [i * C + a for i, a in enumerate(anchors)]
        seen = self.atoms.get(key)
        if seen is None:
            self.atoms[key] = set(atoms)
            return (1, h)
        if not seen.issuperset(atoms):
            seen.update(atoms)
            return (1, h)
        pairs = self.pairs.setdefault(key, set())
        fresh = False
        M = C * len(anchors)
        for i in moved:
            base = atoms[i] * M
            for j, x in enumerate(atoms):
                if j != i:
                    pr = base + x
                    if pr not in pairs:
                        pairs.add(pr)
                        fresh = True
        return (2 if fresh else 3, h)


def _rebuild(ccs: _CCS, closed: dict, goal_key, pack: _Pack) -> Segment:
    """The moves of the path to ``goal_key``: walk to each contact, push; walk home."""
    pushes: list[tuple[int, str]] = []
    key = goal_key
    while closed[key][0] is not None:
        parent, steps = closed[key]
        pushes[:0] = pack.unsteps(steps)
        key = parent
    world, W = ccs.world, ccs.W
    anchors = tuple(a[0] * W + a[1] for a in world.start.anchors)
    moves: list[str] = []
    robot = world.robot[0] * W + world.robot[1]
    for p, name in pushes:
        walk = walk_moves(ccs.free(anchors).tolist(), W, robot, p)
        assert walk is not None  # the search pushed from p: it was in the robot's region
        moves.append(walk)
        moves.append(name.upper())
        occ = ccs.occupancy(anchors)
        robot = p + ccs.step[name]
        new = list(anchors)
        for j in ccs.chain(occ, anchors, occ[robot], name):
            new[j] += ccs.step[name]
        anchors = tuple(new)
    if world.robot_goal is not None:
        walk = walk_moves(ccs.free(anchors).tolist(), W, robot,
                          world.robot_goal[0] * W + world.robot_goal[1])
        assert walk is not None  # solved() checked the goal cell is in the robot's region
        moves.append(walk)
    return Segment(None, "".join(moves), len(pushes), kind="composite")
