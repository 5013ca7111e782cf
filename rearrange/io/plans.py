"""Plan files of every kind: read, validate, and hand the checker a parsed plan.

``check(instance, plan)`` is the one road from a plan to the independent checkers of
:mod:`rearrange.geometry`:

1. the plan is validated like an instance file: non-finite numbers and lone surrogates
   are refused, then the kind's schema (``schemas/plan-<kind>.json``), so that a plan
   field of the wrong type is a :class:`~rearrange.errors.PlanError` naming the field;
2. one rule on ``status``, the same for every system: a plan whose status is not
   ``solved`` or ``optimal`` holds no solution and is *not valid* (exit 1), whatever else
   it carries; a plan that claims success must carry what the checker replays (a
   ``PlanError`` otherwise);
3. the replayable part is parsed here, in ``io`` (move letters, robot steps, joint
   polylines, with the limits of ``docs/input_limits.md``), and the checker receives it
   parsed: ``geometry`` does not read files.

Kinds this module does not parse (a system added later) get steps 1 and 2 and then their
adapter's own ``check``.
"""
from __future__ import annotations

from rearrange.errors import PlanError
from rearrange.io.files import read_json
from rearrange.io.schema import validate
from rearrange.result import CheckReport

SUCCESS = ("solved", "optimal")
#: What a successful plan of each kind must carry for the checker.
REPLAYABLE = {"grid-push": ("moves",), "multirobot-boxes": ("robots_start", "steps"),
              "pebble-shelf": ("actions",)}


def load_plan(path, kind: str | None = None) -> dict:
    """Read a plan file; with ``kind``, validate it against that kind's plan schema."""
    data = read_json(path, error=PlanError)
    source = str(path)
    if not isinstance(data, dict):
        raise PlanError(source, "top level", "expected a JSON object")
    if kind is not None:
        validate_plan(kind, data, source)
    return data


def validate_plan(kind: str, plan: dict, source=None) -> None:
    """Steps 1 and 2's ``PlanError`` part: schema, the plan's own ``kind``, and a
    successful plan's replayable fields."""
    if not isinstance(plan, dict):
        raise PlanError(source, "top level", "expected a JSON object")
    own = plan.get("kind")
    if isinstance(own, str) and own != kind:
        raise PlanError(source, "field 'kind'", f"a plan for {own!r}, the instance is {kind!r}")
    validate(plan, kind, source, plan=True)
    if "status" not in plan:
        raise PlanError(source, "field 'status'", "missing")
    if plan["status"] in SUCCESS and not _answer_only(kind, plan):
        for f in REPLAYABLE.get(kind, ()):
            if plan.get(f) is None:
                raise PlanError(source, f"field {f!r}",
                                f"missing: a {plan['status']} plan must carry it")


def _answer_only(kind, plan) -> bool:
    """A multirobot P4 (``msr``) answer is a number, not a plan: nothing to replay."""
    return kind.startswith("multirobot-") and plan.get("steps") is None and (
        "msr" in plan or "min_robots" in plan)


def check(instance, plan: dict, source=None, budget=None) -> CheckReport:
    """Replay ``plan`` (a plan-file dict) in ``instance``: valid, or the first illegal
    step.  A malformed plan raises :class:`PlanError`; a plan that is well formed but not
    a solution, or whose status says it holds none, is an invalid report."""
    from rearrange.budget import Budget, LimitReached

    kind = instance.kind
    budget = Budget.of(budget)
    validate_plan(kind, plan, source)
    if plan["status"] not in SUCCESS:
        return CheckReport(False, None, f"status {plan['status']!r}: the file holds no "
                                        "solution to replay")
    if _answer_only(kind, plan):
        return CheckReport(False, None, "the file answers a question (a robot count) and "
                                        "holds no trajectories to replay")
    from rearrange.systems import adapter

    try:  # each kind replays its own parsed plan; the rules above are the same for all
        return adapter(kind).check(instance, plan, source, budget)
    except LimitReached as exc:
        return CheckReport(False, None, f"the check's {exc.what} limit ran out", decided=False,
                           limit=exc.what)


def is_timing(key: str) -> bool:
    """Wall-clock entries of ``stats`` (``time``, ``time_total``, ``roadmap_build_time``,
    ``astar_time_heuristic``: a word ``time`` in the name): the only part of a plan file
    that differs between runs of the same instance, seed and options."""
    return "time" in key.split("_")


def without_timings(plan: dict) -> dict:
    """``plan`` with its timing stats left out (``rearrange solve --no-timings``)."""
    out = dict(plan)
    if isinstance(out.get("stats"), dict):
        out["stats"] = {k: v for k, v in out["stats"].items() if not is_timing(k)}
    out.pop("timings", None)
    return out
