"""The validation layer: one JSON Schema per instance and plan kind, shipped in the package,
closed, bounded, picked up by kind, printed by ``rearrange schema``, loaded lazily."""
import json
import shutil
import subprocess
import sys
from pathlib import Path

import pytest
from jsonschema import Draft202012Validator

import rearrange
from rearrange.cli import main
from rearrange.errors import InstanceError
from rearrange.io import schema as S
from rearrange.systems import SYSTEMS

ROOT = Path(__file__).resolve().parent.parent
FILES = sorted(S.SCHEMA_DIR.glob("*.json"))


def _subschemas(node, has, path=()):
    """Every sub-schema of ``node`` (with its path) that has the keyword ``has``."""
    if isinstance(node, dict):
        if has in node:
            yield path, node
        for k, v in node.items():
            yield from _subschemas(v, has, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _subschemas(v, has, path + (i,))


def _objects(node):
    """Every sub-schema of ``node`` that describes an object with named properties."""
    return _subschemas(node, "properties")


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_schemas_are_draft_2020_12_closed_and_bounded(path):
    doc = json.loads(path.read_text())
    assert doc["$schema"] == "https://json-schema.org/draft/2020-12/schema"
    Draft202012Validator.check_schema(doc)
    for where, node in _objects(doc):
        if node.get("type") == "object" and "if" not in where:
            if "allOf" in node:  # a tagged union: each branch is closed
                assert all(b["then"]["additionalProperties"] is False
                           for b in node["allOf"]), where
            else:
                assert node.get("additionalProperties") is False, where
    text = path.read_text()
    # every list is bounded (no unbounded sizes anywhere in a file)
    for where, node in _walk(doc):
        if node.get("type") == "array":
            assert "maxItems" in node, where
        if node.get("type") == "string" and "enum" not in node:
            assert "maxLength" in node, where
    assert text.endswith("\n")


def _walk(node, path=()):
    if isinstance(node, dict):
        yield path, node
        for k, v in node.items():
            yield from _walk(v, path + (k,))
    elif isinstance(node, list):
        for i, v in enumerate(node):
            yield from _walk(v, path + (i,))


def test_every_kind_has_an_instance_and_a_plan_schema():
    for kind in SYSTEMS:
        assert S.has_schema(kind) and S.has_schema(kind, plan=True), kind
    assert set(S.kinds()) >= set(SYSTEMS)


@pytest.mark.parametrize("path", sorted(ROOT.glob("instances/*/*.json")), ids=lambda p: p.stem)
def test_bundled_instances_conform(path):
    data = json.loads(path.read_text())
    S.validate(data, data["kind"], str(path))


def test_a_new_kind_plugs_in_by_its_file(tmp_path, monkeypatch):
    for f in FILES:
        shutil.copy(f, tmp_path / f.name)
    toy = {"$schema": "https://json-schema.org/draft/2020-12/schema", "type": "object",
           "properties": {"kind": {"const": "toy"}, "size": {"type": "integer",
                                                             "maximum": 3}},
           "required": ["kind"], "additionalProperties": False}
    (tmp_path / "toy.json").write_text(json.dumps(toy))
    monkeypatch.setattr(S, "SCHEMA_DIR", tmp_path)
    S.schema.cache_clear()
    S._validator.cache_clear()
    try:
        assert "toy" in S.kinds()
        S.validate({"kind": "toy", "size": 2}, "toy", "t.json")
        with pytest.raises(InstanceError, match=r"t.json: field 'size': must be at most 3"):
            S.validate({"kind": "toy", "size": 9}, "toy", "t.json")
        with pytest.raises(InstanceError, match=r"field 'colour': unknown field"):
            S.validate({"kind": "toy", "colour": 1}, "toy", "t.json")
    finally:
        S.schema.cache_clear()
        S._validator.cache_clear()


def test_schema_command_prints_the_shipped_file(capsys):
    assert main(["schema", "grid-push"]) == 0
    out = capsys.readouterr().out
    assert json.loads(out) == json.loads((S.SCHEMA_DIR / "grid-push.json").read_text())
    assert main(["schema", "multirobot-boxes", "--plan"]) == 0
    assert json.loads(capsys.readouterr().out)["title"] == "plan-multirobot-boxes"
    assert main(["schema", "--list"]) == 0
    assert "plan-pebble-shelf" in capsys.readouterr().out.split()
    assert main(["schema", "grid-pull"]) == 2
    assert "no schema 'grid-pull'" in capsys.readouterr().err


def _imports_jsonschema(code: str) -> bool:
    """Whether running ``code`` in a fresh interpreter imports jsonschema."""
    out = subprocess.run([sys.executable, "-c", f"import sys\n{code}\n"
                          "print('jsonschema' in sys.modules)"], capture_output=True,
                         text=True, cwd=ROOT, env={"PYTHONPATH": str(ROOT), "PATH": ""})
    assert out.stdout.strip() in ("True", "False"), out.stderr
    return out.stdout.strip() == "True"


def test_jsonschema_is_not_imported_at_start_up():
    assert not _imports_jsonschema("import rearrange.cli; rearrange.cli.build_parser()")


def test_first_problem_in_document_order():
    data = {"kind": "multirobot-boxes", "workspace": [0, "a", 9, "b"],
            "object": {"size": [1, 1], "start": [0, 0]}, "robots": {"size": [1, 1]}}
    with pytest.raises(InstanceError, match=r"field 'workspace\[1\]'"):
        rearrange.io.load_data(data, "w.json")


@pytest.mark.parametrize("path", FILES, ids=lambda p: p.stem)
def test_a_ref_has_only_annotations_beside_it(path):
    """The compiled check reads the schemas as draft-07, which ignores a ``$ref``'s
    siblings; so no sibling may constrain anything."""
    for where, node in _subschemas(json.loads(path.read_text()), "$ref"):
        assert set(node) <= {"$ref", "description", "title", "$comment"}, (where, node)


def test_a_valid_file_loads_without_jsonschema():
    assert not _imports_jsonschema(
        "import rearrange; rearrange.load('instances/push/p2_linear.json')")
    # and a file that fails does import it, to name the problem
    assert _imports_jsonschema(
        "import rearrange.io, rearrange.errors\n"
        "try: rearrange.io.load_data({'kind': 'grid-push', 'map': 3}, 'x')\n"
        "except rearrange.errors.InstanceError: pass")


@pytest.mark.parametrize("name", ["grid-push", "plan-grid-push"])
def test_shipped_compiled_checks_are_made_from_the_shipped_schemas(name):
    """The checks shipped compiled are current (else: ``python -m
    rearrange.io.compile_schemas``), are the ones used, and decide as a fresh compile does
    on every bundled file of their kind and on the documents of the fuzz test's kind."""
    import importlib

    import fastjsonschema

    from rearrange.io import compile_schemas

    assert name in compile_schemas.SHIPPED
    module = importlib.import_module(f"rearrange.io.compiled.{name.replace('-', '_')}")
    assert module.SCHEMA_SHA256 == compile_schemas.digest(name), \
        "run python -m rearrange.io.compile_schemas"
    assert S._conforms(name) is module.validate
    fresh = fastjsonschema.compile(S.schema(name), use_default=False, use_formats=False)
    docs = [json.loads(p.read_text()) for p in sorted((ROOT / "instances").rglob("*.json"))]
    docs += [{"kind": "grid-push", "map": ["#@A#"], "goal": ["# A#"], "extra": 1},
             {"kind": "grid-push", "map": [], "goal": ["#"]}, {"moves": 3}, {"moves": "rR"},
             {"kind": "grid-push", "moves": "rR", "status": "solved"}, [], "x", None]
    for doc in docs:
        want = True
        try:
            fresh(doc)
        except fastjsonschema.JsonSchemaValueException:
            want = False
        assert S.conforms(doc, name) == want, doc


def test_a_changed_schema_is_compiled_not_checked_by_stale_code(monkeypatch):
    name = "grid-push"
    S._conforms.cache_clear()
    try:
        text = S.schema_text
        monkeypatch.setattr(S, "schema_text", lambda n: "{}" if n == name else text(n))
        assert S._shipped(name) is None
        assert S._conforms(name).__module__ != "rearrange.io.compiled.grid_push"
    finally:
        S._conforms.cache_clear()
