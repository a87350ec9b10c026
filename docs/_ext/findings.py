"""The numbers of the findings pages, computed when the site is built.

At the start of a build this extension starts the collection's own command,
``python -m nmpc_teach figures --out docs/_generated/figures --json`` (``--fast`` when
``NMPC_TEACH_FAST`` is set, as in ``tests/test_docs.py``), in the background: it runs while
the notebooks execute, and the pages that use its JSON are read after them. The speed page
runs ``benchmarks/bench.py --quick`` (fewer samples, shorter runs; in fast mode ``--quick
--only blocks``: a full benchmark belongs to the command line, not to every build) when it
is read, last, with nothing of the build beside it. Both outputs are cached in
``docs/_generated/`` (not stored) under a key of the package's and the benchmark's source
and the mode: one run of each per code change, which a rebuild reuses.

In a page, the role ``{finding}`path:format``` inserts one number of the JSON: the path's
parts are separated by ``/`` (``metrics/example1_fig2_fig3/rms_error``,
``claims/1/with_``, ``thresholds/Fig. 5a/threshold``), the format is a Python format
spec (``.2f``, ``.2g``) or ``verdict`` (a bool as "holds" / "does not hold"). The
directive ``{benchmark-report}`` inserts the benchmark's report as a literal block, and
``{claim-thresholds}`` a table of every claim's threshold in the JSON, one row per reading
(the rows the figures command prints: a reading added there appears here).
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
        (OUT / f"{name}.stderr").write_text(proc.stderr, encoding="utf-8")   # kept for the tests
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
    """The benchmark's printed report in its quick mode (in fast mode only its per-step blocks)."""
    cmd = [sys.executable, str(ROOT / "benchmarks" / "bench.py"), "--quick"]
    if _fast():
        cmd += ["--only", "blocks"]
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
        value = lookup(findings_of(env.app), text)
    except (KeyError, IndexError, ValueError) as err:
        msg = inliner.reporter.error(str(err), line=lineno)
        return [inliner.problematic(rawtext, rawtext, msg)], [msg]
    return [nodes.inline(rawtext, value, classes=["finding"])], []


class BenchmarkReport(Directive):
    """The benchmark's printed report as a literal block."""

    has_content = False

    def run(self):
        text = benchmark_of(self.state.document.settings.env.app)
        return [nodes.literal_block(text, text, classes=["benchmark-report"])]


#: The JSON's ``thresholds`` entries that are not a claim's reading.
THRESHOLD_EXTRAS = ("fold", "steps", "start")


def threshold_rows(data):
    """One row per reading of ``data["thresholds"]`` (the figures command's JSON):
    ``(claim, holds up to, fails at, verdict changes found, what the scan found)``, the
    factors as the findings page shows them (``.3g``)."""
    rows = []
    for name, t in data["thresholds"].items():
        if name in THRESHOLD_EXTRAS:
            continue
        held = "none" if t["threshold"] is None else format(t["threshold"], ".3g")
        fails = "none found" if t["fails_from"] is None else format(t["fails_from"], ".3g")
        rows.append((name, held, fails, str(t["changes"]), t["note"]))
    return rows


class ClaimThresholds(Directive):
    """Every reading's threshold of the figures command's JSON, as a table."""

    has_content = False
    HEADERS = ("claim (reading)", "holds up to (factor of sin x1)", "fails at",
               "changes found", "what the scan found")

    def run(self):
        rows = threshold_rows(findings_of(self.state.document.settings.env.app))
        table = nodes.table(classes=["claim-thresholds"])
        group = nodes.tgroup(cols=len(self.HEADERS))
        table += group
        for width in (16, 12, 9, 9, 44):
            group += nodes.colspec(colwidth=width)

        def row(cells):
            r = nodes.row()
            for text in cells:
                r += nodes.entry("", nodes.paragraph(text=text))
            return r

        head, body = nodes.thead(), nodes.tbody()
        head += row(self.HEADERS)
        for cells in rows:
            body += row(cells)
        group += head
        group += body
        return [table]


def with_build(data):
    """The figures command's JSON with the build's own entries (``build/mode``)."""
    return {**data, "build": {
        "mode": "in fast mode, with the short runs of the tests" if _fast() else "at full length",
        "benchmark": "benchmarks/bench.py --quick --only blocks" if _fast() else "benchmarks/bench.py --quick"}}


#: What in a page's source asks for the figures command's or the benchmark's output.
USES = ("{finding}", "{benchmark-report}", "{claim-thresholds}")


def _start(app):
    """Start the figures command in the background: it runs while the notebooks execute
    (the pages that use its numbers are read last, see :func:`_read_last`)."""
    from concurrent.futures import ThreadPoolExecutor
    app.nmpc_pool = ThreadPoolExecutor(max_workers=1)
    app.nmpc_figures = app.nmpc_pool.submit(figures_json)


def findings_of(app):
    """The figures command's JSON with the build's entries (waits for the command)."""
    if not hasattr(app, "nmpc_findings"):
        app.nmpc_findings = with_build(app.nmpc_figures.result())
    return app.nmpc_findings


def benchmark_of(app):
    """The benchmark's report, run when first asked for: after the figures command, so that
    the build's own work does not run beside it (its pages are read last)."""
    if not hasattr(app, "nmpc_benchmark"):
        findings_of(app)
        app.nmpc_benchmark = benchmark_report()
    return app.nmpc_benchmark


def _read_last(app, env, docnames):
    """The pages that use the figures command's or the benchmark's output are read after
    the others (the notebooks execute meanwhile), the benchmark's last of all."""
    def rank(docname):
        text = Path(env.doc2path(docname)).read_text(encoding="utf-8", errors="ignore")
        return 2 if "{benchmark-report}" in text else 1 if any(u in text for u in USES) else 0
    docnames.sort(key=rank)


def _finish(app, exception):
    """Wait for the background command (a failure of it fails the build)."""
    app.nmpc_pool.shutdown(wait=True)
    if exception is None:
        app.nmpc_figures.result()


def setup(app):
    app.add_role("finding", finding_role)
    app.add_directive("benchmark-report", BenchmarkReport)
    app.add_directive("claim-thresholds", ClaimThresholds)
    app.connect("builder-inited", _start)
    app.connect("env-before-read-docs", _read_last)
    app.connect("build-finished", _finish)
    return {"parallel_read_safe": True, "parallel_write_safe": True, "version": "1"}
