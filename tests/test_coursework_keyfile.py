"""The answer key: out of the package, complete, consistent with the notebooks, its hidden tests
well formed and reading only the declared answers; the loader's messages."""

import ast
import re
from pathlib import Path

import nbformat
import pytest

from nmpc_teach.coursework import keyfile
from nmpc_teach.coursework.autograder import exercise_cells, exercise_notebooks, is_function_answer

from key_for_tests import KEY as key, KEY_PATH, ROOT

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"


def test_the_key_covers_exactly_the_exercise_cells_of_the_notebooks():
    found = {(p.name, c.get("id")) for p in exercise_notebooks(NB_DIR)
             for c in exercise_cells(nbformat.read(p, as_version=4))}
    assert found == {(e.notebook, e.cell_id) for e in key.exercises}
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


@pytest.mark.parametrize("ex", key.exercises, ids=lambda e: e.label)
def test_the_hidden_test_is_one_function_of_the_answer_variables(ex):
    tree = ast.parse(ex.test)
    (func,) = tree.body
    assert isinstance(func, ast.FunctionDef) and func.name == f"test_{ex.name}"
    params = {a.arg for a in func.args.args}
    assert set(ex.right) <= params, f"{ex.label}: the test does not read {set(ex.right) - params}"
    assert params == set(ex.right), f"{ex.label}: the hidden test reads {sorted(params - set(ex.right))} " \
        "from the student's kernel: it must read only the answers and rebuild the rest itself"
    assert not (func.args.defaults or func.args.kwonlyargs or func.args.vararg or func.args.kwarg)
    assert any(isinstance(n, ast.Assert) for n in ast.walk(func)), f"{ex.label}: a test without an assert"
    assert ex.tolerance and ex.points > 0
    for source in [*ex.right.values(), *(v for d in ex.equivalent for v in d.values()),
                   *(v for d, _ in ex.wrongs for v in d.values())]:
        ast.parse(source, mode="exec" if is_function_answer(source) else "eval")   # a def, or a value


@pytest.mark.parametrize("ex", key.exercises, ids=lambda e: e.label)
def test_the_notebook_holds_neither_the_solution_nor_the_hidden_test(ex):
    nb = nbformat.read(NB_DIR / ex.notebook, as_version=4)
    text = "\n".join(c.source for c in nb.cells)
    for var, value in ex.right.items():
        assert f"{var} = {value}" not in text, f"{ex.label}: the notebook holds the solution of {var}"
    assert f"def test_{ex.name}" not in text


def test_wrong_answers_differ_from_the_right_ones():
    for ex in key.exercises:
        for values, message in ex.wrongs:
            assert any(ex.right[k] != v for k, v in values.items()), ex.label
            assert message, f"{ex.label}: a wrong answer without the message its check must print"


def test_the_key_is_not_in_the_package_nor_in_the_docs():
    import importlib.util
    import nmpc_teach
    assert importlib.util.find_spec("nmpc_teach.coursework.key") is None
    pkg = Path(nmpc_teach.__file__).resolve().parent
    sources = {p: p.read_text() for p in [*pkg.rglob("*.py"), *(ROOT / "docs").rglob("*.md"),
                                          *(ROOT / "docs").rglob("*.py")] if "_build" not in p.parts}
    for ex in key.exercises:
        asserts = [line.strip() for line in ex.test.splitlines() if line.strip().startswith("assert ")]
        for path, text in sources.items():
            assert not [a for a in asserts if a in text], f"{ex.label}: its hidden test is in {path}"
            for var, value in ex.right.items():
                assert f"{var} = {value.strip()}" not in text, f"{ex.label}: its solution is in {path}"


def test_the_loader_says_what_it_needs(tmp_path, monkeypatch):
    monkeypatch.delenv(keyfile.KEY_ENV, raising=False)
    with pytest.raises(keyfile.KeyProblem, match="needs the answer key: --key PATH"):
        keyfile.load()
    with pytest.raises(keyfile.KeyProblem, match="was not found"):
        keyfile.load(tmp_path / "nope.py")
    (tmp_path / "key.py").write_text("EXERCISES = [1]\n")
    with pytest.raises(keyfile.KeyProblem, match="defines no list EXERCISES of Exercise"):
        keyfile.load(tmp_path)
    (tmp_path / "key.py").write_text("raise RuntimeError('broken')\n")
    with pytest.raises(keyfile.KeyProblem, match="does not load: RuntimeError: broken"):
        keyfile.load(tmp_path / "key.py")
    monkeypatch.setenv(keyfile.KEY_ENV, str(KEY_PATH))
    loaded = keyfile.load()
    assert loaded.path == KEY_PATH and loaded.notebooks_folder == ROOT / "notebooks"
    assert loaded.by_stem("01-predictor") == "01-predictor.ipynb" and loaded.by_stem("99-x") is None


def test_the_variant_seed_is_written_into_the_hidden_test():
    ex = keyfile.Exercise("x.ipynb", "i", "exercise_1", {"my_a": "1"}, (), (),
                          "def test_exercise_1(my_a):\n    assert drawn('x', 'exercise_1', VARIANT_SEED) == {}", "t")
    assert "VARIANT_SEED" not in ex.hidden_test(7) and "'exercise_1', 7)" in ex.hidden_test(7)
    assert "'exercise_1', None)" in ex.hidden_test()
