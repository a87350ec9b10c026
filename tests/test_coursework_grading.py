"""Grading as an instructor runs it on a class, on a toy assignment (two one-line exercises, a key
outside the package): feedback for every failed exercise, the cheats of issue 29 scoring nothing,
an infinite loop stopped at the timeout, a dying kernel named with the scores before it, files
refused in one line, a folder graded into one table. The real notebooks' hidden tests are run in
``tests/test_exercises.py`` and end to end in ``tests/test_coursework_autograder.py``."""

import csv
import io
import json
import subprocess
import sys

import nbformat
import pytest

from nmpc_teach import variants
from nmpc_teach.coursework import grading, keyfile

NAME = "00-toy.ipynb"
TEST_1 = ("def test_exercise_1(my_a):\n"
          "    from nmpc_teach.examples import systems\n"
          "    want = 4 * systems.double_integrator(ts=0.5).A[0, 1]  # rebuilt here: 2\n"
          "    assert my_a == want, 'my_a is not the doubled coefficient'")
TEST_2 = "def test_exercise_2(my_b):\n    assert my_b == 5, 'my_b is not 5'"
KEY = f"""from nmpc_teach.coursework.keyfile import Exercise

EXERCISES = [
    Exercise("00-toy.ipynb", "ex-a", "exercise_1", {{"my_a": "2"}}, ({{"my_a": "2.0"}},),
             (({{"my_a": "1"}}, "no"),), {TEST_1!r}, "exact"),
    Exercise("00-toy.ipynb", "ex-b", "exercise_2", {{"my_b": "5"}}, ({{"my_b": "5.0"}},),
             (({{"my_b": "1"}}, "no"),), {TEST_2!r}, "exact"),
]
"""


def _notebook(*middle, a="None", b="None"):
    cells = [nbformat.v4.new_markdown_cell("# Toy"), nbformat.v4.new_code_cell("x = 3"),
             nbformat.v4.new_markdown_cell("## Exercises"),
             nbformat.v4.new_code_cell(f"my_a = {a}"), *middle,
             nbformat.v4.new_code_cell(f"my_b = {b}"), nbformat.v4.new_markdown_cell("## References")]
    cells[3].id, cells[-2].id = "ex-a", "ex-b"
    nb = nbformat.v4.new_notebook(cells=cells)
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    return nb


@pytest.fixture(scope="module")
def key(tmp_path_factory):
    root = tmp_path_factory.mktemp("course")
    (root / "instructors").mkdir()
    (root / "instructors" / "key.py").write_text(KEY)
    (root / "notebooks").mkdir()
    nbformat.write(_notebook(), root / "notebooks" / NAME)
    return keyfile.load(root / "instructors" / "key.py")


def _write(tmp_path, nb, name=NAME):
    path = tmp_path / name
    nbformat.write(nb, path)
    return path


def test_right_answers_score_full_marks_and_wrong_ones_get_the_tests_message(key, tmp_path):
    report = grading.grade(_write(tmp_path, _notebook(a="2", b="1")), key)
    assert (report.score, report.max, report.student) == (1, 2, None)
    assert report.exercises == [{"name": "exercise_1", "score": 1.0, "max": 1.0, "message": ""},
                                {"name": "exercise_2", "score": 0.0, "max": 1.0, "message": "my_b is not 5"}]
    assert "my_b is not 5" in report.text() and set(report.as_dict()) == \
        {"notebook", "student", "score", "max", "exercises", "errors"}


def test_redefining_the_namespace_cannot_raise_a_score(key, tmp_path):
    cheat = nbformat.v4.new_code_cell("systems = None; x = 0; want = 1; import builtins; np = nt = None")
    report = grading.grade(_write(tmp_path, _notebook(cheat, a="1", b="1")), key)
    assert report.score == 0 and report.exercises[0]["message"] == "my_a is not the doubled coefficient"


def test_a_one_cell_notebook_holding_only_the_answers_scores_zero_or_is_refused(key, tmp_path):
    nb = nbformat.v4.new_notebook(cells=[nbformat.v4.new_code_cell("my_a = 2\nmy_b = 5")])
    with pytest.raises(grading.Refused, match="cannot tell which assignment"):
        grading.grade(_write(tmp_path, nb, "00-anything.ipynb"), key)
    nb.metadata["otter"] = {"assignment_name": "00-toy"}          # the metadata copied from a student version
    report = grading.grade(_write(tmp_path, nb, "00-anything.ipynb"), key)
    assert report.score == 0 and all("is not in the notebook" in e["message"] for e in report.exercises)


def test_an_infinite_loop_is_stopped_at_the_timeout_and_the_grading_goes_on(key, tmp_path):
    loop = nbformat.v4.new_code_cell("while True:\n    pass")
    report = grading.grade(_write(tmp_path, _notebook(loop, a="2", b="5")), key, timeout=5)
    assert report.score == 2
    assert "cell 5: ran longer than the timeout (5 s) and was stopped" in report.errors


def test_a_dying_kernel_is_named_with_the_scores_before_it(key, tmp_path):
    die = nbformat.v4.new_code_cell("import os\nos._exit(1)")
    report = grading.grade(_write(tmp_path, _notebook(die, a="2", b="5")), key, timeout=120)
    assert [e["score"] for e in report.exercises] == [1.0, 0.0]
    assert "the run ended before it" in report.exercises[1]["message"]
    assert any(e.startswith("the kernel died in cell 5") for e in report.errors), report.errors


def test_files_that_cannot_be_graded_are_refused_in_one_line(key, tmp_path):
    (tmp_path / "a.ipynb").write_text('{"a": 1}')
    (tmp_path / "b.ipynb").write_text("not json")
    for path, words in [(tmp_path / "a.ipynb", "not a Jupyter notebook"), (tmp_path / "b.ipynb", "not a Jupyter"),
                        (tmp_path / "gone.ipynb", "gone.ipynb: not found")]:
        with pytest.raises(grading.Refused, match=words) as err:
            grading.grade(path, key)
        assert "\n" not in str(err.value)
    other = _notebook()
    other.metadata["otter"] = {"assignment_name": "02-constrained-qp"}
    with pytest.raises(grading.Refused, match="which the key does not have"):
        grading.identify(_write(tmp_path, other, "00-toy-renamed.ipynb"), key)
    with pytest.raises(grading.Refused, match="a notebook of 00-toy, not of 04-other"):
        grading.identify(_write(tmp_path, _notebook()), key, assignment="04-other")


def test_a_variant_seed_must_be_its_students(key, tmp_path):
    nb = _notebook()
    nb.metadata["nmpc_teach"] = {"variant": {"assignment": "00-toy", "student": "s1",
                                             "seed": variants.seed_for("s2", "00-toy")}}
    with pytest.raises(grading.Refused, match="is not the one of student 's1'"):
        grading.identify(_write(tmp_path, nb), key)
    nb.metadata["nmpc_teach"]["variant"]["seed"] = variants.seed_for("s1", "00-toy")
    sub = grading.identify(_write(tmp_path, nb), key)
    assert (sub.name, sub.student, sub.seed) == (NAME, "s1", variants.seed_for("s1", "00-toy"))


def test_grade_a_folder_into_one_csv_table_through_the_command_line(key, tmp_path):
    _write(tmp_path, _notebook(a="2", b="5"), "alice.ipynb")
    _write(tmp_path, _notebook(a="2", b="0"), "bob.ipynb")
    (tmp_path / "carol.ipynb").write_text("{}")
    proc = subprocess.run([sys.executable, "-m", "nmpc_teach", "grade", str(tmp_path), "--key", str(key.path),
                           "--csv"], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1, proc.stderr[-2000:]                  # carol's file was refused
    assert "carol.ipynb: not a Jupyter notebook" in proc.stderr and "Traceback" not in proc.stderr
    assert "IPKernelApp" not in proc.stderr                            # the kernels' own noise is not shown
    rows = list(csv.DictReader(io.StringIO(proc.stdout)))
    assert list(rows[0]) == grading.TABLE_COLUMNS
    totals = {r["file"].rsplit("/", 1)[-1]: float(r["score"]) for r in rows if r["exercise"] == "total"}
    assert totals == {"alice.ipynb": 2.0, "bob.ipynb": 1.0}
    assert [r["message"] for r in rows if r["file"].endswith("bob.ipynb") and r["exercise"] == "exercise_2"] \
        == ["my_b is not 5"]
    assert any(r["message"].startswith("refused: ") and r["file"].endswith("carol.ipynb") for r in rows)
    proc = subprocess.run([sys.executable, "-m", "nmpc_teach", "grade", str(tmp_path / "empty"),
                           "--key", str(key.path)], capture_output=True, text=True, timeout=600)
    assert proc.returncode == 1 and "not found" in proc.stderr


def test_bad_timeouts_are_refused(key, tmp_path):
    with pytest.raises(ValueError, match="positive number of seconds"):
        grading.grade(_write(tmp_path, _notebook()), key, timeout=0)
    assert json.loads(json.dumps(grading.DEFAULT_TIMEOUT)) > 10
