"""The numbers of the findings pages, computed when the site is built.

At the start of a build this extension runs the collection's own command,
``python -m nmpc_teach figures --out docs/_generated/figures --json`` (``--fast`` when
``NMPC_TEACH_FAST`` is set, as in ``tests/test_docs.py``), and keeps its JSON; the
speed page runs ``benchmarks/bench.py`` (in fast mode ``--quick --only blocks``) and keeps its
printed report. Both are cached in ``docs/_generated/`` (not stored) under a key of the
package's and the benchmark's source and the mode, so a rebuild without a code change
does not run them again.

In a page, the role ``{finding}`path:format``` inserts one number of the JSON: the path's
parts are separated by ``/`` (``metrics/example1_fig2_fig3/rms_error``,
``claims/1/with_``, ``thresholds/Fig. 5a/threshold``), the format is a Python format
spec (``.2f``, ``.2g``) or ``verdict`` (a bool as "holds" / "does not hold"). The
directive ``{benchmark-report}`` inserts the benchmark's report as a literal block.
No number on those pages is typed by hand.
"""

import fcntl
import hashlib
import json
import os
import subprocess
import sys
from pathlib import Path

from docutils import nodes
from docutils.parsers.rst import Directive

DOCS = Path(__file__).resolve().parents[1]
ROOT = DOCS.parent
OUT = DOCS / "_generated"


def _fast():
    return os.environ.get("NMPC_TEACH_FAST", "0").strip().lower() not in ("", "0", "false", "no")


def _key(*sources):
    h = hashlib.sha256(("fast" if _fast() else "full").encode())
    for src in sources:
        for path in sorted(Path(src).rglob("*.py")) if Path(src).is_dir() else [Path(src)]:
            h.update(str(path.relative_to(ROOT)).encode())
            h.update(path.read_bytes())
    return h.hexdigest()


def _cached(name, key, command):
    """Run ``command`` (from the root) unless ``OUT/name`` holds the output of this key.

    One process at a time (a lock file beside the output): the suite's test of the figures
    command (``tests/test_cli.py``) and its site build ask for the same run, and the second
    one reads the first one's output."""
    out, stamp = OUT / name, OUT / f"{name}.key"
    OUT.mkdir(parents=True, exist_ok=True)
    with open(OUT / f"{name}.lock", "w") as lock:
        fcntl.flock(lock, fcntl.LOCK_EX)
        if out.exists() and stamp.exists() and stamp.read_text() == key:
            return out.read_text(encoding="utf-8")
        env = {**os.environ, "MPLBACKEND": "Agg", "NMPC_TEACH_PROGRESS": "0"}
        proc = subprocess.run(command, cwd=ROOT, env=env, capture_output=True, text=True)
        if proc.returncode != 0:
            raise RuntimeError(f"{' '.join(command)} failed:\n{proc.stderr[-3000:]}")
        out.write_text(proc.stdout, encoding="utf-8")
        stamp.write_text(key)
        return proc.stdout


def figures_text():
    """The figures command's printed JSON, as text (run once per code change and mode)."""
    cmd = [sys.executable, "-m", "nmpc_teach", "figures", "--out", str(OUT / "figures"), "--json"]
    if _fast():
        cmd.append("--fast")
    return _cached("figures.json", _key(ROOT / "nmpc_teach"), cmd)


def figures_json():
    """The figures command's JSON (run once per code change and mode)."""
    return json.loads(figures_text())


def benchmark_report():
    """The benchmark's printed report (in fast mode only its per-step blocks, quick)."""
    cmd = [sys.executable, str(ROOT / "benchmarks" / "bench.py")]
    if _fast():
        cmd += ["--quick", "--only", "blocks"]
    return _cached("benchmark.txt", _key(ROOT / "nmpc_teach", ROOT / "benchmarks" / "bench.py"), cmd)


def lookup(data, spec):
    """The number at ``path[:format]`` in ``data``, formatted.

    Parameters
    ----------
    data : dict
        The figures command's JSON.
    spec : str
        ``part/part/...`` and an optional ``:format``.

    Returns
    -------
    str
        The formatted value.

    Raises
    ------
    KeyError
        When the path is not in the JSON (the build fails: a page names a number that the
        command no longer computes).
    """
    path, sep, fmt = spec.rpartition(":")
    if not sep:
        path, fmt = spec, ""
    value = data
    for part in path.split("/"):
        if isinstance(value, list):
            value = value[int(part)]
        elif part in value:
            value = value[part]
        else:
            raise KeyError(f"{{finding}}`{spec}`: no {part!r} in the figures command's JSON")
    if fmt == "verdict":
        return "holds" if value else "does not hold"
    if value is None:
        return "none"
    if fmt.endswith("d") and isinstance(value, float):
        value = int(round(value))
    text = format(value, fmt)
    return text.replace("-", "\u2212") if text.startswith("-") else text


def finding_role(name, rawtext, text, lineno, inliner, options=None, content=None):
    """The ``finding`` role: one number of the figures command's JSON, as text."""
    env = inliner.document.settings.env
    env.note_dependency(str(OUT / "figures.json"))
    try:
        value = lookup(env.app.nmpc_findings, text)
    except (KeyError, IndexError, ValueError) as err:
        msg = inliner.reporter.error(str(err), line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    return [nodes.inline(rawtext, value, classes=["finding"])], []


class BenchmarkReport(Directive):
    """The benchmark's printed report as a literal block."""

    has_content = False

    def run(self):
        text = self.state.document.settings.env.app.nmpc_benchmark
        return [nodes.literal_block(text, text, classes=["benchmark-report"])]


def with_build(data):
    """The figures command's JSON with the build's own entries (``build/mode``)."""
    return {**data, "build": {
        "mode": "in fast mode, with the short runs of the tests" if _fast() else "at full length"}}


def _load(app):
    app.nmpc_findings = with_build(figures_json())
    app.nmpc_benchmark = benchmark_report()


def setup(app):
    app.add_role("finding", finding_role)
    app.add_directive("benchmark-report", BenchmarkReport)
    app.connect("builder-inited", _load)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
