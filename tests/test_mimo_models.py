"""Several inputs and outputs: models and the predictor (5)-(6), stacked time-major."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.predictor import simulate_inputs, stacked_input_map


def _plant(seed=3, m=4, nu=2, ny=3):
    rng = np.random.default_rng(seed)
    A = 0.5 * rng.normal(size=(m, m))
    return A, rng.normal(size=(m, nu)), rng.normal(size=(ny, m))


def _tank_like():
    """An input-affine nonlinear model with two inputs and two outputs (√h outflows)."""
    def f(x):
        h = np.abs(x) + 1.0
        return -0.1 * np.sqrt(h) + 0.05 * np.sqrt(np.roll(h, 1))

    def b(x):
        return np.array([[0.2 + 0.1 * np.tanh(x[0]), 0.0], [0.0, 0.3], [0.1, 0.05 * np.cos(x[2])]])
    return nt.Model(f, np.eye(3), b, [[1.0, 0.0, 0.0], [0.0, 1.0, 0.0]], name="tanks")


def test_shapes_and_attributes():
    A, B, C = _plant()
    lm = nt.LinearModel(A, B, C)
    assert (lm.m, lm.nu, lm.ny) == (4, 2, 3)
    assert lm.b(np.zeros(4)).shape == (4, 2)
    assert lm.output(np.ones(4)).shape == (3,)
    np.testing.assert_allclose(lm.step(np.ones(4), [1.0, -1.0]), A @ np.ones(4) + B @ [1.0, -1.0])
    model = _tank_like()
    assert (model.m, model.nu, model.ny) == (3, 2, 2)
    siso = nt.LinearModel(np.eye(2), [0.0, 1.0], [1.0, 0.0])
    assert (siso.nu, siso.ny) == (1, 1) and isinstance(siso.output([1.0, 2.0]), float)


def test_jacobian_columns_per_input():
    model = _tank_like()
    x, u = np.array([0.3, -0.2, 0.5]), np.array([0.4, 1.1])
    A, B = model.jacobian(x, u)
    assert A.shape == (3, 3) and B.shape == (3, 2)
    np.testing.assert_allclose(B, model.b(x), atol=1e-8)      # the step is affine in u


@pytest.mark.parametrize("Hp, Hu", [(1, 1), (4, 2), (7, 7), (12, 3)])
@pytest.mark.parametrize("generic", [False, True])
def test_prediction_exact_on_a_linear_mimo_system(Hp, Hu, generic):
    A, B, C = _plant()
    model = nt.Model(np.zeros(4), A, B, C) if generic else nt.LinearModel(A, B, C)
    rng = np.random.default_rng(Hp * 10 + Hu)
    x, u_prev = rng.normal(size=4), rng.normal(size=2)
    p = nt.predict(model, x, u_prev, Hp, Hu)
    assert p.Omega.shape == (4 * Hp, 2 * Hu) and p.COmega.shape == (3 * Hp, 2 * Hu)
    assert (p.nu, p.ny) == (2, 3)
    for _ in range(5):
        dU = rng.normal(size=2 * Hu)
        xs = simulate_inputs(model, x, u_prev, dU, Hp)
        # simulate by hand too: u(k+j) = u(k-1) + sum of the moves so far (eq. 3-4)
        moves = dU.reshape(Hu, 2)
        xh, hand = x.copy(), []
        for j in range(Hp):
            xh = A @ xh + B @ (u_prev + moves[:min(j, Hu - 1) + 1].sum(axis=0))
            hand.append(xh)
        np.testing.assert_allclose(xs, hand, atol=1e-12)
        np.testing.assert_allclose(p.states(dU), xs, atol=1e-12)
        np.testing.assert_allclose(p.outputs(dU), (xs @ C.T).reshape(-1), atol=1e-12)


def test_stacked_input_map_is_time_major():
    T = stacked_input_map(3, 2, 2)
    U = T @ np.array([1.0, 10.0, 2.0, 20.0])        # Δu(k) = (1, 10), Δu(k+1) = (2, 20)
    np.testing.assert_array_equal(U, [1, 10, 3, 30, 3, 30])


def test_nonlinear_prediction_exact_at_one_step_and_linearized_is_the_jacobian():
    model = _tank_like()
    x, u_prev = np.array([0.3, -0.2, 0.5]), np.array([0.4, 1.1])
    err = nt.prediction_error(model, x, u_prev, 1, 1, scale=0.5)
    assert err[0] < 1e-12                             # affine in u(k): exact at j = 1
    p = nt.predict(model, x, u_prev, 3, 2, method="linearized")
    q = nt.predict(model, x, u_prev, 3, 2)
    np.testing.assert_allclose(p.Psi, q.Psi)          # same nominal trajectory
    dU = 1e-4 * np.array([1.0, -2.0, 0.5, 1.0])
    lin = p.states(dU) - p.states(np.zeros(4))
    sim = simulate_inputs(model, x, u_prev, dU, 3) - simulate_inputs(model, x, u_prev, np.zeros(4), 3)
    np.testing.assert_allclose(lin, sim, atol=1e-8)


def test_shape_errors_name_the_function_and_the_shapes():
    with pytest.raises(ValueError, match=r"b\(x\) must return shape \(3, 2\).*got shape \(3, 3\): 3 columns"):
        nt.Model(np.zeros(3), np.eye(3), lambda x: np.ones((3, 3)), np.eye(3)[:2], nu=2)
    with pytest.raises(ValueError, match=r"LinearModel: B must have 4 rows.*got shape \(3, 2\)"):
        nt.LinearModel(np.eye(4), np.ones((3, 2)), np.eye(4))
    with pytest.raises(ValueError, match=r"StrictFeedbackModel is single-input single-output"):
        nt.StrictFeedbackModel(lambda x: np.zeros(2), lambda x: np.ones(2), np.eye(2))
    A, B, C = _plant()
    with pytest.raises(ValueError, match=r"u_prev must have shape \(2,\)"):
        nt.predict(nt.LinearModel(A, B, C), np.zeros(4), [0.0, 0.0, 0.0], 3, 2)
    with pytest.raises(ValueError, match=r"u must have shape \(2,\)"):
        _tank_like().step(np.zeros(3), 1.0)


def test_section_iv_is_bias_only_with_several_inputs():
    model = _tank_like()
    corr = model.corrected([0.1, 0.0, -0.1], np.zeros(3))
    x, u = np.array([0.3, -0.2, 0.5]), np.array([0.4, 1.1])
    np.testing.assert_allclose(corr.step(x, u), model.step(x, u) + [0.1, 0.0, -0.1], atol=1e-15)
    with pytest.raises(ValueError, match="delta_g"):
        model.corrected(np.zeros(3), [0.0, 0.0, 0.1])
    with pytest.raises(ValueError, match="single-input single-output chain"):
        model.channel(x, u)
