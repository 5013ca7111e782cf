"""Growing the hyper-graph like a bidirectional tree planner (Krontiris et al. 2014, Sec. IV-D).

The paper grows two trees of hyper-nodes, from the start and from the goal hyper-node, "similarly
to a bidirectional tree sampling-based planner (e.g. EST)": each step selects a node of one tree,
a seed arrangement agreeing with its signature, and builds an RPG around the seed (Alg. 2).  The
trees are joined when an RPG holds ``k`` poses on which a node of each tree can put the objects.

Two trees of random seeds meet only by chance in the space of arrangements, and on a crowded
shelf (``k >= 12``: ``C(48, 12)`` sets of poses) they do not: a profile of a failing ``k = 12``
trial showed the start tree stalled at 10 of the goal's 12 poses after 2 600 RPGs, every step
expanding a node drawn uniformly from 17 000.  As in bidirectional planners since RRT-Connect, a
*directed* step therefore grows a tree from its node nearest to the other tree towards that
tree's nearest arrangement: :class:`Frontier` keeps, per tree, concrete arrangements of its nodes
and each one's best match in the other tree (the most common poses), and the step seeds the RPG
with the node's arrangement closest to the match and takes its blank poses from the match.  Each
choice is penalised by how often it was expanded, so that a pair that cannot get closer (an object
in the way of the match's poses) lets its neighbours take over: a best-first search over the
closest pairs.  A pair expanded again starts a *detour* instead
(:mod:`~rearrange.solver.pebble.detour`): the move that would close its gap is blocked by
objects the arm sweeps over, and the detour's RPGs park them one at a time and then make the
move, each of its arrangements ranked at least as the pair it left from.  A pair's history is
also its *gap*'s (the poses to close on either side, hence the same closing moves and
blockers): on a crowded shelf every RPG adds fresh pairs as close as the best, each selected
once, so a fresh pair whose gap was selected :data:`_GAP` times starts the detour at once
(unless the gap is *stuck*: no detour can start on it).  Undirected EST steps
(low out-degree first) keep the growth probabilistically complete.
"""
from __future__ import annotations

import numpy as np
from networkx.utils import UnionFind

from rearrange.solver.pebble.detour import detour_step, start_detour, swept
from rearrange.solver.pebble.rpg import create_rpg, sample_pumped_arrangement
from rearrange.solver.pebble.signatures import arrangement_with, signature_of

#: how much one expansion of a pair lowers its rank, in common poses: after two expansions a
#: pair yields to the pairs one pose farther apart
_TRIED = 0.5
#: selections of pairs with one gap (the same poses to close on either side) after which a
#: fresh pair with that gap counts as expanded before, so that its step starts a detour: on
#: a crowded shelf every RPG adds new arrangements as close as the best, each with the same
#: blocked closing move, and a per-pair count alone never reaches the detour (k = 12, b = 3:
#: 570 RPGs, none a detour).  Fewer (3) started futile detours on pairs a plain step would
#: soon close (k = 12, b = 1 and 4 took 2-3x longer); measured in docs/pebble.md
_GAP = 8


class Trees(UnionFind):
    """networkx's union-find over hyper-nodes, keeping every tree's members as well: the
    growth draws a node from a tree, and listing a tree by scanning all nodes was a third
    of a ``k = 12`` trial's time."""

    def __init__(self):
        super().__init__()
        self.members: dict = {}

    def add(self, v) -> None:
        self[v]  # a tree of its own
        self.members[v] = [v]

    def find(self, v):
        return self[v]

    def union(self, u, v) -> None:  # two nodes (networkx: any number)
        a, b = self[u], self[v]
        if a == b:
            return
        super().union(a, b)
        root = self[a]
        self.members[root] += self.members.pop(b if root == a else a)


class Frontier:
    """Concrete arrangements of the two trees' nodes, each with its nearest arrangement in the
    other tree (a 0/1 row per arrangement: the overlaps with a new one are one product)."""

    def __init__(self, n_poses: int):
        self.P = n_poses
        self.rows = [np.zeros((64, n_poses), dtype=np.float32) for _ in range(2)]
        self.n = [0, 0]
        self.node: list[list] = [[], []]
        self.arr: list[list] = [[], []]
        self.best = [np.zeros(64), np.zeros(64)]                 # common poses with the match
        self.match = [np.zeros(64, dtype=np.int64) for _ in range(2)]
        self.tried = [np.zeros(64), np.zeros(64)]
        self.floor = [np.zeros(64), np.zeros(64)]                # rank kept along a detour
        self.plan: list[dict] = [{}, {}]                         # index -> detour's moves left
        self.seen: list[dict] = [{}, {}]                         # arrangement -> index
        self.last: tuple[int, int] = (0, -1)                     # (side, index) selected
        self.gaps: dict = {}                                     # gap -> times selected
        self.stuck: set = set()                                  # gaps no detour starts on
        self.last_gap: tuple | None = None                       # the gap selected last

    def add(self, side: int, node: int, arrangement, floor: float = 0.0, plan=None) -> None:
        """Record an arrangement of ``node`` in tree ``side``.  ``floor``: the rank it
        gets at least (a detour's steps hold fewer of the other tree's poses than the pair
        they started from, yet are to be expanded next); ``plan``: the detour's moves left
        (:mod:`~rearrange.solver.pebble.detour`)."""
        arrangement = tuple(sorted(int(p) for p in arrangement))
        if arrangement in self.seen[side]:
            i = self.seen[side][arrangement]
            self.floor[side][i] = max(self.floor[side][i], floor)
            if plan:
                self.plan[side].setdefault(i, plan)
            return
        i = self.n[side]
        self.seen[side][arrangement] = i
        if i == len(self.rows[side]):                            # grow the arrays by doubling
            self.rows[side] = np.concatenate([self.rows[side], np.zeros_like(self.rows[side])])
            for field in (self.best, self.match, self.tried, self.floor):
                field[side] = np.concatenate([field[side], np.zeros_like(field[side])])
        self.floor[side][i] = floor
        if plan:
            self.plan[side][i] = plan
        row = np.zeros(self.P, dtype=np.float32)
        row[list(arrangement)] = 1.0
        self.rows[side][i] = row
        self.node[side].append(node)
        self.arr[side].append(arrangement)
        self.n[side] += 1
        o = 1 - side
        if self.n[o]:
            common = self.rows[o][:self.n[o]] @ row
            j = int(np.argmax(common))
            self.best[side][i], self.match[side][i] = common[j], j
            better = np.flatnonzero(common > self.best[o][:self.n[o]])
            self.best[o][better] = common[better]
            self.match[o][better] = i
        else:
            self.best[side][i], self.match[side][i] = -1.0, -1

    def score(self, side: int) -> np.ndarray:
        """Each arrangement's rank: its common poses with its match (at least its floor),
        less :data:`_TRIED` per expansion."""
        n = self.n[side]
        return np.maximum(self.best[side][:n], self.floor[side][:n]) - \
            _TRIED * self.tried[side][:n]

    def select(self, side: int, rng):
        """``(node, target, arrangement, tried)``: the node of tree ``side`` whose
        arrangement is nearest the other tree's (ties drawn at random, repeated choices
        penalised), that nearest arrangement, the node's own, and how often it was chosen
        before; None while the other tree has none."""
        n, o = self.n[side], 1 - side
        if not n or not self.n[o]:
            return None
        score = self.score(side)
        top = np.flatnonzero(score == score.max())
        i = int(top[int(rng.integers(len(top)))])
        self.tried[side][i] += 1
        self.last = (side, i)
        mine, match = self.arr[side][i], self.arr[o][int(self.match[side][i])]
        # a pair's history is its gap's: another pair with the same poses to close (the same
        # closing moves, so the same blockers) counts as this one expanded before
        gap = (side, frozenset(mine) - frozenset(match), frozenset(match) - frozenset(mine))
        seen = self.gaps.get(gap, 0)
        before = max(int(self.tried[side][i]) - 1, int(seen >= _GAP and gap not in self.stuck))
        self.gaps[gap] = seen + 1
        self.last_gap = gap
        return self.node[side][i], match, mine, before


def ranked_arrangement(components, signature, tiers, rng) -> tuple:
    """The arrangement with ``signature`` that takes, in each component, the poses of
    ``tiers[0]`` first, then those of ``tiers[1]``, and so on (ties in random order).  With
    ``(target, not the seed)`` it is a node's arrangement nearest the target and, among
    those, farthest from the seed: the RPG's move that clears the way (an object taken off a
    pose the target needs, or out of the arm's way to it) leaves the overlap with the target
    unchanged, and keeping the seed itself would hide it from the next step."""
    out = []
    for comp, count in zip(components, signature):
        poses = [int(p) for p in rng.permutation(sorted(comp))] if len(comp) > 1 else list(comp)
        rank = lambda p: next((i for i, t in enumerate(tiers) if p in t), len(tiers))
        out += sorted(poses, key=rank)[:count]
    return tuple(sorted(out))


def reachable_blanks(hg, seed, candidates, b: int, rng) -> list:
    """Up to ``b`` poses, drawn in random order from those beside ``seed``, to each of which
    some object of the seed can be moved with the others standing (a conflict-free path):
    blank poses for an RPG around the seed that give it at least one move.  With ``b = 1`` a
    uniformly drawn blank on a crowded shelf is almost never such a pose, and the RPG then
    holds the seed alone; the test is the RPG's own edge test for the pairs it would hold, so
    its answers are memoised for CREATE_RPG."""
    taken = set(seed)
    free = [int(z) for z in candidates if z not in taken
            and not any(hg.overlap[z, q] for q in taken)]
    out: list = []
    for z in (int(z) for z in rng.permutation(free)) if free else ():
        if any(hg.search.free_path_exists(p, z, taken - {p}) for p in sorted(taken)):
            out.append(z)
            if len(out) == b:
                break
        if hg.budget is not None:
            hg.budget.tick("hyper-graph: blank poses")
    return out


def _detour(hg, frontier, picked, target, candidates, rng):
    """A detour's next step from the selected arrangement (:mod:`detour`): ``(blank, after,
    moves left, poses to keep empty, floor)``, or None.  A detour starts where the pair's
    plain step was tried before and continues where one left off."""
    side, i = frontier.last
    stack = frontier.plan[side].get(i)
    if stack is None and picked[3]:
        stack = start_detour(hg, picked[2], target, rng)
        if stack is None:                 # every closing move of the gap has many blockers:
            frontier.stuck.add(frontier.last_gap)   # its fresh pairs get plain steps again
    if not stack:
        return None
    found = detour_step(hg, picked[2], stack, candidates, target, rng)
    if found is None:
        return None
    blank, after, left = found
    moved = next(iter(set(picked[2]) - set(after)))
    # the rank of the pair the detour left from, before this expansion of it
    rank = max(frontier.best[side][i], frontier.floor[side][i]) - _TRIED * picked[3]
    return blank, after, left, swept(hg, picked[2], moved, blank), float(rank)


def grow(hg, rng, b: int, start_node: int, goal_node: int, candidates, budget, max_rpgs: int,
         progress=None, targets=((), ()), bias: float = 0.0) -> bool:
    """Grow ``hg`` until its start and goal nodes are connected (Sec. IV-D); False when the
    budget, ``max_rpgs`` or the room for new RPGs runs out.

    Steps alternate between the two trees.  With probability ``bias`` a step is directed (see
    the module docstring): the node and target come from :class:`Frontier`; otherwise the node
    is drawn from its tree with weight ``1 / (1 + out-degree)`` (EST) and the target is the
    other tree's root arrangement (``targets``).  The seed is the node's arrangement holding
    the most target poses (Alg. 2 receives it), the blank poses are target poses first."""
    frontier = Frontier(hg.overlap.shape[0])
    frontier.add(0, start_node, targets[1])
    frontier.add(1, goal_node, targets[0])
    side, misses = 0, 0
    hg.budget = budget
    while not hg.connected(start_node, goal_node):
        if progress is not None:            # seconds used, or RPGs made without a limit
            progress.done = (int(budget.elapsed()) if budget.time_limit is not None
                             else len(hg.rpgs)) - 1
            progress.update(1)
        if budget.expired() or len(hg.rpgs) >= max_rpgs or misses > 100 * max_rpgs:
            return False
        root = (start_node, goal_node)[side]
        picked = frontier.select(side, rng) if rng.random() < bias else None
        if picked is not None:
            u, target = picked[:2]
        else:
            tree = hg.trees.members[hg.trees.find(root)]
            weights = np.array([1.0 / (1 + hg.graph.out_degree(u)) for u in tree])
            u = tree[int(rng.choice(len(tree), p=weights / weights.sum()))]
            target = targets[side]
        target = set(target)
        nu = hg.nodes[u]
        comps = hg.rpgs[nu.rpg].components
        step = _detour(hg, frontier, picked, target, candidates, rng) if picked else None
        pool = candidates
        blanks: set | list
        if step is not None and picked is not None:   # a detour's step: seed, blank, after
            seed, blanks = picked[2], [step[0]]
            # the RPG's other blanks off the step's path (CREATE_RPG counts them occupied)
            pool = [z for z in candidates if z not in step[3]]
        else:
            found = (ranked_arrangement(comps, nu.signature, (target, set(picked[2])), rng)
                     if picked is not None        # nearest the target, then the pool's own
                     else arrangement_with(comps, nu.signature, rng, prefer=target))
            assert found is not None              # a node's signature is attainable
            seed = found
            # the blanks: the target's poses, except when the pair was expanded before (its
            # target poses gave no move then) -- poses an object of the seed can move to, to
            # clear the way to them
            blanks = (target - set(seed) if picked is None or not picked[3]
                      else reachable_blanks(hg, seed, candidates, b, rng))
        poses = sample_pumped_arrangement(hg.overlap, hg.k + b, rng, seed=seed,
                                          candidates=pool, prefer=blanks,
                                          least=hg.k + min(b, 1))
        if poses is None:                     # no room for a blank pose around this seed
            misses += 1
            side ^= 1
            continue
        rpg = create_rpg(hg.search, poses, hg.cache, budget, hg.k)
        made = (rpg.poses, signature_of(rpg.components, seed))
        if made in hg.made:                   # this RPG grown from this signature: no news
            misses += 1
            side ^= 1
            continue
        hg.made.add(made)
        new = hg.create_hypernodes(rpg, seed=seed)
        tree_root = hg.trees.find(root)
        away = set(rpg.poses) - set(seed)
        if picked is not None:                # a detour's rank, kept while it gains ground
            i = frontier.last[1]
            parent_best, parent_floor = frontier.best[side][i], frontier.floor[side][i]
        for v in new:                          # the new nodes that joined this tree
            if hg.trees.find(v) == tree_root:
                arr = ranked_arrangement(rpg.components, hg.nodes[v].signature,
                                         (target, away), rng)
                frontier.add(side, v, arr)
                if picked is not None and parent_floor:
                    j = frontier.seen[side][tuple(sorted(arr))]
                    if frontier.best[side][j] >= parent_best:
                        frontier.floor[side][j] = max(frontier.floor[side][j], parent_floor)
        if step is not None:
            sig = signature_of(rpg.components, step[1])
            v = hg.index.get((len(hg.rpgs) - 1, sig))
            if v is not None and hg.trees.find(v) == tree_root:
                frontier.add(side, v, step[1], floor=step[4], plan=step[2])
        side ^= 1
    return True
