"""``rearrange solve | check | render``: shared by every system, dispatched by ``kind``."""
from __future__ import annotations

import argparse
import json
import sys


def register(sub, modules) -> None:
    p = sub.add_parser("solve", help="solve an instance file and print a report")
    p.add_argument("instance")
    p.add_argument("--method", default=None,
                   help="planner to use (default: the system's; `rearrange methods` lists them)")
    p.add_argument("--out", metavar="PLAN.json", help="write the plan file here")
    p.add_argument("--animate", metavar="OUT.gif", help="write an animation of the plan")
    add_budget_arguments(p)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--json", action="store_true", help="print the plan file's JSON instead")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    p.add_argument("--no-timings", action="store_true",
                   help="leave wall-clock times out of the plan file, so that runs with the "
                        "same instance, seed and options give identical bytes")
    add_method_options(p)
    p.set_defaults(func=cmd_solve)

    p = sub.add_parser("check", help="replay a plan; print 'valid' or the first illegal step")
    p.add_argument("instance")
    p.add_argument("plan")
    add_budget_arguments(p)
    p.set_defaults(func=cmd_check)

    p = sub.add_parser("render", help="draw an instance (and a plan) as .png, .svg or .gif")
    p.add_argument("instance")
    p.add_argument("plan", nargs="?")
    p.add_argument("--out", required=True, metavar="FILE")
    p.add_argument("--view", default=None,
                   help="what to draw, where a system offers several views")
    add_budget_arguments(p)
    p.set_defaults(func=cmd_render)


def add_budget_arguments(p, default_time: float | None = None) -> None:
    """``--time-limit`` and ``--memory-limit``, shared by every command that searches."""
    p.add_argument("--time-limit", type=float, default=default_time, metavar="S",
                   help="wall-clock budget in seconds, counted from the command's start "
                        f"({'default: none' if default_time is None else f'default {default_time:g}'}"
                        "); when it runs out the status is limit")
    p.add_argument("--memory-limit", type=float, default=None, metavar="MB",
                   help="memory the process may use, in MB (default: 3/4 of the machine's); "
                        "running over it is status limit, not a dead machine")


def add_method_options(p) -> None:
    """One flag per declared option of every method (``rearrange.options``), grouped by
    system; the value is parsed and validated when the method is known."""
    from rearrange.systems import methods

    seen: dict[str, object] = {}
    groups: dict[str, argparse._ArgumentGroup] = {}
    for m in methods():
        for o in m.options:
            if not o.cli:
                continue
            flag = o.cli_flag
            if flag in seen:
                continue
            seen[flag] = o
            users = sorted({f"{mm.name}" for mm in methods(m.kind) if mm.option(o.name)})
            g = groups.get(m.kind)
            if g is None:
                g = groups[m.kind] = p.add_argument_group(f"{m.kind} options")
            text = f"{o.cli_help} (methods: {', '.join(users)}; default " + \
                f"{o.default!r})".replace("%", "%%")
            dest = "opt_" + flag[2:].replace("-", "_")
            if o.type is bool:
                g.add_argument(flag, dest=dest, action="store_true", default=None, help=text)
            else:
                metavar = "|".join(o.choices) if o.choices else o.type.__name__.upper()
                g.add_argument(flag, dest=dest, default=None, metavar=metavar, help=text)


def method_options(args, method) -> dict:
    """The options given on the command line, validated against ``method``'s declaration;
    a flag the method does not take is an error, not silently ignored."""
    from rearrange.options import OptionError
    from rearrange.systems import methods

    out = {}
    declared = {o.cli_flag: o for o in method.options if o.cli}
    for m in methods():
        for o in m.options:
            if not o.cli:
                continue
            flag = o.cli_flag
            value = getattr(args, "opt_" + flag[2:].replace("-", "_"), None)
            if value is None:
                continue
            if flag not in declared:
                raise OptionError(None, flag, f"does not apply to method {method.name!r} "
                                  f"({method.kind}); its options: "
                                  + (", ".join(sorted(declared)) or "none"))
            mine = declared[flag]
            if mine.type is bool:
                out[mine.name] = not mine.default if mine.default is not None else True
            else:
                try:
                    out[mine.name] = mine.validate(mine.parse_text(value), None)
                except OptionError as exc:  # name the flag the user typed
                    raise OptionError(None, flag, exc.problem) from None
    return out


def check_time_limit(seconds) -> None:
    """A budget option must be a positive finite number of seconds (or absent)."""
    import math

    from rearrange.errors import InstanceError

    if seconds is not None and not (seconds > 0 and math.isfinite(seconds)):
        raise InstanceError(None, "option --time-limit",
                            f"must be a positive number of seconds, not {seconds:g}")


def check_outputs(args) -> None:
    """``solve``'s output paths are checked before the search, not after it."""
    from rearrange.io.files import check_output_path

    if getattr(args, "out", None):
        check_output_path(args.out, None, "plan file")
    if getattr(args, "animate", None):
        check_output_path(args.animate, RENDER_SUFFIXES, "animation")


def command_budget(args):
    """The command's one budget, started when the command started (``main``), with the
    memory limit set for the whole process."""
    from rearrange.budget import Budget
    from rearrange.memory import apply_memory_limit

    check_time_limit(args.time_limit)
    mb = apply_memory_limit(getattr(args, "memory_limit", None))
    return Budget(args.time_limit, memory_limit_mb=mb, start=getattr(args, "t_start", None))


def cmd_solve(args) -> int:
    import rearrange
    from rearrange.io import write_json_atomic
    from rearrange.systems import adapter, method

    budget = command_budget(args)
    check_outputs(args)
    inst = rearrange.load(args.instance, budget=budget)
    ad = adapter(inst.kind)
    m = method(inst.kind, args.method, args.instance)
    options = method_options(args, m)
    result = rearrange.solve(inst, m.name, budget=budget, seed=args.seed,
                             progress=not (args.quiet or args.json), **options)
    plan = rearrange.plan_to_dict(inst, result)
    if getattr(args, "no_timings", False):
        from rearrange.io.plans import without_timings

        plan = without_timings(plan)
    if args.out:
        write_json_atomic(args.out, plan)
    if args.animate and result:
        rearrange.render(inst, plan, args.animate)
    if args.json:
        json.dump(plan, sys.stdout, indent=2)
        sys.stdout.write("\n")
    else:
        sys.stdout.write(ad.report(inst, result))
        if args.out:
            sys.stdout.write(f"plan written to {args.out}\n")
        if args.animate and result:
            sys.stdout.write(f"animation written to {args.animate}\n")
    return 0 if result else 1


#: Picture and animation files ``render`` writes, by suffix.
RENDER_SUFFIXES = (".png", ".svg", ".gif")
#: The views each kind offers (``--view``); a kind not listed takes any.
VIEWS = {"grid-push": ("steps", "final", "world"), "multirobot-boxes": ("tiling", "eg", "ftg"),
         "pebble-shelf": ("roadmap",)}


def cmd_check(args) -> int:
    import rearrange
    from rearrange.io.plans import check, load_plan

    budget = command_budget(args)
    inst = rearrange.load(args.instance, budget=budget)
    plan = load_plan(args.plan, inst.kind)
    report = check(inst, plan, args.plan, budget)
    print(report)
    return 0 if report else 1


def stopped(args, what: str, why: object) -> str:
    """The line a command prints when a budget stops it: which one ran out (``why``: a
    :class:`LimitReached`, a ``MemoryError`` or the undecided
    :class:`~rearrange.result.CheckReport`) and that nothing was written."""
    memory = isinstance(why, MemoryError) or "memory" in (getattr(why, "what", None),
                                                          getattr(why, "limit", None))
    if memory:
        limit = "the memory limit" + (f" of {args.memory_limit:g} MB"
                                      if getattr(args, "memory_limit", None) else "")
    elif args.time_limit is not None:
        limit = f"the time limit of {args.time_limit:g} s"
    else:
        limit = "its budget"
    return f"limit: {what} did not finish within {limit}; nothing written"


def cmd_render(args) -> int:
    """Check everything that can be wrong before drawing: the output's name, the
    instance, the plan (and that ``check`` accepts it), the view; then draw."""
    import rearrange
    from rearrange.errors import InstanceError, PlanError
    from rearrange.io.files import check_output_path
    from rearrange.io.plans import check, load_plan

    budget = command_budget(args)
    check_output_path(args.out, RENDER_SUFFIXES, "picture")
    inst = rearrange.load(args.instance, budget=budget)
    views = VIEWS.get(inst.kind)
    if args.view is not None and views is not None and args.view not in views:
        raise InstanceError(None, "option --view", f"unknown view {args.view!r} for "
                            f"{inst.kind} (known: {', '.join(views)})")
    plan = None
    if args.plan:
        plan = load_plan(args.plan, inst.kind)
        report = check(inst, plan, args.plan, budget)
        if not report.decided:
            print(stopped(args, "the plan's check", report))
            return 1
        if not report:
            raise PlanError(args.plan, None if report.step is None else f"step {report.step}",
                            f"not a valid plan ({report.message});"
                            " render draws only plans that check accepts")
    if args.out.lower().endswith(".gif") and plan is None and inst.kind in (
            "multirobot-boxes", "pebble-shelf"):
        raise InstanceError(args.out, None, "an animation needs a plan (render INSTANCE PLAN "
                                            "--out FILE.gif)")
    if inst.kind == "multirobot-boxes" and not args.out.lower().endswith(".gif"):
        # the views draw the decomposition: build it under the budget (it is remembered)
        from rearrange.budget import LimitReached
        from rearrange.solver.multirobot.planner import prepare

        try:
            prepare(inst, with_goal=inst.object_goal is not None, budget=budget)
        except (LimitReached, MemoryError) as exc:
            print(stopped(args, "the decomposition", exc))
            return 1
    if inst.kind == "pebble-shelf" and args.view == "roadmap":
        from rearrange.budget import LimitReached
        from rearrange.solver.pebble.cache import roadmap_for

        try:  # built under the budget and cached, where the drawing finds it
            roadmap_for(inst, budget=budget)
        except (LimitReached, MemoryError) as exc:
            print(stopped(args, "the roadmap", exc))
            return 1
    from rearrange.budget import LimitReached, alarm
    from rearrange.io.files import atomic_output

    # drawn under the budget into a temporary of our own, renamed into place only once the
    # timer is off: a limit that strikes while drawing leaves nothing behind
    picture = atomic_output(args.out)
    try:
        with alarm(budget, "drawing"):
            rearrange.render(inst, plan, str(picture.tmp), view=args.view)
    except (LimitReached, MemoryError) as exc:
        picture.discard()
        print(stopped(args, "the picture", exc))
        return 1
    except PlanError as exc:
        picture.discard()
        if exc.source is None:  # a drawing's own reading of the plan (its segments)
            raise PlanError(args.plan or args.instance, exc.where, exc.problem) from None
        raise
    except (ValueError, TypeError, KeyError, IndexError) as exc:
        picture.discard()
        # a plan check accepted that a drawing code still trips on is the plan's
        # problem as far as the user can tell: name the file, not a traceback
        raise PlanError(args.plan or args.instance, None,
                        f"cannot draw it: {type(exc).__name__}: {exc}") from None
    except BaseException:
        picture.discard()
        raise
    picture.commit()
    print(f"written {args.out}")
    return 0
