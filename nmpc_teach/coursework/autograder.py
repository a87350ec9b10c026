"""Assignments from the notebooks, in otter-grader's own format.

:func:`master_notebook` turns a notebook and the answer key (a :class:`.keyfile.Key`, read
from the instructors' ``key.py``) into an otter-grader master notebook: each exercise cell
becomes a question whose answer lines carry the solution (``# SOLUTION NO PROMPT``) after the
student's ``None`` (``# BEGIN PROMPT``), with the key's hidden test behind it. :func:`assign`
runs ``otter assign`` on it, which writes the student version (answers at ``None``, no test,
no solution) and the autograder (the solutions notebook, the test files and the autograder
zip, whose requirements install this package and its dependencies). With a student and a
seed (:func:`assignments` with a roster), the student version carries the seed in its
metadata and the autograder's hidden tests have it written in (:mod:`nmpc_teach.variants`).

Grading is :mod:`.grading`. The master notebook exists only in a temporary folder: the
notebooks and the key stay the one source.
"""

from __future__ import annotations

import contextlib
import csv
import re
import shutil
import subprocess
import sys
import tempfile
from functools import lru_cache
from importlib import metadata
from pathlib import Path

import nbformat

from .. import variants

__all__ = ["exercise_cells", "exercise_notebooks", "function_block", "is_function_answer",
           "master_notebook", "requirements", "assign", "assignments", "read_roster"]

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
requirements: {requirements}
files: {files}
generate:
  pdf: false
  show_stdout: true
tests:
  files: false
  ok_format: false
"""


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


def exercise_notebooks(folder):
    """Every notebook of ``folder`` (``NN-*.ipynb``) with at least one exercise cell, sorted.

    Parameters
    ----------
    folder : str or path
        Where the notebooks are (a key's ``notebooks_folder``).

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
        raise ValueError(f"{len(starts)} top-level 'def {name}(' blocks in the cell "
                         f"(need exactly 1)")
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


def master_notebook(nb, name, key, seed=None, requirements_file=None, files=()):
    """otter-grader's master notebook for a notebook and its exercises in the key.

    Parameters
    ----------
    nb : nbformat.NotebookNode
        The notebook as stored (answers at ``None``).
    name : str
        Its file name, which selects its exercises in the key.
    key : nmpc_teach.coursework.keyfile.Key
        The answer key.
    seed : int, optional
        A student's variant seed, written into the hidden tests (None: no variant).
    requirements_file : str, optional
        The autograder's requirements file (its lines are installed where otter grades).
    files : sequence of str
        Files put into the autograder zip (``files/...``), relative to the master's folder.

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
    exercises = {e.cell_id: e for e in key.for_notebook(name)}
    cells = {c.get("id") for c in exercise_cells(nb)}
    if cells != set(exercises):
        raise ValueError(f"{name}: exercise cells {sorted(cells)} but the key lists "
                         f"{sorted(exercises)}: "
                         f"every exercise cell needs its answers in the key ({key.path.name})")
    raw = nbformat.v4.new_raw_cell
    config = _CONFIG.format(name=Path(name).stem, requirements=requirements_file or "null",
                            files="[" + ", ".join(files) + "]")
    out = [raw(config)]
    for cell in nb.cells:
        ex = exercises.get(cell.get("id"))
        if ex is None:
            out.append(cell)
            continue
        solved = nbformat.v4.new_code_cell(_answered(cell.source, ex))
        solved.id = cell.get("id")
        test = nbformat.v4.new_code_cell("# HIDDEN\n" + ex.hidden_test(seed))
        out += [raw(f"# BEGIN QUESTION\nname: {ex.name}\npoints: {ex.points}\ncheck_cell: false"),
                raw("# BEGIN SOLUTION"), solved, raw("# END SOLUTION"),
                raw("# BEGIN TESTS"), test, raw("# END TESTS"), raw("# END QUESTION")]
    return nbformat.v4.new_notebook(cells=out, metadata=nb.metadata)


@contextlib.contextmanager
def _quiet():
    """otter's own prints and logs go to stderr (stdout stays the grade or the JSON)."""
    with contextlib.redirect_stdout(sys.stderr):
        yield


@lru_cache(maxsize=None)
def _wheel(root):
    """A wheel of the package built from a clean copy of its source tree ``root`` (the package,
    ``pyproject.toml`` and the README only: nothing else of the tree, no stale build), once per
    process."""
    folder = Path(tempfile.mkdtemp(prefix="nmpc-teach-wheel-"))
    src = folder / "src"
    shutil.copytree(Path(root) / "nmpc_teach", src / "nmpc_teach",
                    ignore=shutil.ignore_patterns("__pycache__", "*.pyc"))
    for name in ("pyproject.toml", "README.md"):
        shutil.copy(Path(root) / name, src / name)
    proc = subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w",
                           str(folder), str(src)],
                          capture_output=True, text=True)
    wheels = sorted(folder.glob("nmpc_teach-*.whl"))
    if proc.returncode != 0 or len(wheels) != 1:
        raise RuntimeError(f"could not build a wheel of nmpc_teach from {root}: "
                           f"{proc.stderr.strip()[-500:]}")
    return wheels[0]


def _source_root(key):
    """The package's source tree: the key's repository, else the installed package's checkout."""
    for root in (key.path.parent.parent, Path(__file__).resolve().parents[2]):
        pyproject = root / "pyproject.toml"
        if pyproject.is_file() and re.search(r'^name = "nmpc_teach"', pyproject.read_text(),
                                             re.MULTILINE):
            return root
    return None


def requirements(key):
    """What the autograder installs where otter grades: this package (a wheel) and its dependencies.

    The wheel is built from the key's repository (the instructors' copy holds the package's
    source); the version the wheel declares is the one that wrote the assignment. Without a
    source tree the requirement is ``nmpc_teach==<installed version>`` (an index that has it).

    Parameters
    ----------
    key : nmpc_teach.coursework.keyfile.Key

    Returns
    -------
    lines : list of str
        The requirement lines (the wheel as ``files/<wheel>``: where the zip holds it).
    wheel : pathlib.Path or None
        The wheel to put into the zip.
    """
    root = _source_root(key)
    if root is None:
        return [f"nmpc_teach=={metadata.version('nmpc_teach')}"], None
    wheel = _wheel(root)
    return [f"./files/{wheel.name}"], wheel


def assign(path, out, key, student=None, seed=None, reqs=None):
    """Run ``otter assign`` on the master notebook of ``path``; write to ``out/<stem>/``.

    Parameters
    ----------
    path : str or path
        A notebook with exercises.
    out : str or path
        The folder for the assignment (``<stem>/student/``, ``<stem>/autograder/``).
    key : nmpc_teach.coursework.keyfile.Key
        The answer key.
    student : str, optional
        A student's id: the student version is that student's variant (its seed, from
        :func:`nmpc_teach.variants.seed_for` unless ``seed`` is given, in its metadata and in the
        autograder's hidden tests).
    seed : int, optional
        The variant seed (default: the student's).
    reqs : tuple, optional
        :func:`requirements` of the key (computed when not given).

    Returns
    -------
    dict
        ``{"student": path of the student notebook, "autograder": path of the autograder
        zip (its ``tests/`` hold the hidden tests), "solutions": path of the solutions
        notebook}``.
    """
    from otter.assign import main as otter_assign

    path, out = Path(path), Path(out).resolve() / Path(path).stem
    if student is not None and seed is None:
        seed = variants.seed_for(student, path.stem)
    lines, wheel = reqs if reqs is not None else requirements(key)
    with tempfile.TemporaryDirectory() as tmp:
        tmp = Path(tmp)
        files = []
        if wheel is not None:
            shutil.copy(wheel, tmp / wheel.name)
            files.append(wheel.name)
        (tmp / "requirements.txt").write_text("\n".join(lines) + "\n")
        master = master_notebook(nbformat.read(path, as_version=4), path.name, key, seed=seed,
                                 requirements_file="requirements.txt", files=files)
        master_path = tmp / path.name
        nbformat.write(master, master_path)
        with _quiet(), contextlib.chdir(tmp):
            otter_assign(str(master_path), str(out), no_pdfs=True, no_run_tests=True)
    student_path = out / "student" / path.name
    if seed is not None:
        nb = nbformat.read(student_path, as_version=4)
        nb.metadata.setdefault("nmpc_teach", {})["variant"] = {  # beside the site's card
            "assignment": path.stem, "student": student, "seed": int(seed)}
        nbformat.write(nb, student_path)
    (zip_path,) = sorted((out / "autograder").glob("*.zip"))
    return {"student": student_path, "autograder": zip_path,
            "solutions": out / "autograder" / path.name}


def read_roster(path):
    """The students of a roster CSV file (columns ``id`` and ``name``, a header line).

    Parameters
    ----------
    path : str or path

    Returns
    -------
    list of dict
        ``{"id", "name"}`` per student, in the file's order.

    Raises
    ------
    ValueError
        If the file is missing, has no ``id`` column, an empty or repeated id, or no student.
    """
    path = Path(path)
    if not path.is_file():
        raise ValueError(f"the roster {str(path)!r} was not found")
    with path.open(newline="", encoding="utf-8") as f:
        rows = list(csv.DictReader(f))
    if not rows or "id" not in rows[0]:
        raise ValueError(f"the roster {str(path)!r} needs a header line with the columns id,name "
                         f"and a student")
    ids = [(r.get("id") or "").strip() for r in rows]
    if not all(ids) or len(set(ids)) != len(ids):
        raise ValueError(f"the roster {str(path)!r} has an empty or repeated id")
    if not all(re.fullmatch(r"[\w.@-]+", i) for i in ids):
        raise ValueError(f"the roster {str(path)!r}: an id may hold letters, digits "
                         f"and . @ _ - only")
    return [{"id": i, "name": (r.get("name") or "").strip()} for i, r in zip(ids, rows)]


def assignments(out, key, roster=None):
    """:func:`assign` for every notebook with exercises; with a roster, one variant per student.

    Parameters
    ----------
    out : str or path
        The output folder (one subfolder per notebook; with a roster
        ``<student id>/<notebook stem>/``).
    key : nmpc_teach.coursework.keyfile.Key
        The answer key (its ``notebooks_folder`` holds the notebooks).
    roster : str or path, optional
        A roster CSV (see :func:`read_roster`).

    Returns
    -------
    dict
        Notebook file name -> what :func:`assign` returned; with a roster, student id -> that.

    Raises
    ------
    ValueError
        If the key's folder holds no notebook with exercises.
    """
    paths = exercise_notebooks(key.notebooks_folder)
    if not paths:
        raise ValueError(f"no notebook with exercises in {str(key.notebooks_folder)!r}")
    reqs = requirements(key)
    if roster is None:
        return {p.name: assign(p, out, key, reqs=reqs) for p in paths}
    students = read_roster(roster)
    return {s["id"]: {p.name: assign(p, Path(out) / s["id"], key, student=s["id"], reqs=reqs)
                      for p in paths}
            for s in students}
