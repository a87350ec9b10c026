"""Notebook 03's "build it" cell and its function exercise (issue 28).

The build-it cell (id ``build-it-03``) writes Section III with numpy and the model's ``step``
and ``jacobian``: the stacked outputs (12) and their Jacobian by the chain rule, the Newton
step (13) as a least-squares solve, iterated, then the forward run to x̂(k). Its functions,
run here without the rest of the notebook, must give ``NewtonObserver``'s estimates to 1e-8
on three systems, windows and settings the cell does not use (N = m and N > m).

Exercise 4 asks for ``my_newton_step``. Its hidden test (the key's source, run through the
autograder's own test file) gives the key's solution and its equivalent full marks, the stub
zero with a message, and zero to a function that returns the steps of this notebook's windows
(it passes the visible check, so it cannot be one of the key's ``wrongs``).
"""

import ast
from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from key_for_tests import EXERCISES
from nmpc_teach.studies.observer import open_loop_run
from systems_for_tests import model15, random_linear, robot_like

NB = Path(__file__).resolve().parents[1] / "notebooks" / "03-newton-observer.ipynb"
NAME = NB.name
EXERCISE = next(e for e in EXERCISES if e.notebook == NAME and e.cell_id == "ex4-my-newton-step")


def cell_source(cell_id):
    """The source of the notebook's cell ``cell_id``."""
    return checks.cell_source(NB, cell_id)


def definitions(cell_id, **namespace):
    """The imports and ``def`` blocks of a cell, executed (nothing else of the cell runs)."""
    return checks.definitions(cell_source(cell_id), cell_id, **namespace)


function = checks.function


def grade(fn, name="my_newton_step"):
    """The autograder's hidden test of exercise 4 on ``fn``: ``(score, possible, messages)``."""
    return checks.grade(NAME, EXERCISE, fn, name)


def window(model, x, inputs):
    """The outputs y(k-N+1) .. y(k) of the model run from x over the inputs."""
    Y = [model.output(x)]
    for u in inputs:
        x = model.step(x, u)
        Y.append(model.output(x))
    return np.array(Y, dtype=float), x


# ---------------------------------------------------------------------------------- build it

CASES = [  # (model, N, iterations, x(k-N+1), guess): none of them is the notebook's
    (random_linear(3, m=3), 3, 1, np.array([0.4, -1.0, 0.3]), 0.1),
    (robot_like(ts=0.05), 6, 4, np.array([0.5, 0.2, 0.4, -0.1]), 0.1),
    (model15(), 2, 6, np.array([0.3, 0.5]), 0.2),
    (model15(), 4, 6, np.array([-0.2, 0.4]), 0.0),
]


@pytest.mark.parametrize("model, N, iterations, x, guess", CASES, ids=lambda v: getattr(v, "name", None))
def test_the_cells_newton_iteration_is_the_observers(model, N, iterations, x, guess):
    ns = definitions("build-it-03")
    inputs = np.random.default_rng(N).uniform(-0.5, 0.5, N - 1)
    Y, x_now = window(model, x, inputs)
    obs = nt.NewtonObserver(model, N=N, iterations=iterations, initial_guess=guess)
    x0_pkg, record, states = obs.solve(Y, inputs, np.full(model.m, guess), return_states=True)
    xhat = ns["newton_estimate"](model, Y, inputs, np.full(model.m, guess), iterations)
    np.testing.assert_allclose(xhat, states[-1], rtol=1e-8, atol=1e-10)
    H, J = ns["stacked_outputs"](model, x, inputs)
    np.testing.assert_allclose(H, obs.H(x, inputs), rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(J, obs.jacobian_H(x, inputs), rtol=1e-8, atol=1e-12)
    step = ns["newton_step"](model, Y, inputs, np.full(model.m, guess))
    one = nt.NewtonObserver(model, N=N, iterations=1).solve(Y, inputs, np.full(model.m, guess))[0]
    np.testing.assert_allclose(step, one, rtol=1e-8, atol=1e-10)


def test_the_cells_estimate_recovers_the_state_of_a_linear_system_in_one_step():
    ns = definitions("build-it-03")
    model, x = random_linear(5, m=3), np.array([1.0, -2.0, 0.5])
    inputs = np.array([0.3, -0.1, 0.2, 0.0])
    Y, x_now = window(model, x, inputs)
    np.testing.assert_allclose(ns["newton_estimate"](model, Y, inputs, np.zeros(3), 1), x_now, atol=1e-8)


def test_the_cell_writes_the_iteration_itself_and_prints_one_line():
    source = cell_source("build-it-03")
    tree = ast.parse(source)
    defs = [n for n in tree.body if isinstance(n, ast.FunctionDef)]
    assert [d.name for d in defs] == ["stacked_outputs", "newton_step", "newton_estimate"]
    body = "\n".join(ast.get_source_segment(source, d) for d in defs)
    assert "nt." not in body and "Observer" not in body and "np.linalg.lstsq" in body
    assert source.count("print(") == 1 and "nt.NewtonObserver" in source


# ---------------------------------------------------------------------------------- exercise 4

def test_the_solution_and_the_equivalent_answer_score_full_marks():
    for answer in (EXERCISE.right, *EXERCISE.equivalent):
        score, possible, messages = grade(function(answer["my_newton_step"], "my_newton_step"))
        assert score == possible > 0, messages


def test_the_stub_scores_zero_and_says_to_write_it():
    stub = function(cell_source(EXERCISE.cell_id), "my_newton_step")
    score, possible, messages = grade(stub)
    assert score == 0 < possible
    assert any("my_newton_step raises NotImplementedError: write it first" in m for m in messages), messages


def test_a_function_that_returns_the_notebooks_steps_scores_zero():
    """The cheat returns the steps of the visible check's three windows (the small system with
    N = 3 and 5, the robot with N = 4, from 0.1), so the visible check passes; the hidden
    windows fail it."""
    stored = {}
    for system, N in (("small", 3), ("small", 5), ("robot", 4)):
        mdl, _, ys, us = open_loop_run(system, steps=30)
        Y, U, guess = ys[30 - N:], us[30 - N:29], np.full(mdl.m, 0.1)
        stored[(mdl.m, N)] = nt.NewtonObserver(mdl, N=N, iterations=1).solve(Y, U, guess)[0]

    def cheat(model, Y, inputs, x0):
        return stored.get((model.m, len(Y)), np.full(model.m, 0.1))

    for system, N in (("small", 3), ("small", 5), ("robot", 4)):    # what the visible check sees
        mdl, _, ys, us = open_loop_run(system, steps=30)
        Y, U, guess = ys[30 - N:], us[30 - N:29], np.full(mdl.m, 0.1)
        assert np.array_equal(cheat(mdl, Y, U, guess),
                              nt.NewtonObserver(mdl, N=N, iterations=1).solve(Y, U, guess)[0])
    score, possible, messages = grade(cheat)
    assert score == 0 < possible and any("is wrong on" in m for m in messages), messages


def test_the_hidden_test_uses_systems_the_notebook_never_shows():
    assert "default_rng(2026)" in EXERCISE.test and "open_loop_run" not in EXERCISE.test
    assert "small_strict_feedback" not in EXERCISE.test and "robot" not in EXERCISE.test
    assert "def test_exercise_4(my_newton_step):" in EXERCISE.test
