"""``rearrange batch``: many instances in one command (local process pool or Dask).

Exit codes: 0 when every instance has a record, no plan failed the checker and no task
failed (bad input, crash, memory, exception); 1 otherwise (the records say which); 2 bad
arguments.
"""
from __future__ import annotations

import json
import sys

#: statuses that make the exit code 1: something other than a search outcome
FAILED = ("error", "crashed", "memory", "exception")


def register(sub, modules) -> None:
    p = sub.add_parser(
        "batch", help="solve many instances (files, directories, .xsb collections) into "
        "one JSON Lines results file, on a local process pool or a Dask cluster",
        description="Solve many instances; one JSON record per instance is appended to "
        "--out as each finishes. See docs/batch.md.")
    p.add_argument("inputs", nargs="*", metavar="INSTANCE_OR_DIR",
                   help="instance files, directories of them, Sokoban .xsb collections")
    p.add_argument("--out", metavar="RESULTS.jsonl", help="the results file (JSON Lines)")
    p.add_argument("--recursive", action="store_true", help="also the subdirectories")
    p.add_argument("--method", default=None,
                   help="planner to use (default: each system's default method)")
    p.add_argument("--time-limit", type=float, default=None, metavar="S",
                   help="wall-clock budget per instance in seconds (default: none)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("-o", "--option", action="append", default=[], metavar="NAME=VALUE",
                   help="a declared solve option by its name, e.g. -o jobs=2 -o "
                   "fallback=false (values read as JSON, else as on the command line); the "
                   "methods' flags below are the same options")
    g = p.add_mutually_exclusive_group()
    g.add_argument("--jobs", type=int, default=None, metavar="N",
                   help="local worker processes (default: the number of cores)")
    g.add_argument("--scheduler", metavar="tcp://HOST:PORT",
                   help="run on this Dask scheduler instead (pip install dask distributed)")
    p.add_argument("--plans", metavar="DIR", help="write every plan file into DIR")
    p.add_argument("--no-timings", action="store_true",
                   help="plan files without their timing stats: the same bytes on every "
                   "run, executor and number of workers")
    p.add_argument("--resume", action="store_true",
                   help="skip instances that --out already has a record of, with the same "
                   "method and options")
    p.add_argument("--memory-limit", type=float, default=None, metavar="MB",
                   help="memory (data segment) each solve may add to its worker process; "
                   "beyond it the record is 'memory'")
    p.add_argument("--retries", type=int, default=1, metavar="K",
                   help="runs more of an instance whose worker crashed or ran out of "
                   "memory (default 1)")
    p.add_argument("--quiet", action="store_true", help="no progress bar, no summary")
    p.add_argument("--summary", metavar="RESULTS.jsonl",
                   help="print the summary table of a results file and exit")
    p.add_argument("--csv", action="store_true", help="the summary as CSV")
    add_solve_flags(p)
    p.set_defaults(func=cmd_batch)


def _declared():
    """``{flag: Option}`` and ``{name: Option}`` of every method's command-line options
    (the first declaration of each; methods sharing an option share its type)."""
    from rearrange.systems import methods

    by_flag, by_name = {}, {}
    for m in methods():
        for o in m.options:
            by_name.setdefault(o.name, o)
            if o.cli:
                by_flag.setdefault(o.cli_flag, o)
    return by_flag, by_name


def add_solve_flags(p) -> None:
    """The flags of ``rearrange solve`` generated from the methods' declared options, but
    those that would shadow a batch flag (``--jobs``: reach it with ``-o jobs=N``)."""
    taken = set(p._option_string_actions)
    groups: dict = {}
    for flag, o in _declared()[0].items():
        if flag in taken:
            continue
        kind = next(m.kind for m in _methods() if m.option(o.name) is not None)
        g = groups.get(kind) or groups.setdefault(kind, p.add_argument_group(
            f"{kind} solve options (as for rearrange solve; each instance's method must "
            "declare them)"))
        dest = "opt_" + flag[2:].replace("-", "_")
        if o.type is bool:
            g.add_argument(flag, dest=dest, action="store_true", default=None, help=o.cli_help)
        else:
            metavar = "|".join(o.choices) if o.choices else o.type.__name__.upper()
            g.add_argument(flag, dest=dest, default=None, metavar=metavar, help=o.cli_help)


def _methods():
    from rearrange.systems import methods

    return methods()


def given_options(args) -> dict:
    """The solve options given as flags and as ``-o NAME=VALUE``, typed by their
    declaration: ``{name: value}``.  A name no method declares is refused here; whether an
    instance's method takes it is checked per instance (a record of status ``error``)."""
    from rearrange.options import OptionError

    by_flag, by_name = _declared()
    out = {}
    for flag, o in by_flag.items():
        value = getattr(args, "opt_" + flag[2:].replace("-", "_"), None)
        if value is None:
            continue
        out[o.name] = (not o.default) if o.type is bool else o.parse_text(value)
    for pair in args.option:
        name, eq, text = pair.partition("=")
        name = name.strip().replace("-", "_")
        if not eq or not name:
            raise OptionError(None, "-o", f"expected NAME=VALUE, got {pair!r}")
        o = by_name.get(name)
        if o is None:
            raise OptionError(None, name, "no method declares it (known: "
                              + ", ".join(sorted(by_name)) + ")")
        try:
            value = json.loads(text)
        except json.JSONDecodeError:
            value = text
        if isinstance(value, str) and o.type is not str:
            value = o.parse_text(value)
        out[name] = value
    return out


def cmd_batch(args) -> int:
    from rearrange.batch import read_records, run_batch, summary_csv, summary_text, tasks_for
    from rearrange.commands.core import check_time_limit
    from rearrange.errors import RearrangeError

    if args.summary:
        records = read_records(args.summary)
        sys.stdout.write(summary_csv(records) if args.csv else summary_text(records))
        return 0
    if not args.inputs:
        raise RearrangeError("batch: give instance files or directories (or --summary FILE)")
    if not args.out:
        raise RearrangeError("batch: --out RESULTS.jsonl is required")
    check_time_limit(args.time_limit)
    if args.memory_limit is not None and not args.memory_limit > 0:
        raise RearrangeError(f"option --memory-limit: must be a positive number of MB, "
                             f"not {args.memory_limit:g}")
    tasks = tasks_for(args.inputs, recursive=args.recursive, method=args.method,
                      time_limit=args.time_limit, seed=args.seed,
                      options=given_options(args), memory_limit_mb=args.memory_limit)
    if not tasks:
        raise RearrangeError("batch: no instance files (.json, .xsb) in the inputs")
    records = run_batch(tasks, args.out, jobs=args.jobs, scheduler=args.scheduler,
                        resume=args.resume, plans_dir=args.plans, retries=args.retries,
                        progress=not args.quiet, no_timings=args.no_timings)
    if not args.quiet:
        sys.stdout.write(summary_text(records))
        sys.stdout.write(f"records in {args.out}\n")
    bad = [r for r in records if r.get("status") in FAILED
           or (r.get("status") in ("solved", "optimal") and r.get("check") != "valid")]
    return 1 if bad else 0
