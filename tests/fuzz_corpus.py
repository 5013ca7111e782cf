"""Seeded mutations of valid instance and plan files, shared by ``tests/test_fuzz.py`` (a few
hundred cases, in process) and ``benchmarks/fuzz.py`` (thousands, in subprocesses).

A mutation is drawn from the file's own structure: a JSON path of the file (every field,
every item) and a hostile value for it (wrong types, NaN and infinities, huge numbers and
sizes, deep nesting, unicode including lone surrogates), a deleted or an unknown field, or a
textual damage (truncation, a flipped character, a 5,000-digit number, 100,000 brackets).
"""
from __future__ import annotations

import copy
import json
import random

HOSTILE_VALUES = [
    None, True, False, 0, -1, 1, 2 ** 31, 10 ** 30, 1e308, -1e308, 1e-320, 0.5, -0.0,
    float("nan"), float("inf"), float("-inf"), "", "x", "\ud800", "é漢😀\u202e", "1e9",
    [], {}, [[]], [[[["deep"]]]], [0, 0, 0], [1e9, 1e9], {"count": 10 ** 9},
    [float("nan"), 1], ["A"] * 3, 1e9, 10 ** 9, -10 ** 9,
]


def paths(data, prefix=()):
    """Every JSON path of ``data`` (the root excluded), in document order."""
    out = []
    if isinstance(data, dict):
        for k, v in data.items():
            out.append(prefix + (k,))
            out.extend(paths(v, prefix + (k,)))
    elif isinstance(data, list):
        for i, v in enumerate(data[:6]):          # a few items of long lists suffice
            out.append(prefix + (i,))
            out.extend(paths(v, prefix + (i,)))
    return out


def _set(data, path, value, delete=False):
    out = copy.deepcopy(data)
    node = out
    for k in path[:-1]:
        node = node[k]
    if delete:
        del node[path[-1]]
    else:
        node[path[-1]] = value
    return out


def _grow(value, rng):
    """A list or string made much longer than the format allows."""
    if isinstance(value, list) and value:
        return value * rng.choice([50, 2000])
    if isinstance(value, str):
        return value * rng.choice([50, 5000]) if value else "#" * 100000
    return value


def mutate(text: str, rng: random.Random) -> tuple[str, str]:
    """One mutation of a JSON file's text: ``(new text, what was done)``."""
    data = json.loads(text)
    ps = paths(data)
    r = rng.random()
    if r < 0.12 or not ps:
        kind = rng.choice(["truncate", "flip", "digits", "brackets", "nan", "bom", "empty"])
        if kind == "truncate":
            k = rng.randrange(len(text))
            return text[:k], f"truncated at {k}"
        if kind == "flip":
            k = rng.randrange(len(text))
            return text[:k] + chr(ord(text[k]) ^ rng.choice([1, 32, 64])) + text[k + 1:], \
                f"flipped character {k}"
        if kind == "digits":
            return text.replace("1", "9" * 5000, 1), "5000-digit number"
        if kind == "brackets":
            return "[" * 100000 + text + "]" * 100000, "100000 brackets"
        if kind == "nan":
            return text.replace("1", "NaN", 1), "raw NaN"
        if kind == "bom":
            return "\ufeff" + text, "byte-order mark"
        return "", "empty file"
    path = rng.choice(ps)
    where = "/".join(map(str, path))
    if r < 0.22:
        return json.dumps(_set(data, path, None, delete=True)), f"deleted {where}"
    if r < 0.30:
        parent = path[:-1]
        node = data
        for k in parent:
            node = node[k]
        if isinstance(node, dict):
            return json.dumps(_set(data, parent + ("surplus",), 1)), f"unknown field in {where}"
    node = data
    for k in path:
        node = node[k]
    if r < 0.40:
        return json.dumps(_set(data, path, _grow(node, rng))), f"grew {where}"
    value = rng.choice(HOSTILE_VALUES)
    return json.dumps(_set(data, path, value)), f"{where} = {value!r:.40}"


ROOT = __import__("pathlib").Path(__file__).resolve().parent.parent
#: name -> (instance file, kind): small instances of every kind, fast to load and check.
CORPUS = {
    "p2_linear": (ROOT / "instances/push/p2_linear.json", "grid-push"),
    "fig8_contact_mode": (ROOT / "instances/push/fig8_contact_mode.json", "grid-push"),
    "doorway": (ROOT / "instances/multirobot/doorway.json", "multirobot-boxes"),
    "fig2_eg": (ROOT / "instances/multirobot/fig2_eg.json", "multirobot-boxes"),
    "tiny": (ROOT / "instances/pebble/tiny.json", "pebble-shelf"),
}
#: The instance whose solved plan each kind's plan mutations start from.
PLAN_OF = {"grid-push": "p2_linear", "multirobot-boxes": "doorway", "pebble-shelf": "tiny"}


def solved_plans(folder, run=None) -> dict:
    """``{kind: plan file}``: each kind's instance of :data:`PLAN_OF` solved into ``folder``
    (``run(argv) -> exit code``: in process by default)."""
    import os

    if run is None:
        from rearrange.cli import main as run
    os.environ.setdefault("REARRANGE_CACHE", str(folder / "cache"))
    out = {}
    for kind, name in PLAN_OF.items():
        path = folder / f"{name}.plan.json"
        code = run(["solve", str(CORPUS[name][0]), "--out", str(path), "--quiet",
                    "--no-timings"])
        assert code == 0, (name, code)
        out[kind] = path
    return out
