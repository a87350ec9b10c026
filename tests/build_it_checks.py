"""What every tests/test_build_it_NN.py asks of its notebook: a cell's source by id, the cell's
imports and ``def`` blocks executed alone (nothing else of the cell runs), a key's function
answer as a function, and the autograder's hidden test run on a function."""

import ast

import nbformat
import numpy as np

import nmpc_teach as nt


def cell_source(notebook, cell_id):
    """The source of the cell ``cell_id`` of the notebook at ``notebook`` (exactly one)."""
    (source,) = [c.source for c in nbformat.read(notebook, as_version=4).cells if c.get("id") == cell_id]
    return source


def definitions(source, label, **namespace):
    """A namespace holding the imports and ``def`` blocks of ``source``, executed (with ``np``
    and ``nt`` predefined, and ``namespace`` added)."""
    tree = ast.parse(source)
    kept = [n for n in tree.body if isinstance(n, (ast.Import, ast.ImportFrom, ast.FunctionDef))]
    namespace = {"np": np, "nt": nt, **namespace}
    exec(compile(ast.Module(body=kept, type_ignores=[]), label, "exec"), namespace)
    return namespace


def function(source, name):
    """The function ``name`` defined by ``source`` (a key's answer, a stub), with ``np``, ``nt``."""
    namespace = {"np": np, "nt": nt}
    exec(source, namespace)
    return namespace[name]


def grade(notebook_name, exercise, fn, name):
    """The autograder's hidden test of ``exercise`` (otter's own test file) on ``fn`` given as
    ``name``: ``(score, possible, messages)``."""
    from otter.test_files import ExceptionTestFile
    from test_exercises import hidden_tests

    test = ExceptionTestFile.from_file(hidden_tests(notebook_name)[exercise.name])
    test.run({name: fn})
    return test.score, test.possible, [r.message or "" for r in test.test_case_results]
