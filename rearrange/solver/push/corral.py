"""PI-corral pruning and corral deadlocks for the composite search (beyond the paper).

A *corral* is a connected area ``K`` of free cells the robot cannot reach; its *barrier*
``B`` is the set of bodies next to a cell of ``K`` (so ``K`` is enclosed by walls and ``B``).
The technique is the Sokoban solvers' (Junghanns & Schaeffer 2001; Damgaard's YASS,
"PI-corral pruning"), restated here with the conditions under which it is exact:

* **I** (only inward pushes): every push of a barrier body the robot could ever make
  before some barrier body moves -- from a cell that is not a wall, not in ``K`` and not a
  barrier body -- ends in ``K``, on a wall or on a barrier body (so it is an inward push,
  or impossible);
* **P** (all of them now): every inward push of that kind can be made now: its robot cell
  is in the robot's region.

Claim: if a corral is PI and *unsettled* (a barrier body is off every goal it may end on,
or ``K`` holds a goal or the robot's goal), then whenever a plan exists, one of that length
begins with one of the corral's inward pushes.  Proof: every plan must move a barrier body
(nothing else can change ``K`` or ``B``: a body enters ``K`` only from a cell next to it,
and those are walls or ``B``; the robot enters it only through a moved barrier body).  The
first push that moves a barrier body is, by I, inward, and by P it can be made now, into
the same free cell of ``K`` (nothing entered ``K`` before).  Making it first leaves every
earlier push legal (they touch neither ``K`` nor ``B``, and only a cell is freed), and the
robot then walks to the cell the barrier body left, so the plans meet again with the same
number of pushes.  So the search may expand only those pushes; A* stays optimal (by
induction on the fewest pushes, every solvable state keeps an optimal successor).  When
an unsettled PI-corral has no inward push at all, no plan exists: a *corral deadlock*.

The same holds for polyominoes word for word, with "a push ends in ``K``" meaning every
cell the body moves into is in ``K`` (then it frees only its own cells), and P asked of
every contact cell of such a push (the robot's cell after it depends on the contact).
Where sound: one body a push (``max_chain`` 1): a chain push could move a barrier body
from outside.  Contact rules only remove pushes, so the tests stay conservative.
"""
from __future__ import annotations

from rearrange.geometry.grid import DIRECTIONS, GridWorld
from rearrange.solver.push.space import DIR_ORDER


class CorralPruning:
    """``restrict(anchors, occ, lab, k)``: None (no unsettled PI-corral: expand every
    push), or the set of ``(body, direction)`` pushes to expand (empty: a deadlock)."""

    def __init__(self, world: GridWorld, contacts):
        self.world = world
        self.applies = world.max_chain == 1
        if not self.applies:
            return
        H, W = world.shape
        self.H, self.W = H, W
        self.wall = [x == 1 for x in world.walls.flat]
        self.shapes = [b.shape for b in world.bodies]
        self.contacts = contacts
        self._geo: dict = {}
        # every cell a goal placement covers: a corral holding one must be entered
        self.goal_cells: set[int] = set()
        for i, b in enumerate(world.bodies):
            for g in world.goal_anchors(i):
                self.goal_cells.update((g[0] + dr) * W + g[1] + dc for dr, dc in b.shape)
        self.goals = [{g[0] * W + g[1] for g in world.goal_anchors(i)}
                      for i in range(world.n)]
        rg = world.robot_goal
        self.robot_goal = None if rg is None else rg[0] * W + rg[1]

    def _flat(self, r: int, c: int) -> int | None:
        return r * self.W + c if 0 <= r < self.H and 0 <= c < self.W else None

    def geometry(self, i: int, a: int):
        """Body i at anchor a: ``(cells next to it, [(direction, contact cells, cells it
        moves into), ...])``, flat, None for a cell off the grid (cached)."""
        out = self._geo.get((i, a))
        if out is None:
            ar, ac = divmod(a, self.W)
            cells = {(ar + dr, ac + dc) for dr, dc in self.shapes[i]}
            around: set[tuple[int, int]] = set()
            pushes = []
            for name in DIR_ORDER:
                dr, dc = DIRECTIONS[name]
                around.update((r + dr, c + dc) for r, c in cells)
                contact = [self._flat(ar + o[0], ac + o[1]) for o in self.contacts[i][name]]
                lead = [self._flat(r + dr, c + dc) for r, c in cells
                        if (r + dr, c + dc) not in cells]
                if contact:
                    pushes.append((name, contact, lead))
            near = [self._flat(r, c) for r, c in sorted(around - cells)]
            out = (near, pushes)
            self._geo[(i, a)] = out
        return out

    def restrict(self, anchors, occ, lab, k):
        # barrier bodies of each corral (label of a free component the robot is not in)
        barrier: dict = {}
        for i, a in enumerate(anchors):
            for q in self.geometry(i, a)[0]:
                if q is not None and lab[q] and lab[q] != k:
                    barrier.setdefault(lab[q], set()).add(i)
        best = None
        for K in sorted(barrier):
            B = barrier[K]
            pushes = self._pi_pushes(K, B, anchors, occ, lab, k)
            if pushes is None or not self._unsettled(K, B, anchors, lab):
                continue
            if best is None or len(pushes) < len(best):
                best = pushes
                if not best:
                    break  # a corral deadlock: nothing to expand
        return best

    def _pi_pushes(self, K, B, anchors, occ, lab, k):
        """The corral's inward pushes if it is PI, else None."""
        out = set()
        wall = self.wall
        for i in sorted(B):
            for name, contact, lead in self.geometry(i, anchors[i])[1]:
                if any(t is None or wall[t] or occ[t] in B for t in lead):
                    continue  # blocked until a barrier body moves
                inward = all(lab[t] == K for t in lead)
                for r in contact:
                    if r is None or wall[r] or lab[r] == K or occ[r] in B:
                        continue  # the robot cannot stand there before a barrier body moves
                    if not inward:
                        return None  # a push out along the barrier: not I
                    if lab[r] != k:
                        return None  # an inward push the robot cannot make now: not P
                    out.add((i, name))
        return out

    def _unsettled(self, K, B, anchors, lab) -> bool:
        if any(anchors[i] not in self.goals[i] for i in B):
            return True
        if self.robot_goal is not None and lab[self.robot_goal] == K:
            return True
        return any(lab[g] == K for g in self.goal_cells)
