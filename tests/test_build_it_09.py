"""Notebook 09's "Build it" cell and its function exercise.

The Build-it cell (id ``a09b0002``) writes the stacking of eq. (5)-(6) for several inputs
and outputs: ``free_response`` (Ψ, the model's own step with the input held at u(k−1),
stacked time-major) and ``output_rows`` (``I_Hp ⊗ C``). Only its imports and function
definitions are executed here, on three systems the notebook does not show, against
:func:`nmpc_teach.predict` (Ψ, CΨ and CΩ to 1e-8: both are sums and products of the same
numbers).

Exercise 4 (``my_stack_weights``): the key's solution and its equivalent score full marks
on the hidden test, the stub scores zero with a message, and a function that returns the
notebook's own matrices (the ones its visible check compares with) scores zero.
"""

from pathlib import Path

import nbformat
import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from key_for_tests import KEY

for_notebook = KEY.for_notebook
from nmpc_teach.examples import aircraft as ac
from nmpc_teach.examples import quadruple_tank as qt

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "09-several-inputs-and-outputs.ipynb"
CELL = "a09b0002"


def cell_source(cell_id):
    return checks.cell_source(NOTEBOOK, cell_id)


def build_it_functions(source, name):
    """The imports and ``def`` blocks of a cell's source, executed."""
    return checks.definitions(source, name)


@pytest.fixture(scope="module")
def cell():
    return build_it_functions(cell_source(CELL), f"{NOTEBOOK.name}:{CELL}")


def _random_several_inputs(seed):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(5, 5))
    A *= 0.9 / np.max(np.abs(np.linalg.eigvals(A)))
    return nt.LinearModel(A, rng.normal(size=(5, 3)), rng.normal(size=(2, 5)))


SYSTEMS = {
    # the tank's other setting, its secant split, at levels away from the steady state
    "tank P-, secant split": (qt.quadruple_tank_model("P-", split="secant"),
                              np.array([9.0, 11.0, 3.0, 6.5]), np.array([2.5, 3.6]), 5, 3),
    # python-control's aircraft (5 states, 2 inputs, 4 outputs)
    "aircraft": (nt.LinearModel(ac.A, ac.B, ac.C), np.array([0.1, -0.2, 0.3, 0.0, 0.5]),
                 np.array([0.4, -1.0]), 6, 2),
    # a random plant with 3 inputs and 2 outputs
    "random 5 states, 3 inputs, 2 outputs": (_random_several_inputs(3), np.random.default_rng(4).normal(size=5),
                                             np.array([0.2, -0.1, 0.3]), 4, 4),
}


@pytest.mark.parametrize("name", SYSTEMS)
def test_the_cells_stacking_is_nt_predicts(cell, name):
    model, x, u_prev, Hp, Hu = SYSTEMS[name]
    pred = nt.predict(model, x, u_prev, Hp, Hu)
    Psi = cell["free_response"](model, x, u_prev, Hp)
    CI = cell["output_rows"](np.reshape(model.C, (model.ny, model.m)), Hp)
    assert Psi.shape == pred.Psi.shape == (model.m * Hp,)
    assert CI.shape == (model.ny * Hp, model.m * Hp)
    scale = max(1.0, np.abs(pred.Psi).max())
    assert np.abs(Psi - pred.Psi).max() < 1e-8 * scale
    assert np.abs(CI @ Psi - pred.CPsi).max() < 1e-8 * scale
    assert np.abs(CI @ pred.Omega - pred.COmega).max() < 1e-8 * max(1.0, np.abs(pred.COmega).max())


def test_the_cell_shows_the_shapes_from_nt_predict():
    source = cell_source(CELL)
    assert "nt.predict(" in source and "np.kron(np.eye(Hp), C)" in source
    for block in ("pred.Psi.shape", "pred.Omega.shape", "pred.COmega.shape", "small.Qm.shape",
                  "small.Rm.shape"):
        assert block in source, block


# -- exercise 4 --------------------------------------------------------------------------

EXERCISE = next(e for e in for_notebook(NOTEBOOK.name) if e.name == "exercise_4")


def hidden_test():
    namespace = {}
    exec(EXERCISE.test, namespace)
    return namespace["test_exercise_4"]


def function(source, name="my_stack_weights"):
    namespace = {"np": np}
    exec(source, namespace)
    return namespace[name]


def test_the_solution_and_its_equivalent_score_full_marks():
    hidden_test()(function(EXERCISE.right["my_stack_weights"]))
    for values in EXERCISE.equivalent:
        hidden_test()(function(values["my_stack_weights"]))


def test_the_stub_scores_zero_with_a_message():
    nb = nbformat.read(NOTEBOOK, as_version=4)
    (source,) = [c.source for c in nb.cells if c.get("id") == EXERCISE.cell_id]
    stub = build_it_functions(source, "stub")["my_stack_weights"]
    with pytest.raises(AssertionError, match="raises NotImplementedError: write it first"):
        hidden_test()(stub)


def test_wrong_functions_score_zero():
    for values, _ in EXERCISE.wrongs:
        with pytest.raises(AssertionError):
            hidden_test()(function(values["my_stack_weights"]))


def test_a_function_returning_the_notebooks_own_matrices_scores_zero():
    # the three matrices the visible check compares with, as a cheat would copy them
    small = qt.quadruple_tank_settings(Hp=3, Hu=2, Q=[1.0, 2.0], R=[0.1, 0.3])
    R_step = [[0.1, 0.02], [0.02, 0.3]]
    copied = {(2, 3): small.Qm, (2, 2): small.replace(R=R_step).Rm,
              (2, 4): small.replace(Hp=4, Q=0.5).Qm}

    def cheat(W, channels, H):
        return copied.get((channels, H), np.eye(channels * H))

    # it passes the notebook's visible check...
    from nmpc_teach.exercises import matches
    assert matches(cheat([1.0, 2.0], 2, 3), small.Qm) and matches(cheat(0.5, 2, 4), 0.5 * np.eye(8))
    # ...and fails the hidden systems
    with pytest.raises(AssertionError):
        hidden_test()(cheat)
