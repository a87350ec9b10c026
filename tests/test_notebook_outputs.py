"""Every notebook, run top to bottom in a fresh kernel, prints no error and no warning, and
its exercise checks pass on right answers and fail on wrong ones.

nbmake (the ``notebooks/`` items of this suite) fails on an exception but not on text a
cell writes to stderr, such as a Python warning; a student would see that text. This test
runs each notebook once more (fast mode, as nbmake does) and reads its outputs. The same
run checks the exercises (see ``tests/test_exercises.py``): the right answers are put into
the exercise cells, and one cell per wrong answer is appended after the last stored cell.
"""

import re
from pathlib import Path

import nbformat
import pytest
from nbclient import NotebookClient

from test_exercises import prepare, verdicts

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
WARNING = re.compile(r"\b\w*Warning:|Traceback \(most recent call last\)")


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


@pytest.mark.parametrize("path", sorted(NB_DIR.glob("[0-9][0-9]-*.ipynb")), ids=lambda p: p.name)
def test_notebook_output_has_no_error_or_warning_text_and_exercise_checks_work(path):
    nb = nbformat.read(path, as_version=4)
    stored = range(len(nb.cells))
    appended = prepare(nb, path.name)
    NotebookClient(nb, timeout=600, kernel_name="python3", allow_errors=True,
                   resources={"metadata": {"path": str(NB_DIR)}}).execute()
    problems = _problems(nb, stored)
    # the wrong answers' cells may raise (their checks' AssertionError), nothing else
    problems += _problems(nb, [i for _, i in appended], allow_error=True)
    problems += verdicts(nb, path.name, appended)
    assert not problems, "\n".join(problems)


def test_the_check_sees_a_warning_and_stderr():
    nb = nbformat.v4.new_notebook()
    nb.cells = [nbformat.v4.new_code_cell("import warnings; warnings.warn('careful')"),
                nbformat.v4.new_code_cell("import sys; print('oops', file=sys.stderr)"),
                nbformat.v4.new_code_cell("print('warnings that escaped: 0')")]
    NotebookClient(nb, timeout=60, kernel_name="python3").execute()
    problems = _problems(nb)
    assert len(problems) == 2 and "UserWarning" in problems[0] and "stderr" in problems[1]
