"""Grading completed notebooks on this machine, with otter-grader's own machinery.

:func:`grade` identifies the submission's assignment by its metadata (otter's
``assignment_name``, or this package's variant) or, for the repository's notebook answered in
place, by its exercise cells' ids (never by its file name); builds that assignment's autograder
from the key (with the submission's variant seed written into the hidden tests); and executes
the notebook in a fresh kernel with otter's grading preprocessor: each hidden test runs right
after its exercise cell, in the kernel, and reads only the declared answers. A cell that raises
is recorded and the run goes on; a cell that runs longer than ``timeout`` is interrupted (named
in the report) and the run goes on; a kernel that dies ends the run, with the scores of the
exercises graded before it. Cell numbers in messages are the submission's own (1 = its first
cell, markdown cells counted).

:func:`grade_folder` grades every notebook of a folder into one table (:func:`table_rows`).
"""

from __future__ import annotations

import contextlib
import json
import os
import pickle
import re
import subprocess
import tempfile
import zipfile
from dataclasses import dataclass, field
from pathlib import Path

import nbformat

from .. import variants
from . import autograder

__all__ = ["DEFAULT_TIMEOUT", "Refused", "GradeReport", "identify", "grade", "grade_folder",
           "table_rows", "TABLE_COLUMNS"]

DEFAULT_TIMEOUT = 120
"""Seconds a cell may run while grading (the longest fast-mode cell runs a few seconds here)."""

_INDEX = "nmpc_teach_cell"                 # cell metadata: the submission's own cell number
_CHECK = re.compile(r"^\w+\(\)\.check\(\"(\w+)\"\)\s*$", re.MULTILINE)


class Refused(ValueError):
    """A file that cannot be graded; its message is one line naming the file and why."""


@dataclass
class GradeReport:
    """The grade of one notebook.

    Attributes
    ----------
    notebook : str
        The assignment's notebook (``"01-predictor.ipynb"``).
    student : str or None
        The student's id from the notebook's variant metadata (None for a notebook without).
    score, max : float
        Points earned and possible.
    exercises : list of dict
        ``{"name", "score", "max", "message"}`` per exercise, in the notebook's order; the
        message is the hidden test's for a failed exercise (empty for a passed one).
    errors : list of str
        What went wrong in the run: cells that raised (``"cell 12: NameError: ..."``), a cell
        stopped at the timeout, a kernel that died.
    path : str
        The graded file.
    """

    notebook: str
    student: object
    score: float
    max: float
    exercises: list = field(default_factory=list)
    errors: list = field(default_factory=list)
    path: str = ""

    def as_dict(self):
        """The JSON form: ``{"notebook", "student", "score", "max", "exercises", "errors"}``."""
        return {"notebook": self.notebook, "student": self.student, "score": self.score,
                "max": self.max, "exercises": self.exercises, "errors": self.errors}

    def text(self):
        """One line per exercise (a failed one with its message), then the total and the errors."""
        who = f" (student {self.student})" if self.student else ""
        lines = [f"{self.notebook}{who}"]
        for e in self.exercises:
            lines.append(f"  {e['name']:<14s} {e['score']:g} / {e['max']:g}")
            if e["message"]:
                lines.append(f"      {e['message']}")
        lines.append(f"  {'total':<14s} {self.score:g} / {self.max:g}")
        lines += [f"  ({err})" for err in self.errors]
        return "\n".join(lines)


def _read(path):
    """The notebook at ``path``, or Refused with one line saying why not."""
    path = Path(path)
    if not path.exists():
        raise Refused(f"{path}: not found")
    if not path.is_file():
        raise Refused(f"{path}: not a file")
    try:
        nb = nbformat.read(path, as_version=4)
        nbformat.validate(nb)
    except Exception as err:                      # not JSON, not a notebook, an invalid one
        first = str(err).strip().splitlines()[0] if str(err).strip() else type(err).__name__
        raise Refused(f"{path}: not a Jupyter notebook ({first[:120]})") from None
    return nb


@dataclass(frozen=True)
class Submission:
    """A submission identified.

    Parameters
    ----------
    name : str
        The assignment's notebook (``"01-predictor.ipynb"``).
    nb : nbformat.NotebookNode
        The submitted notebook as read.
    seed : int or None
        Its variant seed (None: no variant).
    student : str or None
        The student's id of its variant.
    """

    name: str
    nb: object
    seed: object
    student: object


def identify(path, key, assignment=None):
    """Which assignment a notebook answers, by its metadata or its exercise cells' ids.

    Parameters
    ----------
    path : str or path
        The submission.
    key : nmpc_teach.coursework.keyfile.Key
        The answer key.
    assignment : str, optional
        The assignment it must be (a notebook's stem or file name); another one is refused.

    Returns
    -------
    Submission

    Raises
    ------
    Refused
        A missing file, a non-notebook, a notebook of no assignment of the key or of another
        one than ``assignment``, a variant seed that is not its student's.
    """
    nb = _read(path)
    meta = nb.metadata.get("nmpc_teach", {}).get("variant") or {}
    stem = meta.get("assignment") or nb.metadata.get("otter", {}).get("assignment_name")
    if stem:
        name = key.by_stem(str(stem))
        if name is None:
            raise Refused(f"{path}: a notebook of the assignment {stem!r}, "
                          f"which the key does not have")
    else:
        ids = {c.get("id") for c in nb.cells}
        found = [n for n in key.notebooks() if {e.cell_id for e in key.for_notebook(n)} <= ids]
        if len(found) != 1:
            raise Refused(f"{path}: cannot tell which assignment this is "
                          "(no assignment in its metadata "
                          "and not the exercise cells of one notebook)")
        name = found[0]
    if assignment is not None and Path(str(assignment)).stem != Path(name).stem:
        raise Refused(f"{path}: a notebook of {Path(name).stem}, "
                      f"not of {Path(str(assignment)).stem}")
    seed, student = meta.get("seed"), meta.get("student")
    if seed is not None:
        if (not isinstance(student, str) or not student
                or variants.seed_for(student, Path(name).stem) != seed):
            raise Refused(f"{path}: its variant seed {seed!r} "
                          f"is not the one of student {student!r}")
    return Submission(name, nb, seed, student)


def _prepared(submission, key):
    """The submission with each exercise cell tagged to run its hidden test right after it."""
    nb = nbformat.from_dict(json.loads(json.dumps(submission.nb)))
    by_id = {e.cell_id: e.name for e in key.for_notebook(submission.name)}
    for i, cell in enumerate(nb.cells):
        cell.setdefault("metadata", {}).pop("otter", None)      # the grader decides where tests run
        cell.metadata["tags"] = [t for t in cell.metadata.get("tags", []) if t != "otter_ignore"]
        cell.metadata[_INDEX] = i + 1
        if cell.cell_type == "code" and cell.get("id") in by_id:
            cell.metadata["otter"] = {"tests": [by_id[cell.get("id")]]}
    nb.metadata.pop("otter", None)
    return nb


def _dump_cell(path):
    """A cell that writes the results so far (read when the run ends early)."""
    return nbformat.v4.new_code_cell(
        "from otter.execute import Checker as _nmpc_checker\n"
        f"with open({str(path)!r}, 'w') as _nmpc_f:\n"
        "    __import__('json').dump({t.name: [t.score, t.possible, "
        "[r.message for r in t.test_case_results "
        "if not r.passed]] for t in _nmpc_checker.get_results()}, _nmpc_f)")


def _message(messages):
    """The hidden test's failure in one line: its assertion's message (else the exception)."""
    text = "\n".join(m for m in messages if m).strip()
    if not text:
        return ""
    last = [line for line in text.splitlines() if line.strip()][-1].strip()
    if last.startswith("AssertionError:"):
        return last[len("AssertionError:"):].strip() or "the answer is not right"
    if last == "AssertionError":
        return "the answer is not right"
    return last


def _cell_number(cell):
    return cell.get("metadata", {}).get(_INDEX)


def _quiet_kernel_manager():
    """A kernel manager whose kernel writes nothing to the grader's terminal.

    The kernel's own stderr carries ipykernel's warnings (the TCP transport) and, when a cell
    kills the kernel, zmq tracebacks from its shutdown: noise between the grader's lines. What
    the student's cells print reaches the notebook through the kernel's messages, not this stream.
    """
    from jupyter_client.manager import AsyncKernelManager

    class QuietKernelManager(AsyncKernelManager):
        async def start_kernel(self, **kw):
            kw.setdefault("stderr", subprocess.DEVNULL)
            kw.setdefault("stdout", subprocess.DEVNULL)
            return await super().start_kernel(**kw)

    return QuietKernelManager


def _run(nb, tests_dir, tests, timeout, cwd):
    """Execute the prepared notebook with otter's grading preprocessor; return
    (results by name, executed cells, what ended the run or None)."""
    from nbconvert.preprocessors import ExecutePreprocessor
    from otter.execute.logging import start_server
    from otter.execute.preprocessor import GradingPreprocessor
    from traitlets.config import Config

    handle, results_file = tempfile.mkstemp(suffix=".pkl")
    os.close(handle)
    dump = Path(results_file).with_suffix(".json")
    c = Config()
    (host, port), stop_server = start_server()
    ended = None
    try:
        c.GradingPreprocessor.cwd = None
        c.GradingPreprocessor.seed = None                 # the traits default to 0 and ""
        c.GradingPreprocessor.seed_variable = None
        c.GradingPreprocessor.otter_log = None
        c.GradingPreprocessor.variables = None
        c.GradingPreprocessor.test_dir = str(tests_dir)
        c.GradingPreprocessor.tests_glob = []
        c.GradingPreprocessor.results_path = results_file
        c.GradingPreprocessor.logging_server_host = host
        c.GradingPreprocessor.logging_server_port = port
        c.GradingPreprocessor.force_python3_kernel = True
        gp = GradingPreprocessor(config=c)
        nb, _ = gp.preprocess(nb)
        cells = []
        for cell in nb.cells:                     # after each hidden test, the results so far
            cells.append(cell)
            if cell.cell_type == "code" and _CHECK.search(cell.source):
                cells.append(_dump_cell(dump))
        nb.cells = cells
        # at the timeout the kernel is interrupted: the cell ends in KeyboardInterrupt, the run
        # goes on
        # the grader's own cells (otter's set-up, the hidden tests) get at least ten minutes
        # the cell sent to the kernel last is the one running when the kernel dies (its execution
        # count may or may not have come back before it died, so that count cannot say which)
        sent = {}
        ep = ExecutePreprocessor(timeout=timeout, allow_errors=True, interrupt_on_timeout=True,
                                 timeout_func=lambda cell: (timeout if _cell_number(cell)
                                                            else max(timeout, 600)),
                                 kernel_manager_class=_quiet_kernel_manager(),
                                 on_cell_execute=lambda cell, cell_index: sent.update(cell=cell))
        try:
            ep.preprocess(nb, {"metadata": {"path": str(cwd)}})
        except Exception as err:          # the kernel died (os._exit, a crash, out of memory)
            running = sent.get("cell")
            running = running if running is not None and _cell_number(running) else None
            ended = (f"{type(err).__name__}: {str(err).strip() or 'the kernel died'}", running)
        finally:
            gp.cleanup()
    finally:
        stop_server()
    results = {}
    try:
        with open(results_file, "rb") as f:
            graded = pickle.load(f)
        results = {n: (float(t.score), float(t.possible),
                       [r.message for r in t.test_case_results if not r.passed])
                   for n, t in graded.results.items()}
    except Exception:                             # the run did not reach otter's export cell
        if dump.exists():
            results = {n: (float(a), float(b), m)
                       for n, (a, b, m) in json.loads(dump.read_text()).items()}
    for p in (Path(results_file), dump):
        p.unlink(missing_ok=True)
    return results, nb.cells, ended


@contextlib.contextmanager
def _environment(**values):
    saved = {k: os.environ.get(k) for k in values}
    os.environ.update({k: v for k, v in values.items() if v is not None})
    for k, v in values.items():
        if v is None:
            os.environ.pop(k, None)
    try:
        yield
    finally:
        for k, v in saved.items():
            if v is None:
                os.environ.pop(k, None)
            else:
                os.environ[k] = v


def grade(path, key, fast=True, timeout=DEFAULT_TIMEOUT, assignment=None):
    """Grade one completed notebook locally with otter-grader's machinery.

    Parameters
    ----------
    path : str or path
        The completed notebook (a student version, a student's variant, or the repository's
        notebook with answers).
    key : nmpc_teach.coursework.keyfile.Key
        The answer key.
    fast : bool
        Run the notebook in fast mode (``NMPC_TEACH_FAST=1``): short simulations, the same
        code paths; the hidden tests measure on the same run lengths as the notebook.
    timeout : float
        Seconds a cell may run before it is interrupted (positive).
    assignment : str, optional
        The assignment the notebook must be (else refused).

    Returns
    -------
    GradeReport

    Raises
    ------
    Refused
        See :func:`identify`.
    """
    if not (isinstance(timeout, (int, float)) and timeout > 0):
        raise ValueError(f"timeout must be a positive number of seconds, got {timeout!r}")
    path = Path(path).resolve()
    sub = identify(path, key, assignment)
    exercises = key.for_notebook(sub.name)
    present = {c.get("id") for c in sub.nb.cells if c.cell_type == "code"}
    variant = (None if sub.seed is None
               else json.dumps({"assignment": Path(sub.name).stem, "seed": sub.seed}))
    with tempfile.TemporaryDirectory() as tmp, \
            _environment(NMPC_TEACH_FAST="1" if fast else "0", **{variants.VARIANT_ENV: variant}):
        tmp = Path(tmp)
        with autograder._quiet():
            made = autograder.assign(key.notebooks_folder / sub.name, tmp / "assignment", key,
                                     seed=sub.seed)
        with zipfile.ZipFile(made["autograder"]) as z:
            z.extractall(tmp / "autograder")
        nb = _prepared(sub, key)
        (tmp / "run").mkdir()
        with autograder._quiet():
            results, cells, ended = _run(nb, tmp / "autograder" / "tests",
                                         [e.name for e in exercises], timeout, tmp / "run")
    errors = []
    for cell in cells:
        for o in cell.get("outputs", []) or []:
            if o.get("output_type") == "error" and _cell_number(cell):
                what = f"{o.get('ename')}: {o.get('evalue')}"
                if o.get("ename") == "KeyboardInterrupt":
                    what = f"ran longer than the timeout ({timeout:g} s) and was stopped"
                errors.append(f"cell {_cell_number(cell)}: {what}")
    if ended is not None:
        reason, running = ended
        where = f" in cell {_cell_number(running)}" if running is not None else ""
        errors.append(f"the kernel died{where} ({reason}); exercises after it are not graded")
    rows = []
    for ex in exercises:
        got = results.get(ex.name)
        if ex.cell_id not in present:
            rows.append({"name": ex.name, "score": 0.0, "max": float(ex.points),
                         "message": f"its exercise cell (id {ex.cell_id}) is not in the notebook"})
        elif got is None:
            why = "the run ended before it (see errors)" if ended else "its hidden test did not run"
            rows.append({"name": ex.name, "score": 0.0, "max": float(ex.points), "message": why})
        else:
            score, possible, messages = got
            rows.append({"name": ex.name, "score": score, "max": possible,
                         "message": "" if score >= possible else _message(messages)})
    return GradeReport(sub.name, sub.student, sum(e["score"] for e in rows),
                       sum(e["max"] for e in rows), rows, errors, str(path))


def grade_folder(folder, key, **kwargs):
    """:func:`grade` for every ``.ipynb`` file in a folder (and its subfolders), sorted.

    Parameters
    ----------
    folder : str or path
    key : nmpc_teach.coursework.keyfile.Key
    **kwargs
        As :func:`grade`.

    Returns
    -------
    list of GradeReport or Refused
        One per file, in path order (a refused file is its :class:`Refused`, with ``path``).
    """
    folder = Path(folder)
    paths = sorted(p for p in folder.rglob("*.ipynb") if ".ipynb_checkpoints" not in p.parts)
    out = []
    for p in paths:
        try:
            out.append(grade(p, key, **kwargs))
        except Refused as err:
            err.path = str(p)
            out.append(err)
    return out


TABLE_COLUMNS = ["file", "notebook", "student", "exercise", "score", "max", "message"]
"""The columns of :func:`table_rows` (the CSV of ``grade DIR``)."""


def table_rows(graded):
    """One row per exercise, then a ``total`` row, per graded file; one row per refused file.

    Parameters
    ----------
    graded : list of GradeReport or Refused

    Returns
    -------
    list of dict
        Keyed by :data:`TABLE_COLUMNS`.
    """
    rows = []
    for g in graded:
        if isinstance(g, Refused):
            rows.append({"file": getattr(g, "path", ""), "notebook": "", "student": "",
                         "exercise": "", "score": "", "max": "", "message": f"refused: {g}"})
            continue
        base = {"file": g.path, "notebook": g.notebook, "student": g.student or ""}
        rows += [{**base, "exercise": e["name"], "score": e["score"], "max": e["max"],
                  "message": e["message"]}
                 for e in g.exercises]
        rows.append({**base, "exercise": "total", "score": g.score, "max": g.max,
                     "message": "; ".join(g.errors)})
    return rows
