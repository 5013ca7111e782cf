"""Instance and plan files: parse, validate, write.

>>> import json, tempfile, os
>>> d = tempfile.mkdtemp(); p = os.path.join(d, "x.json")
>>> _ = open(p, "w").write('{"kind": "grid-push", "map": ["#####", "#@A #", "#####"], '
...                        '"goal": ["#####", "#  A#", "#####"]}')
>>> load(p).kind
'grid-push'
"""
from __future__ import annotations

from rearrange.io.files import (check_output_path, read_json, write_json_atomic,  # noqa: F401
                                write_text_atomic)


def load(path):
    """Read an instance file of any registered kind."""
    from rearrange.errors import InstanceError
    from rearrange.systems import adapter

    data = read_json(path)
    source = str(path)
    if not isinstance(data, dict):
        raise InstanceError(source, "top level", "expected a JSON object")
    if "kind" not in data:
        raise InstanceError(source, "top level", "missing field 'kind'")
    return adapter(data["kind"], source).load(data, source)


def load_plan(path) -> dict:
    """Read a plan file (JSON object with at least ``status``)."""
    from rearrange.errors import PlanError

    try:
        data = read_json(path)
    except Exception as exc:  # an InstanceError about a plan file is a PlanError
        raise PlanError(str(path), getattr(exc, "where", None),
                        getattr(exc, "problem", str(exc))) from None
    if not isinstance(data, dict):
        raise PlanError(str(path), "top level", "expected a JSON object")
    return data
