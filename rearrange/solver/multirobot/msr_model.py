"""P4, the minimum sufficient robots, decided by CP-SAT models over symbolic robot counts
(Lindzey et al. 2014, Sec. 6: "a constrained integer minimization problem with bounded
variables").

MSR = the maximum over (start, goal) pairs that some team joins of the pair's fewest
robots, a max over pairs of a min.  Asked pair by pair (one P3 minimisation each) that is
thousands of minimisations on a roadmap of 70 nodes, and the few whose fewest robots
walk is longer than their first horizon spend seconds each proving the smaller team too
small at horizons where a longer walk still exists.  Where more robots never hurt
(``walk.monotone``: true of box and disc worlds) the question splits by the team size n
instead.  First the pairs no team joins are set aside: :func:`may_reach`, the least
occupancy invariant, clears most at once, and :func:`enough` robots' invariant the rest.

*does some pair need more than n robots?*  One inductive-invariant model
(``encodings.multirobot_invariant`` with the start chosen by the model: ``start[s]``,
some goal of it outside S) looks for a pair and a certificate that n robots cannot join
it from any placement, once per team size.  Feasible, the pair's exact P3 minimum (the
walk model, ``walk.cp_walk``) is a lower bound m > n on the MSR, and the question is
asked again for m; infeasible (or out of its deterministic work) it proves nothing, and

*does n suffice for every pair?*  Every remaining pair gets a walk of the walk model for
n robots, but one walk answers many pairs: every state of a node is a start placement, so
each stretch of a walk from node a to node b is a walk for the pair (a, b), and walks
found for n robots join where one ends in a state another passes through (the steps are
transitions of the state graph for n robots: their closure is reachability the models
proved).  A pair they do not join yet is first given a *bridge*, a walk model from the
states s's walks reach to the states that reach g (:func:`_bridge`): composed with the
walks at both ends it is a walk for the pair, mostly a push or two long.  A pair that
the walk model proves n robots cannot join (its horizon bound and completeness threshold
make that exact) is either joined by no team (``cp_walk`` without a
team: skipped) or has a minimum m > n, which becomes the bound; monotonicity keeps what
n robots were shown to do true for m.

So the answer is exact: a pair whose proven minimum is the bound (or, when no pair needs
more than the smallest pusher team, any pair, which needs a whole team for its first
push), and a walk of that many robots for every pair some team joins.  Where more robots
can hurt the split is unsound, and every pair gets its own minimisation.
"""
from __future__ import annotations

import numpy as np

from rearrange.budget import LimitReached
from rearrange.encodings.multirobot_invariant import build_invariant_model, decode_pair
from rearrange.encodings.multirobot_walk import build_bridge_model, decode_walk
from rearrange.encodings.run import solve_cp_sat
from rearrange.solver.multirobot import search as S
from rearrange.solver.multirobot.prepare import ncomp
from rearrange.solver.multirobot.walk import (FIND_PARAMS, cp_walk, hops, monotone,
                                              occupancy_bound, relevant, to_walk, too_few)

#: CP-SAT's deterministic time (about seconds) the pair-choosing invariant may take per
#: team size: deterministic, so that whether it speeds the question up does not depend on
#: the load; running out proves nothing (the walks decide).
CHOOSE_WORK = 30.0
#: The walks for every pair: the horizon is doubled this many times before the walk
#: model is asked to prove a team too small (a pair the invariant did not pick is
#: expected to have a walk; its proofs at a short horizon would be wasted).
DEEPEN = 3
#: Horizons the walk model gets for a pair's fewest robots before an invariant is asked
#: whether any team joins it (an unjoinable pair would deepen to the occupancy bound).
GIVE_UP = 2


def msr_by_model(prep, sids, budget, seed, stats):
    """(msr, (start, goal) or None) over the pairs of ``sids`` an FTG path joins."""
    sset = set(sids)
    # pairs an FTG path joins, less those the occupancy invariant proves no team joins
    may = may_reach(prep.ftg)
    nodes, row, hop = hops(prep.ftg)
    pairs = []
    for s in sids:
        after = (hop[row[s]] > 0).nonzero()[0]  # rows in node order
        pairs += [(s, nodes[i]) for i in after if nodes[i] in sset and may[nodes[i]] >> s & 1]
    stats.update(msr_pairs=len(pairs), msr_invariants=0, msr_walks=0,
                 msr_team_sizes_tried=0)
    if not pairs:
        return 0, None
    if not monotone(prep):
        return _pair_by_pair(prep, pairs, budget, seed, stats)
    # the first push of any pair takes a whole pusher team
    n = min(len(t) for _, _, d in prep.ftg.edges(data=True) for t in d["edge"].pushers)
    unjoined: set = set()  # pairs no team joins
    done: set = set()      # pairs a walk of at most n robots joins
    witness = None
    # does some pair need more than n robots?  (the invariant picks it)
    while True:
        budget.check("P4 model")
        stats["msr_team_sizes_tried"] += 1
        pair = _pair_beyond(prep, [p for p in pairs if p not in unjoined and p not in done],
                            n, budget, seed, stats)
        if pair is None:
            break
        m, walk = _minimum(prep, *pair, n, budget, seed, stats)
        if m is None:  # no team joins it; asking again costs a model of the whole
            unjoined.add(pair)  # roadmap, while the walks below find such pairs cheaply
            break
        n, witness = m, pair  # m > n: the invariant proved n too few
        done |= _stretches(walk, sset)
    # does n suffice for every pair?  (walks of the walk model, composed)
    graph = WalkGraph(row)  # the state transitions walks for n robots took
    reach: dict = {}
    # the farthest pairs first: their walks are long, and their stretches join many pairs
    for s, g in sorted(pairs, key=lambda p: (-hop[row[p[0]], row[p[1]]], p)):
        if (s, g) in done or (s, g) in unjoined:
            continue
        if reach.get(s, 0) >> row[g] & 1:
            continue
        # the walks only grow, so a cached set holds nodes still reached; it is
        # brought up to date only when it lacks the goal
        reach[s] = graph.reached(prep, s, n)
        if reach[s] >> row[g] & 1:
            continue
        budget.check("P4 model")
        stats["msr_walks"] += 1
        walk = _bridge(prep, graph, s, g, n, budget, seed, stats) if graph.bits else None
        if walk is not None:
            graph.add_path([state for state, _, _, _ in walk])
            continue
        found, walk, _, _ = cp_walk(prep, s, g, budget, seed, team=n, stats=stats,
                                    deepen=DEEPEN)
        if found != "found":  # proved: n robots cannot; does any team?
            m, walk = _minimum(prep, s, g, n, budget, seed, stats)
            if m is None:
                unjoined.add((s, g))
                continue
            # a bound m > n; what n robots did, m robots do (monotone)
            stats["msr_team_sizes_tried"] += 1
            for a in sids:
                bits = graph.reached(prep, a, n)
                done |= {(a, b) for b in sset if b != a and bits >> row[b] & 1}
            n, witness = m, (s, g)
            graph, reach = WalkGraph(row), {}
            done |= _stretches(walk, sset)
            continue
        graph.add_path([state for state, _, _, _ in walk])
    if witness is None:  # nobody needs more than the smallest team: any joined pair
        witness = next((p for p in pairs if p not in unjoined), None)
        if witness is None:
            return 0, None
    return n, witness


def _minimum(prep, s, g, n, budget, seed, stats):
    """(the fewest robots, a walk of that many) for a pair ``n`` robots are proved unable
    to join, or (None, None) when no team joins it.  The walk model is asked first for
    two horizons (a walk of n + 1 is then optimal at once); without one, an invariant
    for :func:`enough` robots proves no team can, or the exact minimisation decides."""
    found, walk, m, _ = cp_walk(prep, s, g, budget, seed, minimize=True, stats=stats,
                                at_least=n + 1, give_up=GIVE_UP)
    if found == "unknown":
        nodes = relevant(prep, s, g)[0]
        stats["msr_no_team_invariants"] = stats.get("msr_no_team_invariants", 0) + 1
        if too_few(prep, s, g, enough(prep, nodes), budget, seed, nodes, stats=stats):
            return None, None
        found, walk, m, _ = cp_walk(prep, s, g, budget, seed, minimize=True, stats=stats,
                                    at_least=n + 1)
    return (m, walk) if found == "found" else (None, None)


def enough(prep, nodes) -> int:
    """A team that joins a pair if any team does: some team joins it iff the occupancy
    abstraction has a walk, which then has a walk of fewer than ``occupancy_bound``
    steps, and a walk of T pushes needs no more robots than its pushers (``walk``); more
    robots never hurt (monotone).  So an invariant for this many robots proves that no
    team joins the pair."""
    size = max([len(t) for _, _, d in prep.ftg.edges(data=True) for t in d["edge"].pushers]
               + [1])
    return size * max(1, occupancy_bound(prep, nodes) - 1)


def may_reach(ftg) -> dict:
    """{node v: bitset of the starts s from which some team might push the object to v}:
    the least inductive invariant of the *occupancy template* "the object never reaches
    v from s" / "component k of v is empty whenever the object is at v", over all starts
    at once (one bit per start; Lindzey et al. 2014, Sec. 5's manipulation and
    conservation constraints, over-approximated).  From s every placement is allowed, so
    every component of s may be occupied; a push u -> v may be made from s when the
    object may be at u and every source component of one of its teams may be occupied;
    it then may occupy the team's end components and every component related to an
    occupied one (the m = 0 rule is dropped: that only allows more).  By induction on a
    walk, a state (v, m) reachable from s has s in ``reach[v]`` and s in ``occ[v, k]``
    for every k with m_k > 0: a goal v whose bits lack s is joined by no team (on the
    alcove world 518 of the 520 such pairs).  It proves only that: every count and
    every pair it leaves is decided by the CP-SAT models."""
    nodes = sorted(ftg.nodes)
    row = {v: i for i, v in enumerate(nodes)}
    base, k = {}, 0  # occ rows: node v's components from base[v]
    for v in nodes:
        base[v], k = k, k + ftg.nodes[v]["ncomp"]
    words = (len(nodes) + 63) // 64
    # starts as bits of uint64 words, one row per node / per component
    reach = np.zeros((len(nodes), words), dtype=np.uint64)
    occ = np.zeros((k, words), dtype=np.uint64)
    for v in nodes:
        bit = np.uint64(1) << np.uint64(row[v] % 64)
        reach[row[v], row[v] // 64] |= bit
        for c in range(ftg.nodes[v]["ncomp"]):
            occ[base[v] + c, row[v] // 64] |= bit
    # the pushes as index arrays: per team its edge, node u, two sources (one twice for a
    # single robot or a tandem from one component); its ends; the relations of the edges
    teams: list = []  # (edge, u, first source, second source)
    ends: list = []   # (team, occ row of an end component)
    rel: list = []    # (edge, occ row at u, occ row at v)
    heads: list = []  # per edge, the row of v
    for j, (u, v, d) in enumerate(sorted(ftg.edges(data=True), key=lambda e: e[:2])):
        heads.append(row[v])
        for team in d["edge"].pushers:
            srcs = [base[u] + b for b, _ in team]
            ends += [(len(teams), base[v] + c) for c in {c for _, c in team}]
            teams.append((j, row[u], srcs[0], srcs[-1]))
        rel += [(j, base[u] + a, base[v] + c) for a, c in d["edge"].relation]
    tm = np.asarray(teams, dtype=np.int64).reshape(-1, 4)
    en = np.asarray(ends, dtype=np.int64).reshape(-1, 2)
    rl = np.asarray(rel, dtype=np.int64).reshape(-1, 3)
    hd = np.asarray(heads, dtype=np.int64)
    while True:  # a round over every push at once, to the fixpoint (bits only grow)
        before = (reach.copy(), occ.copy())
        bits = reach[tm[:, 1]] & occ[tm[:, 2]] & occ[tm[:, 3]]
        used = np.zeros((len(hd), words), dtype=np.uint64)
        np.bitwise_or.at(used, tm[:, 0], bits)
        np.bitwise_or.at(reach, hd, used)
        np.bitwise_or.at(occ, en[:, 1], bits[en[:, 0]])
        np.bitwise_or.at(occ, rl[:, 2], used[rl[:, 0]] & occ[rl[:, 1]])
        if np.array_equal(before[0], reach) and np.array_equal(before[1], occ):
            break
    out = {}
    for v in nodes:
        b = 0
        for w in range(words - 1, -1, -1):
            b = (b << 64) | int(reach[row[v], w])
        # bit i of b is the start nodes[i]; the callers index by node id
        out[v] = sum(1 << nodes[i] for i in range(len(nodes)) if b >> i & 1) \
            if nodes != list(range(len(nodes))) else b
    return out


def _pair_beyond(prep, pairs, n, budget, seed, stats):
    """A pair of ``pairs`` that an inductive invariant proves ``n`` robots cannot join,
    or ``None`` (none has one, or the model's work ran out)."""
    if not pairs:
        return None
    model, vm = build_invariant_model(prep.ftg, None, None, n, pairs=pairs)
    stats["msr_invariants"] += 1
    try:
        out = solve_cp_sat(model, budget, seed=seed, work=CHOOSE_WORK)
    except LimitReached as exc:
        if exc.what != "work":
            raise
        return None
    if not out.feasible:
        return None
    return decode_pair(out.solver, vm)


#: Horizons a bridge gets (the distance between the two sets of states, then doubled)
#: before the pair is asked of the walk model of its own.
BRIDGE_TRIES = 2


def _bridge(prep, graph, s, g, n, budget, seed, stats):
    """A walk of the walk model for ``n`` robots that joins the pair (s, g) through the
    walks already found: from a state at s or one the transitions reach from s, to a
    state at g or one from which they reach g (``encodings.multirobot_walk``
    ``build_bridge_model``), or ``None``.  The transitions are the models' walks, so the
    composition is a walk for the pair; most bridges are a push or two, where a walk
    of the pair's own crossed the roadmap.  ``None`` proves nothing (the pair's own walk
    model decides)."""
    nodes, row, hop = hops(prep.ftg)
    starts = [(s, c) for c in S.initial_assignments(ncomp(prep, s), n)]
    sources: dict = {s: None}
    for v, c in sorted(graph.states_from(starts)):
        if v != s:
            sources.setdefault(v, []).append(c)
    targets: dict = {g: None}
    for v, c in sorted(graph.states_to(g)):
        if v != g:  # (none is at s: s's every state is a start, and g is not joined)
            targets.setdefault(v, []).append(c)
    src = np.asarray([row[v] for v in sources])
    tgt = np.asarray([row[v] for v in targets])
    big = np.iinfo(np.int32).max
    d_from = np.where(hop[src] < 0, big, hop[src]).min(axis=0)
    d_to = np.where(hop[:, tgt] < 0, big, hop[:, tgt]).min(axis=1)
    T = int(d_from[tgt].min())
    if T >= big:
        return None
    ds = {nodes[i]: int(x) for i, x in enumerate(d_from) if x < big}
    dt = {nodes[i]: int(x) for i, x in enumerate(d_to) if x < big}
    for _ in range(BRIDGE_TRIES):
        budget.check("P4 bridge")
        model, vm = build_bridge_model(prep.ftg, sources, targets, max(1, T), n, ds, dt)
        out = solve_cp_sat(model, budget, seed=seed, params=FIND_PARAMS)
        stats["msr_bridges"] = stats.get("msr_bridges", 0) + 1
        if out.feasible:
            return to_walk(prep, decode_walk(out.solver, vm))
        T = 2 * max(1, T)
    return None


def _stretches(walk, sids) -> set:
    """The pairs (a, b) of ``sids`` that stretches of ``walk`` join."""
    nodes = [state[0] for state, _, _, _ in walk]
    return {(a, b) for i, a in enumerate(nodes) for b in nodes[i + 1:]
            if a != b and a in sids and b in sids}


class WalkGraph:
    """The state transitions the walks for n robots took, with, per state, the FTG nodes
    the transitions reach from it (itself included) as a bitset over the rows of
    ``hops``.  The graph only grows, so the bitsets are kept up to date as each walk is
    added: the walk's own states from its end backwards, then every state whose
    successor's set grew, to the fixpoint.  (A search per query over the composed walks
    was a quarter of P4's time on the random roadmaps.)"""

    def __init__(self, row):
        self.row = row
        self.pred: dict = {}   # state -> states with a transition into it
        self.succ: dict = {}   # state -> states it has a transition into
        self.bits: dict = {}   # state -> bitset of the nodes it reaches

    def __contains__(self, state):
        return state in self.bits

    def add_path(self, states) -> None:
        bits, pred = self.bits, self.pred
        for x in states:
            if x not in bits:
                bits[x] = 1 << self.row[x[0]]
                pred[x], self.succ[x] = set(), set()
        grown = []
        for a, b in zip(states, states[1:]):
            pred[b].add(a)
            self.succ[a].add(b)
        for a, b in reversed(list(zip(states, states[1:]))):
            if bits[a] | bits[b] != bits[a]:
                bits[a] |= bits[b]
                grown.append(a)
        while grown:
            x = grown.pop()
            for p in pred[x]:
                if bits[p] | bits[x] != bits[p]:
                    bits[p] |= bits[x]
                    grown.append(p)

    def states_from(self, starts) -> set:
        """The states the transitions reach from ``starts`` (those in the graph)."""
        seen = {x for x in starts if x in self.bits}
        stack = list(seen)
        while stack:
            for y in self.succ[stack.pop()]:
                if y not in seen:
                    seen.add(y)
                    stack.append(y)
        return seen

    def states_to(self, g) -> list:
        """The states from which the transitions reach a state at node ``g``."""
        bit = 1 << self.row[g]
        return [x for x, b in self.bits.items() if b & bit]

    def reached(self, prep, s, n) -> int:
        """The nodes the walks reach from a placement of ``n`` robots at s, as a bitset
        over the rows of ``hops`` (s's own bit is set: callers ask about other nodes)."""
        out = 0
        for counts in S.initial_assignments(ncomp(prep, s), n):
            out |= self.bits.get((s, counts), 0)
        return out


def _pair_by_pair(prep, pairs, budget, seed, stats):
    """Where more robots can hurt: one exact P3 minimisation per pair."""
    best, pair = 0, None
    for s, g in pairs:
        found, _, m, _ = cp_walk(prep, s, g, budget, seed, minimize=True, stats=stats)
        stats["msr_walks"] += 1
        if found == "found" and m > best:
            best, pair = m, (s, g)
    return best, pair
