"""Instance and plan files: parse, validate, write.

>>> import json, tempfile, os
>>> d = tempfile.mkdtemp(); p = os.path.join(d, "x.json")
>>> _ = open(p, "w").write('{"kind": "grid-push", "map": ["#####", "#@A #", "#####"], '
...                        '"goal": ["#####", "#  A#", "#####"]}')
>>> load(p).kind
'grid-push'
"""
from __future__ import annotations

from contextvars import ContextVar

from rearrange.io.files import (  # noqa: F401
    check_output_path,
    read_json,
    write_json_atomic,
    write_text_atomic,
)

#: The budget of the command that is loading an instance, for loaders whose work is sized by
#: the file (pebble's sampled stable poses): ``budget.check()`` raises ``LimitReached``.
LOAD_BUDGET: ContextVar = ContextVar("rearrange_load_budget", default=None)


def load(path, budget=None):
    """Read an instance file of any registered kind: JSON, then the kind's schema
    (:mod:`rearrange.io.schema`), then the kind's loader with its semantic checks.
    ``budget`` (a :class:`~rearrange.budget.Budget`) bounds the loader's own work."""
    token = LOAD_BUDGET.set(budget)
    try:
        return load_data(read_json(path), str(path))
    finally:
        LOAD_BUDGET.reset(token)


def load_data(data, source=None):
    """:func:`load` of a parsed JSON value (``source`` names it in errors)."""
    from rearrange.errors import InstanceError
    from rearrange.io.files import first_bad_value
    from rearrange.io.schema import _what, validate
    from rearrange.systems import SYSTEMS, adapter

    if not isinstance(data, dict):
        raise InstanceError(source, "top level", f"expected a JSON object, got {_what(data)}")
    if "kind" not in data:
        raise InstanceError(source, "field 'kind'", "missing")
    kind = data["kind"]
    known = f"(known: {', '.join(sorted(SYSTEMS))})"
    if not isinstance(kind, str):
        raise InstanceError(source, "field 'kind'", f"expected a string, got {_what(kind)} {known}")
    if kind not in SYSTEMS:
        bad = first_bad_value(kind)
        shown = repr(kind) if bad is None else "a string that is not Unicode"
        raise InstanceError(source, "field 'kind'", f"unknown kind {shown} {known}")
    validate(data, kind, source)
    return adapter(kind, source).load(data, source)


def load_plan(path, kind: str | None = None) -> dict:
    """Read a plan file (a JSON object); with ``kind``, validated against that kind's plan
    schema (see :mod:`rearrange.io.plans`)."""
    from rearrange.io.plans import load_plan as _load_plan

    return _load_plan(path, kind)
