"""Notebook 10's "Build it" cells and its function exercise.

The Build-it cells write one EKF sample (``ekf_predict``, ``ekf_correct``; cell ``a10b0002``)
and the output-disturbance (DMC) update (``dmc_update``; cell ``a10b0004``) in numpy. Only
their imports and function definitions are executed here, on three systems each that the
notebook does not show, fed the same outputs and inputs as the package's
:class:`~nmpc_teach.ExtendedKalmanFilter` and ``DisturbanceEstimator(kind="output")``:
estimates (and covariances) agree to 1e-8 (both are the same arithmetic, to round-off).

Exercise 4 (``my_offset_free_update``): the key's solution and its equivalent score full
marks on the hidden test, the stub scores zero with a message, the key's wrong functions
score zero, and a function that returns the notebook's own estimates (those its visible
check compares with) scores zero.
"""

from pathlib import Path

import numpy as np
import pytest

import build_it_checks as checks
import nmpc_teach as nt
from key_for_tests import KEY

for_notebook = KEY.for_notebook
from nmpc_teach.examples import ge_li_lee_model
from nmpc_teach.examples.robot import flexible_joint_robot

NOTEBOOK = Path(__file__).resolve().parents[1] / "notebooks" / "10-textbook-alternatives.ipynb"
EKF_CELL, DMC_CELL = "a10b0002", "a10b0004"


def cell_source(cell_id):
    return checks.cell_source(NOTEBOOK, cell_id)


def functions_of(source, name):
    """The imports and ``def`` blocks of a cell's source, executed."""
    return checks.definitions(source, name)


@pytest.fixture(scope="module")
def cells():
    return {**functions_of(cell_source(EKF_CELL), "ekf"), **functions_of(cell_source(DMC_CELL), "dmc")}


def _random_linear(seed, m=3):
    rng = np.random.default_rng(seed)
    A = rng.normal(size=(m, m))
    A *= 0.95 / np.max(np.abs(np.linalg.eigvals(A)))
    return nt.LinearModel(A, rng.normal(size=m), rng.normal(size=m))


def _record(model, steps, seed, noise=1e-2):
    """Outputs and inputs of the model driven open loop by a random input, with output noise."""
    rng = np.random.default_rng(seed)
    x, ys, us = 0.2 * rng.normal(size=model.m), [], []
    for _ in range(steps):
        ys.append(model.output(x) + noise * rng.normal())
        us.append(0.3 * rng.normal())
        x = model.step(x, us[-1])
    return np.array(ys), np.array(us)


SYSTEMS = {
    "robot (14), ts = 0.02": (flexible_joint_robot(0.02), 1e-3),
    "model (15)": (ge_li_lee_model(), 1e-2),
    "random linear, 3 states": (_random_linear(11), 5e-2),
}


@pytest.mark.parametrize("name", SYSTEMS)
def test_the_cells_ekf_is_extended_kalman_filter(cells, name):
    model, noise = SYSTEMS[name]
    y, u = _record(model, 40, seed=5, noise=noise)
    Q = np.diag(np.linspace(1e-6, 1e-4, model.m))
    ekf = nt.ExtendedKalmanFilter(model, Q=Q, R=noise ** 2, x0=0.05, P0=0.5)
    x, P = ekf.x0, ekf.P0
    worst = 0.0
    for k in range(y.size):
        if k:
            x, P = cells["ekf_predict"](model, x, P, u[k - 1], ekf.Q)
        x, P = cells["ekf_correct"](model, x, P, y[k], ekf.R)
        x_pkg = ekf.update(y[k], u[k - 1] if k else 0.0)
        worst = max(worst, np.abs(x - x_pkg).max(), np.abs(P - ekf.P).max())
    assert worst < 1e-8, worst
    assert np.abs(x - ekf.x0).max() > 1e-3, "the filter never moved: a weak comparison"


@pytest.mark.parametrize("name", SYSTEMS)
@pytest.mark.parametrize("alpha", (1.0, 0.4))
def test_the_cells_dmc_update_is_the_output_disturbance_estimator(cells, name, alpha):
    model, noise = SYSTEMS[name]
    y, u = _record(model, 40, seed=9, noise=noise)
    y = y + 0.07                                           # a sensor bias
    est = nt.DisturbanceEstimator(model, kind="output", gain=alpha)
    x_mine, d_mine = np.zeros(model.m), 0.0
    worst = 0.0
    for k in range(y.size):
        if k:
            x_mine, d_mine = cells["dmc_update"](model, x_mine, d_mine, y[k], u[k - 1], alpha)
        else:                                              # the first sample: x̂(0), no step
            d_mine = d_mine + alpha * (y[0] - model.output(x_mine) - d_mine)
        x_pkg = est.observer.update(y[k], u[k - 1] if k else 0.0)
        worst = max(worst, np.abs(x_mine - x_pkg).max(), abs(d_mine - est.d_hat[0]))
    assert worst < 1e-8, worst


def test_the_cells_write_the_filters_themselves():
    ekf, dmc = cell_source(EKF_CELL), cell_source(DMC_CELL)
    assert "model.jacobian" in ekf and "np.outer(K, C)" in ekf and "ExtendedKalmanFilter" not in \
        ekf.split("robot =")[0]
    assert "model.step" in dmc and "DisturbanceEstimator" in dmc


# -- exercise 4 --------------------------------------------------------------------------

EXERCISE = next(e for e in for_notebook(NOTEBOOK.name) if e.name == "exercise_4")
NAME = "my_offset_free_update"


def hidden_test():
    namespace = {}
    exec(EXERCISE.test, namespace)
    return namespace["test_exercise_4"]


def function(source):
    namespace = {"np": np}
    exec(source, namespace)
    return namespace[NAME]


def test_the_solution_and_its_equivalent_score_full_marks():
    hidden_test()(function(EXERCISE.right[NAME]))
    for values in EXERCISE.equivalent:
        hidden_test()(function(values[NAME]))


def test_the_stub_scores_zero_with_a_message():
    stub = functions_of(cell_source(EXERCISE.cell_id), "stub")[NAME]
    with pytest.raises(AssertionError, match="raises NotImplementedError: write it first"):
        hidden_test()(stub)


def test_wrong_functions_score_zero():
    for values, _ in EXERCISE.wrongs:
        with pytest.raises(AssertionError):
            hidden_test()(function(values[NAME]))


def test_a_function_returning_the_notebooks_own_estimates_scores_zero():
    # the estimates the visible check compares with, replayed from the same run and copied
    from nmpc_teach.studies import offset_free
    run = offset_free.correction_run("offset-free, gain 0.3", None, "input", 40, 20)
    xs, us, m15 = run.result.x, run.result.u, ge_li_lee_model()
    copied = {}
    for E in (np.eye(2), np.array([[0.0], [1.0]])):
        pkg = nt.DisturbanceEstimator(m15, gain=0.3, direction=E)
        for k in range(12):
            pkg.update(xs[k], us[k - 1] if k else 0.0, k)
            copied[E.shape, k] = pkg.d_hat.copy()
    calls = {}

    def cheat(model, d_hat, x, x_prev, u_prev, alpha, E):
        k = calls[E.shape] = calls.get(E.shape, 0) + 1
        return copied.get((E.shape, k), np.zeros(E.shape[1]))

    with pytest.raises(AssertionError):
        hidden_test()(cheat)
