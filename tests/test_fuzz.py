"""Fuzzing every kind's bundled instances and solved plans (seeded mutations from
``tests/fuzz_corpus.py``), in process: whatever the file holds, the command exits 0, 1 or 2;
on 2 stderr is exactly one line naming a file it was given; there is never a traceback; and
on an error nothing is written.  ``benchmarks/fuzz.py`` runs thousands of cases in
subprocesses and measures time and memory too."""
import json
import random
import time
from pathlib import Path

import pytest

from fuzz_corpus import CORPUS, PLAN_OF, mutate, solved_plans

from rearrange.cli import main

#: Mutations per instance file (twice as many per plan file): 220 cases in all.
CASES = 20


def _run(capsys, argv):
    try:
        code = main([str(a) for a in argv])
    except SystemExit as exc:  # argparse
        code = exc.code
    out, err = capsys.readouterr()
    return code, out, err


def _case(capsys, tmp_path, argv, files, out=None, budget=None):
    t = time.perf_counter()
    code, stdout, err = _run(capsys, argv)
    took = time.perf_counter() - t
    what = " ".join(map(str, argv))
    assert code in (0, 1, 2), (what, code, err)
    assert "Traceback" not in err, (what, err)
    if code == 2:
        lines = err.strip().splitlines()
        assert len(lines) == 1, (what, err)
        assert any(str(f) in lines[0] for f in files), (what, lines[0])
    if out is not None and code != 0:
        assert not Path(out).exists(), (what, "wrote", out)
    if budget is not None:
        assert took < budget + 1.5, (what, took)
    leftovers = [p.name for p in tmp_path.iterdir() if ".tmp" in p.name]
    assert not leftovers, (what, leftovers)
    return code


@pytest.fixture(scope="module")
def plans(tmp_path_factory):
    return solved_plans(tmp_path_factory.mktemp("plans"))


@pytest.mark.parametrize("name", sorted(CORPUS))
def test_mutated_instances(name, plans, tmp_path, capsys):
    inst, kind = CORPUS[name]
    text = Path(inst).read_text()
    plan = plans[kind]
    rng = random.Random(f"instance {name}")
    codes = []
    for k in range(CASES):
        bad, what = mutate(text, rng)
        f = tmp_path / "inst.json"
        f.write_text(bad, encoding="utf-8", errors="surrogatepass")
        if kind == "grid-push" and k % 3 == 0:
            out = tmp_path / "out.json"
            codes.append(_case(capsys, tmp_path, ["solve", f, "--time-limit", "2", "--quiet",
                                                  "--out", out], [f], out, budget=2))
            out.unlink(missing_ok=True)
        elif k % 10 == 1:
            out = tmp_path / "out.png"
            codes.append(_case(capsys, tmp_path, ["render", f, "--out", out, "--view",
                                                  {"grid-push": "world",
                                                   "multirobot-boxes": "tiling",
                                                   "pebble-shelf": None}[kind] or "x",
                                                  "--time-limit", "3"], [f], out))
            out.unlink(missing_ok=True)
        else:
            codes.append(_case(capsys, tmp_path, ["check", f, plan], [f, plan]))
    assert 2 in codes            # the mutations do reach the validator


@pytest.mark.parametrize("kind", ["grid-push", "multirobot-boxes", "pebble-shelf"])
def test_mutated_plans(kind, plans, tmp_path, capsys):
    inst = CORPUS[PLAN_OF[kind]][0]
    text = Path(plans[kind]).read_text()
    rng = random.Random(f"plan {kind}")
    codes = []
    for k in range(CASES * 2):
        bad, what = mutate(text, rng)
        f = tmp_path / "plan.json"
        f.write_text(bad, encoding="utf-8", errors="surrogatepass")
        codes.append(_case(capsys, tmp_path, ["check", inst, f, "--time-limit", "5"], [f],
                           budget=5))
    assert 2 in codes            # the mutations do reach the validator


def _agree(data, name, what):
    """The compiled check and jsonschema (the authority) say the same of ``data``."""
    from jsonschema import Draft202012Validator

    from rearrange.io import schema as S
    from rearrange.io.files import first_bad_value

    if first_bad_value(data) is not None:    # validate() refuses these before any schema
        return
    want = Draft202012Validator(S.schema(name)).is_valid(data)
    assert S.conforms(data, name) == want, (name, what, want)


def _agree_on_mutations(text, name, seed, count):
    _agree(json.loads(text), name, "as shipped")
    rng = random.Random(seed)
    for _ in range(count):
        mutated, what = mutate(text, rng)
        try:
            data = json.loads(mutated)
        except (ValueError, RecursionError):
            continue
        _agree(data, name, what)


INSTANCES = sorted(Path(__file__).resolve().parents[1].glob("instances/*/*.json"))


@pytest.mark.parametrize("path", INSTANCES, ids=lambda p: p.stem)
def test_the_compiled_check_agrees_with_jsonschema_on_instances(path):
    text = path.read_text()
    _agree_on_mutations(text, json.loads(text)["kind"], f"agree {path.stem}", CASES * 2)


def test_the_compiled_check_agrees_with_jsonschema_on_plans(plans):
    for kind, plan in plans.items():
        _agree_on_mutations(Path(plan).read_text(), f"plan-{kind}", f"agree plan {kind}",
                            CASES * 4)
