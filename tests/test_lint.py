"""The package is linted: ``ruff check nmpc_teach`` with the settings of ``pyproject.toml``
(pyflakes, the syntax and statement errors of pycodestyle, lines of at most 100 columns).

The modules that still hold longer lines are listed there (``per-file-ignores``); the list
only shrinks: a listed module whose lines all fit fails here until it is taken off.
"""

import re
import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]
LIMIT = 100


def _ruff():
    exe = Path(sys.executable).with_name("ruff")
    return str(exe) if exe.exists() else shutil.which("ruff")


def _config():
    return tomllib.loads((ROOT / "pyproject.toml").read_text())["tool"]["ruff"]


pytestmark = pytest.mark.skipif(_ruff() is None, reason="ruff is not installed")


def test_ruff_check_passes_on_the_package():
    proc = subprocess.run([_ruff(), "check", "--no-cache", "nmpc_teach"], cwd=ROOT,
                          capture_output=True, text=True)
    assert proc.returncode == 0, proc.stdout[-3000:] + proc.stderr[-2000:]


def test_the_lint_settings_are_the_stated_ones():
    lint = _config()["lint"]
    assert lint["pycodestyle"]["max-line-length"] == LIMIT
    assert {"E501", "F"} <= set(lint["select"])
    assert _config()["line-length"] == 88, "the notebooks' cells are formatted at 88 columns"


def test_the_long_line_exemptions_only_shrink():
    """Every module exempt from E501 still has a line over 100 columns (else: take it off)."""
    ignores = _config()["lint"].get("per-file-ignores", {})
    stale = []
    for pattern, rules in ignores.items():
        assert not re.search(r"[*?\[]", pattern), f"{pattern}: name modules one by one"
        path = ROOT / pattern
        assert path.exists(), f"{pattern} is listed in per-file-ignores but does not exist"
        if "E501" in rules and max(map(len, path.read_text().splitlines()), default=0) <= LIMIT:
            stale.append(pattern)
    assert not stale, f"these modules fit in {LIMIT} columns: take them off per-file-ignores: {stale}"


def test_the_check_catches_a_long_line(tmp_path):
    """The settings are read (not ruff's defaults): a 101-column line in a package module
    that is not exempt fails."""
    module = tmp_path / "nmpc_teach" / "probe.py"
    module.parent.mkdir()
    module.write_text("X = " + repr("a" * (LIMIT - 5)) + "\n")
    assert len(module.read_text().splitlines()[0]) == LIMIT + 1
    shutil.copy(ROOT / "pyproject.toml", tmp_path / "pyproject.toml")
    proc = subprocess.run([_ruff(), "check", "--no-cache", "nmpc_teach"], cwd=tmp_path,
                          capture_output=True, text=True)
    assert proc.returncode == 1 and "E501" in proc.stdout, proc.stdout + proc.stderr
