"""Several inputs and outputs: settings, the QP of Section II and NMPC on both backends."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach import qp
from nmpc_teach.settings import stacked_weight
from systems_for_tests import mimo_plant, mimo_settings

TIGHT = {"tol_gap_abs": 1e-12, "tol_gap_rel": 1e-12, "tol_feas": 1e-12}


_plant, _settings = mimo_plant, mimo_settings   # the MIMO problem both files test


X, U_PREV, REF = np.array([1.0, -0.5, 0.3]), np.array([0.1, -0.2]), np.array([1.0, -1.0])


def test_weights_per_channel_per_step_and_stacked_agree():
    W = np.array([[2.0, 0.5], [0.5, 1.0]])
    per_step = stacked_weight(W, 2, 3, "Q")
    np.testing.assert_array_equal(per_step, np.kron(np.eye(3), W))
    np.testing.assert_array_equal(stacked_weight(per_step, 2, 3, "Q"), per_step)
    np.testing.assert_array_equal(stacked_weight([1.0, 3.0], 2, 3, "Q"), np.diag([1.0, 3.0] * 3))
    np.testing.assert_array_equal(stacked_weight(2.0, 2, 3, "Q"), 2.0 * np.eye(6))
    np.testing.assert_array_equal(stacked_weight(np.arange(1.0, 7.0), 2, 3, "Q"), np.diag(np.arange(1.0, 7.0)))
    s = _settings()
    assert s.Qm.shape == (8, 8) and s.Rm.shape == (4, 4)
    np.testing.assert_array_equal(s.channel_bounds("u_min"), [-0.5, -np.inf])
    np.testing.assert_array_equal(s.channel_bounds("y_min"), [-1.0, -np.inf])


def _three_solutions(s, model=None, u_prev=U_PREV, ref=REF, x=X):
    model = model or _plant()
    pred = nt.predict(model, x, u_prev, s.Hp, s.Hu)
    d = qp.qp_matrices(s, pred, u_prev, ref)
    z, active = qp.solve_qp_enumeration(d.P, d.q, d.A, d.b)
    fast = nt.NMPC(model, s).step(x, u_prev, ref)
    slow = nt.NMPC(model, s, backend="cvxpy", solver_options=TIGHT).step(x, u_prev, ref)
    return z, d, active, fast, slow


def test_daqp_equals_cvxpy_equals_the_enumeration_with_bounds_active_on_different_inputs_and_outputs():
    s = _settings()
    z, d, active, fast, slow = _three_solutions(s)
    assert z is not None and fast.status == slow.status == "optimal"
    np.testing.assert_allclose(fast.dU, z, atol=1e-8)
    np.testing.assert_allclose(slow.dU, z, atol=1e-6)
    np.testing.assert_allclose(fast.cost, qp.qp_cost(d, z), rtol=1e-9)
    # the active rows lie on different channels: the rate bound of input 2 at step 0
    # (du_min = -0.4) and the upper input bound of input 1 over the horizon
    rows = qp.range_rows(s)
    assert fast.du[1] == pytest.approx(-0.4, abs=1e-9)                         # input 2, rate
    U = U_PREV[None, :] + np.cumsum(fast.dU.reshape(2, 2), axis=0)
    assert U[1, 0] == pytest.approx(0.3, abs=1e-9)                              # input 1, level
    assert rows.L.shape == (4, 4) and len(active) >= 2
    assert isinstance(fast.u, np.ndarray) and fast.u.shape == (2,) and fast.y_pred.shape == (8,)
    np.testing.assert_allclose(fast.u, U_PREV + fast.du)


def test_output_bound_active_on_one_channel_and_soft_outputs():
    s = _settings(y_max=(0.2, None), u_min=-3.0, u_max=3.0, du_min=-2.0, du_max=2.0, Q=[5.0, 1.0])
    z, d, active, fast, slow = _three_solutions(s, ref=np.array([2.0, 0.0]))
    np.testing.assert_allclose(fast.dU, z, atol=1e-8)
    np.testing.assert_allclose(slow.dU, z, atol=1e-6)
    y = fast.y_pred.reshape(4, 2)
    assert y[:, 0].max() == pytest.approx(0.2, abs=1e-8)                       # output 1 on its bound
    soft = s.replace(soft_output=True)
    f2 = nt.NMPC(_plant(), soft).step(X, U_PREV, np.array([2.0, 0.0]))
    c2 = nt.NMPC(_plant(), soft, backend="cvxpy", solver_options=TIGHT).step(X, U_PREV, np.array([2.0, 0.0]))
    np.testing.assert_allclose(f2.dU, fast.dU, atol=1e-6)                      # the exact penalty
    np.testing.assert_allclose(c2.dU, f2.dU, atol=1e-5)
    ds = qp.qp_matrices(soft, nt.predict(_plant(), X, U_PREV, 4, 2), U_PREV, np.array([2.0, 0.0]))
    assert ds.n_slack == 8 and ds.n_du == 4


def test_a_reference_per_step_and_the_plan():
    s = _settings(apply_moves=2)
    ref = np.array([[1.0, -1.0], [0.5, -0.5], [0.0, 0.0], [0.2, 0.1]])
    mpc = nt.NMPC(_plant(), s)
    res = mpc.step(X, U_PREV, ref)
    held = nt.NMPC(_plant(), s).step(X, U_PREV, ref.reshape(-1))
    np.testing.assert_array_equal(res.dU, held.dU)
    nxt = mpc.step(X, res.u, ref)
    assert nxt.status == "plan"
    np.testing.assert_allclose(nxt.du, res.dU[2:])


def test_siso_step_still_returns_floats():
    model = nt.LinearModel([[1.0, 0.1], [0.0, 1.0]], [0.0, 0.1], [1.0, 0.0])
    res = nt.NMPC(model, nt.MPCSettings(Hp=5, Hu=2, u_min=-1, u_max=1)).step([0.0, 0.0], 0.0, 1.0)
    assert isinstance(res.u, float) and isinstance(res.du, float)


def test_iterations_on_a_nonlinear_mimo_model_reach_a_fixed_point():
    def f(x):
        return 0.9 * x + 0.05 * np.sin(x[::-1])

    def b(x):
        return np.array([[0.3 + 0.1 * np.cos(x[0]), 0.0], [0.05, 0.2 + 0.05 * x[1] ** 2]])
    model = nt.Model(f, np.zeros((2, 2)), b, np.eye(2))
    s = nt.MPCSettings(Hp=5, Hu=3, nu=2, ny=2, Q=1.0, R=0.01, u_min=-1.0, u_max=1.0)
    mpc = nt.NMPC(model, s, iterations=30)
    res = mpc.step([0.4, -0.3], [0.0, 0.0], [1.0, -1.0])
    assert res.ok and mpc.iterations_used[-1] < 30
    # at the fixed point the prediction is exact along its own plan
    from nmpc_teach.predictor import simulate_inputs
    xs = simulate_inputs(model, [0.4, -0.3], np.zeros(2), res.dU, 5)
    np.testing.assert_allclose(res.y_pred, xs.reshape(-1), atol=1e-8)


@pytest.mark.parametrize("kwargs, match", [
    (dict(u_max=[1.0, 2.0, 3.0]), r"u_max has 3 entries \(3 inputs\), but nu=2: give u_max 2 entries"),
    (dict(y_min=[0.0]), r"y_min has 1 entry \(one output\), but ny=2: give y_min 2 entries"),
    (dict(Q=np.ones(3)), r"Q has 3 entries .*but ny=2 \(2 outputs\): for 2 outputs give Q as a number, 2 entries"),
    (dict(R=np.eye(3)), r"R has shape \(3, 3\) .*but nu=2 \(2 inputs\): for 2 inputs give R as .*a \(2, 2\) matrix"),
    (dict(u_min=[0.0, 1.0], u_max=[1.0, 0.5]), r"u_min\[1\]=1.0 is above u_max\[1\]=0.5"),
    (dict(du_min=[-1.0, 0.1]), r"du_min=\(-1.0, 0.1\) must be ≤ 0"),
    (dict(y_max=[0.0, np.nan]), r"y_max\[1\] must be a number or None"),
])
def test_settings_name_a_bound_or_weight_of_the_wrong_size(kwargs, match):
    base = dict(Hp=3, Hu=2, nu=2, ny=2)
    base.update(kwargs)
    with pytest.raises(ValueError, match=match):
        nt.MPCSettings(**base)


def test_controllers_and_qp_name_shape_errors():
    model, s = _plant(), _settings()
    mpc = nt.NMPC(model, s)
    with pytest.raises(ValueError, match=r"reference must have shape \(ny,\)=\(2,\).*got shape \(3,\)"):
        mpc.step(X, U_PREV, [1.0, 2.0, 3.0])
    with pytest.raises(ValueError, match=r"u_prev must have shape \(2,\)"):
        mpc.step(X, 0.0, REF)
    assert (nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2)).settings.nu, model.nu) == (2, 2)   # from the model
    with pytest.raises(ValueError, match=r"NMPC: nu=1 \(one input\), but the model's .*: 2 inputs; for one input "
                                         r".*, or leave nu out"):
        nt.NMPC(model, nt.MPCSettings(Hp=3, Hu=2, nu=1))
    pred = nt.predict(model, X, U_PREV, 4, 2)
    with pytest.raises(ValueError, match=r"reference must have shape"):
        qp.qp_matrices(s, pred, U_PREV, np.zeros(5))


def test_settings_for_a_model_take_its_channel_counts():
    s = nt.MPCSettings.for_model(_plant(), Hp=3, Hu=2, Q=[1.0, 2.0])
    assert (s.nu, s.ny) == (2, 2)
    assert nt.NMPC(_plant(), s).step(X, U_PREV, REF).ok
    siso = nt.MPCSettings.for_model(nt.LinearModel(np.eye(2), [0.0, 1.0], [1.0, 0.0]), Hp=3, Hu=1)
    assert siso == nt.MPCSettings(Hp=3, Hu=1)


@pytest.mark.parametrize("backend", ["daqp", "cvxpy"])
def test_an_infeasible_mimo_qp_holds_every_input(backend):
    s = _settings(y_min=[5.0, None], y_max=[6.0, None], u_min=-0.1, u_max=0.1)   # unreachable output
    res = nt.NMPC(_plant(), s, backend=backend).step(X, U_PREV, REF)
    assert not res.ok and res.status != "optimal"
    np.testing.assert_array_equal(res.u, U_PREV)
    np.testing.assert_array_equal(res.du, np.zeros(2))
    assert res.dU.shape == (4,)


def test_a_model_error_holds_every_input():
    def b(x):
        return np.array([[np.nan if x[0] > 0.5 else 0.1, 0.0], [0.0, 0.2], [0.1, 0.1]])
    model = nt.Model(np.zeros(3), 0.9 * np.eye(3), b, np.eye(3)[:2])
    s = nt.MPCSettings(Hp=3, Hu=2, nu=2, ny=2)
    res = nt.NMPC(model, s).step(X, U_PREV, REF)
    assert not res.ok and res.status.startswith("model_error") and res.u.shape == (2,)
