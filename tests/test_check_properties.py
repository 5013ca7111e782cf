"""``check`` cannot be fooled: random mutations of valid plans (one move, one waypoint, one
push target, a non-finite or huge value) are accepted only when an independent replay,
written here from the formats' definitions in DESIGN.md and sharing no code with the
checkers, accepts them too.  Hypothesis draws the mutations (which step, which letter,
which offset), so a failure shrinks to one small change."""
import copy
import json
import math
from pathlib import Path

import pytest
from hypothesis import HealthCheck, event, given, settings
from hypothesis import strategies as st

import rearrange
from rearrange.errors import PlanError

ROOT = Path(__file__).resolve().parent.parent
PUSH = [ROOT / "instances/push/p2_linear.json", ROOT / "instances/push/fig8_contact_mode.json",
        ROOT / "instances/push/chain_double_push.json"]
DOORWAY = ROOT / "instances/multirobot/doorway.json"
SETTINGS = settings(max_examples=40, deadline=None,
                    suppress_health_check=[HealthCheck.function_scoped_fixture,
                                           HealthCheck.too_slow])


# ------------------------------------------------------------------ push: an oracle replay

def push_oracle(data: dict, moves: str) -> bool:
    """Replay LURD on the instance file's own grids (DESIGN.md, grid-push)."""
    rows, goal = data["map"], data["goal"]
    walls = {(r, c) for r, row in enumerate(rows) for c, ch in enumerate(row) if ch == "#"}
    h, w = len(rows), len(rows[0])
    cells, target, robot, robot_goal = {}, {}, None, None
    for grid, into in ((rows, cells), (goal, target)):
        for r, row in enumerate(grid):
            for c, ch in enumerate(row):
                if ch == "@":
                    if grid is rows:
                        robot = (r, c)
                    else:
                        robot_goal = (r, c)
                elif ch not in "# .-_":
                    into.setdefault(ch, set()).add((r, c))
    contacts, cof = data.get("contacts", {}), data.get("cof", {})
    centre = {b: cof.get(b, [sum(r for r, _ in cs) / len(cs), sum(c for _, c in cs) / len(cs)])
              for b, cs in cells.items()}
    step = {"l": (0, -1), "r": (0, 1), "u": (-1, 0), "d": (1, 0)}
    expanded, count = "", ""
    for ch in moves:
        if ch.isdigit():
            count += ch
        elif not ch.isspace():
            expanded += ch * int(count or 1)
            count = ""
    for ch in expanded:
        dr, dc = step[ch.lower()]
        nxt = (robot[0] + dr, robot[1] + dc)
        if nxt in walls or not (0 <= nxt[0] < h and 0 <= nxt[1] < w):
            return False
        owner = {cell: b for b, cs in cells.items() for cell in cs}
        if ch.islower():
            if nxt in owner:
                return False
            robot = nxt
            continue
        if nxt not in owner:
            return False
        first = owner[nxt]
        if contacts.get(first) == "cof":
            k = 0 if dr == 0 else 1   # a row push: the robot's row within 0.5 of the centre
            if abs(robot[k] - centre[first][k]) > 0.5:
                return False
        chain, todo = [first], [first]
        while todo:
            b = todo.pop()
            for r, c in cells[b]:
                dest = (r + dr, c + dc)
                if dest in walls or not (0 <= dest[0] < h and 0 <= dest[1] < w):
                    return False
                o = owner.get(dest)
                if o is not None and o not in chain:
                    chain.append(o)
                    todo.append(o)
        if len(chain) > data.get("max_chain", 1):
            return False
        for b in chain:
            cells[b] = {(r + dr, c + dc) for r, c in cells[b]}
            if contacts.get(b) == "cof" or b in cof:
                centre[b] = [centre[b][0] + dr, centre[b][1] + dc]
        robot = nxt
    if any(cells[b] != target[b] for b in cells):
        return False
    return robot_goal is None or robot == robot_goal


@pytest.fixture(scope="module")
def push_cases():
    out = []
    for path in PUSH:
        world = rearrange.load(path)
        res = rearrange.solve(world, seed=0, time_limit=30)
        assert res
        plan = rearrange.plan_to_dict(world, res)
        data = json.loads(path.read_text())
        assert rearrange.check(world, plan) and push_oracle(data, plan["moves"])
        out.append((world, data, plan))
    return out


@SETTINGS
@given(case=st.integers(0, len(PUSH) - 1), edits=st.lists(
    st.tuples(st.sampled_from(["replace", "insert", "delete", "swap"]),
              st.floats(0, 1, exclude_max=True), st.sampled_from("lurdLURD")),
    min_size=1, max_size=3))
def test_push_mutations_accepted_only_when_the_oracle_agrees(push_cases, case, edits):
    world, data, plan = push_cases[case]
    moves = list(plan["moves"])
    for op, where, letter in edits:
        k = int(where * len(moves)) if moves else 0
        if op == "replace" and moves:
            moves[k] = letter
        elif op == "insert":
            moves.insert(k, letter)
        elif op == "delete" and moves:
            del moves[k]
        elif op == "swap" and k + 1 < len(moves):
            moves[k], moves[k + 1] = moves[k + 1], moves[k]
    moves = "".join(moves)
    report = rearrange.check(world, dict(plan, moves=moves))
    event(f"check accepts: {bool(report)}")
    assert bool(report) == push_oracle(data, moves), (moves, report)


# ------------------------------------------------------------------ multirobot: an oracle

def _overlap(a, b, tol):
    """Interior overlap deeper than ``tol`` in both axes (DESIGN.md: contact allowed)."""
    return min(a[2], b[2]) - max(a[0], b[0]) > tol and min(a[3], b[3]) - max(a[1], b[1]) > tol


def boxes_oracle(data: dict, plan: dict, spacing: float) -> bool:
    """Sampled replay of a multirobot plan: every motion sampled ``spacing`` apart."""
    tol = data.get("tolerance", 1e-6)
    x0, y0, x1, y1 = data["workspace"]
    obs = [tuple(o) for o in data.get("obstacles", [])]
    wm, hm = data["object"]["size"]
    wr, hr = data["robots"]["size"]
    robots = [tuple(p) for p in plan["robots_start"]]
    fixed = data["robots"].get("start")
    if fixed is not None and (len(fixed) != len(robots) or any(
            max(abs(a[0] - b[0]), abs(a[1] - b[1])) > tol for a, b in zip(fixed, robots))):
        return False
    q = tuple(data["object"]["start"])

    def free_robot(p, q):
        b = (p[0], p[1], p[0] + wr, p[1] + hr)
        if b[0] < x0 - tol or b[1] < y0 - tol or b[2] > x1 + tol or b[3] > y1 + tol:
            return False
        return not any(_overlap(b, o, tol) for o in obs + [(q[0], q[1], q[0] + wm, q[1] + hm)])

    def free_object(q, others):
        b = (q[0], q[1], q[0] + wm, q[1] + hm)
        if b[0] < x0 - tol or b[1] < y0 - tol or b[2] > x1 + tol or b[3] > y1 + tol:
            return False
        return not any(_overlap(b, o, tol) for o in obs + [
            (p[0], p[1], p[0] + wr, p[1] + hr) for p in others])

    def samples(a, b):
        n = max(1, math.ceil(math.dist(a, b) / spacing))
        return [(a[0] + (b[0] - a[0]) * t / n, a[1] + (b[1] - a[1]) * t / n)
                for t in range(n + 1)]

    if not all(free_robot(p, q) for p in robots):
        return False
    for st_ in plan["steps"]:
        r = st_["robot"]
        if st_["type"] == "transit":
            path = [tuple(p) for p in st_["path"]]
            if math.dist(path[0], robots[r]) > 2 * tol:
                return False
            for a, b in zip(path, path[1:]):
                if not all(free_robot(p, q) for p in samples(a, b)):
                    return False
            robots[r] = path[-1]
            continue
        to = tuple(st_["object_to"])
        d = (to[0] - q[0], to[1] - q[1])
        if (abs(d[0]) > tol) == (abs(d[1]) > tol):
            return False
        p = robots[r]
        ax = 0 if abs(d[0]) > tol else 1
        size_r, size_m = (wr, wm) if ax == 0 else (hr, hm)
        face = q[ax] - size_r if d[ax] > 0 else q[ax] + size_m
        o = 1 - ax
        span = min(p[o] + (hr if ax == 0 else wr), q[o] + (hm if ax == 0 else wm)) - \
            max(p[o], q[o])
        if abs(p[ax] - face) > tol or span <= tol:
            return False
        others = [x for k, x in enumerate(robots) if k != r]
        for qs, ps in zip(samples(q, to), samples(p, (p[0] + d[0], p[1] + d[1]))):
            if not free_object(qs, others) or not free_robot(ps, qs):
                return False
        robots[r] = (p[0] + d[0], p[1] + d[1])
        q = to
    g = data["object"].get("goal")
    return g is None or max(abs(q[0] - g[0]), abs(q[1] - g[1])) <= tol


@pytest.fixture(scope="module")
def doorway():
    data = json.loads(DOORWAY.read_text())
    data["tolerance"] = 0.01          # the oracle samples at half a tolerance
    world = rearrange.io.load_data(data, "doorway")
    plan = rearrange.plan_to_dict(world, rearrange.solve(world, time_limit=30))
    assert rearrange.check(world, plan) and boxes_oracle(data, plan, 0.005)
    return world, data, plan


coord = st.floats(-3, 3, allow_nan=False).map(lambda v: round(v * 4) / 4)


@SETTINGS
@given(k=st.floats(0, 1, exclude_max=True), dx=coord, dy=coord,
       what=st.sampled_from(["object_to", "robots_start", "transit"]))
def test_multirobot_mutations_accepted_only_when_the_oracle_agrees(doorway, k, dx, dy, what):
    world, data, plan = doorway
    plan = copy.deepcopy(plan)
    steps = plan["steps"]
    n = int(k * len(steps))
    if what == "object_to":
        steps[n]["object_to"] = [steps[n]["object_to"][0] + dx, steps[n]["object_to"][1] + dy]
    elif what == "robots_start":
        plan["robots_start"][n % 2] = [plan["robots_start"][n % 2][0] + dx,
                                       plan["robots_start"][n % 2][1] + dy]
    else:  # one waypoint: robot 1 makes a detour before step n
        x, y = plan["robots_start"][1]
        steps.insert(0, {"type": "transit", "robot": 1,
                         "path": [[x, y], [x + dx, y + dy], [x, y]]})
    accepted = bool(rearrange.check(world, plan))
    event(f"check accepts: {accepted}")
    if accepted:
        assert boxes_oracle(data, plan, 0.005), plan


@pytest.mark.parametrize("value", [float("nan"), float("inf"), 1e308, 10 ** 400, -1e12])
def test_non_finite_or_huge_values_are_refused(doorway, push_cases, value):
    world, data, plan = doorway
    for path in (("robots_start", 0, 0), ("steps", 0, "object_to", 1)):
        bad = copy.deepcopy(plan)
        node = bad
        for key in path[:-1]:
            node = node[key]
        node[path[-1]] = value
        with pytest.raises(PlanError):
            rearrange.check(world, bad)
    w, _, p = push_cases[0]
    with pytest.raises(PlanError):
        rearrange.check(w, dict(p, moves=f"{value}r" if isinstance(value, int) else value))
