"""Tests of the dashboards of notebooks 01 (predictor) and 02 (the QP in the ΔU plane)."""

import re

import numpy as np
import pytest

import nmpc_teach as nt
from nmpc_teach import qp, systems
from nmpc_teach.dashboards import control_extremes
from nmpc_teach.dashboards.predictor import (PredictorDashboard, accuracy_table, example_dU,
                                             state_for)
from nmpc_teach.dashboards.qp_plane import (QPPlaneDashboard, constraint_labels,
                                            default_plane_settings, feasible_polygon,
                                            plane_solution, plot_closed_loop, solve_daqp)


@pytest.fixture(scope="module")
def pred_dash():
    return PredictorDashboard()


@pytest.fixture(scope="module")
def plane_dash():
    return QPPlaneDashboard()


# -- notebook 01 ---------------------------------------------------------------------------

def test_predictor_dashboard_every_control_extreme(pred_dash):
    for vals in control_extremes(pred_dash):
        text = pred_dash.update(**vals)
        assert "exact up to" in text
        assert pred_dash.image.value[:4] == b"\x89PNG"


@pytest.mark.parametrize("system, exact", [("linear (double integrator)", 8),
                                           ("form (2), nonlinear in x_{m-1}", 2),
                                           ("form (2), nonlinear in x_1", 3),
                                           ("model (15) of Example 2", 1)])
def test_predictor_dashboard_reports_the_exact_horizon(pred_dash, system, exact):
    text = pred_dash.update(system=system, Hp=8, Hu=3, scale=1.0, method="paper")
    assert f"exact up to j={exact} " in text


def test_predictor_dashboard_clips_hu(pred_dash):
    text = pred_dash.update(Hp=2, Hu=9)
    assert "Hu=9 clipped to Hp=2" in text


def test_zero_scale_is_exact_everywhere():
    m = systems.example2_model()
    acc = accuracy_table(m, [0.5, 0.5], 0.2, 6, 2, scale=0.0)
    assert acc.exact == {"paper": 6, "linearized": 6, "nonaffinity": 6}


def test_accuracy_table_rows_are_the_package_functions():
    m = systems.form2_example(2)
    x = [0.5, 0.5, 0.0]
    acc = accuracy_table(m, x, 0.2, 5, 2, scale=1.0, samples=8, seed=4)
    np.testing.assert_allclose(acc.paper, nt.prediction_error(m, x, 0.2, 5, 2, "paper", 1.0, 8, 4))
    np.testing.assert_allclose(acc.nonaffinity, nt.nonaffinity(m, x, 0.2, 5, 2, 1.0, 8, 4))
    assert acc.exact["paper"] == 2 and acc.paper[2] > 1e-3


def test_example_dU_and_state_for():
    np.testing.assert_allclose(example_dU(3, 2.0), [2.0, -1.0, 0.5])
    np.testing.assert_allclose(state_for(systems.form2_example(), 0.1, 0.2), [0.1, 0.2, 0.0])


# -- notebook 02: geometry -----------------------------------------------------------------

def _area(poly):
    x, y = poly[:, 0], poly[:, 1]
    return 0.5 * abs(np.dot(x, np.roll(y, -1)) - np.dot(y, np.roll(x, -1)))


def test_feasible_polygon_of_a_box_and_a_cut():
    A = np.array([[1, 0], [-1, 0], [0, 1], [0, -1]], float)
    b = np.array([1, 1, 1, 1], float)
    assert _area(feasible_polygon(A, b, (-5, 5, -5, 5))) == pytest.approx(4.0)
    A2, b2 = np.vstack([A, [1, 1]]), np.r_[b, 0.0]       # cut the square along x+y ≤ 0
    assert _area(feasible_polygon(A2, b2, (-5, 5, -5, 5))) == pytest.approx(2.0)


def test_feasible_polygon_empty():
    A = np.array([[1.0, 0.0], [-1.0, 0.0]])
    assert feasible_polygon(A, [-1.0, -1.0], (-5, 5, -5, 5)).shape == (0, 2)


def test_feasible_polygon_matches_sampling():
    rng = np.random.default_rng(0)
    A, b = rng.normal(size=(6, 2)), rng.uniform(0.2, 1.0, 6)
    poly = feasible_polygon(A, b, (-3, 3, -3, 3))
    assert np.all(poly @ A.T <= b + 1e-9)                # every vertex is feasible
    pts = rng.uniform(-3, 3, size=(40000, 2))
    frac = np.mean(np.all(pts @ A.T <= b, axis=1))
    assert _area(poly) == pytest.approx(36 * frac, rel=0.05)


def test_feasible_polygon_bad_input():
    with pytest.raises(ValueError, match="rows"):
        feasible_polygon(np.ones((2, 2)), [1.0], (-1, 1, -1, 1))
    with pytest.raises(ValueError, match="box"):
        feasible_polygon(np.ones((1, 2)), [1.0], (1, -1, -1, 1))


_LABEL = re.compile(r"^(u|y|Δu)\(k\+(\d+)\) (≤|≥) (\S+)$")


@pytest.mark.parametrize("bounds", [
    dict(u_min=-1, u_max=1, du_min=-0.5, du_max=0.5, y_min=-2, y_max=2),
    dict(u_max=1, du_min=-0.5, y_min=-2),
    dict(u_min=-1, y_max=0.5),
    dict(),
])
def test_constraint_labels_describe_each_row_of_11(bounds):
    """Each label, evaluated on random ΔU, gives the sign of its row of A ΔU − b."""
    s = nt.MPCSettings(Hp=4, Hu=2, **bounds)
    m = systems.double_integrator(0.5)
    u_prev = 0.3
    pred = nt.predict(m, [0.2, -0.1], u_prev, s.Hp, s.Hu)
    A, b = qp.stacked_constraints(s, pred, u_prev)
    labels = constraint_labels(s)
    assert len(labels) == A.shape[0]
    rng = np.random.default_rng(2)
    for dU in rng.uniform(-2, 2, size=(20, 2)):
        sig = {"u": u_prev + np.cumsum(dU), "Δu": dU, "y": pred.outputs(dU)}
        row = A @ dU - b
        for lab, r in zip(labels, row):
            name, idx, op, val = _LABEL.match(lab).groups()
            i = int(idx) - (1 if name == "y" else 0)
            v = sig[name][i]
            want = v - float(val) if op == "≤" else float(val) - v
            assert r == pytest.approx(want, abs=1e-12)


# -- notebook 02: the QP -------------------------------------------------------------------

@pytest.mark.parametrize("seed", range(6))
def test_plane_solution_cvxpy_equals_enumeration(seed):
    rng = np.random.default_rng(seed)
    s = default_plane_settings(Hp=int(rng.integers(2, 8)), Q=float(rng.uniform(0.2, 5)),
                               R=float(rng.uniform(0.02, 1)))
    x = rng.uniform(-0.5, 0.5, 2)
    sol = plane_solution(systems.double_integrator(0.5), s, x, 0.0, float(rng.uniform(0.5, 2)))
    assert sol.step.status == "optimal" and sol.hard_feasible
    assert sol.agreement < 1e-6
    assert sol.active                                      # a constraint is active
    assert np.linalg.norm(sol.dU_unconstrained - sol.step.dU) > 1e-3


def test_plane_solution_unconstrained_optimum_solves_the_gradient():
    sol = plane_solution(systems.double_integrator(0.5), default_plane_settings(), [0, 0], 0.0, 1.0)
    H, c = sol.data.P / 2, sol.data.q / 2
    np.testing.assert_allclose(H @ sol.dU_unconstrained + c, 0.0, atol=1e-10)


def test_plane_solution_infeasible_holds_the_input():
    s = default_plane_settings(y_min=0.5)                   # y(k+1) ≥ 0.5 is out of reach
    sol = plane_solution(systems.double_integrator(0.5), s, [0, 0], 0.3, 1.0)
    assert sol.step.status == "infeasible" and not sol.step.ok
    assert sol.step.u == 0.3 and sol.step.du == 0.0
    assert not sol.hard_feasible and sol.dU_check is None


def test_plane_solution_soft_output_agrees_with_daqp():
    s = default_plane_settings(y_min=0.5, soft_output=True)
    sol = plane_solution(systems.double_integrator(0.5), s, [0, 0], 0.0, 1.0)
    assert sol.step.ok and sol.step.slack > 0.1
    assert sol.check_name.startswith("DAQP")
    assert sol.agreement < 1e-6


def test_soft_output_equals_hard_when_feasible():
    m = systems.double_integrator(0.5)
    hard = plane_solution(m, default_plane_settings(), [0, 0], 0.0, 1.0)
    soft = plane_solution(m, default_plane_settings(soft_output=True), [0, 0], 0.0, 1.0)
    np.testing.assert_allclose(soft.step.dU, hard.step.dU, atol=1e-6)
    assert soft.step.slack < 1e-6


def test_solve_daqp_returns_none_when_infeasible():
    data = qp.QPData(np.eye(2), np.zeros(2), np.array([[1.0, 0.0], [-1.0, 0.0]]),
                     np.array([-1.0, -1.0]), 2, 0, 0.0)
    assert solve_daqp(data) is None


def test_plane_dashboard_every_control_extreme(plane_dash):
    for vals in control_extremes(plane_dash):
        text = plane_dash.update(**vals)
        assert "status" in text
        sol = plane_dash.last
        if sol.step.ok and sol.dU_check is not None:
            assert sol.agreement < 1e-6


def test_plane_dashboard_infeasible_and_soft(plane_dash):
    text = plane_dash.update(y_min=0.5, soft=False)
    assert "infeasible" in text and "input held" in text
    text = plane_dash.update(y_min=0.5, soft=True)
    assert "optimal" in text and plane_dash.last.step.slack > 0
    plane_dash.update(y_min=-1.0, soft=False)


def test_plane_dashboard_crossed_bounds(plane_dash):
    text = plane_dash.update(y_min=0.5, y_max=0.0)
    assert "no QP" in text and plane_dash.last is None
    plane_dash.update(y_min=-1.0, y_max=1.2)


def test_plot_closed_loop_draws_bounds():
    m = systems.double_integrator(0.5)
    s = default_plane_settings(Hp=8)
    res = nt.simulate(m, nt.NMPC(m, s), np.ones(20), 20, [0, 0])
    fig = plot_closed_loop(res, s, "run")
    assert len(fig.axes) == 3
    assert res.violation(s.u_min, s.u_max, "u") < 1e-7
    assert res.violation(s.du_min, s.du_max, "du") < 1e-7


def test_plane_solution_compares_every_backend():
    from nmpc_teach.dashboards.qp_plane import available_backends, make_controller
    m = systems.double_integrator(0.5)
    for kw in ({}, {"y_min": 0.5}, {"y_min": 0.5, "soft_output": True}):
        sol = plane_solution(m, default_plane_settings(**kw), [0, 0], 0.0, 1.0)
        assert set(sol.others) == set(available_backends()) - {"cvxpy"}
        for name in sol.others:
            assert sol.others[name].status == sol.step.status
            assert sol.backend_difference(name) < 1e-6
    with pytest.raises(ValueError, match="backend"):
        make_controller(m, default_plane_settings(), "no such backend")


def test_scale_study_orders_of_the_error():
    """Beyond the exact horizon: the paper's error is first order in ΔU, the linearized second."""
    from nmpc_teach.dashboards.predictor import scale_study
    st = scale_study(systems.example2_model(), [0.5, 0.5], 0.2, 2, 2, scales=(0.02, 0.01))
    np.testing.assert_allclose(st["paper"][0] / st["paper"][1], 2.0, rtol=0.1)
    np.testing.assert_allclose(st["linearized"][0] / st["linearized"][1], 4.0, rtol=0.1)
