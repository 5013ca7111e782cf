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

from rearrange.errors import InstanceError, PlanError, RearrangeError
from rearrange.result import CheckReport, Result, Status

__all__ = ["load", "solve", "check", "render", "draw", "plan_to_dict", "methods",
           "Result", "Status", "CheckReport", "RearrangeError", "InstanceError", "PlanError"]
__version__ = "0.1.0"


def _adapter(instance):
    from rearrange.systems import adapter

    return adapter(instance.kind)


def load(path):
    """Read an instance file (any registered ``kind``) into an immutable instance."""
    from rearrange.io import load as _load

    return _load(path)


def methods(instance) -> list[str]:
    """Names of the methods that can solve this instance, default first."""
    ad = _adapter(instance)
    return [ad.DEFAULT_METHOD] + [m for m in ad.METHODS if m != ad.DEFAULT_METHOD]


def solve(instance, method: str | None = None, *, time_limit: float | None = None,
          seed: int = 0, **options) -> Result:
    """Solve an instance with the named method (default: the system's default).

    ``time_limit`` is in seconds (``None``: unlimited); ``seed`` fixes every random choice,
    so the same instance, seed and options give the same plan.
    """
    from rearrange.systems import resolve

    ad = _adapter(instance)
    name = method or ad.DEFAULT_METHOD
    if name not in ad.METHODS:
        raise ValueError(f"unknown method {name!r} for {instance.kind} "
                         f"(known: {', '.join(ad.METHODS)})")
    spec = ad.METHODS[name]
    from rearrange.options import Method

    if isinstance(spec, Method):  # the declared form: options checked, one Budget
        from rearrange.budget import Budget

        quiet = options.pop("quiet", True)
        bound = spec.bind(options)
        return spec.resolve()(instance, budget=Budget(time_limit), seed=seed,
                              progress=not quiet, **bound)
    return resolve(spec)(instance, time_limit=time_limit, seed=seed, **options)


def plan_to_dict(instance, result: Result) -> dict:
    """The JSON plan-file form of a result."""
    return _adapter(instance).plan_to_dict(instance, result)


def check(instance, plan) -> CheckReport:
    """Replay a plan (a :class:`Result` or a plan-file dict) in the world's own semantics."""
    if isinstance(plan, Result):
        plan = plan_to_dict(instance, plan)
    return _adapter(instance).check(instance, plan)


def draw(instance, plan=None, out="out.png", **options):
    """Draw an instance (and a plan): ``.png``/``.svg`` still, ``.gif`` animation.
    Also available as ``rearrange.render(...)``."""
    if isinstance(plan, Result):
        plan = plan_to_dict(instance, plan)
    return _adapter(instance).render(instance, plan, out, **options)


render = draw
