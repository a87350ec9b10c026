"""Assignments from the notebooks and local grading, in otter-grader's own format.

:func:`master_notebook` turns a notebook and the answer key (:mod:`.key`) into an otter-grader
master notebook: each exercise cell becomes a question whose answer lines carry the
solution (``# SOLUTION NO PROMPT``) after the student's ``None`` (``# BEGIN PROMPT``), with
the key's hidden test behind it. :func:`assign` runs ``otter assign`` on it, which writes the
student version (answers at ``None``, no test, no solution) and the autograder (the
solutions notebook, the test files and the autograder zip). :func:`grade` grades one
completed notebook on this machine with ``otter run``'s machinery: the notebook is executed
in a fresh kernel (errors in a cell are recorded, not fatal), then every hidden test runs on
its namespace. The notebooks' fast mode (``NMPC_TEACH_FAST=1``, the default here) keeps
that execution short.

The master notebook exists only in a temporary folder: the notebooks and the key stay the
one source.
"""

from __future__ import annotations

import contextlib
import os
import re
import sys
import tempfile
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from . import key as answer_key

__all__ = ["NOTEBOOKS", "GradeReport", "exercise_cells", "exercise_notebooks", "master_notebook",
           "assign", "assignments", "grade"]

NOTEBOOKS = Path(__file__).resolve().parents[2] / "notebooks"
_EXERCISES_HEADING = re.compile(r"^##\s+(\d+\.\s*)?Exercises\b", re.MULTILINE)
_REFERENCES_HEADING = re.compile(r"^##\s+(\d+\.\s*)?References\b", re.MULTILINE)
_CONFIG = """# ASSIGNMENT CONFIG
name: {name}
init_cell: false
check_all_cell: false
export_cell: false
run_tests: false
solutions_pdf: false
template_pdf: false
generate:
  pdf: false
  show_stdout: true
tests:
  files: false
  ok_format: false
"""


@dataclass
class GradeReport:
    """The grade of one notebook.

    Attributes
    ----------
    notebook : str
        The notebook graded (its key name, e.g. ``"01-predictor.ipynb"``).
    score, max : float
        Points earned and possible.
    exercises : list of dict
        ``{"name", "score", "max"}`` per exercise, in the notebook's order.
    errors : list of str
        Exceptions raised in the notebook's cells while it ran (``"cell 12: NameError: ..."``):
        the grade stands, the list says why an exercise may have no score.
    """

    notebook: str
    score: float
    max: float
    exercises: list = field(default_factory=list)
    errors: list = field(default_factory=list)

    def as_dict(self):
        """The JSON form: ``{"notebook", "score", "max", "exercises": [{"name", "score", "max"}]}``."""
        return {"notebook": self.notebook, "score": self.score, "max": self.max, "exercises": self.exercises}

    def text(self):
        """One line per exercise, then the total (what ``grade`` prints without ``--json``)."""
        lines = [f"{self.notebook}"]
        lines += [f"  {e['name']:<14s} {e['score']:g} / {e['max']:g}" for e in self.exercises]
        lines.append(f"  {'total':<14s} {self.score:g} / {self.max:g}")
        lines += [f"  (a cell raised: {err})" for err in self.errors]
        return "\n".join(lines)


def exercise_cells(nb):
    """The code cells between a notebook's "Exercises" heading and its "References" heading.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook.

    Returns
    -------
    list of nbformat.NotebookNode
        The exercise code cells, in order (empty for a notebook without exercises).
    """
    cells, inside = [], False
    for cell in nb.cells:
        if cell.cell_type == "markdown":
            text = cell.source
            found = _EXERCISES_HEADING.search(text)
            if found:
                inside, text = True, text[found.end():]
            if inside and _REFERENCES_HEADING.search(text):
                break
        elif inside:
            cells.append(cell)
    return cells


def exercise_notebooks(folder=NOTEBOOKS):
    """Every notebook of ``folder`` (``NN-*.ipynb``) with at least one exercise cell, sorted.

    Parameters
    ----------
    folder : str or path
        Where the notebooks are (default: the repository's ``notebooks/``).

    Returns
    -------
    list of pathlib.Path
    """
    paths = sorted(Path(folder).glob("[0-9][0-9]-*.ipynb"))
    return [p for p in paths if exercise_cells(nbformat.read(p, as_version=4))]


def function_block(source, name):
    """Where the top-level ``def name(...):`` block of a cell's source starts and ends.

    A function exercise's cell holds a stub ``def my_name(...):`` (its body raises
    ``NotImplementedError``); its answer in the key is a whole ``def my_name(...):`` block.
    The block is the ``def`` line and every following line that is indented or blank, up to
    (not including) trailing blank lines.

    Parameters
    ----------
    source : str
        The cell's source.
    name : str
        The function's name.

    Returns
    -------
    tuple of int
        ``(start, end)`` character offsets of the block in ``source``.

    Raises
    ------
    ValueError
        If ``source`` has no top-level ``def name(`` line, or more than one.
    """
    starts = [m.start() for m in re.finditer(rf"^def {re.escape(name)}\(", source, re.MULTILINE)]
    if len(starts) != 1:
        raise ValueError(f"{len(starts)} top-level 'def {name}(' blocks in the cell (need exactly 1)")
    lines = source[starts[0]:].split("\n")
    last = 0
    for i, line in enumerate(lines[1:], start=1):
        if line.strip() and not line[:1].isspace():
            break
        if line.strip():
            last = i
    end = starts[0] + len("\n".join(lines[:last + 1]))
    return starts[0], end


def is_function_answer(value):
    """Is a key's answer a whole function (a ``def`` block) rather than a one-line value?

    Parameters
    ----------
    value : str
        The answer's source, as the key holds it.

    Returns
    -------
    bool
    """
    return value.lstrip().startswith("def ")


def _answered(source, exercise):
    """The exercise cell's source with each answer line kept for the student (a prompt) and
    the key's solution after it (removed from the student version). A function answer (a
    ``def`` block) replaces the stub's block in the same way."""
    for var, value in exercise.right.items():
        if is_function_answer(value):
            start, end = function_block(source, var)
            stub = source[start:end]
            if '"""' in stub:
                raise ValueError(f"{exercise.label}: the stub of {var!r} holds triple quotes "
                                 "(write its explanation as comments)")
            source = (source[:start] + f'""" # BEGIN PROMPT\n{stub}\n"""  # END PROMPT\n'
                      f"# BEGIN SOLUTION NO PROMPT\n{value.strip()}\n# END SOLUTION" + source[end:])
            continue
        pattern = re.compile(rf"^{re.escape(var)} = .*$", re.MULTILINE)
        found = pattern.findall(source)
        if len(found) != 1:
            raise ValueError(f"{exercise.label}: {len(found)} lines assign {var!r} in cell "
                             f"{exercise.cell_id!r} (need exactly 1)")
        prompt = found[0]
        if '"""' in prompt:
            raise ValueError(f"{exercise.label}: the answer line {prompt!r} holds triple quotes")
        source = pattern.sub(lambda _: (f'""" # BEGIN PROMPT\n{prompt}\n"""  # END PROMPT\n'
                                        f"{var} = {value}  # SOLUTION NO PROMPT"), source)
    return source


def master_notebook(nb, name):
    """otter-grader's master notebook for a notebook and its exercises in the key.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook as stored (answers at ``None``).
    name : str
        Its file name, which selects its exercises in :mod:`.key`.

    Returns
    -------
    nbformat.NotebookNode
        The master notebook: the assignment configuration, then the notebook's cells with
        each exercise cell wrapped as a question (solution and hidden test).

    Raises
    ------
    ValueError
        If an exercise cell of the notebook has no entry in the key, or the key names a
        cell the notebook does not have.
    """
    exercises = {e.cell_id: e for e in answer_key.for_notebook(name)}
    cells = {c.get("id") for c in exercise_cells(nb)}
    if cells != set(exercises):
        raise ValueError(f"{name}: exercise cells {sorted(cells)} but the key lists {sorted(exercises)}: "
                         "every exercise cell needs its answers in nmpc_teach/coursework/key.py")
    raw = nbformat.v4.new_raw_cell
    out = [raw(_CONFIG.format(name=Path(name).stem))]
    for cell in nb.cells:
        ex = exercises.get(cell.get("id"))
        if ex is None:
            out.append(cell)
            continue
        solved = nbformat.v4.new_code_cell(_answered(cell.source, ex))
        solved.id = cell.get("id")
        test = nbformat.v4.new_code_cell("# HIDDEN\n" + ex.test)
        out += [raw(f"# BEGIN QUESTION\nname: {ex.name}\npoints: {ex.points}\ncheck_cell: false"),
                raw("# BEGIN SOLUTION"), solved, raw("# END SOLUTION"),
                raw("# BEGIN TESTS"), test, raw("# END TESTS"), raw("# END QUESTION")]
    master = nbformat.v4.new_notebook(cells=out, metadata=nb.metadata)
    return master


@contextlib.contextmanager
def _quiet():
    """otter's own prints and logs go to stderr (stdout stays the grade or the JSON)."""
    with contextlib.redirect_stdout(sys.stderr):
        yield


def assign(path, out):
    """Run ``otter assign`` on the master notebook of ``path``; write to ``out/<stem>/``.

    Parameters
    ----------
    path : str or path
        A notebook with exercises.
    out : str or path
        The folder for the assignment (``<stem>/student/``, ``<stem>/autograder/``).

    Returns
    -------
    dict
        ``{"student": path of the student notebook, "autograder": path of the autograder
        zip (its ``tests/`` hold the hidden tests), "solutions": path of the solutions
        notebook}``.
    """
    from otter.assign import main as otter_assign

    path, out = Path(path), Path(out).resolve() / Path(path).stem
    master = master_notebook(nbformat.read(path, as_version=4), path.name)
    with tempfile.TemporaryDirectory() as tmp:
        master_path = Path(tmp) / path.name
        nbformat.write(master, master_path)
        with _quiet():
            otter_assign(str(master_path), str(out), no_pdfs=True, no_run_tests=True)
    (zip_path,) = sorted((out / "autograder").glob("*.zip"))
    return {"student": out / "student" / path.name, "autograder": zip_path,
            "solutions": out / "autograder" / path.name}


def assignments(out, folder=NOTEBOOKS):
    """:func:`assign` for every notebook of ``folder`` with exercises.

    Parameters
    ----------
    out : str or path
        The output folder (one subfolder per notebook).
    folder : str or path
        Where the notebooks are.

    Returns
    -------
    dict of str to dict
        Notebook file name -> what :func:`assign` returned.
    """
    return {p.name: assign(p, out) for p in exercise_notebooks(folder)}


def _key_name(path):
    """The key's notebook for a submission: its otter assignment name, else its file name's ``NN-``."""
    nb = nbformat.read(path, as_version=4)
    stem = nb.metadata.get("otter", {}).get("assignment_name") or Path(path).stem
    names = answer_key.notebooks()
    by_stem = {Path(n).stem: n for n in names}
    if stem in by_stem:
        return by_stem[stem]
    number = Path(path).name[:2]
    match = [n for n in names if n[:2] == number]
    if len(match) != 1:
        raise ValueError(f"{path}: cannot tell which notebook this is (name it NN-...ipynb as in notebooks/)")
    return match[0]


def grade(path, folder=NOTEBOOKS, fast=True):
    """Grade one completed notebook locally with otter-grader (no server, no container).

    The autograder is built from the key (:func:`assign` in a temporary folder), then
    ``otter run``'s grading executes the notebook in a fresh kernel and runs its hidden tests.

    Parameters
    ----------
    path : str or path
        The completed notebook (a student version or the repository's notebook with answers).
    folder : str or path
        Where the repository's notebooks are (the one the submission answers is built from).
    fast : bool
        Run the notebook in fast mode (``NMPC_TEACH_FAST=1``): short simulations, the same
        code paths; the hidden tests measure on the same run lengths as the notebook.

    Returns
    -------
    GradeReport

    Raises
    ------
    ValueError
        If ``path`` is not a notebook or matches no notebook with exercises.
    """
    from otter.run import main as otter_run

    path = Path(path).resolve()
    if path.suffix != ".ipynb" or not path.is_file():
        raise ValueError(f"grade needs a completed notebook (.ipynb), got {str(path)!r}")
    name = _key_name(path)
    saved = os.environ.get("NMPC_TEACH_FAST")
    os.environ["NMPC_TEACH_FAST"] = "1" if fast else "0"
    try:
        with tempfile.TemporaryDirectory() as tmp:
            made = assign(Path(folder) / name, tmp)
            # the repository's notebook, answered, carries no otter metadata: name its assignment
            submission = nbformat.read(path, as_version=4)
            submission.metadata.setdefault("otter", {})["assignment_name"] = Path(name).stem
            copy = Path(tmp) / "submission" / name
            copy.parent.mkdir()
            nbformat.write(submission, copy)
            with _quiet():
                results = otter_run(str(copy), autograder=str(made["autograder"]), output_dir=None,
                                    no_logo=True)
    finally:
        if saved is None:
            os.environ.pop("NMPC_TEACH_FAST", None)
        else:
            os.environ["NMPC_TEACH_FAST"] = saved
    exercises = []
    for ex in answer_key.for_notebook(name):
        res = results.results.get(ex.name)
        exercises.append({"name": ex.name, "score": float(res.score) if res else 0.0,
                          "max": float(res.possible) if res else float(ex.points)})
    errors = []
    executed = getattr(results, "notebook", None)
    for i, cell in enumerate(executed.cells if executed is not None else []):
        for o in cell.get("outputs", []):
            if o.get("output_type") == "error":
                errors.append(f"cell {i}: {o.get('ename')}: {o.get('evalue')}")
    return GradeReport(name, sum(e["score"] for e in exercises), sum(e["max"] for e in exercises),
                       exercises, errors)
