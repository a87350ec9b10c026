"""The Newton observer of Section III (eq. 12-13)."""

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach.examples import flexible_joint_robot
from nmpc_teach.examples.systems import small_strict_feedback
from nmpc_teach.studies.observer import open_loop_run
from nmpc_teach.observer import ObserverRecord, observability_jacobian, run_observer


def nonlinear_sf():
    """A second strict-feedback system (Section III's form, f_i and g_i of all states),
    with nonlinearities in the states that the first outputs do not fix, so that Newton
    needs more than two steps (the system of notebook 03's dashboard)."""
    return small_strict_feedback()


def record(model, x0, inputs):
    xs = [np.asarray(x0, float)]
    for u in inputs:
        xs.append(model.step(xs[-1], u))
    xs = np.array(xs)
    return xs[:-1], np.array([model.output(x) for x in xs[:-1]])


def robot_run(steps=600):
    """The robot swinging around ±1.2 rad: open loop from the equilibrium at 1.2 rad
    with a slowly varying torque. Returns ``(model, xs, ys, u)``."""
    return open_loop_run("robot", steps)


def sf_run(steps=300):
    """:func:`nonlinear_sf` in open loop from ``[1, −0.5, 1]``. Returns ``(model, xs, ys, u)``."""
    return open_loop_run("small", steps)


def max_error(obs, xs, ys, u):
    est = run_observer(obs, ys, u)
    start = obs.N - 1
    assert np.all(np.isnan(est[:start]))
    assert np.all(np.isfinite(est[start:]))
    return np.max(np.abs(est[start:] - xs[start:]), axis=0)


def test_startup_returns_none_for_n_minus_1_samples():
    model = flexible_joint_robot()
    obs = nt.NewtonObserver(model)
    assert obs.N == 4
    x = np.zeros(4)
    outs = []
    for k in range(5):
        outs.append(obs.update(model.output(x), 0.0))
        x = model.step(x, 0.1)
    assert [o is None for o in outs] == [True, True, True, False, False]
    assert len(obs.history) == 2 and isinstance(obs.history[0], ObserverRecord)


def test_robot_converges_below_1e8_and_paper_setting_error_is_measured():
    """Exact model, no noise: 2 Newton steps from 0.1 (the paper's setting) already reach
    round-off on the robot. The structure explains it: y(k-3) = x1 and y(k-2) = x1 + ts x2
    are linear, so the first step fixes x1 and x2 exactly, and the rest of H is linear in
    x3, x4 once x1, x2 are right."""
    model, xs, ys, u = robot_run()
    assert np.abs(xs[:, 0]).max() > 1.0          # large angles, where sin x1 matters
    err1 = max_error(nt.NewtonObserver(model, iterations=1), xs, ys, u)
    err2 = max_error(nt.NewtonObserver(model, iterations=2), xs, ys, u)
    assert err1.max() > 1e-2                     # one step is not enough (nonlinear H)
    assert err2.max() < 1e-8                     # the paper's setting: exact to round-off
    obs = nt.NewtonObserver(model, iterations=2)
    run_observer(obs, ys, u)
    assert obs.residuals.max() < 1e-10
    assert set(obs.statuses) == {"ok"}
    assert np.all(obs.conditions > 1e5)          # the robot's H is badly conditioned


def test_second_system_needs_more_iterations():
    model, xs, ys, u = sf_run()
    err2 = max_error(nt.NewtonObserver(model, iterations=2), xs, ys, u)
    err8 = max_error(nt.NewtonObserver(model, iterations=8), xs, ys, u)
    assert np.abs(xs).max() > 3.0                # states far from the guess 0.1
    assert err2.max() > 0.1                      # paper's 2 steps from 0.1: far from converged
    assert err8.max() < 1e-8                     # 8 steps: converged


@pytest.mark.parametrize("N", [4, 5, 7])
def test_more_outputs_than_states_uses_least_squares(N):
    model, xs, ys, u = robot_run(300)
    obs = nt.NewtonObserver(model, N=N, iterations=3)
    err = max_error(obs, xs, ys, u)
    assert err.max() < 1e-8
    assert obs.history[-1].rank == 4


@pytest.mark.parametrize("N", [3, 5])
def test_second_system_with_n_greater_than_m(N):
    model, xs, ys, u = sf_run(200)
    err = max_error(nt.NewtonObserver(model, N=N, iterations=8), xs, ys, u)
    assert err.max() < 1e-8


def test_singular_jacobian_is_handled():
    # x2 never reaches the output: dH/dx has rank 1.
    model = nt.LinearModel([[0.9, 0.0], [0.0, 0.5]], [1.0, 1.0], [1.0, 0.0])
    xs, ys = record(model, [2.0, -3.0], np.linspace(0, 1, 20))
    obs = nt.NewtonObserver(model, iterations=2)
    est = run_observer(obs, ys, np.linspace(0, 1, 20))
    assert set(obs.statuses) == {"singular"}
    assert np.all(obs.conditions == np.inf)
    assert all(r.rank == 1 for r in obs.history)
    np.testing.assert_allclose(est[1:, 0], xs[1:, 0], atol=1e-12)   # the observable part
    assert np.all(np.isfinite(est[1:]))


def test_general_output_map_with_finite_differences():
    model = nonlinear_sf()

    def h(x):
        return x[0] + 0.2 * x[0] ** 3

    k = np.arange(150)
    u = 0.5 * np.sin(0.1 * k)
    xs = [np.array([0.5, -0.5, 1.0])]
    for uk in u:
        xs.append(model.step(xs[-1], uk))
    xs = np.array(xs[:-1])
    ys = np.array([h(x) for x in xs])
    # x1 reaches ~7.7: cold starts from 0.1 do not converge there, warm starts do
    assert max_error(nt.NewtonObserver(model, output=h, iterations=8), xs, ys, u).max() > 1.0
    obs = nt.NewtonObserver(model, output=h, iterations=4, warm_start=True)
    assert max_error(obs, xs, ys, u).max() < 1e-8
    # the analytic output Jacobian gives the same Jacobian of H
    obs2 = nt.NewtonObserver(model, output=h, output_jacobian=lambda x: [[1 + 0.6 * x[0] ** 2, 0, 0]])
    x0, ins = np.array([1.3, -0.2, 0.4]), [0.1, -0.3]
    np.testing.assert_allclose(obs.jacobian_H(x0, ins), obs2.jacobian_H(x0, ins), rtol=1e-7)


def test_vector_output_map():
    model = nonlinear_sf()
    obs = nt.NewtonObserver(model, output=lambda x: [x[0], x[1]], iterations=6)
    assert obs.p == 2 and obs.N == 2
    k = np.arange(80)
    u = np.cos(0.2 * k)
    xs, _ = record(model, [0.3, 0.2, -0.4], u)
    ys = xs[:, :2]
    assert max_error(obs, xs, ys, u).max() < 1e-8


@pytest.mark.parametrize("make", [flexible_joint_robot, nonlinear_sf])
def test_chain_rule_jacobian_matches_finite_differences(make):
    model = make()
    rng = np.random.default_rng(1)
    x0 = rng.normal(size=model.m)
    inputs = list(rng.normal(size=model.m - 1))
    a = nt.NewtonObserver(model).jacobian_H(x0, inputs)
    b = nt.NewtonObserver(model, jacobian="finite-difference").jacobian_H(x0, inputs)
    np.testing.assert_allclose(a, b, rtol=1e-6, atol=1e-9)
    np.testing.assert_allclose(observability_jacobian(model, x0, inputs), a)


def test_warm_start_one_iteration_converges_on_second_system():
    model, xs, ys, u = sf_run()
    cold = max_error(nt.NewtonObserver(model, iterations=1), xs, ys, u)
    obs = nt.NewtonObserver(model, iterations=1, warm_start=True)
    est = run_observer(obs, ys, u)
    late = np.abs(est[50:] - xs[50:]).max()
    assert late < 1e-8 < cold.max()


def test_residual_history_decreases_per_iteration():
    model, xs, ys, u = sf_run(60)
    obs = nt.NewtonObserver(model, iterations=6)
    run_observer(obs, ys, u)
    r = np.array(obs.history[10].residuals)
    assert r.size == 7 and r[-1] < 1e-8 < 1.0 < r[0]
    assert np.all(np.diff(r) < 0)


def test_tol_stops_early():
    model, xs, ys, u = sf_run(60)
    obs = nt.NewtonObserver(model, iterations=20, tol=1e-9)
    run_observer(obs, ys, u)
    assert all(r.iterations < 20 for r in obs.history)
    assert set(obs.statuses) == {"converged"}


def test_noise_is_amplified_by_conditioning():
    model, xs, ys, u = robot_run(300)
    rng = np.random.default_rng(0)
    noisy = ys + 1e-6 * rng.normal(size=ys.size)
    est = run_observer(nt.NewtonObserver(model), noisy, u)
    err = np.abs(est[3:] - xs[3:]).max(axis=0)
    assert err[0] < 1e-5            # x1 is (nearly) measured
    assert err[3] > 1e-3            # x4: amplified by the badly conditioned H


@pytest.mark.parametrize("kw", [dict(N=0), dict(N=2), dict(iterations=-1), dict(initial_guess=[0.1, 0.2]),
                                dict(jacobian="exact"), dict(tol=-1.0), dict(output=3.0), dict(N=2.5)])
def test_bad_arguments_raise(kw):
    with pytest.raises(ValueError):
        nt.NewtonObserver(flexible_joint_robot(), **kw)


def test_bad_measurement_raises():
    obs = nt.NewtonObserver(flexible_joint_robot())
    with pytest.raises(ValueError, match="y must be"):
        obs.update(np.nan, 0.0)


def test_in_closed_loop_with_simulate():
    model = flexible_joint_robot()
    mpc = nt.NMPC(model, nt.MPCSettings(Hp=6, Hu=2, Q=1000.0, R=1e-3))
    obs = nt.NewtonObserver(model)
    res = nt.simulate(model, mpc, np.full(300, 0.5), 200, np.zeros(4), observer=obs)
    assert list(res.status[:3]) == ["observer-startup"] * 3
    np.testing.assert_allclose(res.x_hat[3:], res.x[3:-1], atol=1e-8)


# -- the fast window pass (issue 7) ---------------------------------------------------------
@pytest.mark.parametrize("make,kw", [(flexible_joint_robot, {}), (nonlinear_sf, {}),
                                     (nonlinear_sf, {"N": 5, "iterations": 3}),
                                     (nonlinear_sf, {"warm_start": True, "iterations": 1})])
def test_fast_pass_for_y_equals_cx_matches_the_generic_pass(make, kw):
    """y = C x with the chain rule takes a vectorised pass; the same observer with the
    output map given explicitly takes the generic, row-by-row pass. Same numbers."""
    model, xs, ys, u = (robot_run(200) if make is flexible_joint_robot else sf_run(200))
    fast = nt.NewtonObserver(model, **kw)
    generic = nt.NewtonObserver(model, output=lambda x: model.C @ x,
                                output_jacobian=lambda x: model.C.reshape(1, -1), **kw)
    a, b = run_observer(fast, ys, u), run_observer(generic, ys, u)
    np.testing.assert_allclose(a, b, rtol=1e-12, atol=1e-14)
    np.testing.assert_allclose(fast.residuals, generic.residuals, rtol=1e-9, atol=1e-14)
    assert list(fast.statuses) == list(generic.statuses)
    assert [r.rank for r in fast.history] == [r.rank for r in generic.history]


def test_strict_feedback_step_follows_a_state_dependent_g():
    """The model caches G(x), b(x) per value of g(x): the step must still follow g when
    it changes, and the arrays coefficients() returns stay the caller's own."""
    model = nonlinear_sf()
    rng = np.random.default_rng(3)
    for _ in range(20):
        x, u = rng.normal(size=3), float(rng.normal())
        f, G, b = model.coefficients(x)
        gv = model.g(x)
        np.testing.assert_array_equal(G, model.linear + np.diag(gv[:-1], 1))
        np.testing.assert_array_equal(b, gv[-1] * np.eye(3)[-1])
        np.testing.assert_array_equal(model.step(x, u), f + G @ x + b * u)
        G[:] = 0.0                                     # the caller may change its copy
        np.testing.assert_array_equal(model.step(x, u), f + model.G(x) @ x + b * u)


@pytest.mark.parametrize("Y, inputs", [([0.1, 0.2, 0.3], [0.0, 0.0, 0.0]),      # one output short
                                       ([0.1, 0.2, np.nan, 0.4], [0.0, 0.0, 0.0]),
                                       ([0.1, 0.2, 0.3, 0.4], [0.0, np.inf, 0.0])])
def test_solve_rejects_a_bad_window(Y, inputs):
    obs = nt.NewtonObserver(flexible_joint_robot())
    with pytest.raises(ValueError, match="Y must|inputs must"):
        obs.solve(Y, inputs, np.zeros(4))
