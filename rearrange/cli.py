"""The ``rearrange`` console script (also ``python -m rearrange``).

Commands are registered by the modules in :mod:`rearrange.commands` (one per system plus
the shared ``solve``/``check``/``render``).  Heavy modules (OR-Tools, PySAT, matplotlib) are
imported only by the commands that use them, so the CLI starts fast.

Exit codes: 0 success (solved, valid); 1 a search that did not succeed or a plan that is
not valid; 2 bad input (one line on stderr naming the file, the place and the problem).
"""
from __future__ import annotations

import argparse
import importlib
import sys

COMMAND_MODULES = [
    "rearrange.commands.core",
    "rearrange.commands.methods",
    "rearrange.commands.push",
    "rearrange.commands.push_tools",
    "rearrange.commands.pddl",
    "rearrange.commands.multirobot",
    "rearrange.commands.pebble",
    "rearrange.commands.schema",
    "rearrange.commands.batch",
]
#: The module that registers each command: ``rearrange solve ...`` imports and registers
#: only ``core`` (the other modules and their parsers cost a small solve ~5 ms).
COMMANDS = {
    "solve": "rearrange.commands.core", "check": "rearrange.commands.core",
    "render": "rearrange.commands.core", "methods": "rearrange.commands.methods",
    "classify": "rearrange.commands.push", "generate": "rearrange.commands.push",
    "import-xsb": "rearrange.commands.push_tools", "precedence": "rearrange.commands.push_tools",
    "export": "rearrange.commands.pddl", "robots": "rearrange.commands.multirobot",
    "roadmap": "rearrange.commands.pebble", "schema": "rearrange.commands.schema",
    "batch": "rearrange.commands.batch",
}


class _Parser(argparse.ArgumentParser):
    """Bad arguments are bad input too: one line (argparse would print the whole usage
    first), then exit 2; ``--help`` still shows everything.  Subcommands inherit this."""

    def error(self, message):
        self.exit(2, f"{self.prog}: error: {message} (see {self.prog} --help)\n")


def build_parser(command: str | None = None) -> argparse.ArgumentParser:
    """The whole parser; with ``command`` (a word of :data:`COMMANDS`), one holding only
    the commands of the module that registers it (``--help`` of a command is the same)."""
    parser = _Parser(
        prog="rearrange",
        description="Plan how robots rearrange movable objects in clutter.")
    parser.add_argument("--version", action="version", version="rearrange 0.1.0")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    module = COMMANDS.get(command) if isinstance(command, str) else None
    names = [module] if module is not None and module in COMMAND_MODULES else COMMAND_MODULES
    mods = [importlib.import_module(m) for m in names]
    for mod in mods:
        mod.register(sub, mods)
    return parser


def _process_start() -> float:
    """The ``time.perf_counter()`` reading at this process's start (Linux ``/proc``, to
    10 ms), or now where that cannot be read."""
    import os
    import time

    now = time.perf_counter()
    try:
        with open("/proc/self/stat", "rb") as f:
            # the fields after the command name, whose parentheses may hold anything;
            # the 22nd field of the whole line, the start time in clock ticks after boot,
            # is the 20th of these
            start_ticks = int(f.read().rsplit(b")", 1)[1].split()[19])
        with open("/proc/uptime", "rb") as f:
            uptime = float(f.read().split()[0])
        age = uptime - start_ticks / os.sysconf("SC_CLK_TCK")
    except (OSError, ValueError, IndexError):
        return now
    # a process older than any start-up (main() called from a long-lived program) counts
    # from this call
    return now - age if 0.0 <= age <= 10.0 else now


def main(argv=None) -> int:
    """Run one command.  Warnings (numpy's, matplotlib's) are held back while it runs: on
    bad input the one error line is all that stderr shows; otherwise they follow the
    output."""
    import time
    import warnings

    from rearrange.budget import LimitReached
    from rearrange.errors import RearrangeError

    # a command's --time-limit counts from the start of the command: of the process when
    # this is the command line (so imports count too), else from this call
    t_start = _process_start() if argv is None else time.perf_counter()
    words = sys.argv[1:] if argv is None else list(argv)
    parser = build_parser(words[0] if words else None)
    args = parser.parse_args(words)
    args.t_start = t_start
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("default")
        try:
            code = int(args.func(args) or 0)
        except RearrangeError as exc:
            print(f"rearrange: error: {_one_line(exc)}", file=sys.stderr)
            return 2
        except LimitReached as exc:  # a budget that ran out before a search could report it
            print(f"status: limit ({exc.what}{': ' + exc.detail if exc.detail else ''}): "
                  "the command stopped before its work was done")
            return 1
        except (RecursionError, MemoryError) as exc:  # last guards: the limits should hold
            what = "nested too deeply" if isinstance(exc, RecursionError) else \
                "needs more memory than there is (see docs/input_limits.md)"
            print(f"rearrange: error: {getattr(args, 'instance', None) or 'input'}: {what}",
                  file=sys.stderr)
            return 2
        except BrokenPipeError:
            return 0
        except KeyboardInterrupt:
            print("rearrange: interrupted", file=sys.stderr)
            return 130
    for w in caught:
        print(warnings.formatwarning(w.message, w.category, w.filename, w.lineno).rstrip(),
              file=sys.stderr)
    return code


def _one_line(exc) -> str:
    """The error as one printable line, whatever text the input put in it."""
    from rearrange.io.files import printable

    return printable(" ".join(str(exc).split()), 2000)


if __name__ == "__main__":
    raise SystemExit(main())
