"""Tests of nmpc_teach.studies.predictor: eq. (1) read off the predictor, the exact horizon,
the accuracy and scale studies of notebook 01 and their tables."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import systems
from nmpc_teach.predictor import simulate_inputs
from nmpc_teach.studies import predictor as study
from nmpc_teach.studies.predictor import (accuracy_table, eq1_linear_table, error_per_step_table,
                                          example_dU, measure_accuracy, scale_study, scale_table,
                                          state_for)

METHODS = ["paper", "linearized"]


# name, exact horizon of the state prediction (None: every horizon)
EXACT = [("linear (double integrator)", None), ("form (2), nonlinear in xₘ₋₁", 2),
         ("form (2), nonlinear in x₁", 3), ("model (15) of Example 2", 1)]


@pytest.mark.parametrize("name, exact", EXACT)
@pytest.mark.parametrize("method", METHODS)
def test_exact_horizon_of_each_system(name, exact, method):
    m = systems.teaching_system(name)
    Hp = 7
    x = np.linspace(0.3, -0.4, m.m)
    err = nt.prediction_error(m, x, 0.2, Hp, 3, method, scale=1.0, samples=10)
    if exact is None:
        assert np.all(err < 1e-9)
        assert study.exact_horizon(err) == Hp
    else:
        assert np.all(err[:exact] < 1e-9)
        assert err[exact] > 1e-3                       # a measured, non-zero error beyond it
        assert study.exact_horizon(err) == exact


@pytest.mark.parametrize("name, exact", EXACT)
def test_nonaffinity_agrees_with_the_exact_horizon(name, exact):
    m = systems.teaching_system(name)
    n = nt.nonaffinity(m, np.linspace(0.3, -0.4, m.m), 0.2, 6, 2, scale=1.0, samples=10)
    assert study.exact_horizon(n) == (6 if exact is None else exact)


@pytest.mark.parametrize("Hp", [1, 3, 6])
def test_eq1_terms_linear_are_powers_of_A(Hp):
    m = systems.double_integrator(0.3)
    A, B = m.A, m.B
    x, u_prev = np.array([0.4, -1.2]), 0.7
    t = study.eq1_terms(m, x, u_prev, Hp)
    for j in range(1, Hp + 1):
        np.testing.assert_allclose(t.F[j - 1], np.linalg.matrix_power(A, j) @ x, atol=1e-12)
        for p in range(Hp):
            want = np.linalg.matrix_power(A, j - 1 - p) @ B if p < j else np.zeros(2)
            np.testing.assert_allclose(t.G[j - 1, :, p], want, atol=1e-12)


@pytest.mark.parametrize("name, exact", EXACT)
def test_eq1_reproduces_simulation_within_the_exact_horizon(name, exact):
    m = systems.teaching_system(name)
    Hp = 5
    x, u_prev = np.linspace(0.3, -0.4, m.m), 0.2
    t = study.eq1_terms(m, x, u_prev, Hp)
    rng = np.random.default_rng(7)
    U = u_prev + rng.uniform(-1, 1, Hp)
    dU = np.diff(np.r_[u_prev, U])
    sim = simulate_inputs(m, x, u_prev, dU, Hp)
    n = Hp if exact is None else exact
    np.testing.assert_allclose(t.states(U)[:n], sim[:n], atol=1e-10)
    if exact is not None:
        assert np.abs(t.states(U)[n] - sim[n]).max() > 1e-4


def test_exact_horizon_counts_leading_exact_steps():
    assert study.exact_horizon([0, 1e-12, 1e-3, 0]) == 2
    assert study.exact_horizon([1.0, 0.0]) == 0
    assert study.exact_horizon([0.0, 0.0, 0.0]) == 3


@pytest.mark.parametrize("model, answer", [(systems.form2_example(1), 3), (systems.form2_example(2), 2)])
def test_check_exact_horizon_accepts_the_right_answer_only(model, answer):
    assert "Correct" in study.check_exact_horizon(model, answer)
    for wrong in (answer - 1, answer + 1):
        with pytest.raises(AssertionError, match="Not quite"):
            study.check_exact_horizon(model, wrong)


def test_zero_scale_is_exact_everywhere():
    m = systems.example2_model()
    acc = measure_accuracy(m, [0.5, 0.5], 0.2, 6, 2, scale=0.0)
    assert acc.exact == {"paper": 6, "linearized": 6, "nonaffinity": 6}


def test_accuracy_rows_are_the_package_functions():
    m = systems.form2_example(2)
    x = [0.5, 0.5, 0.0]
    acc = measure_accuracy(m, x, 0.2, 5, 2, scale=1.0, samples=8, seed=4)
    np.testing.assert_allclose(acc.paper, nt.prediction_error(m, x, 0.2, 5, 2, "paper", 1.0, 8, 4))
    np.testing.assert_allclose(acc.nonaffinity, nt.nonaffinity(m, x, 0.2, 5, 2, 1.0, 8, 4))
    assert acc.exact["paper"] == 2 and acc.paper[2] > 1e-3


def test_example_dU_and_state_for():
    np.testing.assert_allclose(example_dU(3, 2.0), [2.0, -1.0, 0.5])
    np.testing.assert_allclose(state_for(systems.form2_example(), 0.1, 0.2), [0.1, 0.2, 0.0])


def test_scale_study_orders_of_the_error():
    """Beyond the exact horizon: the paper's error is first order in ΔU, the linearized second."""
    st = scale_study(systems.example2_model(), [0.5, 0.5], 0.2, 2, 2, scales=(0.02, 0.01))
    np.testing.assert_allclose(st.paper[0] / st.paper[1], 2.0, rtol=0.1)
    np.testing.assert_allclose(st.linearized[0] / st.linearized[1], 4.0, rtol=0.1)
    assert st.ratio("linearized", 0, 1) == pytest.approx(st.linearized[0] / st.linearized[1])


# -- tables --------------------------------------------------------------------------------

def _accuracies(Hp=6):
    return {name: measure_accuracy(systems.teaching_system(name),
                                   np.full(systems.teaching_system(name).m, 0.5), 0.2, Hp, 2)
            for name in systems.TEACHING_SYSTEMS}


def test_accuracy_table_holds_the_measured_exact_horizons():
    accs = _accuracies()
    df = accuracy_table(accs)
    assert list(df.index) == list(accs)
    for name, acc in accs.items():
        assert df.loc[name, "paper: exact to j"] == acc.exact["paper"]
        assert df.loc[name, "linearized: exact to j"] == acc.exact["linearized"]
        assert df.loc[name, "true trajectory: affine to j"] == acc.exact["nonaffinity"]
        assert df.loc[name, "paper: max |error| at j=6"] == acc.paper[-1]
    lin = df.loc["linear (double integrator)", "paper: max |error| at the first inexact j"]
    assert lin == study.NOT_APPLICABLE
    f2 = df.loc["form (2), nonlinear in xₘ₋₁", "paper: max |error| at the first inexact j"]
    assert f2 == accs["form (2), nonlinear in xₘ₋₁"].paper[2] and f2 > 1e-3


def test_error_per_step_table():
    accs = _accuracies()
    df = error_per_step_table(accs, "nonaffinity", steps=4)
    assert list(df.columns) == [f"non-affinity at j={j}" for j in range(1, 5)]
    np.testing.assert_array_equal(df.loc["model (15) of Example 2"].to_numpy(),
                                  accs["model (15) of Example 2"].nonaffinity[:4])
    assert error_per_step_table(accs).shape == (4, 6)
    with pytest.raises(ValueError, match="row"):
        error_per_step_table(accs, "no such row")


def test_scale_table_rows_and_ratios():
    st = scale_study(systems.example2_model(), [0.5, 0.5], 0.2, 4, 2, scales=(0.01, 0.1, 1.0))
    df = scale_table({"model (15)": st})
    assert df.shape[0] == 3
    row = df.loc[("model (15)", 0.1)]
    assert row["paper: max |error| at j=4"] == st.paper[1]
    assert row["linearized: error ÷ error at the previous scale"] == pytest.approx(st.linearized[1] / st.linearized[0])
    assert df.loc[("model (15)", 0.01), "paper: error ÷ error at the previous scale"] == study.NOT_APPLICABLE


def test_eq1_linear_table_matches_the_closed_form():
    m = systems.double_integrator(0.5)
    df = eq1_linear_table(m, [0.4, -0.2], 0.3, 3)
    assert len(df) == 3 + 6                         # F per j, G per (j, p < j)
    assert df["max |difference|"].max() < 1e-12
    assert df.loc["G, j = 3, p = 0", "closed form"] == "A²B"


def test_prediction_trace_is_exact_on_a_linear_system_and_its_panels_draw():
    """The dashboard's left panel: for a linear model the prediction (6) is the simulation."""
    import matplotlib
    matplotlib.use("Agg")
    from matplotlib.figure import Figure

    import nmpc_teach as nt
    from nmpc_teach.studies.predictor import (measure_accuracy, plot_accuracy, plot_prediction,
                                              prediction_trace)
    model = nt.LinearModel([[1.0, 0.1], [0.0, 0.9]], [0.0, 0.1], [1.0, 0.0])
    x = np.array([0.3, -0.2])
    tr = prediction_trace(model, x, 0.1, 6, 3, scale=0.5)
    np.testing.assert_allclose(tr.predicted, tr.simulated, atol=1e-12)
    np.testing.assert_allclose(tr.nominal, nt.predict(model, x, 0.1, 6, 3).CPsi)
    assert tr.y0 == model.output(x) and not np.allclose(tr.predicted, tr.nominal)
    ax1, ax2 = Figure().subplots(1, 2)
    plot_prediction(ax1, tr)
    plot_accuracy(ax2, measure_accuracy(model, x, 0.1, 6, 3, samples=3), "paper")
    assert len(ax1.lines) == 3 and len(ax2.lines) == 4
