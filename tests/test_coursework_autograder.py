"""Assignments and local grading with otter-grader, through the command line.

``assignments --out`` runs once for every notebook (no notebook is executed: ``otter
assign`` without its test run). Grading executes a notebook, so it runs end to end on one
notebook only (01, the quickest, in fast mode): the solutions score full marks, the student
version zero (both through the command line, as JSON), one right answer exactly that exercise,
and a cell that raises does not stop the grading (in this process, to read the report). Every other notebook's hidden tests are run on its right, equivalent and wrong
answers in the suite's one run of that notebook (``tests/test_exercises.py``).
"""

import json
import os
import re
import shutil
import subprocess
import sys
import zipfile
from pathlib import Path

import nbformat
import pytest

from nmpc_teach.coursework import autograder, grading

from key_for_tests import KEY as key, KEY_PATH

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
GRADED = "01-predictor.ipynb"


def _cli(*args, timeout=900):
    proc = subprocess.run([sys.executable, "-m", "nmpc_teach", *map(str, args)], capture_output=True,
                          text=True, timeout=timeout)
    return proc


@pytest.fixture(scope="module")
def made(tmp_path_factory):
    out = tmp_path_factory.mktemp("assignments")
    proc = _cli("assignments", "--key", KEY_PATH, "--out", out)
    assert proc.returncode == 0, proc.stderr[-3000:]
    return out, proc.stdout


def test_assignments_writes_a_student_version_and_an_autograder_for_every_notebook(made):
    out, printed = made
    for name in key.notebooks():
        with zipfile.ZipFile(next((out / Path(name).stem / "autograder").glob("*.zip"))) as z:
            env = z.read("environment.yml").decode()
            (wheel,) = [n for n in z.namelist() if n.startswith("files/nmpc_teach-")]
            assert f"./{wheel}" in env and "otter-grader" in env       # the package where otter grades
            assert not [n for n in zipfile.ZipFile(z.open(wheel)).namelist() if "instructors" in n or
                        n.endswith("coursework/key.py")]
        stem = Path(name).stem
        assert (out / stem / "student" / name).is_file(), name
        (zip_path,) = (out / stem / "autograder").glob("*.zip")
        with zipfile.ZipFile(zip_path) as z:
            tests = {Path(n).stem for n in z.namelist() if n.startswith("tests/")}
            assert tests == {e.name for e in key.for_notebook(name)}, name
            for ex in key.for_notebook(name):
                source = z.read(f"tests/{ex.name}.py").decode()
                assert "hidden=True" in source and f"def test_{ex.name}" in source
        assert str(out / stem / "student" / name) in printed


@pytest.mark.parametrize("name", key.notebooks())
def test_the_student_version_is_the_notebook_without_solutions_or_tests(made, name):
    out, _ = made
    student = nbformat.read(out / Path(name).stem / "student" / name, as_version=4)
    stored = nbformat.read(NB_DIR / name, as_version=4)
    assert [c.source for c in student.cells] == [c.source for c in stored.cells]
    text = "\n".join(c.source for c in student.cells) + json.dumps(student.metadata)
    assert "SOLUTION" not in text and "BEGIN PROMPT" not in text and "test_case(" not in text
    assert "variant" not in student.metadata.get("nmpc_teach", {})   # no variant without a roster
    for ex in key.for_notebook(name):
        assert f"def test_{ex.name}" not in text, f"{ex.label}: the hidden test is in the student version"
        for var, value in ex.right.items():
            solution = value.strip() if autograder.is_function_answer(value) else f"{var} = {value}"
            assert solution not in text, f"{ex.label}: the solution is in the student version"


def test_the_autograder_notebook_holds_the_solutions(made):
    out, _ = made
    solved = nbformat.read(out / Path(GRADED).stem / "autograder" / GRADED, as_version=4)
    text = "\n".join(c.source for c in solved.cells)
    for ex in key.for_notebook(GRADED):
        for var, value in ex.right.items():
            assert (value.strip() if autograder.is_function_answer(value) else f"{var} = {value}") in text


def _grade(path):
    proc = _cli("grade", path, "--key", KEY_PATH, "--json")
    assert proc.returncode == 0, proc.stderr[-3000:]
    return json.loads(proc.stdout)


def test_grade_gives_the_solutions_full_marks(made):
    out, _ = made
    got = _grade(out / Path(GRADED).stem / "autograder" / GRADED)
    n = len(key.for_notebook(GRADED))
    assert got == {"notebook": GRADED, "student": None, "score": n, "max": n, "errors": [],
                   "exercises": [{"name": e.name, "score": 1.0, "max": 1.0, "message": ""}
                                 for e in key.for_notebook(GRADED)]}


def test_grade_gives_the_unanswered_student_version_zero(made):
    out, _ = made
    got = _grade(out / Path(GRADED).stem / "student" / GRADED)
    assert got["score"] == 0 and got["max"] == len(key.for_notebook(GRADED))
    assert all(e["score"] == 0 and e["message"] for e in got["exercises"])


def test_one_right_answer_scores_exactly_that_exercise_even_after_a_cell_that_raises(made, tmp_path):
    out, _ = made
    nb = nbformat.read(out / Path(GRADED).stem / "student" / GRADED, as_version=4)
    first, *others = key.for_notebook(GRADED)
    (cell,) = [c for c in nb.cells if c.get("id") == first.cell_id]
    for var, value in first.right.items():
        cell.source = re.sub(rf"^{var} = None", f"{var} = {value}", cell.source, flags=re.MULTILINE)
    nb.cells.insert(nb.cells.index(cell), nbformat.v4.new_code_cell("raise RuntimeError('a student slip')"))
    path = tmp_path / GRADED
    nbformat.write(nb, path)
    report = grading.grade(path, key)                    # in this process: the report with its errors
    got = report.as_dict()
    assert got["score"] == 1 and [e["score"] for e in got["exercises"]] == [1.0] + [0.0] * len(others)
    slip = nb.cells.index(cell)                          # the raising cell, 1-based as the student counts
    assert f"cell {slip}: RuntimeError: a student slip" in report.errors
    text = report.text()
    assert re.search(rf"{first.name}\s+1 / 1", text) and "a student slip" in text
    assert re.search(rf"total\s+1 / {len(others) + 1}", text)


def test_grade_refuses_a_file_that_is_no_notebook_with_exercises(tmp_path):
    proc = _cli("grade", tmp_path / "missing.ipynb", "--key", KEY_PATH)   # one line, status 1
    assert proc.returncode == 1 and "missing.ipynb: not found" in proc.stderr and "Traceback" not in proc.stderr
    other = tmp_path / "notes.ipynb"
    nbformat.write(nbformat.v4.new_notebook(), other)
    with pytest.raises(grading.Refused, match="cannot tell which assignment"):
        grading.grade(other, key)
    proc = _cli("grade", tmp_path / "missing.ipynb")
    assert proc.returncode == 2 and "needs the answer key" in proc.stderr and "Traceback" not in proc.stderr


def test_a_future_notebook_with_exercises_is_picked_up_and_needs_its_answers_in_the_key(tmp_path):
    for p in NB_DIR.glob("0[01]-*.ipynb"):
        shutil.copy(p, tmp_path / p.name)
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("## Exercises\n1. Try it."),
                                         nbformat.v4.new_code_cell("my_answer = None")])
    nbformat.write(nb, tmp_path / "09-future.ipynb")
    nbformat.write(nbformat.v4.new_notebook(cells=[nbformat.v4.new_markdown_cell("# none")]),
                   tmp_path / "10-no-exercises.ipynb")
    names = [p.name for p in autograder.exercise_notebooks(tmp_path)]
    assert names == ["00-start-here.ipynb", "01-predictor.ipynb", "09-future.ipynb"]
    with pytest.raises(ValueError, match=r"every exercise cell needs its answers in the key \(key.py\)"):
        autograder.master_notebook(nbformat.read(tmp_path / "09-future.ipynb", as_version=4), "09-future.ipynb", key)


def test_a_variant_per_student_and_a_classmates_answer_scores_zero(tmp_path):
    """00's exercise 1 varies the mismatch's frequency: s000 gets 2.5 rad/step (the correction does
    not reduce the violation: False), s001 0.2 (it does: True). Each scores with their own
    verdict; s000 handing in s001's answer scores zero."""
    from nmpc_teach import variants
    folder = tmp_path / "notebooks"
    folder.mkdir()
    shutil.copy(NB_DIR / "00-start-here.ipynb", folder)
    (tmp_path / "roster.csv").write_text("id,name\ns000,Ada\ns001,Bo\n")
    proc = _cli("assignments", "--key", KEY_PATH, "--notebooks", folder, "--out", tmp_path / "dist",
                "--roster", tmp_path / "roster.csv")
    assert proc.returncode == 0, proc.stderr[-3000:]
    (ex,) = key.for_notebook("00-start-here.ipynb")
    scores = {}
    for student, answer in [("s000", "False"), ("s001", "True"), ("s000", "True")]:
        path = tmp_path / "dist" / student / "00-start-here" / "student" / "00-start-here.ipynb"
        nb = nbformat.read(path, as_version=4)
        assert nb.metadata["nmpc_teach"]["variant"] == {
            "assignment": "00-start-here", "student": student, "seed": variants.seed_for(student, "00-start-here")}
        (cell,) = [c for c in nb.cells if c.get("id") == ex.cell_id]
        cell.source = re.sub(r"^my_answer = None", f"my_answer = {answer}", cell.source, flags=re.MULTILINE)
        nbformat.write(nb, tmp_path / f"{student}-{answer}.ipynb")
        report = grading.grade(tmp_path / f"{student}-{answer}.ipynb", key)
        assert report.student == student
        scores[student, answer] = report.score
    assert scores == {("s000", "False"): 1, ("s001", "True"): 1, ("s000", "True"): 0}


@pytest.mark.slow
@pytest.mark.skipif(os.environ.get("NMPC_TEACH_SLOW") != "1",
                    reason="builds a fresh venv from the zip's requirements (minutes): NMPC_TEACH_SLOW=1 runs it")
def test_otter_run_in_a_fresh_venv_made_from_the_zip_gives_the_scores_of_grade(made, tmp_path):
    """The autograder zip installs what its tests import: a venv made from its environment.yml's pip
    lines alone (otter-grader and the package's wheel in files/, with their dependencies) grades
    the solutions and the student version with ``otter run`` exactly as ``grade`` does."""
    import yaml
    out, _ = made
    zip_path = next((out / Path(GRADED).stem / "autograder").glob("*.zip"))
    unzipped = tmp_path / "zip"
    with zipfile.ZipFile(zip_path) as z:
        z.extractall(unzipped)
    env = yaml.safe_load((unzipped / "environment.yml").read_text())
    (pip_lines,) = [d["pip"] for d in env["dependencies"] if isinstance(d, dict)]
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True)
    python = venv / "bin" / "python"
    clean = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "VIRTUAL_ENV")}
    proc = subprocess.run([str(python), "-m", "pip", "install", "-q", *pip_lines], cwd=unzipped,
                          capture_output=True, text=True, timeout=3600, env=clean)
    assert proc.returncode == 0, proc.stderr[-3000:]
    where = subprocess.run([str(python), "-c", "import nmpc_teach; print(nmpc_teach.__file__)"], env=clean,
                           cwd=tmp_path, capture_output=True, text=True, check=True).stdout
    assert str(venv) in where, where                                  # the wheel's package, not a checkout
    for version in ("autograder", "student"):
        notebook = out / Path(GRADED).stem / version / GRADED
        results = tmp_path / version
        results.mkdir()
        proc = subprocess.run([str(venv / "bin" / "otter"), "run", "-a", str(zip_path), "-o", str(results),
                               str(notebook)], capture_output=True, text=True, timeout=1800,
                              env={**clean, "NMPC_TEACH_FAST": "1",
                                   "PATH": f"{venv / 'bin'}:{os.environ['PATH']}"})  # the venv's own kernel
        assert proc.returncode == 0, proc.stderr[-3000:]
        otter_scores = {t["name"]: float(t["score"])
                        for t in json.loads((results / "results.json").read_text())["tests"] if "score" in t}
        ours = {e["name"]: e["score"] for e in grading.grade(notebook, key).exercises}
        assert otter_scores == ours, (version, otter_scores, ours)


def _answer_literal(value):
    import numpy as np
    if isinstance(value, list) and all(isinstance(v, str) for v in value):
        return repr(value)
    value = np.asarray(value, dtype=float)
    return repr(float(value)) if value.ndim == 0 else repr([float(v) for v in value.ravel()])


@pytest.mark.parametrize("notebook, own, classmates", [
    ("01-predictor", {"exercise_1": "my_Omega"}, {}),
    ("02-constrained-qp", {}, {"exercise_1": "my_active"}),
    ("09-several-inputs-and-outputs", {"exercise_2": "my_zero"}, {"exercise_3": "my_v"}),
    ("10-textbook-alternatives", {"exercise_2": "my_alpha"}, {"exercise_1": "my_omega_star"}),
])
def test_a_number_variant_notebook_runs_and_grades_its_students_own_numbers(tmp_path, notebook, own,
                                                                            classmates):
    """01's Ω (the sampling period), 02's active rows (the rate bound), 09's zero and pump voltages, 10's band edge and Kalman gain vary per student: the student's notebook
    (written with --roster) runs whole under its variant, its own numbers score and a classmate's
    (drawn with other parameters) score zero. The answers are computed in tests/test_variants.py
    another way than the hidden tests compute them."""
    from nmpc_teach import variants
    from test_variants import NUMBER_VARIANTS
    folder = tmp_path / "notebooks"
    folder.mkdir()
    shutil.copy(NB_DIR / f"{notebook}.ipynb", folder)
    students = [f"s{i:03d}" for i in range(30)]
    (tmp_path / "roster.csv").write_text("id,name\n" + "".join(f"{s},N{s}\n" for s in students))
    proc = _cli("assignments", "--key", KEY_PATH, "--notebooks", folder, "--out", tmp_path / "dist",
                "--roster", tmp_path / "roster.csv")
    assert proc.returncode == 0, proc.stderr[-3000:]

    def params(student, name):
        _, defaults = NUMBER_VARIANTS[notebook, name]
        return {**defaults, **variants.drawn(notebook, name, variants.seed_for(student, notebook))}

    me = students[0]
    other = {name: next(s for s in students if params(s, name) != params(me, name)) for name in classmates}
    path = tmp_path / "dist" / me / notebook / "student" / f"{notebook}.ipynb"
    nb = nbformat.read(path, as_version=4)
    by_name = {e.name: e for e in key.for_notebook(f"{notebook}.ipynb")}
    for name, var in {**own, **classmates}.items():
        whose = other.get(name, me)
        (value,) = NUMBER_VARIANTS[notebook, name][0](params(whose, name)).values()
        (cell,) = [c for c in nb.cells if c.get("id") == by_name[name].cell_id]
        cell.source, n = re.subn(rf"^{var} = None", f"{var} = {_answer_literal(value)}", cell.source,
                                 flags=re.MULTILINE)
        assert n == 1, cell.source
    nbformat.write(nb, tmp_path / "answered.ipynb")
    report = grading.grade(tmp_path / "answered.ipynb", key)
    assert report.student == me and not report.errors, report.errors
    scores = {e["name"]: e["score"] for e in report.exercises}
    for name in own:
        assert scores[name] == by_name[name].points, (name, report.exercises)
    for name in classmates:
        assert scores[name] == 0, (name, report.exercises)
