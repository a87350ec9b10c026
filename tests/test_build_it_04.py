"""Notebook 04's "Build it" cell and its function exercise (issue 28).

The cell writes Section IV's least squares for the input row (the residuals ``A_m``, the
regressor ``B_m``, ``np.linalg.lstsq``) and steps ``PastInformationCorrection.update`` beside
it. Its functions are run here (only the cell's imports and ``def`` blocks) on three systems
the notebook does not show, against the package: exact, to 1e-8. Exercise 4's key: the
solution scores full marks on the hidden test, the stub zero with a message, and a function
that returns the notebook's own numbers scores zero.
"""

from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from nmpc_teach.correction import PastInformationCorrection
from key_for_tests import KEY

for_notebook = KEY.for_notebook
from nmpc_teach.examples import ge_li_lee_model
from nmpc_teach.examples.systems import small_strict_feedback
from nmpc_teach.studies.correction import known_mismatch_plant
from systems_for_tests import robot_like

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "04-past-information-correction.ipynb"
CELL = "build-it-ls"


def cell_source(cell_id=CELL):
    return checks.cell_source(NOTEBOOK, cell_id)


def definitions(source):
    """A namespace holding the cell's imports and functions (nothing else of it is run)."""
    return checks.definitions(source, CELL)


@pytest.fixture(scope="module")
def cell():
    return definitions(cell_source())


def _systems():
    """Three (model, plant with known constant corrections) pairs; not the notebook's."""
    rng = np.random.default_rng(4)
    out = [(ge_li_lee_model(), known_mismatch_plant(df2=-0.2, dg2=0.4, df1=0.03, dg1=0.1))]
    for model in (small_strict_feedback(), robot_like()):
        out.append((model, model.corrected(rng.uniform(-0.2, 0.2, model.m), rng.uniform(-0.2, 0.2, model.m))))
    return out


@pytest.mark.parametrize("index", range(3))
@pytest.mark.parametrize("Hh", (1, 2, 4))
def test_the_cells_least_squares_equals_the_package_update_by_update(cell, index, Hh):
    model, plant = _systems()[index]
    m = model.m
    rng = np.random.default_rng(10 * index + Hh)
    pic = PastInformationCorrection(model, Hh=Hh, gain_floor=None, gain_ceiling=None)
    xs, us, compared = [rng.uniform(-0.3, 0.3, m)], [], 0
    for k in range(10):
        pic.update(xs[-1], us[-1] if us else 0.0, k)
        if k >= Hh:
            X = cell["ls_input_row"](model, xs, us, Hh)
            applied = pic.history[-1]
            np.testing.assert_allclose(X, [applied["df"][m - 1], applied["dg"][m - 1]], rtol=1e-8, atol=1e-12)
            compared += 1
        us.append(float(rng.uniform(-0.5, 0.5)))
        xs.append(plant.step(xs[-1], us[-1]))
    assert compared == 10 - Hh
    if Hh >= 2:   # constant corrections and a moving input: the last row's truth, recovered
        true_df = plant.step(xs[-1], 0.0)[m - 1] - model.step(xs[-1], 0.0)[m - 1]
        true_dg = (plant.step(xs[-1], 1.0) - model.step(xs[-1], 1.0))[m - 1] - true_df
        np.testing.assert_allclose(X, [true_df, true_dg], atol=1e-8)


def test_the_window_is_the_newest_transitions_first(cell):
    model = ge_li_lee_model()
    xs = [np.array([0.1, 0.2]), np.array([0.3, -0.1]), np.array([0.0, 0.4])]
    A, B = cell["input_row_window"](model, xs, [0.5, -0.2], 2)
    assert B.tolist() == [[1.0, -0.2], [1.0, 0.5]]
    assert A[0] == pytest.approx(xs[2][1] - model.step(xs[1], -0.2)[1])


def test_the_cell_prints_one_comparison_line_at_round_off():
    import contextlib
    import io
    namespace = {"model": ge_li_lee_model(), "plant": known_mismatch_plant(df2=0.1, dg2=-0.3)}
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        exec(cell_source(), namespace)
    first, second = out.getvalue().splitlines()
    assert first.startswith("max |[Δf₂, Δg₂] (lstsq) − PastInformationCorrection.update| over 10 steps")
    assert float(first.rsplit("= ", 1)[1]) < 1e-12
    assert namespace["X"] == pytest.approx([0.1, -0.3], abs=1e-10)      # recovered
    assert all(len(line) <= 100 for line in (first, second))


# -- exercise 4: the key -----------------------------------------------------------------

(EXERCISE,) = [e for e in for_notebook(NOTEBOOK.name) if e.name == "exercise_4"]


def _function(source):
    namespace = {"np": np, "nt": nt}
    exec(source, namespace)
    return namespace["my_ls_correction"]


def _hidden(fn):
    namespace = {}
    exec(EXERCISE.test, namespace)
    namespace["test_exercise_4"](fn)


def test_the_solution_and_the_equivalent_score_full_marks():
    _hidden(_function(EXERCISE.right["my_ls_correction"]))
    for values in EXERCISE.equivalent:
        _hidden(_function(values["my_ls_correction"]))


def test_the_stub_scores_zero_with_a_message():
    stub = definitions(cell_source("ex4-ls-correction"))["my_ls_correction"]
    with pytest.raises(NotImplementedError):
        stub(None, [], [], 1)
    with pytest.raises(AssertionError, match="raises NotImplementedError: write it first"):
        _hidden(stub)


def test_the_wrong_functions_score_zero():
    for values, _ in EXERCISE.wrongs:
        with pytest.raises(AssertionError):
            _hidden(_function(values["my_ls_correction"]))


def test_a_function_returning_the_notebooks_own_numbers_scores_zero():
    namespace = {"model": ge_li_lee_model(), "plant": known_mismatch_plant(df2=0.1, dg2=-0.3)}
    exec(cell_source(), namespace)           # the notebook's run: xs, us
    solution = _function(EXERCISE.right["my_ls_correction"])
    own = {h: solution(namespace["model"], namespace["xs"], namespace["us"], h) for h in (1, 2)}

    def cheat(model, xs, us, Hh):           # passes the visible check: the notebook's numbers
        return own.get(Hh, own[2])

    with pytest.raises(AssertionError):
        _hidden(cheat)
