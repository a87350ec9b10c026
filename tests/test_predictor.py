"""The predictor X = Ψ + ΩΔU (eq. 5-6) against simulation."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.predictor import simulate_inputs
from systems_for_tests import form2_nonlinear_in_xm1, model15, random_linear, robot_like


@pytest.mark.parametrize("seed", range(4))
@pytest.mark.parametrize("Hp, Hu", [(1, 1), (3, 2), (10, 4), (30, 10)])
@pytest.mark.parametrize("method", ["paper", "linearized"])
def test_linear_prediction_is_exact_at_any_horizon(seed, Hp, Hu, method):
    model = random_linear(seed)
    rng = np.random.default_rng(seed)
    x, u_prev = rng.normal(size=model.m), rng.normal()
    err = nt.prediction_error(model, x, u_prev, Hp, Hu, method=method, scale=2.0, samples=10, seed=seed)
    assert err.max() < 1e-9


def test_paper_omega_for_linear_model_is_the_sum_of_G_ijp():
    """Block row j, column c of Ω is Σ_{p=c}^{j-1} A^{j-1-p} B (eq. 1 and 5 for a linear system)."""
    model = random_linear(7, m=2)
    A, B = model.A, model.B
    Hp, Hu = 6, 3
    pred = nt.predict(model, [0.3, -0.2], 0.5, Hp, Hu)
    for j in range(1, Hp + 1):
        for c in range(Hu):
            ref = sum((np.linalg.matrix_power(A, j - 1 - p) @ B for p in range(c, j)), np.zeros(2))
            np.testing.assert_allclose(pred.Omega[(j - 1) * 2:j * 2, c], ref, atol=1e-12)
    # Ψ: every input held at u(k-1)
    np.testing.assert_allclose(pred.Psi.reshape(Hp, 2), simulate_inputs(model, [0.3, -0.2], 0.5, np.zeros(Hu), Hp))


@pytest.mark.parametrize("make, exact_until", [
    (lambda: robot_like(ts=0.5), 3),  # Example 1's shape: only sin x1, reached by u at k+3
    (form2_nonlinear_in_xm1, 2),  # form (2) nonlinear in x_{m-1}: the paper's "Hp <= 3" fails
    (model15, 1),                 # model (15): f_2 depends on x_2, reached by u at once
])
def test_nonlinear_prediction_exact_up_to_first_nonlinear_reach_and_not_beyond(make, exact_until):
    model = make()
    x, u_prev = np.full(model.m, 0.4), 0.2
    Hp, Hu = exact_until + 2, 2
    err = nt.prediction_error(model, x, u_prev, Hp, Hu, scale=1.0, samples=20)
    assert err[:exact_until].max() < 1e-9
    assert err[exact_until] > 1e-6, err
    # independent of any predictor: the true trajectory is affine exactly as long
    nona = nt.nonaffinity(model, x, u_prev, Hp, Hu, scale=1.0, samples=20)
    assert nona[:exact_until].max() < 1e-9
    assert nona[exact_until] > 1e-6


@pytest.mark.parametrize("make", [robot_like, form2_nonlinear_in_xm1, model15])
def test_linearized_omega_is_the_jacobian_of_the_trajectory(make):
    model = make()
    x, u_prev, Hp, Hu = np.full(model.m, 0.3), -0.1, 5, 3
    pred = nt.predict(model, x, u_prev, Hp, Hu, method="linearized")
    paper = nt.predict(model, x, u_prev, Hp, Hu, method="paper")
    np.testing.assert_allclose(pred.Psi, paper.Psi, rtol=1e-14)   # same Ψ
    h = 1e-6
    J = np.column_stack([(simulate_inputs(model, x, u_prev, h * e, Hp)
                          - simulate_inputs(model, x, u_prev, -h * e, Hp)).ravel() / (2 * h)
                         for e in np.eye(Hu)])
    np.testing.assert_allclose(pred.Omega, J, atol=1e-7)


def test_linearized_beats_paper_for_small_moves_on_model15():
    model = model15()
    x, u_prev = np.array([0.5, 0.5]), 0.1
    e_paper = nt.prediction_error(model, x, u_prev, 3, 2, "paper", scale=1e-3)
    e_lin = nt.prediction_error(model, x, u_prev, 3, 2, "linearized", scale=1e-3)
    assert e_lin[1:].max() < 1e-2 * e_paper[1:].max()


def test_outputs_are_C_times_states():
    model = robot_like()
    pred = nt.predict(model, np.zeros(4) + 0.1, 0.0, 4, 2)
    dU = np.array([0.3, -0.2])
    np.testing.assert_allclose(pred.outputs(dU), pred.states(dU) @ model.C, rtol=1e-14)


@pytest.mark.parametrize("Hp, Hu, match", [(0, 1, "Hp must be at least 1"), (3, 0, "Hu must be at least 1"),
                                           (2, 3, "Hu must not exceed Hp"), (2.5, 1, "Hp must be an integer")])
def test_bad_horizons_raise(Hp, Hu, match):
    with pytest.raises(ValueError, match=match):
        nt.predict(model15(), [0.1, 0.1], 0.0, Hp, Hu)


@pytest.mark.parametrize("x, u, match", [([0.1], 0.0, "x must have shape"), ([np.nan, 0.1], 0.0, "x must be finite"),
                                         ([0.1, 0.1], np.inf, "u_prev must be finite")])
def test_bad_state_or_input_raises(x, u, match):
    with pytest.raises(ValueError, match=match):
        nt.predict(model15(), x, u, 3, 2)


def test_bad_method_raises():
    with pytest.raises(ValueError, match="method"):
        nt.predict(model15(), [0.1, 0.1], 0.0, 3, 2, method="magic")
