"""The site's build runs what a notebook's Run All leaves for when asked (issue 34).

``docs/conf.py`` sets ``NMPC_TEACH_SITE=1``; notebook 06's ``SWEEPS`` and 08's and 10's
``ENSEMBLE_N`` read it through ``nmpc_teach.site_build()``. Here each switch line of the
stored notebooks is evaluated as its cell would evaluate it, in the three modes: a plain
Run All at full length (off), the site's full-length build (on), fast mode (on, short, and
the same with or without the site's switch, so the suite's runs are the fast site's).
"""

import json
import re
from pathlib import Path
from types import SimpleNamespace

import pytest

ROOT = Path(__file__).resolve().parents[1]
NB = ROOT / "notebooks"
SWITCHES = [("06-example2-model-correction.ipynb", "SWEEPS"),
            ("08-full-nmpc-comparison.ipynb", "ENSEMBLE_N"),
            ("10-textbook-alternatives.ipynb", "ENSEMBLE_N")]


def _line(notebook, name):
    nb = json.loads((NB / notebook).read_text(encoding="utf-8"))
    lines = [line for c in nb["cells"] if c["cell_type"] == "code"
             for line in "".join(c["source"]).splitlines() if re.match(rf"{name}\s*=", line)]
    assert len(lines) == 1, f"{notebook}: {len(lines)} lines set {name}"
    return lines[0]


def _value(line, name, fast, site):
    scope = {"FAST": fast, "nt": SimpleNamespace(site_build=lambda: site, fast_mode=lambda: fast)}
    exec(line, scope)
    return scope[name]


@pytest.mark.parametrize("notebook, name", SWITCHES, ids=[n[:2] for n, _ in SWITCHES])
def test_the_long_computations_run_on_the_site_and_when_asked_only(notebook, name):
    line = _line(notebook, name)
    plain, site = _value(line, name, False, False), _value(line, name, False, True)
    fast, fast_site = _value(line, name, True, False), _value(line, name, True, True)
    assert not plain, f"{notebook}: a plain Run All at full length runs {name} = {plain!r}"
    assert site, f"{notebook}: the site's build leaves {name} off"
    assert fast and fast == fast_site, (fast, fast_site)
    if name == "ENSEMBLE_N":                     # a verdict needs 10 members (studies/shares.py)
        assert site >= 10 and fast < site, (site, fast)


def test_the_site_build_sets_the_switch_for_its_kernels():
    """docs/conf.py sets the variable the notebooks' kernels inherit (and no fast mode)."""
    text = (ROOT / "docs" / "conf.py").read_text(encoding="utf-8")
    assert re.search(r'os\.environ\["NMPC_TEACH_SITE"\]\s*=\s*"1"', text)
    assert "NMPC_TEACH_FAST" not in re.sub(r"#.*|\"\"\"[\s\S]*?\"\"\"", "", text)


def test_kernels_of_the_site_build_use_ipc_and_log_no_tcp_warning(tmp_path):
    """A kernel started as myst-nb starts it (jupyter-cache's executor, nbclient's default
    kernel manager) with the build's setting (docs/_ext/kernels.py) uses IPC: ipykernel 7
    logs no "running over TCP" line; the same kernel without it does (the check can fail).
    The kernel runs in another folder than the build (as in the notebook's) and leaves no
    socket file in it."""
    import subprocess
    import sys
    code = """
import sys, nbformat
if sys.argv[1] == "site":
    sys.path.insert(0, sys.argv[2])
    import kernels
    kernels.use_ipc()
from jupyter_cache.executors.utils import single_nb_execution
nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("print(6 * 7)")])
nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
result = single_nb_execution(nb, cwd=sys.argv[3], timeout=120, allow_errors=False)
assert result.err is None, result.exc_string
print(nb.cells[0].outputs[0]["text"].strip())
"""
    runs = {}
    for mode in ("site", "plain"):
        folder = tmp_path / mode                 # the kernel's folder (the notebook's), not ours
        folder.mkdir()
        proc = subprocess.run([sys.executable, "-c", code, mode, str(ROOT / "docs" / "_ext"), str(folder)],
                              capture_output=True, text=True, timeout=300, cwd=tmp_path)
        assert proc.returncode == 0 and proc.stdout.strip().endswith("42"), proc.stderr[-2000:]
        runs[mode] = proc.stderr
    assert "running over TCP" not in runs["site"], runs["site"][-1000:]
    assert not list((tmp_path / "site").iterdir()), list((tmp_path / "site").iterdir())
    assert "running over TCP" in runs["plain"], "ipykernel no longer warns over TCP: is the setting still needed?"
