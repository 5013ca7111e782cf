"""rearrange: planners for rearranging movable objects in clutter.

Public API::

    import rearrange
    inst = rearrange.load("instances/push/p2_linear.json")
    result = rearrange.solve(inst, time_limit=30, seed=0)
    if result:
        print(result.plan["moves"], rearrange.check(inst, result))

Every solver returns a :class:`Result` whose :class:`Status` is truthy only on success.
Errors form one tree: :class:`RearrangeError` <- :class:`InstanceError`, :class:`PlanError`.
"""
from __future__ import annotations

from rearrange.budget import Budget, LimitReached
from rearrange.errors import InstanceError, PlanError, RearrangeError
from rearrange.options import OptionError
from rearrange.result import CheckReport, Result, Status

__all__ = ["load", "solve", "check", "render", "draw", "plan_to_dict", "methods",
           "Result", "Status", "CheckReport", "Budget", "LimitReached", "RearrangeError",
           "InstanceError", "PlanError", "OptionError"]
__version__ = "0.1.0"


def _adapter(instance):
    from rearrange.systems import adapter

    return adapter(instance.kind)


def load(path):
    """Read an instance file (any registered ``kind``) into an immutable instance."""
    from rearrange.io import load as _load

    return _load(path)


def methods(kind=None) -> list:
    """The registered methods (:class:`~rearrange.options.Method`: options, guarantees,
    stats keys), of every kind or of one (a kind name or an instance), defaults first."""
    from rearrange.systems import methods as _methods

    if kind is not None and not isinstance(kind, str):
        kind = kind.kind
    return _methods(kind)


def solve(instance, method: str | None = None, *, time_limit: float | None = None,
          budget=None, seed: int = 0, progress: bool = False, **options) -> Result:
    """Solve an instance with the named method (default: the system's default).

    ``time_limit`` is in seconds (``None``: unlimited), or pass a
    :class:`~rearrange.budget.Budget` already running; ``seed`` fixes every random choice,
    so the same instance, seed and options give the same plan.  ``options`` are the
    method's declared options (``rearrange.methods(kind)``); an unknown or ill-typed one
    raises :class:`~rearrange.options.OptionError`.  A budget that runs out is
    ``Status.LIMIT``, never an exception.
    """
    from rearrange.budget import Budget
    from rearrange.systems import run

    if budget is None:
        if time_limit is not None:
            import math

            from rearrange.options import OptionError

            if isinstance(time_limit, bool) or not isinstance(time_limit, (int, float)) \
                    or not math.isfinite(time_limit) or time_limit < 0:
                raise OptionError("solve", "time_limit", "must be a finite number of seconds "
                                  f">= 0, got {time_limit!r}")
        budget = Budget(time_limit)
    return run(instance, method, budget, seed, progress, options)


def plan_to_dict(instance, result: Result) -> dict:
    """The JSON plan-file form of a result."""
    return _adapter(instance).plan_to_dict(instance, result)


def check(instance, plan, *, time_limit: float | None = None) -> CheckReport:
    """Replay a plan (a :class:`Result` or a plan-file dict) in the world's own semantics:
    validated like a plan file, then replayed by the kind's independent checker
    (:func:`rearrange.io.plans.check`)."""
    from rearrange.io.plans import check as _check

    if isinstance(plan, Result):
        plan = plan_to_dict(instance, plan)
    return _check(instance, plan, budget=time_limit)


def draw(instance, plan=None, out="out.png", **options):
    """Draw an instance (and a plan): ``.png``/``.svg`` still, ``.gif`` animation.
    Also available as ``rearrange.render(...)``."""
    if isinstance(plan, Result):
        plan = plan_to_dict(instance, plan)
    return _adapter(instance).render(instance, plan, out, **options)


render = draw
