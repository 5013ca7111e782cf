"""The package type-checks: ``mypy rearrange`` with the ``[mypy]`` configuration of setup.cfg.

The public API and the annotated modules of ``encodings/``, ``geometry/`` and ``io/`` are
checked in full (setup.cfg makes an unannotated function there an error); the rest is
checked wherever it is annotated.
"""
from __future__ import annotations

import os
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_mypy_is_clean_on_the_package(tmp_path):
    env = dict(os.environ, PYTHONPATH=str(ROOT))
    proc = subprocess.run(
        [sys.executable, "-m", "mypy", "rearrange", "--config-file", str(ROOT / "setup.cfg"),
         "--cache-dir", str(tmp_path / "mypy-cache"), "--no-error-summary"],
        cwd=ROOT, env=env, capture_output=True, text=True, timeout=600)
    errors = [ln for ln in proc.stdout.splitlines() if ": error:" in ln]
    assert proc.returncode == 0, (f"mypy exit {proc.returncode}, {len(errors)} error(s):\n"
                                  + proc.stdout + proc.stderr)


def test_the_package_ships_its_marker():
    """``py.typed`` (PEP 561) is in the package and declared as package data."""
    assert (ROOT / "rearrange" / "py.typed").is_file()
    import configparser

    cfg = configparser.ConfigParser()
    cfg.read(ROOT / "setup.cfg")
    assert "py.typed" in cfg["options.package_data"]["rearrange"]
