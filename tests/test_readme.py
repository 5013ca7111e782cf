"""The README's commands and Python example work as written."""
from __future__ import annotations

import re
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
README = (ROOT / "README.md").read_text()


def test_readme_python_example_runs(tmp_path, monkeypatch):
    block = re.search(r"```python\n(.*?)```", README, re.S).group(1)
    block = block.replace('"instances/', f'"{ROOT}/instances/')
    monkeypatch.chdir(tmp_path)
    exec(compile(block, "README.md", "exec"), {})
    assert (tmp_path / "p2.gif").stat().st_size > 0


def test_readme_main_command_solves_the_bundled_instance(tmp_path):
    first = README.split("```bash\n", 1)[1].splitlines()[0]
    cmd = first.split("&&", 1)[1].split()
    assert cmd[:2] == ["rearrange", "solve"]
    out = tmp_path / "anim.gif"
    args = [str(ROOT / a) if a.startswith("instances/") else a for a in cmd[2:]]
    args[args.index("--animate") + 1] = str(out)
    r = subprocess.run([sys.executable, "-m", "rearrange", "solve", *args, "--out",
                        str(tmp_path / "plan.json")], capture_output=True, text=True, timeout=300)
    assert r.returncode == 0, r.stderr
    assert "status: solved" in r.stdout and out.stat().st_size > 0
    r = subprocess.run([sys.executable, "-m", "rearrange", "check", args[0],
                        str(tmp_path / "plan.json")], capture_output=True, text=True)
    assert r.stdout.strip() == "valid"


def test_ci_runs_the_readme_test_command():
    second = README.split("```bash\n", 1)[1].splitlines()[1]
    assert second in (ROOT / ".ci" / "run").read_text()


def test_docs_python_examples_run(tmp_path, monkeypatch):
    """The Python blocks of the push planner's docs that load bundled instances."""
    for doc in ("docs/push_search.md",):
        blocks = re.findall(r"```python\n(.*?)```", (ROOT / doc).read_text(), re.S)
        assert blocks and all("assert " in b for b in blocks), doc  # each checks itself
        for block in blocks:
            block = block.replace('"instances/', f'"{ROOT}/instances/')
            monkeypatch.chdir(tmp_path)
            exec(compile(block, doc, "exec"), {})


def test_api_doc_examples_hold():
    """docs/api.md's examples are doctests: the listed methods and options are the
    registry's."""
    import doctest

    failures, tried = doctest.testfile(str(ROOT / "docs" / "api.md"), module_relative=False)
    assert tried > 0 and failures == 0
