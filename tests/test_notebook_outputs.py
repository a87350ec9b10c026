"""Every notebook, run top to bottom in a fresh kernel, prints no error and no warning, shows
what a student should see (figures as images, tables as HTML tables, no line wider than
100 characters), and its exercise checks pass on right answers and fail on wrong ones.

This is the suite's one run of each notebook (``pytest notebooks`` runs them through
nbmake alone, which fails on an exception but not on text a cell writes to stderr, such as a
Python warning; a student would see that text). :func:`run_notebook` runs each notebook once
per session in a fresh kernel (fast mode, the environment of the site's build: no
``MPLBACKEND``, which conftest sets to Agg for this process and a student's kernel does not
have, and no progress bar) and reads its outputs: what the page shows; errors fail it as
they fail nbmake. Every stored cell runs as stored; after the last one, the exercises'
answers are appended (see ``tests/test_exercises.py``): one cell per right, equivalent and
wrong answer, each followed by the autograder's hidden test. The stored cells' outputs are
therefore exactly a student's Run All of the stored notebook: the site's build
(``tests/test_docs.py``) shows them instead of executing every notebook a second time.

pytest-xdist: the run of a notebook is made by the first worker that needs it (this test
or the site's build), under a lock in the session's shared folder (``conftest.py``); the
other reads it from there.
"""

import contextlib
import json
import os
import re
import sys
import time
import traceback
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from test_exercises import EXERCISES, prepare, verdicts

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
WARNING = re.compile(r"\b\w*Warning:|Traceback \(most recent call last\)")
WIDTH = 100  # the widest line a notebook may print
FIGURE_REPR = "<Figure size"
# a cell that draws a figure: it shows one, or calls a study's figure function
DRAWS = re.compile(r"\bshow\(|_figure\(|\bplot_\w+\(")
WIDGET = "application/vnd.jupyter.widget-view+json"


def _kernel_env():
    """The test's environment for the kernel, without ``MPLBACKEND`` (a student has none)."""
    return {k: v for k, v in os.environ.items() if k != "MPLBACKEND"}


def _site_env():
    """The kernel's environment of the site's build (``docs/conf.py``): no progress bar, and
    the site's switch (``nmpc_teach.site_build``; fast mode keeps its short runs with it)."""
    return {**_kernel_env(), "NMPC_TEACH_PROGRESS": "0", "NMPC_TEACH_SITE": "1"}


@contextlib.contextmanager
def _lock(path, wait=True):
    """An exclusive lock on the file ``path`` between processes (the system releases it when
    its holder exits, even by a crash); yields whether it was taken (always, when ``wait``)."""
    with open(path, "a+b") as f:
        if os.name == "nt":                              # pragma: no cover - Windows
            import msvcrt

            def take():
                f.seek(0)
                try:
                    msvcrt.locking(f.fileno(), msvcrt.LK_NBLCK, 1)
                    return True
                except OSError:
                    return False

            def release():
                f.seek(0)
                msvcrt.locking(f.fileno(), msvcrt.LK_UNLCK, 1)
        else:
            import fcntl

            def take():
                try:
                    fcntl.flock(f.fileno(), fcntl.LOCK_EX | fcntl.LOCK_NB)
                    return True
                except BlockingIOError:
                    return False

            def release():
                fcntl.flock(f.fileno(), fcntl.LOCK_UN)
        taken = take()
        while wait and not taken:
            time.sleep(0.5)
            taken = take()
        try:
            yield taken
        finally:
            if taken:
                release()


def _shared():
    """The session's folder of notebook runs (``conftest.py`` names it; a new one otherwise)."""
    if not os.environ.get("NMPC_TEACH_TEST_SHARED"):
        os.environ["NMPC_TEACH_TEST_SHARED"] = __import__("tempfile").mkdtemp(prefix="nmpc-teach-session-")
    folder = Path(os.environ["NMPC_TEACH_TEST_SHARED"]) / "runs"
    folder.mkdir(parents=True, exist_ok=True)
    return folder


def _execute(path):
    """Run the notebook at ``path`` with the exercises' answers appended; the record kept."""
    nb = nbformat.read(path, as_version=4)
    stored = len(nb.cells)
    appended = prepare(nb, path.name)
    record = {"stored": stored, "error": None,
              "appended": [[kind, ex.name, variant, i, h] for kind, ex, variant, i, h in appended]}
    try:
        NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=True,
                       resources={"metadata": {"path": str(NB_DIR)}}).execute(env=_site_env())
    except Exception:                                # a dead kernel, a cell over its timeout
        record["error"] = traceback.format_exc()
    record["notebook"] = nbformat.writes(nb)
    return record


NOTEBOOKS = sorted(NB_DIR.glob("[0-9][0-9]-*.ipynb"))


def run_notebook(path, wait=True):
    """The session's one run of the notebook at ``path``: ``(executed notebook, number of
    stored cells, appended exercise cells as returned by prepare, error or None)``; made here
    unless another worker made it. While another worker is making it, this one makes the
    runs nobody has started (from the last notebook down: the tests ask from the first one
    up), then waits; with ``wait=False`` it returns None at once instead."""
    runs = _shared()
    done = runs / f"{path.stem}.json"
    with _lock(runs / f"{path.stem}.lock", wait=False) as mine:
        if mine and not done.exists():
            _keep(done, _execute(path))
    if not mine:
        if not wait:
            return None
        for other in reversed(NOTEBOOKS):
            if other != path and not (runs / f"{other.stem}.json").exists():
                run_notebook(other, wait=False)
        with _lock(runs / f"{path.stem}.lock"):
            if not done.exists():                    # its maker broke off (a crashed worker)
                _keep(done, _execute(path))
    record = json.loads(done.read_text())
    by_name = {ex.name: ex for ex in EXERCISES if ex.notebook == path.name}
    appended = [(kind, by_name[name], variant, i, h) for kind, name, variant, i, h in record["appended"]]
    return nbformat.reads(record["notebook"], as_version=4), record["stored"], appended, record["error"]


def _keep(done, record):
    done.with_suffix(".tmp").write_text(json.dumps(record))
    done.with_suffix(".tmp").replace(done)


def site_copy(path, run):
    """The stored notebook at ``path`` with the outputs its stored cells got in ``run`` (the
    appended cells left out): a student's Run All of it. None when a stored cell raised or
    the run broke off (the site's build then executes the notebook itself and fails)."""
    executed, stored, _, error = run
    nb = nbformat.read(path, as_version=4)
    ran = executed.cells[:stored]
    if error or len(nb.cells) != stored or any(c.source != r.source for c, r in zip(nb.cells, ran)) \
            or any(o.output_type == "error" for c in ran for o in c.get("outputs", [])):
        return None
    for cell, done in zip(nb.cells, ran):
        if cell.cell_type == "code":
            cell.outputs, cell.execution_count = done.outputs, done.execution_count
    for key in ("language_info", "widgets"):         # what the kernel adds, as myst-nb keeps it
        if key in executed.metadata:
            nb.metadata[key] = executed.metadata[key]
    return nb


def _shown_text(out):
    """The text an output shows: a stream's text, or ``text/plain`` when nothing richer is there."""
    if out.output_type == "stream":
        return out.text
    data = out.get("data", {})
    if out.output_type in ("execute_result", "display_data") and set(data) <= {"text/plain"}:
        return str(data.get("text/plain", ""))
    return ""


def _page_problems(nb, cells=None):
    """What a student should not see in the outputs of ``nb.cells`` (or ``cells``): a figure
    as its text repr, a figure cell without an image, a table cell without an HTML table, a
    dashboard cell without its widget, a line wider than :data:`WIDTH`."""
    found = []
    for i in range(len(nb.cells)) if cells is None else cells:
        cell = nb.cells[i]
        if cell.cell_type != "code":
            continue
        outs = cell.get("outputs", [])
        data = [out.get("data", {}) for out in outs]
        for out in outs:
            everything = out.get("text", "") + "".join(str(v) for v in out.get("data", {}).values())
            if FIGURE_REPR in everything:
                found.append(f"cell {i} shows a figure as its text repr: {everything[:120]!r}")
            for line in _shown_text(out).splitlines():
                if len(line) > WIDTH:
                    found.append(f"cell {i} prints a line of {len(line)} > {WIDTH} characters: {line[:80]!r}")
        images = sum("image/png" in d for d in data)
        if DRAWS.search(cell.source) and images < max(1, len(re.findall(r"\bshow\(", cell.source))):
            found.append(f"cell {i} draws a figure but displays {images} image/png output(s)")
        tables = sum("<table" in str(d.get("text/html", "")) for d in data)
        if tables < cell.source.count("styled("):
            found.append(f"cell {i} shows {cell.source.count('styled(')} table(s) but {tables} HTML table(s)")
        if re.search(r"\w+Dashboard\(", cell.source) and not any(WIDGET in d for d in data):
            found.append(f"cell {i} builds a dashboard but displays no widget")
    return found


def _problems(nb, cells=None, allow_error=False):
    """Errors, stderr text and warnings in the outputs of ``nb.cells`` (or ``cells``, indices)."""
    found = []
    for i in range(len(nb.cells)) if cells is None else cells:
        cell = nb.cells[i]
        for out in cell.get("outputs", []):
            if out.output_type == "error":
                if allow_error:
                    continue
                found.append(f"cell {i}: {out.ename}: {out.evalue}")
            elif out.output_type == "stream" and out.name == "stderr" and out.text.strip():
                found.append(f"cell {i} wrote to stderr: {out.text[:300]}")
            else:
                text = out.get("text", "") + str(out.get("data", {}).get("text/plain", ""))
                if WARNING.search(text):
                    found.append(f"cell {i} printed a warning: {text[:300]}")
    return found


@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_notebook_shows_figures_and_tables_without_errors_and_exercise_checks_work(path):
    nb, stored, appended, error = run_notebook(path)
    assert not error, f"the run broke off:\n{error}"
    stored = range(stored)
    problems = _problems(nb, stored)
    problems += _page_problems(nb, stored)
    # the appended cells (right, equivalent and wrong answers, hidden tests) raise nothing either,
    # and a right answer's cell shows what a student's does
    problems += _problems(nb, range(len(stored), len(nb.cells)))
    problems += _page_problems(nb, [i for kind, _, _, i, _ in appended if kind == "right"])
    problems += verdicts(nb, appended)
    assert not problems, "\n".join(problems)


def test_the_check_sees_a_warning_and_stderr():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("import warnings; warnings.warn('careful')"),
                nbformat.v4.new_code_cell("import sys; print('oops', file=sys.stderr)"),
                nbformat.v4.new_code_cell("print('warnings that escaped: 0')")]
    NotebookClient(nb, timeout=60, kernel_name="python3").execute()
    problems = _problems(nb)
    assert len(problems) == 2 and "UserWarning" in problems[0] and "stderr" in problems[1]


def test_the_page_check_sees_a_figure_repr_a_missing_image_and_a_long_line():
    nb = nbformat.v4.new_notebook()
    nb.cells = [
        nbformat.v4.new_code_cell("from matplotlib.figure import Figure\nfrom IPython.display import display\n"
                                  "fig = Figure(); fig.add_subplot().plot([0, 1])\ndisplay(fig)"),
        nbformat.v4.new_code_cell("def show(fig):\n    pass\nshow(fig)"),
        nbformat.v4.new_code_cell("print('x' * 101)"),
        nbformat.v4.new_code_cell("from nmpc_teach.studies import plots\nplots.show(fig)"),
        nbformat.v4.new_code_cell("import pandas as pd\nfrom nmpc_teach.studies.tables import styled\n"
                                  "styled(pd.DataFrame({'a [s]': [1.0]}))"),
        nbformat.v4.new_code_cell("styled = print\nstyled('not a table')"),
    ]
    NotebookClient(nb, timeout=120, kernel_name="python3").execute(env=_kernel_env())
    problems = _page_problems(nb)
    assert len(problems) == 4, problems
    assert "cell 0 shows a figure as its text repr" in problems[0]
    assert problems[1].startswith("cell 1 draws a figure")
    assert problems[2].startswith("cell 2 prints a line of 101")
    assert problems[3].startswith("cell 5 shows 1 table(s) but 0")


def _fake_run(path, error_in=None, broke_off=None):
    """A made-up run of the notebook at ``path``: each code cell printed its index, one cell
    appended after the last stored one; ``error_in``: that cell raised."""
    nb = nbformat.read(path, as_version=4)
    stored = len(nb.cells)
    nb.cells.append(nbformat.v4.new_code_cell("print('appended')"))
    for i, cell in enumerate(nb.cells):
        if cell.cell_type == "code":
            cell.outputs = [nbformat.v4.new_output("stream", name="stdout", text=f"cell {i}\n")]
            cell.execution_count = i + 1
            if i == error_in:
                cell.outputs.append(nbformat.v4.new_output("error", ename="ValueError", evalue="", traceback=[]))
    nb.metadata["language_info"] = {"name": "python"}
    return nb, stored, [], broke_off


def test_the_site_copy_is_the_stored_notebook_with_its_run_outputs():
    path = NB_DIR / "00-start-here.ipynb"
    stored = nbformat.read(path, as_version=4)
    copy = site_copy(path, _fake_run(path))
    assert [c.source for c in copy.cells] == [c.source for c in stored.cells]     # nothing appended
    code = [i for i, c in enumerate(stored.cells) if c.cell_type == "code"]
    assert [copy.cells[i].outputs[0].text for i in code] == [f"cell {i}\n" for i in code]
    assert copy.metadata["language_info"] == {"name": "python"}
    # a run whose stored cell raised, or that broke off, is not shown: the build executes it
    assert site_copy(path, _fake_run(path, error_in=code[-1])) is None
    assert site_copy(path, _fake_run(path, broke_off="DeadKernelError")) is None
    assert site_copy(path, _fake_run(path, error_in=len(stored.cells))) is not None   # an appended cell


def test_a_run_is_made_once_and_read_by_the_others(tmp_path, monkeypatch):
    monkeypatch.setenv("NMPC_TEACH_TEST_SHARED", str(tmp_path))
    made = []
    path = NB_DIR / "00-start-here.ipynb"

    def execute(p):
        made.append(p)
        nb, stored, _, _ = _fake_run(p)
        return {"stored": stored, "error": None, "appended": [], "notebook": nbformat.writes(nb)}

    monkeypatch.setattr(sys.modules[__name__], "_execute", execute)
    first, again = run_notebook(path), run_notebook(path, wait=False)
    assert made == [path] and first[1] == again[1] and first[0] == again[0]
    with _lock(tmp_path / "runs" / "01-predictor.lock"):           # another worker is making it
        assert run_notebook(NB_DIR / "01-predictor.ipynb", wait=False) is None
    assert made == [path]
