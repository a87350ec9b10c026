"""The answer key: complete, consistent with the notebooks, and its hidden tests well formed."""

import ast
import re
from pathlib import Path

import nbformat
import pytest

from nmpc_teach.coursework import key
from nmpc_teach.coursework.autograder import exercise_cells, exercise_notebooks

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"


def test_the_key_covers_exactly_the_exercise_cells_of_the_notebooks():
    found = {(p.name, c.get("id")) for p in exercise_notebooks(NB_DIR)
             for c in exercise_cells(nbformat.read(p, as_version=4))}
    assert found == {(e.notebook, e.cell_id) for e in key.EXERCISES}
    assert key.notebooks() == sorted({p.name for p in exercise_notebooks(NB_DIR)})


def test_names_are_unique_per_notebook_and_follow_the_cells_order():
    for name in key.notebooks():
        exercises = key.for_notebook(name)
        names = [e.name for e in exercises]
        assert len(set(names)) == len(names), f"{name}: {names}"
        assert all(re.fullmatch(r"exercise_\d+", n) for n in names)
        nb = nbformat.read(NB_DIR / name, as_version=4)
        order = [c.get("id") for c in exercise_cells(nb)]
        assert [e.cell_id for e in exercises] == order, f"{name}: the key's order is not the notebook's"


@pytest.mark.parametrize("ex", key.EXERCISES, ids=lambda e: e.label)
def test_the_hidden_test_is_one_function_of_the_answer_variables(ex):
    tree = ast.parse(ex.test)
    (func,) = tree.body
    assert isinstance(func, ast.FunctionDef) and func.name == f"test_{ex.name}"
    params = {a.arg for a in func.args.args}
    assert set(ex.right) <= params, f"{ex.label}: the test does not read {set(ex.right) - params}"
    assert any(isinstance(n, ast.Assert) for n in ast.walk(func)), f"{ex.label}: a test without an assert"
    assert ex.tolerance and ex.points > 0
    for source in [*ex.right.values(), *(v for d in ex.equivalent for v in d.values()),
                   *(v for d, _ in ex.wrongs for v in d.values())]:
        ast.parse(source, mode="eval")


@pytest.mark.parametrize("ex", key.EXERCISES, ids=lambda e: e.label)
def test_the_notebook_holds_neither_the_solution_nor_the_hidden_test(ex):
    nb = nbformat.read(NB_DIR / ex.notebook, as_version=4)
    text = "\n".join(c.source for c in nb.cells)
    for var, value in ex.right.items():
        assert f"{var} = {value}" not in text, f"{ex.label}: the notebook holds the solution of {var}"
    assert f"def test_{ex.name}" not in text


def test_wrong_answers_differ_from_the_right_ones():
    for ex in key.EXERCISES:
        for values, message in ex.wrongs:
            assert any(ex.right[k] != v for k, v in values.items()), ex.label
            assert message, f"{ex.label}: a wrong answer without the message its check must print"
