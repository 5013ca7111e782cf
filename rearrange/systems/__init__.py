"""The registry of worlds and methods: instance ``kind`` -> the module that adapts one system.

Each adapter module (``rearrange/systems/<system>.py``) provides

``KIND``            the instance kind it reads
``METHODS``         ``{name: Method}`` (:class:`rearrange.options.Method`): the function, its
                    typed options, its guarantees and its stats keys, declared once
``DEFAULT_METHOD``  the method ``solve`` uses when none is named
``load(data, source)``            a parsed JSON dict -> immutable instance (raises InstanceError)
``check(instance, plan, source)`` replay a plan dict -> CheckReport
``plan_to_dict(instance, result)`` a Result -> the JSON plan file's dict
``report(instance, result)``       the text ``rearrange solve`` prints
``render(instance, plan, out, view=None)`` draw a picture or an animation

Adapters are imported lazily so that the CLI starts fast (cf. pyperplan's ``SEARCHES``
registry feeding ``--search`` choices).  :func:`run` is the one place a method is called:
it binds the options, hands down the one budget, and turns running out of it
(:class:`~rearrange.budget.LimitReached`, ``MemoryError``) into ``Status.LIMIT``.
"""
from __future__ import annotations

import importlib
import time
from typing import Any

SYSTEMS: dict[str, str] = {
    "grid-push": "rearrange.systems.push",
    "multirobot-boxes": "rearrange.systems.multirobot",
    "multirobot-discs": "rearrange.systems.multirobot_discs",
    "pebble-shelf": "rearrange.systems.pebble",
    "pebble-arm": "rearrange.systems.pebble_arm",
}


def adapter(kind: Any, source: str | None = None):
    """The adapter module of an instance kind."""
    from rearrange.errors import InstanceError

    if not isinstance(kind, str) or kind not in SYSTEMS:
        raise InstanceError(source, "field 'kind'",
                            f"unknown kind {kind!r} (known: {', '.join(sorted(SYSTEMS))})")
    return importlib.import_module(SYSTEMS[kind])


def methods(kind: str | None = None) -> list:
    """Every registered :class:`~rearrange.options.Method` (of one kind), defaults first."""
    out = []
    for k in sorted(SYSTEMS) if kind is None else [kind]:
        ad = adapter(k)
        out.append(ad.METHODS[ad.DEFAULT_METHOD])
        out += [m for name, m in ad.METHODS.items() if name != ad.DEFAULT_METHOD]
    return out


def method(kind: str, name: str | None, source: str | None = None):
    """The :class:`~rearrange.options.Method` ``name`` of ``kind`` (default: the kind's)."""
    from rearrange.options import OptionError

    ad = adapter(kind, source)
    name = name or ad.DEFAULT_METHOD
    if name not in ad.METHODS:
        raise OptionError(source, "method", f"unknown method {name!r} for {kind} "
                          f"(known: {', '.join(ad.METHODS)})")
    return ad.METHODS[name]


def run(instance, name: str | None, budget, seed: int, progress: bool, options: dict):
    """Call a method with its bound options under ``budget``; a budget that runs out is
    ``Status.LIMIT`` with ``stats["limit"]`` saying which (``time``, ``memory``)."""
    from rearrange.budget import LimitReached
    from rearrange.result import Result, Status

    m = method(instance.kind, name, getattr(instance, "source", None))
    bound = m.bind(options)
    if m.chooses_placement and getattr(instance, "robot_starts", None) is not None:
        from rearrange.errors import InstanceError

        raise InstanceError(getattr(instance, "source", None), "field 'robots.start'",
                            f"method {m.name!r} chooses where the robots start, and this "
                            "instance fixes them: use method 'ftg', or leave robots.start out")
    if isinstance(seed, bool) or not isinstance(seed, int) or seed < 0:
        from rearrange.options import OptionError

        raise OptionError(f"method {m.name!r}", "seed", f"expected a whole number >= 0, "
                          f"got {seed!r}")
    fn = m.resolve()
    t0 = time.perf_counter()
    try:
        result = fn(instance, budget=budget, seed=seed, progress=progress, **bound)
    except LimitReached as exc:
        result = Result(Status.LIMIT, None, {"limit": exc.what})
    except MemoryError:
        result = Result(Status.LIMIT, None, {"limit": "memory"})
    if result.status is Status.LIMIT:  # which budget: the method's word, else the clock's
        result.stats.setdefault("limit", "time" if budget.expired() else "count")
    result.stats["time_total"] = round(time.perf_counter() - t0, 6)
    return result
