"""The registry of worlds: instance ``kind`` -> the module that adapts one system.

Each adapter module (``rearrange/systems/<system>.py``) provides

``KIND``            the instance kind it reads
``METHODS``         ``{name: "module:function"}``, each ``function(instance, **options) -> Result``
``DEFAULT_METHOD``  the method ``solve`` uses when none is named
``load(data, source)``            a parsed JSON dict -> immutable instance (raises InstanceError)
``check(instance, plan, source)`` replay a plan dict -> CheckReport
``plan_to_dict(instance, result)`` a Result -> the JSON plan file's dict
``render(instance, plan, out, **options)`` draw a picture or an animation

Adapters are imported lazily so that the CLI starts fast (cf. pyperplan's ``SEARCHES``
registry feeding ``--search`` choices).
"""
from __future__ import annotations

import importlib

SYSTEMS: dict[str, str] = {
    "grid-push": "rearrange.systems.push",
    "multirobot-boxes": "rearrange.systems.multirobot",
    "pebble-shelf": "rearrange.systems.pebble",
    "pebble-arm": "rearrange.systems.pebble_arm",
}


def adapter(kind: str, source: str | None = None):
    """The adapter module of an instance kind."""
    from rearrange.errors import InstanceError

    if kind not in SYSTEMS:
        raise InstanceError(source, "field 'kind'",
                            f"unknown kind {kind!r} (known: {', '.join(sorted(SYSTEMS))})")
    return importlib.import_module(SYSTEMS[kind])


def resolve(spec):
    """``"package.module:function"`` -> the function; a typed
    :class:`~rearrange.options.Method` -> a function taking ``time_limit`` that calls it with
    a :class:`~rearrange.budget.Budget` and its bound options (a run out of budget is
    ``Status.LIMIT``)."""
    if hasattr(spec, "resolve"):
        return _budgeted(spec)
    mod, _, fn = spec.partition(":")
    return getattr(importlib.import_module(mod), fn)


def _budgeted(method):
    def call(instance, *, time_limit=None, seed: int = 0, progress: bool = False, **options):
        from rearrange.budget import Budget, LimitReached
        from rearrange.result import Result, Status

        budget = Budget(time_limit)
        try:
            result = method.resolve()(instance, budget=budget, seed=seed, progress=progress,
                                      **method.bind(options))
        except LimitReached as exc:
            result = Result(Status.LIMIT, None, {"limit": exc.what})
        result.stats["time_total"] = budget.elapsed()
        return result

    return call
