"""One validation layer for every instance and plan kind: a JSON Schema per kind.

The schemas ship in ``rearrange/io/schemas/``: ``<kind>.json`` for instance files and
``plan-<kind>.json`` for plan files, JSON Schema Draft 2020-12, every object closed
(``additionalProperties: false``), every number and list bounded (the limits of
``docs/input_limits.md``).  Any ``<kind>.json`` found in the folder is a kind: a new
system plugs in by adding its two files.  The formats of ``DESIGN.md`` are the schemas'
source; ``rearrange schema KIND`` prints one.

:func:`validate` runs, in order, the checks no schema can say (non-finite numbers, lone
surrogates, nesting depth: :func:`rearrange.io.files.first_bad_value`), then the schema;
the semantic checks (a body's goal is a translation of its shape, a disc is graspable) are
the loaders' and come after.  The first problem is one error: the file, the field as a
JSON path (``field 'object.start[1]'``) and what is wrong.

Two libraries, one schema.  ``fastjsonschema`` compiles each schema once per process into
Python code that only decides whether a document conforms: it imports in 3 ms and
compiles a schema in 5-10 ms, where importing ``jsonschema`` costs 50-60 ms of a small
solve's start-up.  ``jsonschema`` (Draft 2020-12, the schemas' own draft) is imported only
when a document does not conform, to name its first problem, and it has the last word: a
document it accepts is accepted.  fastjsonschema reads the schemas with draft-07
semantics; for the keywords they use the two drafts agree except that draft-07 ignores
the siblings of ``$ref``, so the schemas put only annotations beside a ``$ref`` (a test
checks it, and another that both libraries agree on every fuzzed document).

>>> validate({"kind": "multirobot-boxes", "workspace": [0, 0, 4, 4],
...           "object": {"size": [1, 1], "start": [0, "x"]}, "robots": {"size": [1, 1]}},
...          "multirobot-boxes", "w.json")
Traceback (most recent call last):
...
rearrange.errors.InstanceError: w.json: field 'object.start[1]': expected a number, got the string 'x'
"""
from __future__ import annotations

import functools
import itertools
import json
from pathlib import Path

from rearrange.errors import InstanceError, PlanError
from rearrange.io.files import first_bad_value, pointer, printable

SCHEMA_DIR = Path(__file__).with_name("schemas")
#: Where a limit's number comes from, for error messages.
LIMITS_DOC = "docs/input_limits.md"


def kinds() -> list[str]:
    """Every instance kind with a schema file, sorted."""
    return sorted(p.stem for p in SCHEMA_DIR.glob("*.json") if not p.stem.startswith("plan-"))


def schema_name(kind: str, plan: bool = False) -> str:
    return f"plan-{kind}" if plan else kind


@functools.lru_cache(maxsize=None)
def schema(name: str) -> dict:
    """The schema ``name`` (``grid-push``, ``plan-grid-push``, ...) as a dict."""
    path = SCHEMA_DIR / f"{name}.json"
    if not path.is_file():
        raise KeyError(name)
    return json.loads(path.read_text(encoding="utf-8"))


def schema_text(name: str) -> str:
    """The schema file's text, as shipped."""
    return (SCHEMA_DIR / f"{name}.json").read_text(encoding="utf-8")


@functools.lru_cache(maxsize=None)
def _validator(name: str):
    from jsonschema import Draft202012Validator

    return Draft202012Validator(schema(name))


@functools.lru_cache(maxsize=None)
def _conforms(name: str):
    """The compiled yes/no check of schema ``name`` (it raises a ``ValueError`` on a
    document that does not conform); ``use_default=False`` so that it never fills defaults
    into the document.  The kinds of the small-problem path ship theirs already compiled
    (:mod:`rearrange.io.compile_schemas`), used while made from this very schema."""
    shipped = _shipped(name)
    if shipped is not None:
        return shipped
    import fastjsonschema

    return fastjsonschema.compile(schema(name), use_default=False, use_formats=False)


def _shipped(name: str):
    import hashlib
    import importlib

    try:
        module = importlib.import_module(f"rearrange.io.compiled.{name.replace('-', '_')}")
    except ImportError:
        return None
    text = schema_text(name).encode("utf-8")
    if module.SCHEMA_SHA256 != hashlib.sha256(text).hexdigest():
        return None   # the schema was edited since: compile it instead
    return module.validate


def conforms(data, name: str) -> bool:
    """Whether ``data`` conforms to schema ``name``, by the compiled check (fastjsonschema's
    exceptions, like the shipped checks', are ``ValueError``)."""
    try:
        _conforms(name)(data)
    except ValueError:
        return False
    return True


def has_schema(kind: str, plan: bool = False) -> bool:
    return (SCHEMA_DIR / f"{schema_name(kind, plan)}.json").is_file()


def validate(data, kind: str, source=None, plan: bool = False) -> None:
    """Raise :class:`InstanceError` (``plan``: :class:`PlanError`) for the first problem
    of ``data`` as an instance (plan) of ``kind``; return ``None`` when it conforms."""
    error = PlanError if plan else InstanceError
    bad = first_bad_value(data)
    if bad is not None:
        raise error(source, bad[0], bad[1])
    name = schema_name(kind, plan)
    if not has_schema(kind, plan) or conforms(data, name):
        return
    errors = list(itertools.islice(_validator(name).iter_errors(data), 1000))
    if not errors:
        return
    err = min(errors, key=_document_order)
    where, problem = describe(err)
    raise error(source, where, problem)


def describe(err) -> tuple[str, str]:
    """A jsonschema error as ``(place, problem)``, one short line."""
    path = list(err.absolute_path)
    v, val, inst = err.validator, err.validator_value, err.instance
    if v == "additionalProperties":
        known = set(err.schema.get("properties", {}))
        extra = sorted(k for k in inst if k not in known) if isinstance(inst, dict) else []
        field = extra[0] if extra else "?"
        hint = f" (known: {', '.join(sorted(known))})" if known else ""
        return pointer(path + [field]), f"unknown field{hint}"
    if v == "required":
        missing = [k for k in val if isinstance(inst, dict) and k not in inst]
        return pointer(path + missing[:1]), "missing"
    if v == "type":
        want = val if isinstance(val, list) else [val]
        return pointer(path), f"expected {_or([_article(t) for t in want])}, got {_what(inst)}"
    if v == "const":
        return pointer(path), f"expected {json.dumps(val)}, got {_what(inst)}"
    if v == "enum":
        return pointer(path), (f"expected one of {', '.join(json.dumps(x) for x in val)}, "
                               f"got {_what(inst)}")
    if v in ("minimum", "exclusiveMinimum"):
        rel = "at least" if v == "minimum" else "more than"
        return pointer(path), f"must be {rel} {_num(val)}, got {_num(inst)}"
    if v in ("maximum", "exclusiveMaximum"):
        rel = "at most" if v == "maximum" else "less than"
        return pointer(path), (f"must be {rel} {_num(val)} (limit, see {LIMITS_DOC}), "
                               f"got {_num(inst)}")
    if v == "minItems":
        if err.schema.get("maxItems") == val:
            return pointer(path), f"expected {val} items, got {len(inst)}"
        return pointer(path), f"expected at least {val} items, got {len(inst)}"
    if v == "maxItems":
        if err.schema.get("minItems") == val:
            return pointer(path), f"expected {val} items, got {len(inst)}"
        return pointer(path), f"at most {val} items (limit, see {LIMITS_DOC}), got {len(inst)}"
    if v == "maxProperties":
        return pointer(path), f"at most {val} entries (limit, see {LIMITS_DOC}), got {len(inst)}"
    if v == "minLength":
        return pointer(path), f"expected at least {val} characters, got {len(inst)}"
    if v == "maxLength":
        return pointer(path), (f"at most {val} characters (limit, see {LIMITS_DOC}), "
                               f"got {len(inst)}")
    if v == "pattern":
        desc = err.schema.get("description")
        return pointer(path), (f"expected {desc}, got {_what(inst)}" if desc
                               else f"does not match {val!r}")
    if v in ("anyOf", "oneOf"):
        desc = err.schema.get("description")
        if desc:
            return pointer(path), f"expected {desc}, got {_what(inst)}"
        if err.context:  # jsonschema's pick of the alternative that got furthest
            from jsonschema.exceptions import best_match

            # an alternative of another type ("or null") says least about a value
            typed = [e for e in err.context
                     if not (e.validator == "type" and list(e.absolute_path) == path)]
            return describe(best_match(typed or err.context))
    return pointer(path), printable(err.message, 120)


def _document_order(err):
    """Errors sort by where they are: the first field, item by item, is reported first."""
    return [(0, p, "") if isinstance(p, int) else (1, 0, str(p)) for p in err.absolute_path]


def _article(t: str) -> str:
    return {"integer": "an integer", "object": "an object", "array": "a list",
            "null": "null", "boolean": "true or false", "string": "a string",
            "number": "a number"}.get(t, t)


def _or(words):
    return words[0] if len(words) == 1 else ", ".join(words[:-1]) + " or " + words[-1]


def _num(x) -> str:
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, int) and abs(x) >= 10 ** 15:
        return f"an integer of {len(str(abs(x)))} digits"
    return f"{x:g}" if isinstance(x, float) else str(x)


def _what(x) -> str:
    """A short description of a JSON value for an error message."""
    if x is None:
        return "null"
    if isinstance(x, bool):
        return str(x).lower()
    if isinstance(x, (int, float)):
        return _num(x)
    if isinstance(x, str):
        return f"the string {printable(x, 40)!r}"
    if isinstance(x, list):
        return f"a list of {len(x)}"
    if isinstance(x, dict):
        return "an object"
    return type(x).__name__
