"""Regenerate the designed multirobot instances.

    python instances/multirobot/make_instances.py


The paper's Figs. 2-5 are not in the text we have, so these worlds are designed to have
the properties the text describes; each file's ``note`` says what it shows.  Worlds are
drawn as unit-cell maps (``rearrange.io.multirobot.from_ascii``): corridors one cell wide
with *nooks*, one-cell pockets behind every corner where a robot must wait, because once
the object stands in the corner the nook is cut off and nobody else can push it on.
"""
import json
import os
import sys

sys.path.insert(0, os.path.join(os.path.dirname(__file__), "..", ".."))
from rearrange.io.multirobot import from_ascii  # noqa: E402

D = {"E": (1, 0), "W": (-1, 0), "U": (0, 1), "D": (0, -1)}
HERE = os.path.dirname(os.path.abspath(__file__))


def carve(free, start, moves):
    """Carve a unit corridor from ``start`` along ``moves`` [(direction, cells)], with a
    nook behind the object at every corner."""
    x, y = start
    prev = None
    for d, n in moves:
        dx, dy = D[d]
        if prev is not None and prev != d:
            free.add((x - dx, y - dy))
        for _ in range(n):
            x, y = x + dx, y + dy
            free.add((x, y))
        prev = d
    return (x, y)


def rows_of(free, start, goal, robots=()):
    w = max(x for x, _ in free) + 2
    h = max(y for _, y in free) + 2
    out = []
    for r in range(h):
        y = h - 1 - r
        out.append("".join("S" if (x, y) == start else "G" if (x, y) == goal else
                           "r" if (x, y) in robots else "." if (x, y) in free else "#"
                           for x in range(w)))
    return out


def room(x0, y0, x1, y1):
    return {(x, y) for x in range(x0, x1 + 1) for y in range(y0, y1 + 1)}


def fig2():
    rows = ["############",
            "#....#.....#",
            "#....#.....#",
            "#.S........#",
            "#....#.....#",
            "#....#######",
            "#r...#######",
            "##.#########",
            "############"]
    return from_ascii(rows, "fig2_eg", (
        "Designed for Fig. 2 (EG with merge, split and vanishing components): a one-cell "
        "doorway splits the robots' space when the object closes it and merges it when the "
        "object has passed; the one-cell slot below the room is a component that vanishes "
        "when the object moves over its mouth (m = 0). Goal: through the doorway."),
    ) | {"object": {"size": [1, 1], "start": [2, 5], "goal": [8, 5]}}


def fig3():
    free = room(1, 8, 4, 10) | room(1, 1, 10, 3)
    carve(free, (4, 9), [("E", 5), ("D", 3)])          # short route, one corner
    carve(free, (2, 8), [("D", 4)])                     # long route down to the lower hall
    carve(free, (9, 3), [("U", 2)])
    d = from_ascii(rows_of(free, (2, 9), (9, 5)), "fig3_two_routes", (
        "Designed for Fig. 3 (topologically distinct paths needing different robot "
        "counts): from S the short route east and down turns a corridor corner, so a "
        "second robot must wait in the corner's nook (2 robots, length 11); the long route "
        "down, across the lower hall and up turns only in open space (1 robot, length 17)."))
    return d


def fig4():
    free = room(1, 5, 3, 7)
    carve(free, (2, 5), [("D", 2), ("E", 2)])          # left: one corner
    right = room(9, 5, 11, 7)
    carve(right, (10, 5), [("D", 2), ("E", 2), ("D", 2)])  # right: two corners
    free |= right
    return from_ascii(rows_of(free, (2, 6), (4, 3)), "fig4_halves", (
        "Designed for Fig. 4 (the union of all constraints overestimates the MSR): two "
        "halves the object cannot travel between; the left needs 2 robots for its worst "
        "motion, the right 3, so the MSR is 3, while requiring every constraint of the "
        "environment at once asks for the robots of both halves (5)."))


def fig5():
    free = room(1, 17, 3, 19)
    ends = [carve(free, (3, 18), [("E", 4), ("D", 2), ("E", 2), ("D", 2)]),
            carve(free, (2, 19), [("U", 2), ("E", 12), ("D", 2), ("E", 2), ("D", 2),
                                  ("E", 2)]),
            carve(free, (2, 17), [("D", 2), ("E", 2)] * 4 + [("D", 2)])]
    d = from_ascii(rows_of(free, (2, 18), ends[0]), "fig5_4_6_9", (
        "Designed for Fig. 5 (paths needing 4, 6 and 9 robots): three dead-end staircases "
        "leave the start room; every corridor corner needs a robot already waiting in its "
        "nook, so pushing the object to the ends of the staircases with 3, 5 and 8 corners "
        "needs 4, 6 and 9 robots. The goal is the end of the first. (In the paper two of "
        "these paths share their endpoints; with two routes between the same points the "
        "robots left behind can walk round the loop to the next nook ahead, and our exact "
        "planner then finds 2 robots enough for both, so the routes here are dead ends.)"))
    d["ends"] = [list(e) for e in ends]
    return d


def main():
    for name, fn in (("fig2_eg", fig2), ("fig3_two_routes", fig3), ("fig4_halves", fig4),
                     ("fig5_4_6_9", fig5)):
        d = fn()
        ends = d.pop("ends", None)
        if ends:
            d["note"] += f" Staircase ends: {ends}."
        with open(os.path.join(HERE, name + ".json"), "w") as fh:
            json.dump(d, fh, indent=1)
            fh.write("\n")


if __name__ == "__main__":
    main()
