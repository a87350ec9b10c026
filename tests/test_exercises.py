"""The notebooks' exercises answer: right and equivalent answers pass, wrong ones get a message.

The answers live in the instructors' key ``instructors/key.py`` (the one source the autograder
is built from; not importable from the package). The notebook run of ``tests/test_notebook_outputs.py`` (one run per notebook, fast
mode) executes every stored cell as stored (the exercise cells with their answers ``None``:
what a student's Run All shows, and what the site shows), then, after the last stored cell,
for every exercise one cell with the right answer, one per equivalent and one per wrong
answer, each followed by the hidden test of its otter-grader autograder on that namespace.
It asserts with :func:`verdicts`: each stored exercise cell prints nothing and raises
nothing; the visible check prints ``check: True`` for the right and equivalent answers and
``check: False`` with the key's message for each wrong one, never an exception; the hidden
test passes for the right and equivalent answers and fails for each wrong one.

An answer checked after the last stored cell is checked as it would be in place: no later
stored cell rebinds a name the exercise cell or its hidden test reads
(:func:`test_no_later_cell_rebinds_what_an_exercise_reads`).

The tests in this file need no kernel: that the key covers every exercise cell, that each
stored cell leaves its answers at ``None``, and the helpers themselves.
"""

import ast
import builtins
import functools
import re
import tempfile
import zipfile
from pathlib import Path

import nbformat
import pytest

from nmpc_teach.exercises import FAILED, PASSED
from nmpc_teach.coursework import autograder
from nmpc_teach.coursework.keyfile import Exercise

from key_for_tests import EXERCISES, KEY

NB_DIR = Path(__file__).resolve().parents[1] / "notebooks"
NOTEBOOKS = sorted(NB_DIR.glob("[0-9][0-9]-*.ipynb"))
HIDDEN = "hidden test "


def inject(source, values):
    """``source`` with the line ``name = ...`` of every ``name`` in ``values`` set to its value;
    a value that is a whole function (``def name(...):``) replaces the stub's ``def`` block.

    Raises
    ------
    ValueError
        When a name has no such line (or block), or more than one.
    """
    for name, value in values.items():
        if autograder.is_function_answer(value):
            start, end = autograder.function_block(source, name)
            source = source[:start] + value.strip() + source[end:]
            continue
        pattern = re.compile(rf"^{re.escape(name)} = .*$", re.MULTILINE)
        found = pattern.findall(source)
        if len(found) != 1:
            raise ValueError(f"{len(found)} lines assign {name!r} in the cell (need exactly 1)")
        source = pattern.sub(lambda _: f"{name} = {value}", source)
    return source


def stdout(cell):
    """Everything the cell printed (stdout and plain-text results)."""
    parts = []
    for out in cell.get("outputs", []):
        if out.output_type == "stream" and out.name == "stdout":
            parts.append(out.text)
        elif out.output_type in ("execute_result", "display_data"):
            parts.append(str(out.get("data", {}).get("text/plain", "")))
    return "".join(parts)


def errors(cell):
    """The names of the exceptions raised in the cell."""
    return [out.ename for out in cell.get("outputs", []) if out.output_type == "error"]


def shown_label(ex):
    """``exercise_2`` -> ``Exercise 2``: the label the notebook's check prints."""
    return ex.name.replace("_", " ").capitalize()


def _flat(text):
    """``text`` with every run of white space one space (the check wraps long verdicts)."""
    return " ".join(text.split())


def check_passed(ex, cell, what="the right answer"):
    """Did the cell run without an error and print its pass line? Returns a problem or None."""
    if errors(cell):
        return f"{ex.label}: {what} raised {errors(cell)}"
    if f"{PASSED} — {shown_label(ex)} is right" not in _flat(stdout(cell)):
        return f"{ex.label}: {what} did not print {PASSED!r}; got {stdout(cell)!r}"
    return None


def check_failed(ex, cell, message):
    """Did the check reject the wrong answer with ``message``, without an exception?"""
    if errors(cell):
        return f"{ex.label}: a wrong answer raised {errors(cell)} (it must print what is off)"
    if f"{FAILED} — {shown_label(ex)}: " not in _flat(stdout(cell)) or _flat(message) not in _flat(stdout(cell)):
        return f"{ex.label}: a wrong answer must print {FAILED!r} and {message!r}; got {stdout(cell)!r}"
    return None


def hidden_verdict(ex, cell, expect_pass, what):
    """Did the hidden test (the autograder's test file run in the kernel) give the expected verdict?"""
    match = re.search(rf"{HIDDEN}{ex.name}: ([\d.]+) / ([\d.]+)", stdout(cell))
    if errors(cell) or not match:
        return f"{ex.label}: the hidden test did not run on {what}: {errors(cell)} {stdout(cell)!r}"
    full = float(match.group(1)) == float(match.group(2)) > 0
    if full != expect_pass:
        return f"{ex.label}: the hidden test {'rejected' if expect_pass else 'accepted'} {what}"
    return None


@functools.lru_cache(maxsize=None)
def hidden_tests(name):
    """The autograder's test files of notebook ``name`` (``otter assign`` into a temporary folder)."""
    out = Path(tempfile.mkdtemp(prefix="nmpc-assign-"))
    made = autograder.assign(NB_DIR / name, out, KEY)
    with zipfile.ZipFile(made["autograder"]) as z:
        z.extractall(out / "unzipped")
    return {p.stem: str(p) for p in (out / "unzipped" / "tests").glob("*.py")}


def _hidden_cell(ex, path):
    return nbformat.v4.new_code_cell(
        "from otter.test_files import ExceptionTestFile as _OtterTest\n"
        f"_t = _OtterTest.from_file({path!r}); _t.run(globals())\n"
        f"print('{HIDDEN}{ex.name}: %g / %g' % (_t.score, _t.possible))")


def prepare(nb, name):
    """Append to ``nb``, after its last stored cell, every exercise's right answer, then its
    equivalent and wrong answers, each followed by its hidden test; the stored cells (the
    exercise cells with their answers ``None``) stay as they are.

    Returns
    -------
    list of tuple
        ``(kind, exercise, variant, answer cell index, hidden test cell index or None)``,
        kind ``"stored"`` (the exercise cell in place, no hidden test), ``"right"``,
        ``"equivalent"`` or ``"wrong"`` (variant: the values put in, or for a wrong answer the
        message its check must print).
    """
    index = {c.get("id"): i for i, c in enumerate(nb.cells)}
    tests = hidden_tests(name)
    exercises = [e for e in EXERCISES if e.notebook == name]
    stored = {ex.name: nb.cells[index[ex.cell_id]].source for ex in exercises}
    appended = [("stored", ex, None, index[ex.cell_id], None) for ex in exercises]

    def add(cell):
        nb.cells.append(cell)
        return len(nb.cells) - 1

    def answer(ex, values):
        return add(nbformat.v4.new_code_cell(inject(stored[ex.name], {**ex.right, **values})))

    for ex in exercises:
        i = answer(ex, {})
        appended.append(("right", ex, None, i, add(_hidden_cell(ex, tests[ex.name]))))
    for ex in exercises:
        for values in ex.equivalent:
            i = answer(ex, values)
            appended.append(("equivalent", ex, values, i, add(_hidden_cell(ex, tests[ex.name]))))
        for values, message in ex.wrongs:
            i = answer(ex, values)
            appended.append(("wrong", ex, message, i, add(_hidden_cell(ex, tests[ex.name]))))
    return appended


def verdicts(nb, appended):
    """All problems of an executed :func:`prepare`-d notebook's exercise checks and hidden tests."""
    found = []
    for kind, ex, variant, i, h in appended:
        if kind == "stored":
            if errors(nb.cells[i]) or "check:" in stdout(nb.cells[i]):
                found.append(f"{ex.label}: the stored cell (answers None) printed "
                             f"{stdout(nb.cells[i])!r} {errors(nb.cells[i])} (it must wait for an answer)")
        elif kind == "right":
            found.append(check_passed(ex, nb.cells[i]))
            found.append(hidden_verdict(ex, nb.cells[h], True, "the right answer"))
        elif kind == "equivalent":
            found.append(check_passed(ex, nb.cells[i], f"the equivalent answer {variant}"))
            found.append(hidden_verdict(ex, nb.cells[h], True, f"the equivalent answer {variant}"))
        else:
            found.append(check_failed(ex, nb.cells[i], variant))
            found.append(hidden_verdict(ex, nb.cells[h], False, f"a wrong answer ({variant})"))
    return [p for p in found if p]


# ------------------------------------------------------------------ tests without a kernel

@pytest.mark.parametrize("path", NOTEBOOKS, ids=lambda p: p.name)
def test_every_exercise_cell_has_answers(path):
    nb = nbformat.read(path, as_version=4)
    stored = [c.get("id") for c in autograder.exercise_cells(nb)]
    listed = [e.cell_id for e in EXERCISES if e.notebook == path.name]
    assert sorted(stored) == sorted(listed), f"{path.name}: exercise cells {stored}, key {listed}"


def test_every_listed_notebook_exists():
    assert {e.notebook for e in EXERCISES} <= {p.name for p in NOTEBOOKS}
    assert {p.name for p in NOTEBOOKS} <= {e.notebook for e in EXERCISES}, "a notebook without exercise checks"


@pytest.mark.parametrize("ex", EXERCISES, ids=lambda e: e.label)
def test_stored_cell_leaves_the_answers_open_and_uses_the_check_helper(ex):
    nb = nbformat.read(NB_DIR / ex.notebook, as_version=4)
    (cell,) = [c for c in nb.cells if c.get("id") == ex.cell_id]
    for name, value in ex.right.items():
        if autograder.is_function_answer(value):     # a stub that raises until it is written
            start, end = autograder.function_block(cell.source, name)
            assert "raise NotImplementedError" in cell.source[start:end], f"{ex.label}: stub {name}"
            assert re.match(rf"def {re.escape(name)}\(", value.strip()), f"{ex.label}: answer {name}"
            continue
        (line,) = re.findall(rf"^{re.escape(name)} = .*$", cell.source, re.MULTILINE)
        assert re.match(rf"{re.escape(name)} = None\b", line), f"{ex.label}: stored {line!r} (must be None)"
    assert re.search(rf'check(_function)?\(\s*"{shown_label(ex)}"', cell.source), \
        f"{ex.label}: the cell does not end in check(...) or check_function(...)"
    assert "assert " not in cell.source, f"{ex.label}: a bare assert answers with a traceback"
    for values in ex.equivalent + tuple(w for w, _ in ex.wrongs):
        assert set(values) <= set(ex.right) and values, f"{ex.label}: an answer names unknown variables"
    assert ex.equivalent and ex.wrongs, f"{ex.label}: needs an equivalent and a wrong answer"


def test_inject_replaces_a_stub_function_by_the_answer_and_keeps_the_rest():
    src = ("# write it\ndef my_f(x):\n    # a hint\n\n    raise NotImplementedError('write my_f')\n\n\n"
           "if True:\n    print(my_f(2))")
    got = inject(src, {"my_f": "def my_f(x):\n    return 2 * x\n"})
    assert got == "# write it\ndef my_f(x):\n    return 2 * x\n\n\nif True:\n    print(my_f(2))"
    namespace = {}
    exec(got, namespace)
    assert namespace["my_f"](3) == 6
    with pytest.raises(ValueError, match="0 top-level 'def my_g"):
        inject(src, {"my_g": "def my_g():\n    pass"})


def test_the_master_notebook_keeps_the_stub_for_the_student_and_the_function_as_solution():
    src = "def my_f(x):\n    raise NotImplementedError('write my_f')\n\nprint(1)"
    ex = Exercise("01-x.ipynb", "i", "exercise_1", {"my_f": "def my_f(x):\n    return 2 * x"}, (), (), "", "")
    from otter.assign.solutions import replace_solutions
    master = autograder._answered(src, ex)
    namespace = {}
    exec(master, namespace)                        # the master (solutions) version runs the answer
    assert namespace["my_f"](3) == 6
    student = "\n".join(replace_solutions(master.split("\n"), "python"))
    assert student == src                          # the student version is the stub again
    with pytest.raises(ValueError, match="triple quotes"):
        autograder._answered('def my_f(x):\n    """doc"""\n    raise NotImplementedError', ex)


def test_inject_replaces_exactly_one_line():
    src = "my_x = None   # a comment\nif my_x is not None:\n    print(my_x)"
    assert inject(src, {"my_x": "3"}).splitlines()[0] == "my_x = 3"
    assert inject(src, {"my_x": "3"}).splitlines()[1:] == src.splitlines()[1:]
    with pytest.raises(ValueError, match="0 lines assign 'my_y'"):
        inject(src, {"my_y": "1"})
    with pytest.raises(ValueError, match="2 lines"):
        inject(src + "\nmy_x = 2", {"my_x": "1"})


def _cell(text="", ename=None):
    outputs = [nbformat.v4.new_output("stream", name="stdout", text=text)]
    if ename:
        outputs.append(nbformat.v4.new_output("error", ename=ename, evalue="", traceback=[]))
    return nbformat.v4.new_code_cell("", outputs=outputs)


def test_verdicts_reject_a_crash_a_silent_cell_and_a_wrong_message():
    ex = Exercise("x", "i", "exercise_1", {"a": "1"}, ({"a": "1.0"},), (({"a": "2"}, "too big"),), "", "")
    assert check_passed(ex, _cell("check: True — Exercise 1 is right\n")) is None
    assert check_passed(ex, _cell("check: False — Exercise 1: too big\n"))
    assert check_passed(ex, _cell("check: True — Exercise 1 is right\n", "NameError"))
    assert check_passed(ex, _cell(""))
    assert check_failed(ex, _cell("check: False — Exercise 1: too big\n"), "too big") is None
    assert check_failed(ex, _cell("check: False — Exercise 1: too small\n"), "too big")
    assert check_failed(ex, _cell("check: False — Exercise 1: too big\n", "TypeError"), "too big")
    assert check_failed(ex, _cell(""), "too big")
    assert hidden_verdict(ex, _cell(f"{HIDDEN}exercise_1: 1 / 1\n"), True, "it") is None
    assert hidden_verdict(ex, _cell(f"{HIDDEN}exercise_1: 0 / 1\n"), False, "it") is None
    assert hidden_verdict(ex, _cell(f"{HIDDEN}exercise_1: 0 / 1\n"), True, "it")
    assert hidden_verdict(ex, _cell(f"{HIDDEN}exercise_1: 1 / 1\n"), False, "it")
    assert hidden_verdict(ex, _cell(""), True, "it")


def _tree(source):
    from IPython.core.inputtransformer2 import TransformerManager
    return ast.parse(TransformerManager().transform_cell(source))


def _bound(tree):
    """The names a cell binds: assignments, deletions, definitions, imports."""
    names = set()
    for node in ast.walk(tree):
        if isinstance(node, ast.Name) and isinstance(node.ctx, (ast.Store, ast.Del)):
            names.add(node.id)
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)):
            names.add(node.name)
        elif isinstance(node, (ast.Import, ast.ImportFrom)):
            names.update((a.asname or a.name).split(".")[0] for a in node.names)
    return names


def reads(ex, source):
    """The names of the notebook's namespace the exercise cell ``source`` and its hidden
    test read (not the ones the cell binds itself, not builtins)."""
    tree = _tree(source)
    loaded = {n.id for n in ast.walk(tree) if isinstance(n, ast.Name) and isinstance(n.ctx, ast.Load)}
    (test,) = [n for n in ast.parse(ex.test).body if isinstance(n, ast.FunctionDef)]
    return ((loaded - _bound(tree)) | {a.arg for a in test.args.args}) - set(dir(builtins))


@pytest.mark.parametrize("ex", EXERCISES, ids=lambda e: e.label)
def test_no_later_cell_rebinds_what_an_exercise_reads(ex):
    """The suite checks each answer after the last stored cell (one notebook run serves the
    site too); that is the check in place only while no later cell rebinds a name it reads."""
    nb = nbformat.read(NB_DIR / ex.notebook, as_version=4)
    (i,) = [j for j, c in enumerate(nb.cells) if c.get("id") == ex.cell_id]
    later = set().union(*(_bound(_tree(c.source)) for c in nb.cells[i + 1:] if c.cell_type == "code"))
    clash = reads(ex, nb.cells[i].source) & later
    assert not clash, f"{ex.label}: later cells rebind {sorted(clash)}, which the exercise reads"


def test_the_rebinding_check_sees_a_rebound_name():
    ex = Exercise("x", "i", "exercise_1", {"a": "1"}, (), (), "def test_exercise_1(a, model):\n    pass\n", "")
    source = "from nmpc_teach.exercises import check\na = None\nif a is not None:\n    check('Exercise 1', lambda: a == x0)"
    assert reads(ex, source) == {"a", "model", "x0"}
    assert _bound(_tree("x0 = 2\ndef model(): pass\nimport numpy.linalg as la")) >= {"x0", "model", "la"}


def test_prepare_keeps_the_stored_cells_and_appends_every_answer():
    name = "01-predictor.ipynb"
    nb = nbformat.read(NB_DIR / name, as_version=4)
    stored = [c.source for c in nb.cells]
    appended = prepare(nb, name)
    assert [c.source for c in nb.cells[:len(stored)]] == stored
    exercises = [e for e in EXERCISES if e.notebook == name]
    for ex in exercises:
        kinds = [k for k, e, *_ in appended if e is ex]
        assert kinds.count("stored") == kinds.count("right") == 1, kinds
        assert kinds.count("equivalent") == len(ex.equivalent) and kinds.count("wrong") == len(ex.wrongs)
    for kind, ex, _, i, h in appended:
        assert (i < len(stored)) == (kind == "stored") and (h is None) == (kind == "stored")
        if kind != "stored":
            assert nb.cells[h].source.count(f"{HIDDEN}{ex.name}") == 1 and h == i + 1
