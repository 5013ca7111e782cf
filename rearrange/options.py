"""Typed options and method declarations: one place for names, types, defaults and ranges.

Each method declares its options once as :class:`Option` values inside a :class:`Method`;
the Python API (:func:`rearrange.solve`) validates what it is given against them and the
command line generates its flags and help from the same declarations (cf. pyperplan's
``SEARCHES`` registry feeding ``--search``, OMPL's ``PlannerSpecs`` for guarantees).

>>> o = Option("epsilon", int, 3, "radius of the perturbation neighbourhood", min=1)
>>> o.validate(5, "solve")
5
>>> o.validate(0, "solve")
Traceback (most recent call last):
...
rearrange.options.OptionError: solve: option 'epsilon': must be at least 1, got 0
"""
from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Callable

from rearrange.errors import RearrangeError


class OptionError(RearrangeError):
    """An unknown, ill-typed or out-of-range option: names it, and the known ones."""

    def __init__(self, where: str | None, option: str, problem: str) -> None:
        self.where, self.option, self.problem = where, option, problem
        super().__init__(": ".join(p for p in (where, f"option {option!r}", problem) if p))


_TYPE_NAMES = {int: "a whole number", float: "a number", str: "a string", bool: "true or false"}


@dataclass(frozen=True)
class Option:
    """One option of a method: ``name`` (a Python keyword), ``type`` (``int``, ``float``,
    ``str``, ``bool``), ``default``, ``help``, an inclusive range ``min``/``max``,
    ``choices``, whether ``None`` is allowed (``nullable``), extra accepted words
    (``words``, e.g. ``"greedy"`` beside a number), the CLI ``flag`` (default
    ``--name-with-dashes``; ``--no-name`` for a boolean that defaults to true); ``type``
    ``object`` with ``cli=False`` is a Python-only option that is passed as it is."""

    name: str
    type: type
    default: Any
    help: str
    min: float | None = None
    max: float | None = None
    choices: tuple[Any, ...] | None = None
    nullable: bool = False
    words: tuple[str, ...] = ()
    flag: str | None = None
    cli: bool = True

    def validate(self, value: Any, where: str | None = None) -> Any:
        """The value, checked (an ``int`` is accepted where a ``float`` is declared)."""
        def bad(problem: str) -> OptionError:
            return OptionError(where, self.name, problem)

        if value is None:
            if self.nullable or self.default is None:
                return None
            raise bad("must not be null")
        if isinstance(value, str) and value in self.words:
            return value
        t = self.type
        if t is object:  # a Python-only option (a prebuilt roadmap, a list of points)
            return value
        if t is bool:
            if not isinstance(value, bool):
                raise bad(f"expected true or false, got {value!r}")
            return value
        if t is int:
            if isinstance(value, bool) or not isinstance(value, int):
                raise bad(f"expected {_TYPE_NAMES[int]}{self._words()}, got {value!r}")
        elif t is float:
            if isinstance(value, bool) or not isinstance(value, (int, float)):
                raise bad(f"expected {_TYPE_NAMES[float]}{self._words()}, got {value!r}")
            if not math.isfinite(value):
                raise bad(f"must be finite, got {value!r}")
            value = float(value)
        elif t is str:
            if not isinstance(value, str):
                raise bad(f"expected a string, got {value!r}")
        if self.choices is not None and value not in self.choices:
            raise bad(f"must be one of {', '.join(map(str, self.choices))}, got {value!r}")
        if self.min is not None and value < self.min:
            raise bad(f"must be at least {self.min:g}, got {value!r}")
        if self.max is not None and value > self.max:
            raise bad(f"must be at most {self.max:g}, got {value!r}")
        return value

    def _words(self) -> str:
        return "".join(f" or {w!r}" for w in self.words)

    @property
    def cli_help(self) -> str:
        """The help as argparse takes it: argparse formats help texts with ``%``, so a
        literal ``%`` ("50 % of the budget") is doubled."""
        return self.help.replace("%", "%%")

    @property
    def cli_flag(self) -> str:
        if self.flag:
            return self.flag
        dashed = self.name.replace("_", "-")
        return f"--no-{dashed}" if self.type is bool and self.default is True else f"--{dashed}"

    def parse_text(self, text: str) -> Any:
        """A command-line word -> a value of the declared type (then :meth:`validate`)."""
        if text in self.words:
            return text
        if self.type is int:
            try:
                return int(text)
            except ValueError:
                raise OptionError(None, self.cli_flag, f"expected {_TYPE_NAMES[int]}"
                                  f"{self._words()}, got {text!r}") from None
        if self.type is float:
            try:
                return float(text)
            except ValueError:
                raise OptionError(None, self.cli_flag, f"expected {_TYPE_NAMES[float]}"
                                  f"{self._words()}, got {text!r}") from None
        return text

    def describe(self) -> str:
        rng = []
        if self.min is not None:
            rng.append(f">= {self.min:g}")
        if self.max is not None:
            rng.append(f"<= {self.max:g}")
        if self.choices:
            rng.append("|".join(map(str, self.choices)))
        if self.words:
            rng.append("or " + "|".join(self.words))
        t = self.type.__name__ + (f" ({', '.join(rng)})" if rng else "")
        return f"{self.name}: {t}, default {self.default!r}. {self.help}"


@dataclass(frozen=True)
class Guarantees:
    """What a method promises (cf. OMPL's ``PlannerSpecs``); each a bool or the words
    that qualify it."""

    complete: bool | str
    optimal: bool | str
    proves_infeasibility: bool | str

    def as_dict(self) -> dict[str, bool | str]:
        return {"complete": self.complete, "optimal": self.optimal,
                "proves_infeasibility": self.proves_infeasibility}


#: Stats keys every method reports, under these names in every system.
COMMON_STATS = ("time_total",)


@dataclass(frozen=True)
class Method:
    """A method of one system: the function (``"module:function"``, imported only when
    called), its options, its guarantees and the stats keys its results carry.

    The function is called as ``function(instance, *, budget, seed, progress, **options)``
    with every declared option bound (defaults filled in).
    """

    name: str
    kind: str
    function: str
    summary: str
    guarantees: Guarantees
    options: tuple[Option, ...] = ()
    stats: tuple[str, ...] = COMMON_STATS
    randomized: bool = False
    #: The method chooses where the robots start (P1 for some placement, P3): it cannot
    #: answer for an instance that fixes the starts, whose plans must start there.
    chooses_placement: bool = False

    def option(self, name: str) -> Option | None:
        for o in self.options:
            if o.name == name:
                return o
        return None

    def bind(self, given: dict[str, Any]) -> dict[str, Any]:
        """Every declared option, from ``given`` or its default; an unknown name or a bad
        value raises :class:`OptionError` naming it and the known ones."""
        where = f"method {self.name!r} ({self.kind})"
        known = {o.name: o for o in self.options}
        for k in given:
            if k not in known:
                names = ", ".join(sorted(known)) or "none"
                raise OptionError(where, k, f"unknown option (known: {names})")
        return {name: o.validate(given[name], where) if name in given else o.default
                for name, o in known.items()}

    def resolve(self) -> Callable[..., Any]:
        import importlib

        mod, _, fn = self.function.partition(":")
        return getattr(importlib.import_module(mod), fn)

    def as_dict(self) -> dict[str, Any]:
        return {"name": self.name, "kind": self.kind, "summary": self.summary,
                "guarantees": self.guarantees.as_dict(),
                "options": [{"name": o.name, "type": o.type.__name__, "default": o.default,
                             "min": o.min, "max": o.max,
                             "choices": list(o.choices) if o.choices else None,
                             "words": list(o.words), "flag": o.cli_flag, "help": o.help}
                            for o in self.options],
                "stats": list(self.stats)}


def stats_keys(*keys: str) -> tuple[str, ...]:
    """A method's stats keys: the common ones, then its own."""
    return COMMON_STATS + tuple(k for k in keys if k not in COMMON_STATS)

